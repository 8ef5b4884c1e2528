"""sandia: the flexible slewing beam of Hinnerichs & Martinez §5.4.1, a DC-motor hub turning a clamped beam.

Description
    An armature-controlled DC motor (negligible inductance, gear ratio Ng) turns a hub of negligible
    radius; a uniform Euler-Bernoulli beam is clamped to it, with an optional point tip mass that
    carries the accelerometer. Beam deflection w(x, t) = sum_i phi_i(x) q_i(t) with the clamped-free
    shapes of :mod:`plant_nodes.models.sandia_modes` (n >= 1 modes, ``beam.modes``). To second order in
    q the Lagrangian is (M_tt, M_t, m, k, Kc, Kg, b as in :mod:`~plant_nodes.models.sandia_modes`,
    D = Kc - m, J_hub = hub.inertia + Ng^2 Jm)::

        T = 1/2 th'^2 (M_tt - q^T D q) + th' M_t^T q' + 1/2 q'^T m q'
        V = 1/2 q^T k q + g [sin th (S0 - 1/2 q^T Kg q) + cos th b^T q]          (g = 0: horizontal plane)

    where -1/2 th'^2 q^T Kc q is the foreshortening of the beam in the centrifugal field (centrifugal
    stiffening) and +1/2 th'^2 q^T m q the rotation of the deflection; the gravity terms exist only
    with ``plane: vertical`` (th measured from the horizontal, gravity along -Y). Lagrange's
    equations, with modal damping C = diag(2 zeta sqrt(k_ii m_ii)) and the motor torque::

        (M_tt - q^T D q) th'' + M_t^T q'' = tau - b_v th' + 2 th' q^T D q' - dV/dth
        M_t th'' + m q'' + C q' + (k + th'^2 D) q = -dV/dq
        tau = Ng Kt (V - Kb Ng th') / Ra                                     (armature, L = 0)

    These are the assumed-modes equations of a hub-beam (docs/sandia.md "Equations"), with the
    th'-coupled quadratic terms (q^T D q and 2 th' q^T D q') kept, so that the total energy T + V
    is an exact invariant of the model with the motor open and no damping (tested); at the default
    slews they change the hub angle by less than 1e-4 rad.

    Integration: classical RK4 with ceil(h / integrator.max_substep) sub-steps (more if the highest
    mode's phase per sub-step would exceed ``integrator.max_phase``), voltage held over the call.
    The mass matrix is solved by block elimination with the constant modal mass m.

Inputs
    u = [V]: motor voltage [V], clamped to [amplifier.voltage_min, voltage_max] and counted
    (:attr:`SandiaModel.clamped_steps`); ``motor.open_circuit`` disconnects the armature (no torque,
    no back-EMF).
Outputs
    :meth:`SandiaModel.truth`: hub angle, velocity, acceleration; tip deflection w(L), its rate, its
    slope; tip acceleration in the beam-fixed frame (tangential, radial) and the specific force an
    ideal tip accelerometer reads along its own (slope-rotated) axes; modal coordinates and rates;
    motor current, hub torque, applied voltage (energy: :meth:`SandiaModel.energy`).
    Measured: :mod:`plant_nodes.sensors.sandia`.
States
    [th, q_1..q_n, th', q_1'..q_n', V_held] (:attr:`SandiaModel.state`): the mechanical state and the
    voltage the amplifier holds, which the tip accelerometer's reading depends on.
Parameters
    :class:`SandiaParams` from ``config/sandia.yaml`` (node ``sandia_plant``), :func:`load_sandia_params`.
Sources
    Hinnerichs & Martinez (Sandia), §5.4.1 (motor, gear, 0.2 % damping, three modes, centrifugal
    stiffening and gravity) and §5.1; beam and motor numbers are "Juang-like" defaults
    assumed here (docs/sandia.md "Parameter provenance").
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numba import njit

from msgs_bridge.errors import ParameterError
from msgs_bridge.params import load_parameters, param, positive
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models.sandia_modes import ModalMatrices, modal_matrices
from plant_nodes.sensors.sandia import SandiaSensorParams
from plant_nodes.share import plant_config

NODE_NAME = "sandia_plant"
CONFIG_NAME = "sandia.yaml"


@dataclass(frozen=True)
class BeamParams:
    """Uniform beam, slewing in its weak bending plane; EI and rho A are derived from these."""

    length: float = positive("m", "L, from the hub axis to the tip")
    width: float = positive("m", "b, in the plane of the bending axis")
    thickness: float = positive("m", "t, in the slewing plane")
    youngs_modulus: float = positive("Pa", "E; EI = E b t^3 / 12")
    density: float = positive("kg/m^3", "rho; rho A = rho b t")
    modes: int = param(unit="1", doc="number n of flexible (clamped-free) modes", low=1, high=30)
    damping_ratio: float = param(unit="1", doc="zeta of every flexible mode (material damping)", low=0.0,
                                 high=1.0)

    @property
    def bending_stiffness(self) -> float:
        """EI [N m^2]."""
        return self.youngs_modulus * self.width * self.thickness**3 / 12.0

    @property
    def mass_per_length(self) -> float:
        """rho A [kg/m]."""
        return self.density * self.width * self.thickness


@dataclass(frozen=True)
class HubParams:
    """Hub of negligible radius on the gearbox output."""

    inertia: float = positive("kg m^2", "J_h, hub and clamp about the axis (without the motor rotor)")
    viscous_friction: float = param(unit="N m s/rad", doc="b_h, bearing viscous friction at the hub", low=0.0)


@dataclass(frozen=True)
class TipParams:
    """Point mass at the tip (accelerometer and its mount); 0 for the bare beam."""

    mass: float = param(unit="kg", doc="m_t", low=0.0)


@dataclass(frozen=True)
class MotorParams:
    """Armature-controlled DC motor with negligible inductance and a gear of ratio Ng to the hub."""

    torque_constant: float = positive("N m/A", "Kt")
    back_emf_constant: float = positive("V s/rad", "Kb")
    resistance: float = positive("ohm", "Ra, armature resistance")
    gear_ratio: float = positive("1", "Ng, motor turns per hub turn")
    rotor_inertia: float = param(unit="kg m^2", doc="Jm, rotor (reflected as Ng^2 Jm at the hub)", low=0.0)
    open_circuit: bool = param(doc="armature disconnected: no torque and no back-EMF (amplifier off)")


@dataclass(frozen=True)
class AmplifierParams:
    """Voltage amplifier: the command range; commands outside it are clamped and counted."""

    voltage_min: float = param(unit="V", doc="lowest output voltage")
    voltage_max: float = param(unit="V", doc="highest output voltage")

    def __post_init__(self) -> None:
        if not self.voltage_min < 0.0 < self.voltage_max:
            raise ParameterError(f"amplifier range [{self.voltage_min!r}, {self.voltage_max!r}] V must contain "
                                 "0 V (the safe command) in its interior")


@dataclass(frozen=True)
class IntegratorParams:
    """Fixed-step RK4 inside one call of :meth:`SandiaModel.step`."""

    max_substep: float = positive("s", "longest RK4 sub-step")
    max_phase: float = positive("rad", "bound of omega_max x sub-step (highest clamped mode)")


@dataclass(frozen=True)
class SandiaParams:
    """All parameters of the sandia plant (node ``sandia_plant``)."""

    period: float = positive("s", "control period of the rig")
    plane: Literal["horizontal", "vertical"]
    gravity: float = param(unit="m/s^2", doc="g, used only in the vertical plane", low=0.0)
    beam: BeamParams
    hub: HubParams
    tip: TipParams
    motor: MotorParams
    amplifier: AmplifierParams
    integrator: IntegratorParams
    sensors: SandiaSensorParams

    @property
    def hub_inertia(self) -> float:
        """J_h + Ng^2 Jm [kg m^2]: the hub side of the drive."""
        return self.hub.inertia + self.motor.gear_ratio**2 * self.motor.rotor_inertia

    @property
    def torque_per_volt(self) -> float:
        """Ng Kt / Ra [N m/V] (0 with the armature open)."""
        m = self.motor
        return 0.0 if m.open_circuit else m.gear_ratio * m.torque_constant / m.resistance

    @property
    def back_emf_damping(self) -> float:
        """Ng^2 Kt Kb / Ra [N m s/rad] (0 with the armature open)."""
        m = self.motor
        return 0.0 if m.open_circuit else m.gear_ratio**2 * m.torque_constant * m.back_emf_constant / m.resistance


def load_sandia_params(path: str | Path | None = None,
                       overrides: Mapping[str, Any] | None = None) -> SandiaParams:
    """Load :class:`SandiaParams` from ``path`` (default :func:`default_config`); dotted ``overrides``."""
    return load_parameters(SandiaParams, default_config() if path is None else path, NODE_NAME,
                           overrides=overrides)


def default_config() -> Path:
    """The package's ``config/sandia.yaml``."""
    return plant_config(CONFIG_NAME)


def matrices_of(p: SandiaParams) -> ModalMatrices:
    """The assumed-modes matrices of a parameter set."""
    b = p.beam
    return modal_matrices(length=b.length, mass_per_length=b.mass_per_length,
                          bending_stiffness=b.bending_stiffness, hub_inertia=p.hub_inertia,
                          tip_mass=p.tip.mass, n=b.modes)


# ---- compiled physics ---------------------------------------------------------------------------
# scalars: M_tt, torque/volt, back-EMF + viscous damping, g, S0, M_t^T m^-1 M_t, L
_MTT, _KV, _BV, _G, _S0, _MWM, _L, _NS = range(8)


@njit(cache=True)
def _rhs(y: np.ndarray, volts: float, sc: np.ndarray, w: np.ndarray, minv: np.ndarray, mt: np.ndarray,
         k: np.ndarray, c: np.ndarray, d: np.ndarray, kg: np.ndarray, bl: np.ndarray, out: np.ndarray) -> None:
    """d/dt [th, q, th', q'] into ``out`` (equations of the module docstring), ``out`` not ``y``.

    The modal forces fq are kept in ``out[1:n + 1]`` until the modal accelerations are taken from them (an
    array of their own, allocated per call, was some 0.1 us of each of a period's 16 calls)."""
    n = mt.shape[0]
    th, thd = y[0], y[n + 1]
    s, co = math.sin(th), math.cos(th)
    g = sc[_G]
    fq = out[1:n + 1]
    qdq = 0.0
    qdqd = 0.0
    qgq = 0.0
    bq = 0.0
    for i in range(n):
        dq = 0.0
        dqd = 0.0
        kq = 0.0
        cqd = 0.0
        gq = 0.0
        for j in range(n):
            qj, qdj = y[1 + j], y[n + 2 + j]
            dq += d[i, j] * qj
            dqd += d[i, j] * qdj
            kq += k[i, j] * qj
            cqd += c[i, j] * qdj
            gq += kg[i, j] * qj
        qi = y[1 + i]
        qdq += qi * dq
        qdqd += qi * dqd
        qgq += qi * gq
        bq += bl[i] * qi
        fq[i] = -kq - cqd - thd * thd * dq - g * (co * bl[i] - s * gq)
    f_th = (sc[_KV] * volts - sc[_BV] * thd + 2.0 * thd * qdqd
            - g * (co * (sc[_S0] - 0.5 * qgq) - s * bq))
    wf = 0.0
    for i in range(n):
        wf += w[i] * fq[i]
    thdd = (f_th - wf) / (sc[_MTT] - qdq - sc[_MWM])
    out[0] = thd
    out[n + 1] = thdd
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += minv[i, j] * (fq[j] - mt[j] * thdd)
        out[n + 2 + i] = acc
    for i in range(n):
        out[1 + i] = y[n + 2 + i]  # over fq, now used


@njit(cache=True)
def _advance(y: np.ndarray, volts: float, h: float, steps: int, sc: np.ndarray, w: np.ndarray,
             minv: np.ndarray, mt: np.ndarray, k: np.ndarray, c: np.ndarray, d: np.ndarray, kg: np.ndarray,
             bl: np.ndarray, work: np.ndarray) -> bool:
    """``steps`` RK4 sub-steps of ``h`` [s] on ``y`` in place at ``volts``; False if y became non-finite."""
    k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4]
    m = y.shape[0]
    for _ in range(steps):
        _rhs(y, volts, sc, w, minv, mt, k, c, d, kg, bl, k1)
        for j in range(m):
            tmp[j] = y[j] + 0.5 * h * k1[j]
        _rhs(tmp, volts, sc, w, minv, mt, k, c, d, kg, bl, k2)
        for j in range(m):
            tmp[j] = y[j] + 0.5 * h * k2[j]
        _rhs(tmp, volts, sc, w, minv, mt, k, c, d, kg, bl, k3)
        for j in range(m):
            tmp[j] = y[j] + h * k3[j]
        _rhs(tmp, volts, sc, w, minv, mt, k, c, d, kg, bl, k4)
        for j in range(m):
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    for j in range(m):
        if not math.isfinite(y[j]):
            return False
    return True


@njit(cache=True)
def _tip(y: np.ndarray, dy: np.ndarray, tip_phi: np.ndarray, tip_slope: np.ndarray, length: float,
         g: float, out: np.ndarray) -> None:
    """[w, w', w'', slope, a_t, a_r, f_t, f_r] of the tip into ``out`` (state y, its derivative dy).

    a_t = L th'' + w'' - th'^2 w, a_r = -L th'^2 - 2 th' w' - th'' w (beam-fixed frame, e2 and e1);
    f = a + g Y (specific force) rotated into the accelerometer's axes by the tip slope.
    """
    n = tip_phi.shape[0]
    w = 0.0
    wd = 0.0
    wdd = 0.0
    slope = 0.0
    for i in range(n):
        w += tip_phi[i] * y[1 + i]
        wd += tip_phi[i] * y[n + 2 + i]
        wdd += tip_phi[i] * dy[n + 2 + i]
        slope += tip_slope[i] * y[1 + i]
    th, thd, thdd = y[0], y[n + 1], dy[n + 1]
    a_t = length * thdd + wdd - thd * thd * w
    a_r = -length * thd * thd - 2.0 * thd * wd - thdd * w
    ft = a_t + g * math.cos(th)
    fr = a_r + g * math.sin(th)
    cs, sn = math.cos(slope), math.sin(slope)
    out[0], out[1], out[2], out[3] = w, wd, wdd, slope
    out[4], out[5] = a_t, a_r
    out[6] = cs * ft - sn * fr
    out[7] = cs * fr + sn * ft


# ---- the model ----------------------------------------------------------------------------------
class SandiaModel:
    """The sandia plant: ``reset``, ``step(u, h)``, ``state``, ``truth()``, ``derivatives``; deterministic."""

    def __init__(self, params: SandiaParams) -> None:
        """Model with ``params`` (see :func:`load_sandia_params`), at rest at th = 0."""
        self.params = params
        self.matrices = mm = matrices_of(params)
        n = params.beam.modes
        self.n_modes = n
        self._minv = np.linalg.inv(mm.mass)
        self._w = self._minv @ mm.coupling
        self._mt = mm.coupling.copy()
        self._k = mm.stiffness.copy()
        zeta = params.beam.damping_ratio
        self._c = np.diag(2.0 * zeta * np.sqrt(np.diag(mm.stiffness) * np.diag(mm.mass)))
        self._d = mm.centrifugal - mm.mass
        self._kg = mm.gravity_stiffness.copy()
        self._bl = mm.gravity_load.copy()
        self._g = params.gravity if params.plane == "vertical" else 0.0
        sc = np.zeros(_NS)
        sc[_MTT], sc[_KV], sc[_BV] = mm.hub_inertia_total, params.torque_per_volt, (
            params.back_emf_damping + params.hub.viscous_friction)
        sc[_G], sc[_S0], sc[_MWM], sc[_L] = self._g, mm.static_moment, mm.coupling @ self._w, params.beam.length
        self._sc = sc
        self._size = 2 * (n + 1)
        self._y = np.zeros(self._size)
        self._dy = np.zeros(self._size)
        self._tip_out = np.zeros(8)
        self._work = np.zeros((5, self._size))
        self._u_lo, self._u_hi = params.amplifier.voltage_min, params.amplifier.voltage_max
        omega_max = float(np.sqrt(np.max(np.linalg.eigvals(self._minv @ self._k).real)))
        self._substep = min(params.integrator.max_substep, params.integrator.max_phase / omega_max)
        self.clamped_steps = 0
        self._held = np.zeros(1)  # the amplifier's held voltage; an array, so that a batch can make it its row
        self._t = 0.0
        self.reset()

    @property
    def size(self) -> int:
        """Length 2 (n + 1) of the mechanical state."""
        return self._size

    def reset(self, x0: float = 0.0, *, state: np.ndarray | None = None) -> None:
        """At rest with the hub at ``x0`` [rad] and the beam straight, or at a mechanical ``state``.

        ``state`` = [th, q_1..q_n, th', q_1'..q_n'] (length 2 (n + 1)); time, held voltage and the
        clamp counter restart at 0.
        """
        if state is None:
            self._y[:] = 0.0
            self._y[0] = float(x0)
        else:
            self.set_state(state)
        self._held[0], self._t, self.clamped_steps = 0.0, 0.0, 0

    def set_state(self, state: np.ndarray) -> None:
        """Put the plant at the mechanical ``state`` [th, q_1..q_n, th', q_1'..q_n'] without a reset.

        For prediction-error identification (:mod:`rig_experiments.identification`): a simulation
        re-initialised from measurements at the start of each window. Time, the held voltage and the
        clamp counter go on as they were.
        """
        s = np.asarray(state, dtype=float).ravel()
        if s.size != self._size or not np.all(np.isfinite(s)):
            raise ValueError(f"state must be {self._size} finite values [th, q.., th', q'..], got {s!r}")
        self._y[:] = s

    def step(self, u: np.ndarray, h: float) -> np.ndarray:
        """Advance by ``h`` [s] with the motor voltage ``u`` = [V] held; returns the applied (clamped) voltage.

        Raises :class:`CommandError` for a bad command or step, :class:`PlantDivergedError` when the
        state becomes non-finite (the state is then left as before the call).
        """
        volts = float(u[0]) if len(u) == 1 else math.nan
        if not math.isfinite(volts):
            raise CommandError(f"motor command must be 1 finite voltage, got {u!r}")
        if not (h > 0.0 and math.isfinite(h)):
            raise CommandError(f"step h = {h!r} s must be positive and finite")
        applied = min(max(volts, self._u_lo), self._u_hi)
        if applied != volts:
            self.clamped_steps += 1
        n = max(1, math.ceil(h / self._substep - 1e-9))
        before = self._y.copy()
        if not _advance(self._y, applied, h / n, n, self._sc, self._w, self._minv, self._mt, self._k, self._c,
                        self._d, self._kg, self._bl, self._work):
            bad = self._y.copy()
            self._y[:] = before
            raise PlantDivergedError(f"sandia plant diverged at t = {self._t:.6f} s: state {bad!r}, "
                                     f"voltage {applied!r} V")
        self._held[0] = applied
        self._t += h
        return np.array([applied])

    @property
    def state(self) -> np.ndarray:
        """Copy of [th [rad], q_1..q_n [m], th' [rad/s], q' [m/s], V_held [V]]."""
        out = np.empty(self._size + 1)
        out[:-1] = self._y
        out[-1] = self._held[0]
        return out

    @property
    def t(self) -> float:
        """Simulated time since the last reset [s]."""
        return self._t

    def derivatives(self, state: np.ndarray, u: np.ndarray | float) -> np.ndarray:
        """d/dt of the mechanical state (first 2 (n + 1) values of ``state``) at the voltage ``u`` (clamped)."""
        y = np.ascontiguousarray(np.asarray(state, dtype=float).ravel()[:self._size])
        volts = min(max(float(np.asarray(u, dtype=float).reshape(-1)[0]), self._u_lo), self._u_hi)
        out = np.empty(self._size)
        _rhs(y, volts, self._sc, self._w, self._minv, self._mt, self._k, self._c, self._d, self._kg, self._bl,
             out)
        return out

    def tip(self, state: np.ndarray) -> np.ndarray:
        """[w, w', w'', slope, a_t, a_r, f_t, f_r] at ``state`` (with its held voltage, last entry).

        Units m, m/s, m/s^2, rad, then m/s^2: kinematic tip acceleration in the beam-fixed frame
        (tangential, radial) and the specific force along the accelerometer's axes.
        """
        y = np.ascontiguousarray(state[:self._size], dtype=float)
        volts = float(state[self._size]) if len(state) > self._size else float(self._held[0])
        _rhs(y, volts, self._sc, self._w, self._minv, self._mt, self._k, self._c, self._d, self._kg, self._bl,
             self._dy)
        mm = self.matrices
        _tip(y, self._dy, mm.tip_shape, mm.tip_slope, self.params.beam.length, self._g, self._tip_out)
        return self._tip_out.copy()

    def _tip_now(self) -> np.ndarray:
        """:meth:`tip` of the current state, without copies (for truth and the sensors)."""
        _rhs(self._y, self._held[0], self._sc, self._w, self._minv, self._mt, self._k, self._c, self._d, self._kg,
             self._bl, self._dy)
        mm = self.matrices
        _tip(self._y, self._dy, mm.tip_shape, mm.tip_slope, self.params.beam.length, self._g, self._tip_out)
        return self._tip_out

    def energy(self, state: np.ndarray | None = None) -> float:
        """T + V [J] of the mechanical ``state`` (default: the current one); gravity zero at th = 0, q = 0."""
        y = self._y if state is None else np.asarray(state, dtype=float)[:self._size]
        n, mm = self.n_modes, self.matrices
        q, thd, qd = y[1:n + 1], y[n + 1], y[n + 2:2 * n + 2]
        kinetic = 0.5 * thd * thd * (mm.hub_inertia_total - q @ self._d @ q) + thd * (mm.coupling @ qd) \
            + 0.5 * qd @ mm.mass @ qd
        potential = 0.5 * q @ mm.stiffness @ q + self._g * (
            math.sin(y[0]) * (mm.static_moment - 0.5 * q @ self._kg @ q) + math.cos(y[0]) * (mm.gravity_load @ q))
        return float(kinetic + potential)

    def truth(self) -> dict[str, float]:
        """True signals (SI units): hub, tip, modes, motor and energy (see the module docstring)."""
        y, n, p = self._y, self.n_modes, self.params
        volts = float(self._held[0])
        tip = self._tip_now()
        thd = float(y[n + 1])
        current = 0.0 if p.motor.open_circuit else (
            (volts - p.motor.back_emf_constant * p.motor.gear_ratio * thd) / p.motor.resistance)
        out = {"hub_angle": float(y[0]), "hub_velocity": thd, "hub_acceleration": float(self._dy[n + 1]),
               "tip_deflection": float(tip[0]), "tip_deflection_rate": float(tip[1]),
               "tip_slope": float(tip[3]), "tip_accel_tangential": float(tip[4]),
               "tip_accel_radial": float(tip[5]), "accel_tangential": float(tip[6]),
               "accel_radial": float(tip[7])}
        for i in range(n):
            out[f"q{i + 1}"] = float(y[1 + i])
            out[f"q{i + 1}_rate"] = float(y[n + 2 + i])
        out.update({"motor_current": current, "hub_torque": p.motor.gear_ratio * p.motor.torque_constant * current,
                    "voltage": volts})
        return out
