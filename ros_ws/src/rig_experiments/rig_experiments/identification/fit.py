"""The fit: bounded nonlinear least squares on the window predictions, and the intervals of its estimates.

Parameters are fitted as ``z = log(theta / theta_start)`` (positive, and of one scale), except the
upper one of an ordered pair (the rig's :attr:`~.shooting.ShootingPredictor.ORDERED` name suffixes,
e.g. hust's ``static_force`` over its direction's ``coulomb_force``) when both are fitted: it is
fitted as the excess ``upper - lower = excess_start exp(z)``, so upper >= lower holds for every trial.
A signed term that starts at zero (a sensor's calibration offset or gain error, :class:`Additive`) is
fitted as ``value = unit z`` within its bounds instead.
The residual is the predicted minus the measured signal over its scale
(:class:`~rig_experiments.identification.config.Scales`).

Intervals: the covariance of z is ``(J^T J)^-1`` with J the Jacobian at the optimum (from
``least_squares``), each signal's rows weighted by 1 / (its residual RMS * sqrt(tau)), tau =
1 + 2 sum_k rho_k the integrated autocorrelation of its residuals up to ``autocorrelation_lag`` (so
correlated residuals count as fewer independent samples, Bartlett 1946); the covariance of the
physical values follows by the delta method. A parameter whose interval half-width exceeds its
value is *not identifiable* from the bag, and is reported so.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import sparse
from scipy.optimize import least_squares
from scipy.stats import norm

from msgs_bridge.errors import ParameterError
from rig_experiments.identification.config import IdentificationParams, LeastSquares

Ordered = tuple[tuple[str, str], ...]  # (upper, lower) name suffixes


def normal_quantile(confidence: float) -> float:
    """The half-width of a two-sided ``confidence`` interval of a standard normal variable (1.96 at 95 %)."""
    return float(norm.ppf(0.5 + confidence / 2.0))

@dataclass(frozen=True)
class Profile:
    """A parameter's profile-likelihood interval [low, high] (physical values): where the weighted cost, the
    others refitted, has risen by the confidence's chi-square quantile (1 dof) over its minimum. ``open_low`` /
    ``open_high``: the fit's bound was reached first, so the interval reaches at least that far. ``refits``:
    the constrained fits it took."""

    low: float
    high: float
    open_low: bool
    open_high: bool
    refits: int

    def half_width(self, value: float) -> float:
        """The wider side about ``value``; infinite when a side is open."""
        if self.open_low or self.open_high:
            return math.inf
        return max(value - self.low, self.high - value)


@dataclass(frozen=True)
class Estimate:
    """One fitted parameter: its start, estimate, interval half-width and what can be said of it."""

    name: str
    start: float
    value: float
    half_width: float
    unit: str
    at_bound: bool
    # an interval this narrow counts as determined even when the value is smaller (a term that may be 0:
    # a sensor's offset known to 2 kPa is known, whether it is 5 or 0.5 kPa); 0 for the positive parameters
    resolution: float = 0.0
    signed: bool = False  # a term fitted from zero (:class:`Additive`), not a positive parameter about its start
    profile: Profile | None = None  # the profile-likelihood interval, where asked for (:func:`profile_interval`)

    @property
    def identifiable(self) -> bool:
        """Its interval no wider than its value (or its resolution): the profile's wider side where profiled."""
        half = self.half_width if self.profile is None else self.profile.half_width(self.value)
        return bool(math.isfinite(half) and half <= max(abs(self.value), self.resolution))

    @property
    def interval(self) -> tuple[float, float]:
        """(low, high): the profile's where profiled, else the linearised value +- half_width."""
        return (self.low, self.high) if self.profile is None else (self.profile.low, self.profile.high)

    def holds(self, value: float) -> bool:
        """Whether ``value`` lies inside :attr:`interval`."""
        low, high = self.interval
        return bool(low <= value <= high)

    @property
    def low(self) -> float:
        return self.value - self.half_width

    @property
    def high(self) -> float:
        return self.value + self.half_width


@dataclass(frozen=True)
class FitResult:
    estimates: tuple[Estimate, ...]
    values: dict[str, float]
    residual_scale: dict[str, float]  # per signal: RMS of the weighted residual at the optimum
    inflation: dict[str, float]  # per signal: tau of the interval inflation
    cost_start: float
    cost: float
    nfev: int
    status: str
    confidence: float
    covariance: np.ndarray | None = field(default=None, repr=False, compare=False)  # of the values, in names order
    runs: int = 1  # least_squares runs: 1 + the continuations taken (config least_squares.continuations)


@dataclass(frozen=True)
class Additive:
    """A signed term fitted from zero, ``value = unit z`` with ``|z| <= bound``: a sensor's calibration offset
    (unit: the channel's scale) or gain error (unit 1). ``resolution`` is :attr:`Estimate.resolution`."""

    unit: float
    bound: float
    resolution: float
    unit_name: str


class Parameterisation:
    """Between the fitted z and the physical parameter values (see the module's docstring): the estimated
    plant parameters, then the ``additive`` terms."""

    def __init__(self, start: Mapping[str, float], params: IdentificationParams, ordered: Ordered = (),
                 additive: Mapping[str, Additive] | None = None) -> None:
        self.additive = dict(additive or {})
        positive = params.estimate.names
        self.names = (*positive, *self.additive)
        self.start = {**{n: float(start[n]) for n in positive}, **{n: 0.0 for n in self.additive}}
        self.lower_of = {n: n[: -len(up)] + low for n in positive for up, low in ordered
                         if n.endswith(up) and n[: -len(up)] + low in positive}
        self.excess = set(self.lower_of)
        bounds = [a.bound for a in self.additive.values()]
        self.lower = np.concatenate([np.log(np.asarray(params.estimate.low)), -np.asarray(bounds, dtype=float)])
        self.upper = np.concatenate([np.log(np.asarray(params.estimate.high)), np.asarray(bounds, dtype=float)])

    def base(self, name: str) -> float:
        """What exp(z) multiplies: the start, or the start's static excess."""
        return self.start[name] - self.start[self.lower_of[name]] if name in self.excess else self.start[name]

    def _plain(self, z: np.ndarray) -> dict[str, float]:
        """Each name's own term: base exp(z) (positive), unit z (additive)."""
        return {n: self.additive[n].unit * zi if n in self.additive else self.base(n) * math.exp(zi)
                for n, zi in zip(self.names, z, strict=True)}

    def values(self, z: np.ndarray) -> dict[str, float]:
        plain = self._plain(z)
        return {n: plain[n] + plain[self.lower_of[n]] if n in self.excess else plain[n] for n in self.names}

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        """d values / d z (rows: the names, columns: z)."""
        plain = self._plain(z)
        g = np.diag([self.additive[n].unit if n in self.additive else plain[n] for n in self.names])
        for n in self.excess:
            i, j = self.names.index(n), self.names.index(self.lower_of[n])
            g[i, j] = plain[self.lower_of[n]]
        return g


Residuals = Callable[[dict[str, float], np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Problem:
    """What :func:`fit` fits: ``residuals(values, nuisance)`` is the weighted residual vector, entry i of
    signal ``signal_of[i]``; ``nuisance`` are per-window variables (the window-start states), bounded by
    ``nuisance_low`` and ``nuisance_high``, and ``sparsity`` (rows x nuisance) says which residuals each moves."""

    residuals: Residuals
    signal_of: np.ndarray
    nuisance_start: np.ndarray
    nuisance_low: np.ndarray
    nuisance_high: np.ndarray
    sparsity: Any  # scipy.sparse matrix, rows x len(nuisance_start)
    # signals whose rows are already over their true scale (a reading's noise pinning a node): weighted as
    # given, not by their residual RMS, which a free variable per row makes too small (0.3 seen on zju)
    known_scale: tuple[int, ...] = ()
    # a signal's weighted residual RMS below this is taken as this: a still joint's quantised reading, which the
    # prediction from it meets almost exactly, would otherwise weigh its rows without limit (0: no floor)
    scale_floor: float = 0.0


def fit(problem: Problem, start: Mapping[str, float], units: Mapping[str, str], params: IdentificationParams,
        signals: tuple[str, ...], ordered: Ordered = (), additive: Mapping[str, Additive] | None = None,
        profile: Sequence[str] = ()) -> tuple[FitResult, np.ndarray]:
    """Fit ``params.estimate.names`` from ``start`` and the ``additive`` terms from zero with the problem's
    nuisance variables, the ``ordered`` pairs kept in order; the result and the fitted nuisance. The names in
    ``profile`` also get their profile-likelihood interval (:func:`profile_interval`)."""
    shape = Parameterisation(start, params, ordered, additive)
    p = len(shape.names)

    def weighted(theta: np.ndarray) -> np.ndarray:
        return problem.residuals(shape.values(theta[:p]), theta[p:])

    x0 = np.concatenate([np.zeros(p), problem.nuisance_start])
    lower = np.concatenate([shape.lower, problem.nuisance_low])
    upper = np.concatenate([shape.upper, problem.nuisance_high])
    x0 = np.clip(x0, lower, upper)
    sparsity = sparse.hstack([sparse.csr_matrix(np.ones((len(problem.signal_of), p))), problem.sparsity]).tocsr()
    r0 = weighted(x0)
    result, runs = _least_squares(weighted, x0, (lower, upper), sparsity, params.least_squares)
    scale, inflation = {}, {}
    rows = np.empty(len(result.fun))
    for i, name in enumerate(signals):
        r = result.fun[problem.signal_of == i]
        known = i in problem.known_scale or not r.size
        scale[name] = 1.0 if known else max(float(np.sqrt(np.mean(r ** 2))), problem.scale_floor)
        inflation[name] = 1.0 if known else integrated_autocorrelation(r, params.autocorrelation_lag)
        rows[problem.signal_of == i] = 1.0 / (max(scale[name], 1e-300) * math.sqrt(inflation[name]))
    jac = sparse.csr_matrix(result.jac).multiply(rows[:, None]).tocsr()
    cov_z = _covariance(jac)[:p, :p]  # the nuisance velocities' uncertainty is in the parameters' block
    g = shape.jacobian(result.x[:p])
    cov = g @ cov_z @ g.T
    q = normal_quantile(params.confidence)
    values = shape.values(result.x[:p])
    unknown = [n for n in profile if n not in shape.names]
    if unknown:
        raise ParameterError(f"profile: {unknown[0]!r} is not a fitted parameter (fitted: {', '.join(shape.names)})")
    weighted_problem = _Weighted(weighted, rows, (lower, upper), sparsity, params.least_squares)
    profiles = {n: profile_interval(weighted_problem, shape, result.x, shape.names.index(n),
                                    q * math.sqrt(max(cov_z[shape.names.index(n), shape.names.index(n)], 0.0)), q)
                for n in profile}
    estimates = tuple(Estimate(n, shape.start[n], values[n], q * math.sqrt(max(cov[i, i], 0.0)),
                               shape.additive[n].unit_name if n in shape.additive else units.get(n, ""),
                               bool(result.active_mask[i] != 0),
                               shape.additive[n].resolution if n in shape.additive else 0.0, n in shape.additive,
                               profiles.get(n))
                      for i, n in enumerate(shape.names))
    return (FitResult(estimates, values, scale, inflation, float(0.5 * r0 @ r0), float(result.cost),
                      int(result.nfev), str(result.message), params.confidence, cov, runs), result.x[p:])


EVALUATION_LIMIT = 0  # least_squares' status when it stopped at max_nfev


def _least_squares(weighted: Callable[[np.ndarray], np.ndarray], x0: np.ndarray,
                   bounds: tuple[np.ndarray, np.ndarray], sparsity: Any, ls: LeastSquares) -> tuple[Any, int]:
    """``least_squares`` (trf) from ``x0``, run again from where it ended while it ends at ``max_nfev`` (at most
    ``continuations`` times); the last run's result with the evaluations of all, and the number of runs.

    A run that ends at its limit in a flat valley (sandia seed 5: E, Kt and the tip mass trade) has shrunk its
    trust region there; a fresh run from its end, with a new Jacobian scaling, converged in 8 more evaluations
    (docs/identification.md "sandia")."""
    result, runs, evaluations = None, 0, 0
    while runs == 0 or (result.status == EVALUATION_LIMIT and runs <= ls.continuations):
        start = x0 if result is None else result.x
        result = least_squares(weighted, start, bounds=bounds, method="trf", x_scale="jac", max_nfev=ls.max_nfev,
                               ftol=ls.ftol, xtol=ls.xtol, gtol=ls.gtol, diff_step=ls.diff_step,
                               jac_sparsity=sparsity, tr_solver="lsmr")
        runs += 1
        evaluations += result.nfev
    result.nfev = evaluations
    return result, runs


@dataclass(frozen=True)
class _Weighted:
    """The fit's residual with the rows weighted as the intervals weigh them (1 / (RMS sqrt(tau)) per signal),
    its bounds, sparsity and least-squares options: what a profile refits."""

    residuals: Callable[[np.ndarray], np.ndarray]
    rows: np.ndarray
    bounds: tuple[np.ndarray, np.ndarray]
    sparsity: Any
    ls: LeastSquares

    def refit(self, start: np.ndarray, fixed: int | None) -> tuple[float, np.ndarray]:
        """(the least weighted cost sum r_w^2, its x) from ``start``, entry ``fixed`` held at its start value."""
        lower, upper = self.bounds
        free = np.ones(start.size, dtype=bool)
        if fixed is not None:
            free[fixed] = False

        def residuals(v: np.ndarray) -> np.ndarray:
            x = start.copy()
            x[free] = v
            return self.residuals(x) * self.rows

        ls = self.ls
        # lsmr's 2-d subspace needs two free variables (scipy's trf fails with one); a problem that small is dense
        small = int(free.sum()) < SPARSE_FROM
        solver = {"tr_solver": "exact"} if small else {
            "tr_solver": "lsmr", "jac_sparsity": sparse.csc_matrix(self.sparsity)[:, np.flatnonzero(free)]}
        result = least_squares(residuals, np.clip(start[free], lower[free], upper[free]),
                               bounds=(lower[free], upper[free]), method="trf", x_scale="jac", max_nfev=ls.max_nfev,
                               ftol=ls.ftol, xtol=ls.xtol, gtol=ls.gtol, diff_step=ls.diff_step, **solver)
        x = start.copy()
        x[free] = result.x
        return float(result.fun @ result.fun), x


SPARSE_FROM = 3  # free variables from which a refit uses the sparse solver
PROFILE_TOLERANCE = 0.02  # a side's crossing is taken when sqrt(rise) is within 2 % of the quantile
PROFILE_STEPS = 8  # constrained refits per side at most (the search doubles the step, then interpolates)


def profile_interval(problem: _Weighted, shape: Parameterisation, x_opt: np.ndarray, index: int,
                     linear_half_z: float, quantile: float) -> Profile:
    """The profile-likelihood interval of fitted entry ``index`` (Venzon & Moolgavkar 1988): z_index held at
    trial values and the rest (the other parameters, the nuisance) refitted, each side searched for where the
    weighted cost has risen by ``quantile``^2 (3.84 at 95 %) over its minimum. The linearised interval's
    half-width ``linear_half_z`` (in z) is the first step. The root of sqrt(rise) - quantile is interpolated
    (sqrt(rise) is linear in z where the cost is quadratic, so a quadratic cost gives the linearised interval
    back, tests/rig_experiments/test_identification_fit.py). An ordered pair's upper member is fitted as its
    excess over the lower (the module's docstring), so its profile holds the excess and refits the lower."""
    base, x_min = problem.refit(x_opt, None)  # the weighted cost's own minimum, near the fit's
    p = len(shape.names)
    lower, upper = problem.bounds
    step = linear_half_z if math.isfinite(linear_half_z) and linear_half_z > 0.0 else 0.1
    ends, opens, refits = [], [], 1
    for sign in (-1.0, 1.0):
        end, is_open, used = _profile_side(problem, x_min, index, base, sign, step, quantile,
                                           (float(lower[index]), float(upper[index])))
        refits += used
        ends.append(shape.values(end[:p])[shape.names[index]])
        opens.append(is_open)
    low, high = sorted(ends)
    return Profile(low, high, opens[0], opens[1], refits)


def _profile_side(problem: _Weighted, x_min: np.ndarray, index: int, base: float, sign: float, step: float,
                  quantile: float, bounds: tuple[float, float]) -> tuple[np.ndarray, bool, int]:
    """The x where sqrt(rise) reaches ``quantile`` on one side of z_index's minimum; whether the bound came first;
    the refits."""
    z0 = float(x_min[index])
    limit = bounds[0] if sign < 0 else bounds[1]
    inside, inside_root = x_min, 0.0  # the last point below the quantile and its sqrt(rise)
    x_start, crossed = x_min, False
    for refit in range(1, PROFILE_STEPS + 1):
        trial = z0 + sign * step
        at_bound = (trial - limit) * sign >= 0.0
        trial = limit if at_bound else trial
        x = x_start.copy()
        x[index] = trial
        cost, x = problem.refit(x, index)
        root = math.sqrt(max(cost - base, 0.0))
        if abs(root - quantile) <= PROFILE_TOLERANCE * quantile:
            return x, False, refit
        if root > quantile:  # crossed: interpolate between the last point inside and this one
            crossed = True
            fraction = (quantile - inside_root) / (root - inside_root)
            z_inside = float(inside[index])
            step = abs(z_inside + fraction * (trial - z_inside) - z0)
            x_start = inside
            continue
        if at_bound:
            return x, True, refit
        inside, inside_root, x_start = x, root, x
        # below: go further, by the root's slope so far (sqrt(rise) ~ |z - z0| / sigma), at most doubling
        step = min(2.0 * step, step * quantile / root) if root > 0.0 else 2.0 * step
    return inside, not crossed, PROFILE_STEPS  # never crossed: the interval reaches at least this far


def fit_nuisance(problem: Problem, values: Mapping[str, float], params: IdentificationParams) -> np.ndarray:
    """The nuisance variables alone for fixed parameter ``values`` (a model's best window starts on a bag)."""
    low, high = problem.nuisance_low, problem.nuisance_high
    x0 = np.clip(problem.nuisance_start, low, high)
    result, _runs = _least_squares(lambda v: problem.residuals(dict(values), v), x0, (low, high), problem.sparsity,
                                   params.least_squares)
    return result.x


def _covariance(j: Any) -> np.ndarray:
    """(J^T J)^-1; directions the data do not see (eigenvalues below 1e-14 of the largest) get a variance of
    1e14 times the best one, i.e. an interval far wider than any value (not identifiable), never a small one."""
    lam, vec = np.linalg.eigh((j.T @ j).toarray() if sparse.issparse(j) else j.T @ j)
    floor = max(float(lam.max()), 1e-300) * 1e-14
    return (vec / np.maximum(lam, floor)) @ vec.T


def integrated_autocorrelation(r: np.ndarray, lags: int) -> float:
    """tau = 1 + 2 sum_{k=1..lags} rho_k of ``r`` (at least 1): how many correlated samples make one independent."""
    if lags <= 0 or r.size <= lags + 1:
        return 1.0
    rho = autocorrelation(r, lags)
    return max(1.0, 1.0 + 2.0 * float(np.sum(rho[1:])))


def autocorrelation(r: np.ndarray, lags: int) -> np.ndarray:
    """Sample autocorrelation rho_0..rho_lags of ``r`` (rho_0 = 1)."""
    d = r - r.mean()
    var = float(d @ d)
    if var <= 0.0:
        return np.concatenate([[1.0], np.zeros(lags)])
    return np.array([float(d[: d.size - k] @ d[k:]) / var for k in range(lags + 1)])


def summary(result: FitResult) -> dict[str, Any]:
    """The fit as plain data (for JSON)."""
    return {"confidence": result.confidence, "cost_start": result.cost_start, "cost": result.cost,
            "evaluations": result.nfev, "runs": result.runs, "status": result.status,
            "residual_scale": result.residual_scale,
            "interval_inflation_tau": result.inflation,
            "estimates": {e.name: {"start": e.start, "value": e.value, "half_width": e.half_width,
                                   "low": e.low, "high": e.high, "unit": e.unit, "at_bound": e.at_bound,
                                   "identifiable": e.identifiable, "signed": e.signed,
                                   "resolution": e.resolution, "profile": _profile_summary(e.profile)}
                              for e in result.estimates}}


def _profile_summary(profile: Profile | None) -> dict[str, Any] | None:
    if profile is None:
        return None
    return {"low": profile.low, "high": profile.high, "open_low": profile.open_low, "open_high": profile.open_high,
            "refits": profile.refits}
