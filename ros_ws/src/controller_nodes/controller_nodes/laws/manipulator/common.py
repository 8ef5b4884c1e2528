"""Shared parts of the manipulator laws: parameter schema, nominal dynamics, velocity estimate, IO spec,
and the equivalent-plus-switching sliding law that ETSM, FETSM and ESM specialise (Liu 2021 Eq. 4-13).

Joint count N, the controller's own copy of the arm (``model``), the gains and the torque limits are
parameters; nothing here knows the plant's configuration. Channels: inputs q1..qN [rad] (plus
dq1..dqN [rad/s] if ``velocity.estimator: measured``), outputs tau1..tauN [N m]; ``tracked`` is
q1..qN and the reference vector is derivative-major, [q1r..qNr, dq1r..dqNr, ddq1r..ddqNr, ...].

Nominal dynamics (``model.kind``): ``two_link``, the point-mass arm of Liu 2021 ref. [29]
(:class:`TwoLinkDynamics`); ``urdf``, any serial arm from its robot description through Pinocchio
(:class:`UrdfDynamics`: M(q) by CRBA, V(q, q') q' + G(q) by RNEA at zero acceleration, the armature
N^2 Jm of the geared motors added to M), with the channels named as the rig names them: <joint>
[rad], <joint>_velocity [rad/s], <joint>_torque [N m] (the AUTAREP arm's, as
:mod:`controller_nodes.laws.autarep.common`; docs/fetsm.md "On the AUTAREP arm").

Sliding law (e = qd - q, r = p/q, odd powers x^a = sign(x) |x|^a)::

    s_j   = e_j + e_j'^r / beta_j                                              (Eq. 4)
    tau   = M(q) [qd'' + (beta / r) e'^(2 - r)] + V(q, q') q' + G(q)           (Eq. 11)
            + eps_j kappa_j sgn(s_j),  kappa_j = max|Delta_j + d_j| + eta      (Eq. 12-13)

with eps_j = 1 (ETSM; ESM with r = 1, the linear surface of Table 6's p = q = 1) or the fuzzy gain
of :mod:`.fuzzy` (FETSM). For odd p and q the powers are real and sign-preserving.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from controller_nodes.base import Channel, Controller, IOSpec
from controller_nodes.filters import DerivativeFilter
from msgs_bridge.errors import ParameterError
from msgs_bridge.params import param, positive


@dataclass(frozen=True)
class UrdfArm:
    """kind ``urdf``: the controller's copy of a serial arm (robot description, gears, rotor inertia)."""

    file: str = param("", doc="robot description: package://<pkg>/<path> or an absolute path")
    joints: tuple[str, ...] = param((), doc="URDF joint names in command order (also the channel names)")
    gear_ratio: tuple[float, ...] = param((), doc="N per joint, for the armature N^2 Jm", low=0.0,
                                          low_exclusive=True)
    rotor_inertia: float = param(0.0, unit="kg m^2", doc="Jm of every motor", low=0.0)


TWO_LINK_FIELDS = ("mass1", "mass2", "length1", "length2")


def numbered_channels(n: int) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """(q1..qN, dq1..dqN, tau1..tauN): the channels of the two-link rig and of laws without a model."""
    js = range(1, n + 1)
    return tuple(f"q{j}" for j in js), tuple(f"dq{j}" for j in js), tuple(f"tau{j}" for j in js)


@dataclass(frozen=True)
class ArmModel:
    """The controller's nominal copy of the arm: the two-link point-mass model of Liu 2021 ref. [29]
    (``kind: two_link``, the mass and length fields) or a URDF arm (``kind: urdf``, the ``urdf`` group)."""

    gravity: float = param(unit="m/s^2", doc="g", low=0.0)
    mass1: float = param(0.0, unit="kg", doc="two_link: m1, point mass at the end of link 1", low=0.0,
                         low_exclusive=True)
    mass2: float = param(0.0, unit="kg", doc="two_link: m2, point mass at the end of link 2", low=0.0,
                         low_exclusive=True)
    length1: float = param(0.0, unit="m", doc="two_link: r1, length of link 1", low=0.0, low_exclusive=True)
    length2: float = param(0.0, unit="m", doc="two_link: r2, length of link 2", low=0.0, low_exclusive=True)
    kind: Literal["two_link", "urdf"] = param("two_link", doc="dynamics model: two_link or urdf")
    urdf: UrdfArm = dataclasses.field(default_factory=UrdfArm)

    def __post_init__(self) -> None:
        if self.kind == "two_link":
            missing = [f"model.{name}" for name in TWO_LINK_FIELDS if not getattr(self, name) > 0.0]
            if missing:
                raise ParameterError(f"model.kind = 'two_link' needs {', '.join(missing)} (positive)")
        elif not self.urdf.file or not self.urdf.joints:
            raise ParameterError("model.kind = 'urdf' needs model.urdf.file (the robot description) and "
                                 "model.urdf.joints (its joint names in command order)")

    @property
    def joints(self) -> int:
        """Number of joints the model describes."""
        return 2 if self.kind == "two_link" else len(self.urdf.joints)

    def channel_names(self) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
        """(angle, rate, torque) channel names per joint: q1.., dq1.., tau1.. (two_link) or the rig's
        <joint>, <joint>_velocity, <joint>_torque (urdf)."""
        if self.kind == "two_link":
            return numbered_channels(self.joints)
        names = self.urdf.joints
        return names, tuple(f"{j}_velocity" for j in names), tuple(f"{j}_torque" for j in names)


class TwoLinkDynamics:
    """M(q), V(q, q') q' + G(q) of the two-link arm in Python floats (docs/fetsm.md "## Model")."""

    def __init__(self, model: ArmModel) -> None:
        m1, m2, r1, r2 = model.mass1, model.mass2, model.length1, model.length2
        self._a = (m1 + m2) * r1 * r1 + m2 * r2 * r2
        self._b = m2 * r1 * r2
        self._c = m2 * r2 * r2
        self._g1 = (m1 + m2) * r1 * model.gravity
        self._g2 = m2 * r2 * model.gravity

    def terms(self, q: Sequence[float], w: Sequence[float]) -> tuple[tuple[tuple[float, float], ...], list[float]]:
        """(M as rows (kg m^2), V q' + G (N m)) at angles ``q`` (rad) and rates ``w`` (rad/s)."""
        c2, s2 = math.cos(q[1]), math.sin(q[1])
        bc, bs = self._b * c2, self._b * s2
        m12 = self._c + bc
        mass = ((self._a + 2.0 * bc, m12), (m12, self._c))
        c12 = math.cos(q[0] + q[1])
        bias = [-bs * w[1] * w[0] - bs * (w[0] + w[1]) * w[1] + self._g1 * math.cos(q[0]) + self._g2 * c12,
                bs * w[0] * w[0] + self._g2 * c12]
        return mass, bias

    def inverse(self, q: Sequence[float], w: Sequence[float], accel: Sequence[float]) -> list[float]:
        """M(q) accel + V(q, q') q' + G(q) (N m)."""
        mass, bias = self.terms(q, w)
        return [sum(mass[i][k] * accel[k] for k in range(2)) + bias[i] for i in range(2)]


class UrdfDynamics:
    """M(q), V(q, q') q' + G(q) of a URDF arm by Pinocchio (CRBA; RNEA at zero acceleration), armature included.

    The Pinocchio model is the one the AUTAREP laws build (:func:`~controller_nodes.laws.autarep.common.
    pinocchio_arm`: the URDF's joints checked against ``model.urdf.joints``, N^2 Jm, g along -z).
    """

    def __init__(self, model: ArmModel) -> None:
        import pinocchio as pin  # here: the registry imports this module for every rig

        from controller_nodes.laws.autarep.common import pinocchio_arm

        u = model.urdf
        self.model = pinocchio_arm(u.file, u.joints, u.gear_ratio, u.rotor_inertia, model.gravity)
        self.data = self.model.createData()
        self._crba, self._rnea = pin.crba, pin.rnea
        self._zero = np.zeros(self.model.nv)
        self.lower = np.array(self.model.lowerPositionLimit, dtype=float)
        self.upper = np.array(self.model.upperPositionLimit, dtype=float)

    def terms(self, q: Sequence[float], w: Sequence[float]) -> tuple[list[list[float]], list[float]]:
        """(M as rows (kg m^2), V q' + G (N m)) at angles ``q`` (rad) and rates ``w`` (rad/s)."""
        qa, wa = np.asarray(q, dtype=float), np.asarray(w, dtype=float)
        upper = self._crba(self.model, self.data, qa)  # Pinocchio fills the upper triangle only
        mass = np.triu(upper) + np.triu(upper, 1).T
        bias = self._rnea(self.model, self.data, qa, wa, self._zero)
        return mass.tolist(), bias.tolist()

    def inverse(self, q: Sequence[float], w: Sequence[float], accel: Sequence[float]) -> list[float]:
        """M(q) accel + V(q, q') q' + G(q) (N m): one RNEA call."""
        return self._rnea(self.model, self.data, np.asarray(q, dtype=float), np.asarray(w, dtype=float),
                          np.asarray(accel, dtype=float)).tolist()


DYNAMICS: dict[str, Any] = {"two_link": TwoLinkDynamics, "urdf": UrdfDynamics}


@dataclass(frozen=True)
class VelocityParams:
    """Where the joint rates come from: measured channels (oracle) or the encoders' angles."""

    estimator: Literal["measured", "difference"] = param(
        doc="measured: dq channels (the paper's full state); difference: from the sampled angles")
    rate_max: float = positive("rad/s", "range of the dq channels (documentation of the inputs)")
    cutoff: float = param(0.0, unit="Hz", doc="difference: low-pass corner of the derivative filter; 0 = "
                          "plain backward difference", low=0.0)
    order: int = param(1, unit="1", doc="difference with a cutoff: order of the filter's low-pass (1 or 2)",
                       low=1, high=2)
    damping: float = param(0.7071, unit="1", doc="damping of the second-order low-pass", low=0.0,
                           low_exclusive=True)


@dataclass(frozen=True)
class ActuatorLimits:
    """Torque range of the commands; the base class clamps to it and counts saturation."""

    torque_max: tuple[float, ...] = param(unit="N m", doc="|tau_j| limit, one per joint")


def check_per_joint(name: str, values: Sequence[float], joints: int, *, positive_only: bool = True) -> None:
    """ParameterError unless ``values`` has one finite (and positive) entry per joint."""
    ok = len(values) == joints and all(math.isfinite(v) and (v > 0.0 or not positive_only) for v in values)
    if not ok:
        kind = "positive finite" if positive_only else "finite"
        raise ParameterError(f"{name} = {tuple(values)!r} must hold {joints} {kind} values (one per joint)")


def check_common(p: Any) -> None:
    """Joint count consistent across the model, the limits and the velocity estimate of a parameter set."""
    if p.model.joints != p.joints:
        raise ParameterError(f"joints = {p.joints!r} but model.kind = {p.model.kind!r} has {p.model.joints}")
    check_limits_and_rates(p)


def check_limits_and_rates(p: Any) -> None:
    """One torque limit per joint; a velocity low-pass below the Nyquist frequency."""
    check_per_joint("actuator.torque_max", p.actuator.torque_max, p.joints)
    if p.velocity.cutoff and p.velocity.cutoff >= 0.5 / p.period:
        raise ParameterError(f"velocity.cutoff = {p.velocity.cutoff!r} Hz must be below the Nyquist "
                             f"frequency {0.5 / p.period!r} Hz")


def manipulator_io_spec(p: Any, reference_order: int) -> IOSpec:
    """Channels of an N-joint torque controller (module docstring; names from :meth:`ArmModel.channel_names`)."""
    model = getattr(p, "model", None)  # a law without a model (PID) has the numbered channels
    angles, rates, torques = numbered_channels(p.joints) if model is None else model.channel_names()
    inputs = [Channel(a, "rad", -math.tau, math.tau, doc=f"joint {j + 1} angle") for j, a in enumerate(angles)]
    if p.velocity.estimator == "measured":
        vmax = p.velocity.rate_max
        inputs += [Channel(r, "rad/s", -vmax, vmax, doc=f"joint {j + 1} rate") for j, r in enumerate(rates)]
    outputs = tuple(Channel(name, "N m", -lim, lim, 0.0, f"joint {j + 1} torque")
                    for j, (name, lim) in enumerate(zip(torques, p.actuator.torque_max, strict=True)))
    return IOSpec(inputs=tuple(inputs), outputs=outputs, period_s=p.period, reference_order=reference_order,
                  tracked=angles)


class JointRates:
    """Joint rates from the measurement: the dq channels, or a (filtered) difference of the angles."""

    def __init__(self, p: Any) -> None:
        self._n, self._h = p.joints, p.period
        self._measured = p.velocity.estimator == "measured"
        v = p.velocity
        self._filters = ([DerivativeFilter(p.period, v.cutoff, v.order, v.damping) for _ in range(self._n)]
                         if p.velocity.cutoff else None)
        self._last: list[float] = []

    def reset(self, y: list[float]) -> None:
        """Start at rest at the measured angles (bumpless: the first estimate is 0)."""
        self._last = list(y[:self._n])
        if self._filters is not None:
            for f, q in zip(self._filters, self._last, strict=True):
                f.reset(q)

    def __call__(self, y: list[float]) -> list[float]:
        """dq (rad/s) for the measurement ``y``."""
        n = self._n
        if self._measured:
            return y[n:2 * n]
        if self._filters is not None:
            return [f.step(q) for f, q in zip(self._filters, y[:n], strict=True)]
        angles, h = y[:n], self._h  # the slice is a new list: it becomes the next step's _last as it is
        rates = [(q - q0) / h for q, q0 in zip(angles, self._last, strict=True)]
        self._last = angles
        return rates


def odd_power(x: float, a: float) -> float:
    """sign(x) |x|^a: x^(m/n) for odd m and n, real for negative x."""
    return math.copysign(abs(x) ** a, x)


def sgn(x: float) -> float:
    """The sign function of Eq. 12 (0 at 0)."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


class SlidingLaw(Controller):
    """Equivalent term (Eq. 11) plus eps kappa sgn(s) (Eq. 12-13) on the surface of Eq. 4 with r = p/q."""

    def __init__(self, p: Any, ratio: float, beta: Sequence[float]) -> None:
        self.params = p
        self._n = p.joints
        self._ratio = ratio
        self._beta = tuple(beta)
        self._kappa = p.switching.kappa
        self._dyn = DYNAMICS[p.model.kind](p.model)
        self._rates = JointRates(p)
        self._keys = tuple((f"s{j + 1}", f"eps{j + 1}") for j in range(p.joints))
        self.signals: dict[str, float] = {}
        super().__init__(manipulator_io_spec(p, reference_order=2))

    @property
    def dynamics(self) -> Any:
        """The nominal dynamics object (``DYNAMICS[model.kind]``)."""
        return self._dyn

    def epsilon(self, j: int, s: float) -> float:
        """Switching-gain factor eps_j of Eq. 12 (1: the basic switching term)."""
        return 1.0

    def _reset(self, t0: float, y: list[float]) -> None:
        self._rates.reset(y)
        self.signals = {}

    def _compute(self, t: float, y: list[float], r: list[float]) -> Sequence[float]:
        n, ratio = self._n, self._ratio
        q, w = y[:n], self._rates(y)
        accel, switch = [], []
        for j in range(n):
            e, de = r[j] - q[j], r[n + j] - w[j]
            beta = self._beta[j]
            s = e + odd_power(de, ratio) / beta  # Eq. 4
            accel.append(r[2 * n + j] + beta / ratio * odd_power(de, 2.0 - ratio))  # Eq. 11 bracket
            eps = self.epsilon(j, s)
            switch.append(eps * self._kappa[j] * sgn(s))  # Eq. 12
            key_s, key_eps = self._keys[j]
            self.signals[key_s], self.signals[key_eps] = s, eps
        tau = self._dyn.inverse(q, w, accel)  # M(q) [qd'' + (beta / r) e'^(2 - r)] + V q' + G (Eq. 11)
        return [tau[i] + switch[i] for i in range(n)]


@dataclass(frozen=True)
class Switching:
    """kappa_j = max|Delta_j + d_j| + eta (Eq. 12), from the disturbance bounds of Table 5 and eta of Table 6."""

    disturbance_bound: tuple[float, ...] = param(unit="N m", doc="max |Delta_j + d_j| per joint")
    eta: float = param(unit="N m", doc="eta, margin above the bound (Table 6: 0.2)", low=0.0)

    @property
    def kappa(self) -> tuple[float, ...]:
        """kappa_j (N m)."""
        return tuple(b + self.eta for b in self.disturbance_bound)


@dataclass(frozen=True)
class SlidingParams:
    """What the parameter sets of the sliding laws (ESM, ETSM, FETSM) share; each adds its ``surface``
    (a ``beta`` per joint), the FETSM its fuzzy rules too."""

    period: float = positive("s", "control period")
    joints: int = param(unit="1", doc="N, number of joints", low=1)
    model: ArmModel
    switching: Switching
    actuator: ActuatorLimits
    velocity: VelocityParams

    def __post_init__(self) -> None:
        check_common(self)
        check_per_joint("surface.beta", self.surface.beta, self.joints)  # type: ignore[attr-defined]
        check_per_joint("switching.disturbance_bound", self.switching.disturbance_bound, self.joints)
