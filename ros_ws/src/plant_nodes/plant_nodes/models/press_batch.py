"""A batch of fine-blanking presses: N plants with their own parameters and seeds, one compiled call per period.

Each plant is a :class:`~plant_nodes.models.press.PressModel` whose state [x7, x8, x9, v7, v8, v9, f_a]
is a row of the batch's (N, 7) array. Its exact discretisation for the period (Phi, Gamma_u,
Gamma_f0, Gamma_f1 and the sub-step count, taken from the model's own cache, so computed by the same
``discretise`` call) is a row of (N, 7, 7) and (N, 7) arrays, its excitation constants (those of its
:class:`~plant_nodes.models.press.Excitation`) a row of an (N, 10) array, and its M^-1, C, K rows of
(N, 3, 3) arrays. A period is one call of :func:`_step_batch`, which clamps each plant's command to
its actuator's force limit (counting the clamped steps) and runs the sub-steps of
:meth:`PressModel.step` plant by plant.

PressModel.step is numpy, not numba: it computes ``phi @ x + gu * u + gf0 * f0 + gf1 * f1`` with
numpy's matmul and F_exc with Python's math module. The batch does the same operations in the same
order: ``np.dot(phi, x, out)`` in numba, which calls the same BLAS routine (dgemv) that numpy's
matmul calls (numpy's and scipy's bundled OpenBLAS; numba reaches it through scipy), then the three
products added in numpy's order, and F_exc with the same formulas on libm's fmod and cos. So every
plant computes exactly what the single plant computes, bit for bit (tests/plant_nodes/test_press_batch.py,
which would show it if a platform's two BLAS differ: an explicit loop instead of dgemv differs from
numpy in the last bit for most states, as OpenBLAS sums in its own order). The truth (the
accelerations of Eq. 19, the energy) takes the same route.

A plant whose state becomes non-finite is put back to its state before the period, frozen (later
periods skip it) and named by index in :attr:`PressBatch.diverged`; the others go on. The excitation
is on for every plant (PressModel's default, as the rig runs it).

:class:`PressBatchSensors` is the batch of :class:`~plant_nodes.sensors.press.PressSensors`: per plant
its own generator seeded as the single plant's, the accelerometers' and the reference's calibration
errors drawn from it in the same order, and the noise of the groups that have it on drawn ahead in
blocks of periods, so its readings equal the single sensors' bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit

from msgs_bridge.errors import ParameterError
from plant_nodes.models.batch import PlantBatch, check_batch_size
from plant_nodes.models.press import N_DOF, N_STATES, Excitation, PressModel, PressParams
from plant_nodes.sensors.analog import AnalogSensors
from plant_nodes.sensors.analog_batch import AnalogBatch, check_seed
from plant_nodes.sensors.press import NAMES as SENSOR_NAMES
from plant_nodes.sensors.press import PressSensorParams

TRUTH_NAMES = ("x_main_drive", "v_main_drive", "a_main_drive", "x_frame", "v_frame", "a_frame", "x_footing",
               "v_footing", "a_footing", "acc_upper", "acc_lower", "excitation_force", "blanking_force",
               "inertia_force", "actuator_force", "energy")  # PressModel.truth's keys, in its order
_SENSED = tuple(TRUTH_NAMES.index(name) for name in SENSOR_NAMES)  # the truth columns the sensors read

# columns of the excitation constants (Excitation's attributes)
(_E_PERIOD, _E_T0, _E_T_PEAK, _E_T_BREAK, _E_T_END, _E_PEAK_FORCE, _E_F_BREAK, _E_OMEGA, _E_INERTIA_AMP,
 _E_ROD_RATIO) = range(10)
_E_SIZE = 10


def _excitation_row(e: Excitation) -> np.ndarray:
    """The constants :func:`_blanking` and :func:`_inertia` read, from the single model's Excitation."""
    return np.array([e.period, e._t0, e._t_peak, e._t_break, e._t_end, e.peak_force, e._f_break, e._omega,
                     e._inertia_amp, e._rod_ratio])


@njit(cache=True)
def _blanking(t: float, e: np.ndarray) -> float:
    """F_fb(t) [N]: :meth:`Excitation.blanking`, the same operations in the same order."""
    tau = np.fmod(t, e[_E_PERIOD]) - e[_E_T0]
    if tau < 0.0:
        return 0.0
    if tau < e[_E_T_PEAK]:
        return 0.5 * e[_E_PEAK_FORCE] * (1.0 - math.cos(math.pi * tau / e[_E_T_PEAK]))
    if tau < e[_E_T_BREAK]:
        frac = (tau - e[_E_T_PEAK]) / (e[_E_T_BREAK] - e[_E_T_PEAK])
        return e[_E_PEAK_FORCE] - (e[_E_PEAK_FORCE] - e[_E_F_BREAK]) * frac
    if tau < e[_E_T_END]:
        return e[_E_F_BREAK] * (e[_E_T_END] - tau) / (e[_E_T_END] - e[_E_T_BREAK])
    return 0.0


@njit(cache=True)
def _inertia(t: float, e: np.ndarray) -> float:
    """F_y(t) [N]: :meth:`Excitation.inertia`."""
    theta = e[_E_OMEGA] * np.fmod(t, e[_E_PERIOD])
    return e[_E_INERTIA_AMP] * (math.cos(theta) + e[_E_ROD_RATIO] * math.cos(2.0 * theta))


@njit(cache=True)
def _force(t: float, e: np.ndarray) -> float:
    """F_exc(t) = F_y - F_fb [N]: :meth:`Excitation.force`."""
    return _inertia(t, e) - _blanking(t, e)


@njit(cache=True)
def _step_batch(x: np.ndarray, before: np.ndarray, t: np.ndarray, u: np.ndarray, limit: np.ndarray, h: float,
                n: np.ndarray, phi: np.ndarray, gamma: np.ndarray, exc: np.ndarray, work: np.ndarray,
                run: np.ndarray, applied: np.ndarray, clamped: np.ndarray, active: np.ndarray,
                failed: np.ndarray) -> None:
    """One period of the plants with ``run`` set: PressModel.step's clamp and sub-steps (then ``t`` += h).

    ``gamma`` holds Gamma_u, Gamma_f0, Gamma_f1 (3, N, 7). A plant whose state becomes non-finite gets
    its state back and is marked ``failed`` and no longer ``active`` (its clamped step is counted, as the
    single plant counts it before it raises). The bookkeeping is here, not in numpy calls around the
    call: a plant's period is about a microsecond of arithmetic.
    """
    for i in range(x.shape[0]):
        failed[i] = False
        if not run[i]:
            continue
        command = u[i, 0]
        a = min(max(command, -limit[i]), limit[i])
        if a != command:
            clamped[i] += 1
        before[i] = x[i]
        if _substeps(x[i], t[i], a, h / n[i], n[i], phi[i], gamma[0, i], gamma[1, i], gamma[2, i], exc[i],
                     work[i]):
            applied[i] = a
            t[i] += h
        else:
            x[i] = before[i]
            failed[i], active[i] = True, False


@njit(cache=True)
def _substeps(x: np.ndarray, t: float, a: float, hs: float, n: int, phi: np.ndarray, gu: np.ndarray,
              gf0: np.ndarray, gf1: np.ndarray, e: np.ndarray, work: np.ndarray) -> bool:
    """PressModel.step's loop: x = phi @ x + gu a + gf0 F(t_i-1) + gf1 F(t_i), n times; whether x is finite."""
    f0 = _force(t, e)
    for k in range(1, n + 1):
        f1 = _force(t + k * hs, e)
        np.dot(phi, x, work)  # numpy's matmul calls the same dgemv
        for j in range(x.shape[0]):
            x[j] = work[j] + gu[j] * a + gf0[j] * f0 + gf1[j] * f1
        f0 = f1
    for j in range(x.shape[0]):
        if not math.isfinite(x[j]):
            return False
    return True


@njit(cache=True)
def _truth_batch(x: np.ndarray, t: np.ndarray, exc: np.ndarray, minv: np.ndarray, c: np.ndarray, k: np.ndarray,
                 m: np.ndarray, work: np.ndarray, out: np.ndarray) -> None:
    """Rows of :data:`TRUTH_NAMES` at each plant's time, as :meth:`PressModel.truth` computes them."""
    for i in range(x.shape[0]):
        pos, vel = x[i, :N_DOF], x[i, N_DOF:2 * N_DOF]
        blanking, inertia = _blanking(t[i], exc[i]), _inertia(t[i], exc[i])
        f_exc, f_a = inertia - blanking, x[i, 2 * N_DOF]  # _force's value
        acc = _accelerations(pos, vel, f_exc, f_a, minv[i], c[i], k[i], work[i])
        for j in range(N_DOF):
            out[i, 3 * j], out[i, 3 * j + 1], out[i, 3 * j + 2] = pos[j], vel[j], acc[j]
        out[i, 9], out[i, 10], out[i, 11] = acc[1], acc[2], f_exc
        out[i, 12], out[i, 13], out[i, 14] = blanking, inertia, f_a
        out[i, 15] = 0.5 * (np.dot(np.dot(vel, m[i]), vel) + np.dot(np.dot(pos, k[i]), pos))


@njit(cache=True)
def _accelerations(pos: np.ndarray, vel: np.ndarray, f_exc: float, f_a: float, minv: np.ndarray, c: np.ndarray,
                   k: np.ndarray, work: np.ndarray) -> np.ndarray:
    """M^-1 (force - C v - K x) (Eq. 19), as :meth:`PressModel.accelerations`: a view of ``work`` (4, 3)."""
    np.dot(c, vel, work[0])
    np.dot(k, pos, work[1])
    work[2, 0], work[2, 1], work[2, 2] = f_exc, f_a, 0.0
    for j in range(N_DOF):
        work[2, j] = work[2, j] - work[0, j] - work[1, j]
    np.dot(minv, work[2], work[3])
    return work[3]


class PressBatch(PlantBatch):
    """N presses stepped together: ``step(u, h)`` with u of shape (N, 1) actuator forces [N], ``state``,
    ``truth_array()``. ``params`` holds one :class:`PressParams` per plant; all share the period."""

    rig, params_type, model_type, command_doc = "press", PressParams, PressModel, "force"

    def __init__(self, params: Sequence[PressParams]) -> None:
        super().__init__(params)
        n = len(self)
        self._x, self._before = np.zeros((n, N_STATES)), np.zeros((n, N_STATES))
        self._n = np.zeros(n, dtype=np.int64)
        self._phi = np.zeros((n, N_STATES, N_STATES))
        self._gamma = np.zeros((3, n, N_STATES))  # Gamma_u, Gamma_f0, Gamma_f1 of the period
        self._exc = np.zeros((n, _E_SIZE))
        self._limit = np.zeros(n)
        self._structure = np.zeros((4, n, N_DOF, N_DOF))  # M^-1, C, K, M
        self._work = np.zeros((n, N_STATES))
        self._truth_work = np.zeros((n, 4, N_DOF))
        self._applied = np.zeros(n)
        self._clamped = np.zeros(n, dtype=np.int64)
        self._adopt_all()
        self._truth = np.empty((n, len(TRUTH_NAMES)))

    def _adopt(self, i: int, model: PressModel) -> None:
        """Make ``model``'s state a row of the batch (its reset and state use the batch's) and copy its constants."""
        self._x[i] = model._x
        model._x = self._x[i]
        self._n[i] = self._discretised(model, self.period, self._phi[i], self._gamma[:, i])
        self._exc[i] = _excitation_row(model.excitation)
        self._limit[i] = model._limit
        for j, matrix in enumerate((model._minv, model.c, model.k, model.m)):
            self._structure[j, i] = matrix
        self._models[i] = model

    @staticmethod
    def _discretised(model: PressModel, h: float, phi: np.ndarray, gamma: np.ndarray) -> int:
        """``model``'s sub-step count for a step of ``h`` [s], its Phi into ``phi`` and Gammas into ``gamma``."""
        n, (p, gu, gf0, gf1) = model._matrices(h)
        phi[:], gamma[0], gamma[1], gamma[2] = p, gu, gf0, gf1
        return n

    @property
    def models(self) -> tuple[PressModel, ...]:
        """The plants, each a PressModel reading and writing its row of the batch (reset, state, truth),
        its time and clamped steps brought up to the batch's (stepping one alone would detach it)."""
        for i, model in enumerate(self._models):
            model._t, model.clamped_steps = float(self._t[i]), int(self._clamped[i])
        return tuple(self._models)

    @property
    def clamped_steps(self) -> np.ndarray:
        """Each plant's periods with its command clamped to the force limit since its reset (a copy)."""
        return self._clamped.copy()

    def reset(self, x0: Any = None) -> None:
        """Every plant at rest, at its equilibrium (``x0`` None) or displaced by ``x0`` [m] (one or 3 values)."""
        for i in range(len(self)):
            self.reset_plant(i, x0)

    def reset_plant(self, i: int, x0: Any = None, params: PressParams | None = None) -> None:
        """Plant ``i`` at rest at ``x0`` (None: the equilibrium; with new ``params`` if given), active again."""
        if params is not None:
            self._adopt(i, self._checked_model(i, params))
        self._reset_model(i, x0)
        self._applied[i], self._clamped[i] = 0.0, 0

    def step(self, u: np.ndarray, h: float, mask: np.ndarray | None = None) -> np.ndarray:
        """Advance every active plant (of ``mask``, if given) by ``h`` [s] with the forces ``u`` [N] held.

        ``u`` has shape (N, 1); the rows of plants not stepped are not read. Returns the applied
        (clamped) commands (N, 1) (a plant not stepped keeps its last). A plant that fails is frozen
        and listed in :attr:`diverged` (:meth:`check` raises for it); CommandError for a command of
        the wrong shape or a non-finite one (naming the plants), or a bad ``h``.
        """
        u, run = self._checked_step(u, h, mask, 1)
        n, phi, gamma = self._n, self._phi, self._gamma
        if h != self._period:
            n, phi, gamma = np.zeros_like(n), np.zeros_like(phi), np.zeros_like(gamma)
            for i, model in enumerate(self._models):
                n[i] = self._discretised(model, h, phi[i], gamma[:, i])
        # the plants that fail in this period (frozen from now on) are marked in self.failed
        _step_batch(self._x, self._before, self._t, u, self._limit, h, n, phi, gamma, self._exc, self._work,
                    run.copy(), self._applied, self._clamped, self._active, self.failed)
        return self._applied[:, None].copy()

    @property
    def state(self) -> np.ndarray:
        """[x7, x8, x9 [m], v7, v8, v9 [m/s], F_exc(t), f_a [N]] of the plants, shape (N, 8), as PressModel.state."""
        out = np.empty((len(self), N_STATES + 1))
        out[:, :2 * N_DOF] = self._x[:, :2 * N_DOF]
        out[:, 2 * N_DOF] = self.truth_array()[:, TRUTH_NAMES.index("excitation_force")]
        out[:, 2 * N_DOF + 1] = self._x[:, 2 * N_DOF]
        return out

    def truth_array(self) -> np.ndarray:
        """Rows of :data:`TRUTH_NAMES` (all of PressModel.truth's signals, energy included); a view,
        rewritten per call."""
        minv, c, k, m = self._structure
        _truth_batch(self._x, self._t, self._exc, minv, c, k, m, self._truth_work, self._truth)
        return self._truth


class _GroupedAnalogBatch(AnalogBatch):
    """An :class:`AnalogBatch` whose plant may draw noise for some channels only: the press sensors' two
    banks share one generator, and each draws its normals per period only when its group's noise is on
    (the accelerometers' two, then the reference's one), so plant i's block holds standard normals only
    in its noisy columns, drawn as a (block, noisy channels) array: the single sensors' stream."""

    def __init__(self, n: int, channels: int) -> None:
        super().__init__(n, channels)
        self._noisy = np.zeros((n, channels), dtype=np.bool_)

    def adopt_banks(self, i: int, banks: Sequence[AnalogSensors], rng: np.random.Generator,
                    noise: Sequence[bool]) -> None:
        """Plant ``i``'s banks (built in this order from ``rng``, which then draws the noise of those with
        ``noise`` on) as one bank of their channels."""
        self._tables[i] = np.concatenate([bank._table for bank in banks], axis=1)
        self._noisy[i] = np.concatenate([np.full(bank._table.shape[1], on) for bank, on in zip(banks, noise,
                                                                                                  strict=True)])
        self._std[i] = np.concatenate([np.zeros(bank._table.shape[1]) if bank._noise_std is None
                                       else bank._noise_std for bank in banks])
        self._rngs[i] = rng if self._noisy[i].any() else None
        self._refill(i)

    def _refill(self, i: int) -> None:
        rng, noisy = self._rngs[i], self._noisy[i]
        self._noise[i] = 0.0
        if rng is not None:  # each noisy bank's noise_std * standard_normal(k), a block of periods at once
            block = self._noise.shape[1]
            self._noise[i][:, noisy] = self._std[i, noisy] * rng.standard_normal((block, int(noisy.sum())))
        self._next[i] = 0


class PressBatchSensors:
    """The sensors of N presses: ``sample(truth)`` with truth rows (:data:`TRUTH_NAMES`) gives (N, 3) readings
    [acc_upper, acc_lower [m/s^2], excitation_force [N]].

    Plant i's generator is ``numpy.random.default_rng(params[i].seed)``, its accelerometers' and its
    reference's banks built from it in :class:`~plant_nodes.sensors.press.PressSensors`' order, so its
    readings are that class's with the same parameters, bit for bit.
    """

    NAMES = SENSOR_NAMES

    def __init__(self, params: Sequence[PressSensorParams]) -> None:
        params = list(params)
        n = check_batch_size(len(params), "PressBatchSensors")
        self._banks = _GroupedAnalogBatch(n, len(self.NAMES))
        self._columns = list(_SENSED)
        for i, p in enumerate(params):
            self.reset_plant(i, p)

    def __len__(self) -> int:
        return len(self._banks)

    def reset_plant(self, i: int, params: PressSensorParams) -> None:
        """Plant ``i``'s sensors rebuilt from ``params``: generator seeded anew, calibration drawn, noise refilled."""
        if not isinstance(params, PressSensorParams):
            raise ParameterError(f"PressBatchSensors: plant {i}'s sensors must be PressSensorParams, got "
                                 f"{type(params).__name__}")
        rng = np.random.default_rng(check_seed(params.seed, f"PressBatchSensors: plant {i}'s sensors.seed"))
        acc = AnalogSensors((params.acceleration, params.acceleration), calibration_error=params.calibration_error,
                            noise=params.acceleration_noise, rng=rng)  # PressSensors' order: accelerometers first
        ref = AnalogSensors((params.reference,), calibration_error=params.calibration_error,
                            noise=params.reference_noise, rng=rng)
        self._banks.adopt_banks(i, (acc, ref), rng, (params.acceleration_noise, params.reference_noise))

    def sample(self, truth: np.ndarray, t: np.ndarray | None = None) -> np.ndarray:
        """Readings (N, 3) in :attr:`NAMES`' order of truth rows (:meth:`PressBatch.truth_array`); ``t`` is
        accepted for the sensor protocol."""
        return self._banks.sample(truth[:, self._columns])
