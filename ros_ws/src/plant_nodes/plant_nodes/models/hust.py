"""hust: the Hanoi pneumatic rig of Tran 2021, a double-acting cylinder driven by two proportional 3/2 valves.

Description
    Valve 1 feeds the cap-side chamber 1, valve 2 the rod-side chamber 2. A voltage above the null
    (2.5 V) opens the valve from the supply, below the null to the atmosphere (Eq. 1). The mass
    flow through an opening of effective area A from upstream pu to downstream pd < pu is
    ``A sqrt(k / (R T)) pu beta(pd / pu)`` with the flow function of Eq. 2-3::

        beta(r) = sqrt(2 / (k - 1) (r^(2/k) - r^((k+1)/k)))   r* < r < lam
        beta(r) = beta(r*) = (2 / (k + 1))^((k+1) / (2 (k-1)))  r <= r*  (choked; the paper's 0.58)
        beta(r) = beta(lam) (1 - r) / (1 - lam)               lam <= r <= 1  (laminar segment)

    with ``A = H_V1 (u - 2.5)`` for charging and ``A = H_V2 (2.5 - u)`` for exhausting. The
    laminar segment (lam = 0.995) is not in the paper: without it d(mdot)/dp is infinite at zero
    flow and the pressure ODE infinitely stiff; with it the flow is linear in the pressure
    difference near equilibrium. The choked value is computed from k, so beta is continuous
    (0.5787 for k = 1.3997; the paper prints it rounded to 0.58). Flow against the valve's
    direction (a chamber compressed above ps, or expanded below patm) reverses through the same
    opening instead of being undefined.

    Chambers (Eq. 4-5), with n = chamber_exponent (the paper uses n = k)::

        p1' = n / V1 (R T mdot1 - p1 A1 v),  V1 = V10 + A1 x
        p2' = n / V2 (R T mdot2 + p2 A2 v),  V2 = V20 + A2 (L - x)

    Piston (Eq. 6): ``M v' = p1 A1 - p2 A2 - F_fr`` with LuGre friction (Eq. 7-9, module
    :mod:`plant_nodes.models.lugre`). As in the paper, no atmospheric pressure acts on the rod-side
    annulus: with both chambers at patm the net force is patm (A1 - A2) = 7.8 N outward.

    End stops at x = 0 and x = L are inelastic: the piston stops there (velocity set to zero,
    position projected back after each sub-step, no acceleration into the stop), the chamber
    volumes never go below the dead volumes, and the bristle state is left as it was (w' = 0 at
    v = 0). The optional valve model is a dead time followed by a first-order lag on each voltage
    (both 0, i.e. off, by default as in the paper's simulation).

    Integration: classical RK4 on the state [x, v, E1, E2, w] with Ei = pi Vi, sub-steps of at
    most ``integrator.max_substep``, inputs held over the call (zero-order hold). Written with
    Ei the chamber equations read ``E1' = n R T mdot1 - (n - 1) p1 dV1/dt``, which RK4 integrates
    together with the valve mass Q_i = int mdot_i dt and the boundary work W_i = int p_i dV_i, so
    ``E_i - n R T Q_i + (n - 1) W_i`` is conserved to round-off (the chambers' mass/energy balance;
    for n = 1, isothermal, it is the mass balance p V / (R T) = m0 + Q).

    ``integrator.method`` chooses RK4 (the default) or an adaptive embedded pair, Dormand-Prince
    5(4) (``dopri5``) or Bogacki-Shampine 3(2) (``bs3``), on the same state: any Runge-Kutta
    method keeps the linear balances to round-off. The pairs' steps follow their error estimate
    and are capped so that |lambda| h stays where the method damps the fastest chamber or bristle
    mode without a sign change (:func:`damping_interval`); with the valve dead time they integrate
    each command's interval exactly instead of at sub-step resolution. On a paper run they take
    about one step per period and cost a quarter of RK4 at errors far below 1e-3 relative
    (``benchmarks/integrators.py``, docs/hust.md "Numerics").

Inputs
    u = [u1, u2]: valve amplifier voltages [V], clamped to [voltage_min, voltage_max] = [0, 5].
Outputs
    :meth:`HustModel.truth`: position [m], velocity [m/s], p1, p2 [Pa abs], friction [N], bristle [m].
    Measured outputs come from :class:`plant_nodes.sensors.hust.HustSensors` (position, p1, p2).
States
    x in [0, L] [m], v [m/s], p1, p2 [Pa abs], w [m] (the public state); internally E1, E2 [J]
    in place of the pressures, plus the effective valve voltages when the valve lag is on.
Parameters
    :class:`HustParams`, loaded from ``config/hust.yaml`` (node ``hust_plant``) by
    :func:`load_hust_params`; units and sources are in the YAML comments and ``docs/hust.md``.
Sources
    X. B. Tran, "Nonlinear Control of a Pneumatic Actuator Based on a Dynamic Friction Model",
    SV-JME 67(9):458-472, 2021: Eq. 1-11 and Table 1. Laminar segment, valve lag and end stops
    are defaults of this emulator (``docs/hust.md``, "What the paper leaves out, and the defaults chosen").
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit

from msgs_bridge.errors import ParameterError
from msgs_bridge.params import load_parameters, param
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models import lugre
from plant_nodes.models.lugre import LugreParams
from plant_nodes.sensors.hust import HustSensorParams
from plant_nodes.share import plant_config

NODE_NAME = "hust_plant"
CONFIG_NAME = "hust.yaml"


@dataclass(frozen=True)
class CylinderParams:
    """Cylinder and load (Table 1)."""

    mass: float = param(unit="kg", doc="M, moving mass (load and piston)", low=0.0, low_exclusive=True)
    area_cap: float = param(unit="m^2", doc="A1, piston area on the cap side", low=0.0, low_exclusive=True)
    area_rod: float = param(unit="m^2", doc="A2, annulus area on the rod side", low=0.0, low_exclusive=True)
    stroke: float = param(unit="m", doc="L, piston stroke", low=0.0, low_exclusive=True)
    dead_volume_cap: float = param(unit="m^3", doc="V10, dead volume of chamber 1", low=0.0,
                                   low_exclusive=True)
    dead_volume_rod: float = param(unit="m^3", doc="V20, dead volume of chamber 2", low=0.0,
                                   low_exclusive=True)


@dataclass(frozen=True)
class PneumaticParams:
    """Air and the two pressure sources (Table 1)."""

    supply_pressure: float = param(unit="Pa", doc="ps, supply pressure (absolute)", low=0.0,
                                   low_exclusive=True)
    atmospheric_pressure: float = param(unit="Pa", doc="patm, exhaust pressure (absolute)", low=0.0,
                                        low_exclusive=True)
    temperature: float = param(unit="K", doc="T, supply temperature", low=0.0, low_exclusive=True)
    gas_constant: float = param(unit="J/(kg K)", doc="R, specific gas constant of air", low=0.0,
                                low_exclusive=True)
    heat_capacity_ratio: float = param(unit="1", doc="k, ratio of specific heats", low=1.0,
                                       low_exclusive=True)
    chamber_exponent: float = param(unit="1", doc="n, polytropic exponent of Eq. 4 (paper: k)", low=1.0)


@dataclass(frozen=True)
class ValveParams:
    """The two proportional 3/2 valves with their amplifiers (Eq. 1, Eq. 10)."""

    coefficient_supply: float = param(unit="m^2/V", doc="H_V1, effective area per volt, supply", low=0.0)
    coefficient_exhaust: float = param(unit="m^2/V", doc="H_V2, effective area per volt, exhaust", low=0.0)
    null_voltage: float = param(unit="V", doc="voltage at which the valve is closed")
    voltage_min: float = param(unit="V", doc="lowest amplifier input; commands are clamped to it")
    voltage_max: float = param(unit="V", doc="highest amplifier input; commands are clamped to it")
    laminar_ratio: float = param(unit="1", doc="pressure ratio above which the flow is linear in dp",
                                 low=0.0, high=1.0, low_exclusive=True)
    lag_time_constant: float = param(unit="s", doc="first-order valve lag; 0 = off", low=0.0)
    dead_time: float = param(unit="s", doc="valve dead time before the lag; 0 = off", low=0.0)

    def __post_init__(self) -> None:
        if not self.voltage_min < self.null_voltage < self.voltage_max:
            raise ParameterError(f"valves: need voltage_min < null_voltage < voltage_max, got "
                                 f"{self.voltage_min!r}, {self.null_voltage!r}, {self.voltage_max!r}")
        if self.laminar_ratio >= 1.0:
            raise ParameterError(f"valves.laminar_ratio = {self.laminar_ratio!r} must be below 1")


METHODS = ("rk4", "dopri5", "bs3")


@dataclass(frozen=True)
class IntegratorParams:
    """Integration inside one call of :meth:`HustModel.step`: fixed-step RK4 or an adaptive embedded pair.

    ``rk4`` takes ceil(h / max_substep) classical RK4 sub-steps. ``dopri5`` (Dormand-Prince 5(4))
    and ``bs3`` (Bogacki-Shampine 3(2)) choose their steps by an error estimate against ``rtol``
    and the absolute tolerances, capped so that the stiffest chamber or bristle mode stays where
    the method damps it without a sign change (``stiff_fraction`` of :func:`damping_interval`):
    a blocked chamber then charges monotonically, without overshoot.
    """

    method: str = param(doc="integration scheme", choices=METHODS)
    max_substep: float = param(unit="s", doc="longest RK4 sub-step; a step of h takes ceil(h / max_substep)",
                               low=0.0, low_exclusive=True)
    rtol: float = param(unit="1", doc="relative tolerance of the adaptive pairs", low=0.0, low_exclusive=True)
    atol_position: float = param(unit="m", doc="absolute tolerance on x (adaptive pairs)", low=0.0,
                                 low_exclusive=True)
    atol_velocity: float = param(unit="m/s", doc="absolute tolerance on v (adaptive pairs)", low=0.0,
                                 low_exclusive=True)
    atol_pressure: float = param(unit="Pa", doc="absolute tolerance on p1, p2 (adaptive pairs)", low=0.0,
                                 low_exclusive=True)
    atol_bristle: float = param(unit="m", doc="absolute tolerance on w (adaptive pairs)", low=0.0,
                                low_exclusive=True)
    stiff_fraction: float = param(unit="1", doc="largest |lambda| h as a fraction of the pair's damping interval",
                                  low=0.0, high=1.0, low_exclusive=True)


@dataclass(frozen=True)
class HustParams:
    """All parameters of the hust plant (node ``hust_plant``).

    Groups: ``cylinder`` and load, ``pneumatics`` (air, supply, exhaust), ``valves``, ``lugre``
    friction, ``integrator`` sub-stepping, ``sensors`` (read by :class:`plant_nodes.sensors.hust.HustSensors`).
    """

    period: float = param(unit="s", doc="control period of the rig (programme step)", low=0.0,
                          low_exclusive=True)
    cylinder: CylinderParams
    pneumatics: PneumaticParams
    valves: ValveParams
    lugre: LugreParams
    integrator: IntegratorParams
    sensors: HustSensorParams

    def __post_init__(self) -> None:
        gas = self.pneumatics
        if not gas.atmospheric_pressure < gas.supply_pressure:
            raise ParameterError(f"pneumatics: atmospheric_pressure = {gas.atmospheric_pressure!r} must be "
                                 f"below supply_pressure = {gas.supply_pressure!r}")
        if self.valves.laminar_ratio <= critical_ratio(gas.heat_capacity_ratio):
            raise ParameterError(f"valves.laminar_ratio = {self.valves.laminar_ratio!r} must exceed the "
                                 f"critical ratio {critical_ratio(gas.heat_capacity_ratio):.4f}")


def load_hust_params(path: str | Path | None = None,
                     overrides: Mapping[str, Any] | None = None) -> HustParams:
    """Load :class:`HustParams` from ``path`` (default: :func:`default_config`), node ``hust_plant``.

    ``overrides`` maps dotted names (``"pneumatics.supply_pressure"``) to values.
    """
    if path is None:
        path = default_config()
    return load_parameters(HustParams, path, NODE_NAME, overrides=overrides)


def default_config() -> Path:
    """The package's ``config/hust.yaml``."""
    return plant_config(CONFIG_NAME)


def critical_ratio(k: float) -> float:
    """Critical pressure ratio r* = (2 / (k + 1))^(k / (k - 1)) of Eq. 2-3."""
    return (2.0 / (k + 1.0)) ** (k / (k - 1.0))


# ---- packed parameters for the compiled kernels -------------------------------------------------
(_M, _A1, _A2, _L, _V10, _V20, _PS, _PATM, _RT, _C, _N, _HV1, _HV2, _UNULL, _LAM, _BLAM, _RSTAR,
 _BCHOKE, _PK, _E1, _E2, _TAU, _SIZE) = range(23)
_NY = 9  # x, v, E1, E2, w, Q1, Q2, W1, W2
_OK, _NONFINITE, _NONPOSITIVE = 0, 1, 2


def _pack(p: HustParams) -> np.ndarray:
    """Parameters and derived constants in the layout of the ``_M`` ... ``_TAU`` indices."""
    cyl, gas, valves = p.cylinder, p.pneumatics, p.valves
    k, lam = gas.heat_capacity_ratio, valves.laminar_ratio
    out = np.empty(_SIZE)
    out[[_M, _A1, _A2, _L, _V10, _V20]] = (cyl.mass, cyl.area_cap, cyl.area_rod, cyl.stroke,
                                            cyl.dead_volume_cap, cyl.dead_volume_rod)
    out[[_PS, _PATM, _N]] = gas.supply_pressure, gas.atmospheric_pressure, gas.chamber_exponent
    out[_RT] = gas.gas_constant * gas.temperature
    out[_C] = math.sqrt(k / out[_RT])  # sqrt(k / (R T)) of Eq. 1
    out[[_HV1, _HV2, _UNULL, _LAM]] = (valves.coefficient_supply, valves.coefficient_exhaust,
                                       valves.null_voltage, lam)
    out[_PK], out[_E1], out[_E2] = 2.0 / (k - 1.0), 2.0 / k, (k + 1.0) / k
    out[_RSTAR] = critical_ratio(k)
    out[_BCHOKE] = (2.0 / (k + 1.0)) ** ((k + 1.0) / (2.0 * (k - 1.0)))
    out[_BLAM] = math.sqrt(out[_PK] * (lam ** out[_E1] - lam ** out[_E2]))
    out[_TAU] = valves.lag_time_constant
    return out


# ---- compiled physics ---------------------------------------------------------------------------
@njit(cache=True)
def _beta(r: float, prm: np.ndarray) -> float:
    """Flow function beta(r) of Eq. 2-3 for 0 <= r <= 1, with the laminar segment above r = lam."""
    if r >= prm[_LAM]:
        return prm[_BLAM] * (1.0 - r) / (1.0 - prm[_LAM])
    if r <= prm[_RSTAR]:
        return prm[_BCHOKE]
    return math.sqrt(prm[_PK] * (r ** prm[_E1] - r ** prm[_E2]))


@njit(cache=True)
def _orifice(pa: float, pb: float, area: float, prm: np.ndarray) -> float:
    """Mass flow [kg/s] from pressure pa to pb [Pa] through effective ``area`` [m^2] (negative if pb > pa)."""
    if pa >= pb:
        return area * prm[_C] * pa * _beta(pb / pa, prm)
    return -area * prm[_C] * pb * _beta(pa / pb, prm)


@njit(cache=True)
def _valve_flow(u: float, p: float, prm: np.ndarray) -> float:
    """Mass flow [kg/s] into a chamber at ``p`` [Pa] through a valve at ``u`` [V] (Eq. 1)."""
    du = u - prm[_UNULL]
    if du >= 0.0:
        return _orifice(prm[_PS], p, prm[_HV1] * du, prm)
    return -_orifice(p, prm[_PATM], -prm[_HV2] * du, prm)


@njit(cache=True)
def _rhs(y: np.ndarray, u1: float, u2: float, prm: np.ndarray, lg: np.ndarray, out: np.ndarray) -> None:
    """Time derivative of y = [x, v, E1, E2, w, Q1, Q2, W1, W2] into ``out`` (Eq. 1-9, end stops)."""
    x, v, w = y[0], y[1], y[4]
    xc = min(max(x, 0.0), prm[_L])
    v1 = prm[_V10] + prm[_A1] * xc  # Eq. 5
    v2 = prm[_V20] + prm[_A2] * (prm[_L] - xc)
    p1, p2 = y[2] / v1, y[3] / v2
    m1, m2 = _valve_flow(u1, p1, prm), _valve_flow(u2, p2, prm)
    wdot = lugre.bristle_rate(v, w, lg)  # Eq. 7-8
    acc = (p1 * prm[_A1] - p2 * prm[_A2] - lugre.friction_force(v, w, wdot, lg)) / prm[_M]  # Eq. 6, 9
    if (x <= 0.0 and v <= 0.0 and acc < 0.0) or (x >= prm[_L] and v >= 0.0 and acc > 0.0):
        acc = 0.0  # held against an end stop
    vol_rate = v if xc == x else 0.0  # the chambers stop at the end stops
    pw1, pw2 = p1 * prm[_A1] * vol_rate, -p2 * prm[_A2] * vol_rate  # p dV/dt of each chamber
    n = prm[_N]
    out[0], out[1], out[4] = v, acc, wdot
    out[2] = n * prm[_RT] * m1 - (n - 1.0) * pw1  # Eq. 4 written for E1 = p1 V1
    out[3] = n * prm[_RT] * m2 - (n - 1.0) * pw2
    out[5], out[6], out[7], out[8] = m1, m2, pw1, pw2


@njit(cache=True)
def _rhs_pressure(s: np.ndarray, u1: float, u2: float, prm: np.ndarray, lg: np.ndarray) -> np.ndarray:
    """Time derivative of the public state [x, v, p1, p2, w] (Eq. 4 in its pressure form)."""
    xc = min(max(s[0], 0.0), prm[_L])
    v1 = prm[_V10] + prm[_A1] * xc
    v2 = prm[_V20] + prm[_A2] * (prm[_L] - xc)
    y = np.zeros(_NY)
    y[0], y[1], y[2], y[3], y[4] = s[0], s[1], s[2] * v1, s[3] * v2, s[4]
    d = np.empty(_NY)
    _rhs(y, u1, u2, prm, lg, d)
    out = np.empty(5)
    out[0], out[1], out[4] = d[0], d[1], d[4]
    out[2] = (d[2] - d[7]) / v1  # p' = (E' - p V') / V
    out[3] = (d[3] - d[8]) / v2
    return out


@njit(cache=True)
def _rk4_stage(y: np.ndarray, k: np.ndarray, a: float, dst: np.ndarray) -> None:
    for i in range(_NY):
        dst[i] = y[i] + a * k[i]


@njit(cache=True)
def _project_stops(y: np.ndarray, stroke: float) -> None:
    if y[0] <= 0.0:
        y[0] = 0.0
        y[1] = max(y[1], 0.0)
    elif y[0] >= stroke:
        y[0] = stroke
        y[1] = min(y[1], 0.0)


@njit(cache=True)
def _advance(y: np.ndarray, ueff: np.ndarray, ud: np.ndarray, h: float, n: int, prm: np.ndarray,
             lg: np.ndarray, work: np.ndarray) -> int:
    """``n`` RK4 sub-steps of ``h`` [s] on ``y`` in place.

    ``ud[i]`` (or ``ud[0]`` for all) is the command in force at sub-step i; ``ueff`` holds the
    effective valve voltages (the lag state). Returns a status code.
    """
    k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4]
    tau = prm[_TAU]
    a_half = math.exp(-0.5 * h / tau) if tau > 0.0 else 0.0
    a_full = a_half * a_half
    for i in range(n):
        row = i if ud.shape[0] > 1 else 0
        d1, d2 = ud[row, 0], ud[row, 1]
        if tau <= 0.0:
            ueff[0], ueff[1] = d1, d2
        s1, s2 = ueff[0], ueff[1]  # exact lag response at the stage times 0, h/2, h
        h1, h2 = d1 + (s1 - d1) * a_half, d2 + (s2 - d2) * a_half
        f1, f2 = d1 + (s1 - d1) * a_full, d2 + (s2 - d2) * a_full
        _rhs(y, s1, s2, prm, lg, k1)
        _rk4_stage(y, k1, 0.5 * h, tmp)
        _rhs(tmp, h1, h2, prm, lg, k2)
        _rk4_stage(y, k2, 0.5 * h, tmp)
        _rhs(tmp, h1, h2, prm, lg, k3)
        _rk4_stage(y, k3, h, tmp)
        _rhs(tmp, f1, f2, prm, lg, k4)
        for j in range(_NY):
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        ueff[0], ueff[1] = f1, f2
        _project_stops(y, prm[_L])
        for j in range(_NY):
            if not math.isfinite(y[j]):
                return _NONFINITE
        if y[2] <= 0.0 or y[3] <= 0.0:
            return _NONPOSITIVE
    return _OK


# ---- adaptive embedded pairs --------------------------------------------------------------------
# Step-size controller of Hairer, Norsett & Wanner, "Solving Ordinary Differential Equations I",
# 2nd ed., Springer 1993, Sec. II.4 (Eq. 4.13): h_new = h min(fac_max, max(fac_min, fac (1/err)^(1/(q+1)))).
_SAFETY, _FAC_MIN, _FAC_MAX = 0.9, 0.2, 5.0  # fac, fac_min, fac_max as recommended there
_MAX_REJECTS = 60  # consecutive rejected steps before the plant is declared diverged
_STEP_FAILED = 3
(_RTOL, _ATOL_X, _ATOL_V, _ATOL_P, _ATOL_W, _ZCAP, _EXPO, _CTL_SIZE) = range(8)


def dormand_prince_54() -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Dormand & Prince 1980 (J. Comput. Appl. Math. 6:19-26), RK5(4)7M: (A, b, b_hat, q) with FSAL."""
    a = np.zeros((7, 7))
    a[1, 0] = 1 / 5
    a[2, :2] = 3 / 40, 9 / 40
    a[3, :3] = 44 / 45, -56 / 15, 32 / 9
    a[4, :4] = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
    a[5, :5] = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
    a[6, :6] = 35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
    b_hat = np.array([5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])
    return a, a[6].copy(), b_hat, 4


def bogacki_shampine_32() -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Bogacki & Shampine 1989 (Appl. Math. Lett. 2(4):321-325), RK3(2) with FSAL: (A, b, b_hat, q)."""
    a = np.zeros((4, 4))
    a[1, 0] = 1 / 2
    a[2, 1] = 3 / 4
    a[3, :3] = 2 / 9, 1 / 3, 4 / 9
    return a, a[3].copy(), np.array([7 / 24, 1 / 4, 1 / 3, 1 / 8]), 2


PAIRS = {"dopri5": dormand_prince_54, "bs3": bogacki_shampine_32}


def stability_function(a: np.ndarray, b: np.ndarray, z: float) -> float:
    """R(z) = 1 + z b^T (I - z A)^-1 1 of the Runge-Kutta method (A, b) at real z."""
    ones = np.ones(len(b))
    return float(1.0 + z * b @ np.linalg.solve(np.eye(len(b)) - z * a, ones))


def damping_interval(a: np.ndarray, b: np.ndarray) -> float:
    """End z0 of the interval (0, z0) on which 0 < R(-z) < 1 for the Runge-Kutta method (A, b).

    There a decaying linear mode is damped at every step without changing sign, so a chamber
    charging towards ps approaches it monotonically. z0 is where R(-z) first reaches 0 (bs3: 1.60)
    or returns to 1 (dopri5: 3.31, the end of its real stability interval).
    """
    def inside(z: float) -> bool:
        return 0.0 < stability_function(a, b, -z) < 1.0

    grid = np.linspace(0.0, 10.0, 10001)[1:]
    i = next((i for i, z in enumerate(grid) if not inside(z)), None)
    if i is None or i == 0:
        raise ParameterError("the integration pair's damping interval is not within (0, 10)")
    lo, hi = grid[i - 1], grid[i]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if inside(mid) else (lo, mid)
    return lo


def _pack_pair(method: str) -> np.ndarray:
    """Tableau rows: A (s rows), b, b - b_hat, c."""
    a, b, b_hat, _ = PAIRS[method]()
    return np.vstack([a, b, b - b_hat, a.sum(axis=1)])


@functools.cache
def _method_damping_interval(method: str) -> float:
    """:func:`damping_interval` of a pair, computed once (a root search of 40 ms; models are built per reset)."""
    a, b, _, _ = PAIRS[method]()
    return damping_interval(a, b)


def _pack_control(p: IntegratorParams) -> np.ndarray:
    q = PAIRS[p.method]()[3]
    out = np.empty(_CTL_SIZE)
    out[[_RTOL, _ATOL_X, _ATOL_V, _ATOL_P, _ATOL_W]] = (p.rtol, p.atol_position, p.atol_velocity,
                                                        p.atol_pressure, p.atol_bristle)
    out[_ZCAP] = p.stiff_fraction * _method_damping_interval(p.method)
    out[_EXPO] = 1.0 / (q + 1.0)
    return out


@njit(cache=True)
def _stiff_rate(y: np.ndarray, u1: float, u2: float, dy: np.ndarray, prm: np.ndarray, lg: np.ndarray) -> float:
    """Fastest decay rate [1/s] of a chamber energy (d E_i' / d E_i) or of the bristle state at ``y``.

    ``dy`` is :func:`_rhs` at ``y`` for the same voltages: its valve flows are reused.
    """
    xc = min(max(y[0], 0.0), prm[_L])
    v1 = prm[_V10] + prm[_A1] * xc
    v2 = prm[_V20] + prm[_A2] * (prm[_L] - xc)
    p1, p2 = y[2] / v1, y[3] / v2
    rel = 1e-7  # relative pressure increment of the difference quotient (the flow is smooth on it)
    g = prm[_N] * prm[_RT]
    r1 = g * abs(_valve_flow(u1, p1 * (1.0 + rel), prm) - dy[5]) / (p1 * rel * v1)
    r2 = g * abs(_valve_flow(u2, p2 * (1.0 + rel), prm) - dy[6]) / (p2 * rel * v2)
    v = y[1]
    rb = 0.0 if v == 0.0 else lg[lugre.IDX_SIGMA0] * abs(v) / lugre.stribeck(v, lg)
    return max(r1, r2, rb)


@njit(cache=True)
def _error_norm(y: np.ndarray, ynew: np.ndarray, k: np.ndarray, e: np.ndarray, h: float,
                prm: np.ndarray, ctl: np.ndarray) -> float:
    """Max-norm of the embedded error estimate h sum e_i k_i over x, v, E1, E2, w, scaled by the tolerances."""
    xc = min(max(y[0], 0.0), prm[_L])
    atol = (ctl[_ATOL_X], ctl[_ATOL_V], ctl[_ATOL_P] * (prm[_V10] + prm[_A1] * xc),
            ctl[_ATOL_P] * (prm[_V20] + prm[_A2] * (prm[_L] - xc)), ctl[_ATOL_W])
    worst = 0.0
    for m in range(5):
        est = 0.0
        for i in range(e.shape[0]):
            est += e[i] * k[i, m]
        scale = atol[m] + ctl[_RTOL] * max(abs(y[m]), abs(ynew[m]))
        worst = max(worst, abs(h * est) / scale)
    return worst


@njit(cache=True)
def _lagged(d: float, s: float, t: float, tau: float) -> float:
    """Valve voltage at time ``t`` after a segment start with lag state ``s`` and command ``d``."""
    return d if tau <= 0.0 else d + (s - d) * math.exp(-t / tau)


@njit(cache=True)
def _advance_adaptive(y: np.ndarray, ueff: np.ndarray, seg: np.ndarray, prm: np.ndarray, lg: np.ndarray,
                      tab: np.ndarray, ctl: np.ndarray, hnext: np.ndarray, work: np.ndarray) -> int:
    """Integrate ``y`` in place over the segments ``seg`` = rows [duration, u1, u2] with an embedded pair.

    ``tab`` from :func:`_pack_pair`, ``ctl`` from :func:`_pack_control`; ``hnext[0]`` is the step
    to try first and is left at the controller's next proposal; ``hnext[1]`` and ``hnext[2]``
    count the accepted and rejected steps. Returns a status code.
    """
    ns = tab.shape[1]
    a, b, e, c = tab[:ns], tab[ns], tab[ns + 1], tab[ns + 2]
    k, ynew = work[:ns], work[ns]
    tau, expo = prm[_TAU], ctl[_EXPO]
    h_try = hnext[0]
    for j in range(seg.shape[0]):
        dur, d1, d2 = seg[j, 0], seg[j, 1], seg[j, 2]
        s1, s2 = ueff[0], ueff[1]
        t, fresh, rejects, done = 0.0, True, 0, False
        while not done:
            if fresh:
                _rhs(y, _lagged(d1, s1, t, tau), _lagged(d2, s2, t, tau), prm, lg, k[0])
            rate = _stiff_rate(y, _lagged(d1, s1, t, tau), _lagged(d2, s2, t, tau), k[0], prm, lg)
            hs = h_try if rate * h_try <= ctl[_ZCAP] else ctl[_ZCAP] / rate
            last = t + hs >= dur
            if last:
                hs = dur - t
            for i in range(1, ns):
                for m in range(_NY):
                    acc = 0.0
                    for col in range(i):
                        acc += a[i, col] * k[col, m]
                    ynew[m] = y[m] + hs * acc
                ti = t + c[i] * hs
                _rhs(ynew, _lagged(d1, s1, ti, tau), _lagged(d2, s2, ti, tau), prm, lg, k[i])
            for m in range(_NY):  # the propagated solution (equal to the last stage's argument: FSAL)
                acc = 0.0
                for i in range(ns):
                    acc += b[i] * k[i, m]
                ynew[m] = y[m] + hs * acc
            err = _error_norm(y, ynew, k, e, hs, prm, ctl)
            if not math.isfinite(err) or err > 1.0:
                factor = _FAC_MIN if not math.isfinite(err) else max(_FAC_MIN, _SAFETY * err ** -expo)
                h_try, fresh, rejects = hs * factor, False, rejects + 1
                hnext[2] += 1.0
                if rejects > _MAX_REJECTS:
                    return _STEP_FAILED
                continue
            rejects = 0
            hnext[1] += 1.0
            factor = _FAC_MAX if err == 0.0 else min(_FAC_MAX, _SAFETY * err ** -expo)
            h_try = max(h_try, hs * factor) if last else hs * factor
            x_before, v_before = ynew[0], ynew[1]
            y[:] = ynew
            _project_stops(y, prm[_L])
            fresh = y[0] != x_before or y[1] != v_before
            if not fresh:
                k[0, :] = k[ns - 1]
            for m in range(_NY):
                if not math.isfinite(y[m]):
                    return _NONFINITE
            if y[2] <= 0.0 or y[3] <= 0.0:
                return _NONPOSITIVE
            t, done = t + hs, last
        ueff[0], ueff[1] = _lagged(d1, s1, dur, tau), _lagged(d2, s2, dur, tau)
    hnext[0] = h_try
    return _OK


# ---- one compiled call per period ----------------------------------------------------------------
# The model's mutable state lives in one array (views: y, last good y, valve lag state, next trial
# step and step counts, clamped command, stage work rows) and its constants in another (packed
# plant, LuGre, pair control, command bounds, the pair's tableau), so that a period without a dead
# time costs one dispatch of two arrays: at 2-5 us of integration the Python side of a step
# (clamping, copies, unboxing eight arguments) was half the cost.
_WORK_ROWS = max(5, *(PAIRS[m]()[0].shape[0] + 1 for m in PAIRS)) + 1  # stages, y_new; then the segment
_ST_Y, _ST_GOOD, _ST_UEFF, _ST_HNEXT, _ST_APPLIED, _ST_WORK = 0, _NY, 2 * _NY, 2 * _NY + 2, 2 * _NY + 5, 2 * _NY + 7
_ST_SIZE = _ST_WORK + _WORK_ROWS * _NY
_C_LG = _SIZE
_C_CTL = _C_LG + lugre.SIZE
_C_BOUNDS = _C_CTL + _CTL_SIZE
_C_NS = _C_BOUNDS + 4  # number of stages of the pair
_C_TAB = _C_NS + 1
_BAD_COMMAND = 4


@njit(cache=True)
def _step_held(st: np.ndarray, u: np.ndarray, h: float, n: int, const: np.ndarray) -> int:
    """One period with ``u`` clamped and held (no dead time): RK4 with ``n`` sub-steps if n > 0, else the pair.

    The last work row holds the segment [h, u1, u2]; the rows before it are the stages.
    """
    if not (math.isfinite(u[0]) and math.isfinite(u[1])):
        return _BAD_COMMAND
    y, good, ueff = st[_ST_Y:_ST_GOOD], st[_ST_GOOD:_ST_UEFF], st[_ST_UEFF:_ST_HNEXT]
    prm, lg = const[:_C_LG], const[_C_LG:_C_CTL]
    lo1, hi1, lo2, hi2 = const[_C_BOUNDS], const[_C_BOUNDS + 1], const[_C_BOUNDS + 2], const[_C_BOUNDS + 3]
    a1, a2 = min(max(u[0], lo1), hi1), min(max(u[1], lo2), hi2)
    st[_ST_APPLIED], st[_ST_APPLIED + 1] = a1, a2
    good[:] = y
    work = st[_ST_WORK:].reshape((_WORK_ROWS, _NY))
    held = work[-1:, :3]
    held[0, 0], held[0, 1], held[0, 2] = h, a1, a2
    if n > 0:
        return _advance(y, ueff, held[:, 1:], h / n, n, prm, lg, work)
    ns = int(const[_C_NS])
    tab = const[_C_TAB:_C_TAB + (ns + 3) * ns].reshape((ns + 3, ns))
    return _advance_adaptive(y, ueff, held, prm, lg, tab, const[_C_CTL:_C_BOUNDS],
                             st[_ST_HNEXT:_ST_APPLIED], work)


# ---- the model ----------------------------------------------------------------------------------
class _DelayLine:
    """Commands by application time; at time t the valves see the latest one applied at or before t."""

    def __init__(self, initial: float) -> None:
        self._initial = initial
        self._t = np.empty(64)
        self._u = np.empty((64, 2))
        self._n = 0
        self.clear()

    def clear(self) -> None:
        """Forget all commands: the valves sit at ``initial`` until the first one comes due."""
        self._t[0], self._u[0], self._n = -math.inf, self._initial, 1

    def push(self, t: float, u: np.ndarray) -> None:
        """Record command ``u`` [V] applied at ``t`` [s] (times never decrease)."""
        if self._n == len(self._t):
            self._t = np.concatenate([self._t, np.empty(len(self._t))])
            self._u = np.concatenate([self._u, np.empty_like(self._u)])
        self._t[self._n], self._u[self._n] = t, u
        self._n += 1

    def segments(self, start: float, h: float, slack: float) -> np.ndarray:
        """Rows [duration, u1, u2] of the commands in force over [start, start + h] [s].

        A command applied within ``slack`` [s] after a boundary counts from the boundary (rounding of t).
        """
        first = int(np.searchsorted(self._t[: self._n], start + slack, side="right")) - 1
        later = [j for j in range(first + 1, self._n) if self._t[j] < start + h - slack]
        edges = [start] + [float(self._t[j]) for j in later] + [start + h]
        rows = [first, *later]
        out = np.empty((len(rows), 3))
        for i, j in enumerate(rows):
            out[i, 0], out[i, 1:] = edges[i + 1] - edges[i], self._u[j]
        if first > 0:
            keep = self._n - first
            self._t[:keep], self._u[:keep] = self._t[first: self._n], self._u[first: self._n]
            self._n = keep
        return out

    def lookup(self, times: np.ndarray) -> np.ndarray:
        """Commands in force at the increasing ``times`` [s]; drops those that can no longer come due."""
        idx = np.searchsorted(self._t[: self._n], times, side="right") - 1
        out = self._u[idx]
        first = int(idx[0])
        if first > 0:
            keep = self._n - first
            self._t[:keep], self._u[:keep] = self._t[first: self._n], self._u[first: self._n]
            self._n = keep
        return out


class HustModel:
    """The hust plant: ``reset``, ``step(u, h)``, ``state``, ``truth()``, ``derivatives``; deterministic."""

    def __init__(self, params: HustParams) -> None:
        """Model with the parameters ``params`` (see :func:`load_hust_params`), reset to x = 0 at patm."""
        self.params = params
        integ = params.integrator
        self._adaptive = integ.method != "rk4"
        method = integ.method if self._adaptive else "dopri5"  # rk4 ignores the pair's tableau
        valves = params.valves
        tab = _pack_pair(method)
        self._const = np.concatenate([_pack(params), params.lugre.as_array(), _pack_control(
            IntegratorParams(**{**integ.__dict__, "method": method})),
            [valves.voltage_min, valves.voltage_max, valves.voltage_min, valves.voltage_max, tab.shape[1]],
            tab.ravel()])
        self._tab = self._const[_C_TAB:].reshape(tab.shape)
        self._prm, self._lg = self._const[:_C_LG], self._const[_C_LG:_C_CTL]
        self._ctl = self._const[_C_CTL:_C_BOUNDS]
        self._st = np.zeros(_ST_SIZE)  # the only mutable array: its parts are views made on access
        self._n_rk4 = 0 if self._adaptive else max(1, math.ceil(params.period / integ.max_substep - 1e-9))
        self._u_lo = np.full(2, valves.voltage_min)
        self._u_hi = np.full(2, valves.voltage_max)
        self._t = 0.0
        self._period = params.period
        self._held = valves.dead_time <= 0.0  # one command per step: the single compiled call
        self._delay = _DelayLine(valves.null_voltage)
        self.reset()

    def reset(self, x0: float = 0.0, p1: float | None = None, p2: float | None = None) -> None:
        """Piston at rest at ``x0`` [m] with chamber pressures ``p1``, ``p2`` [Pa abs] (None: patm), w = 0.

        The valves start closed (null voltage) and the time, valve mass and boundary work at 0.
        """
        cyl, patm = self.params.cylinder, self.params.pneumatics.atmospheric_pressure
        p1 = patm if p1 is None else float(p1)
        p2 = patm if p2 is None else float(p2)
        if not 0.0 <= x0 <= cyl.stroke:
            raise ValueError(f"x0 = {x0!r} m is outside the stroke [0, {cyl.stroke!r}]")
        if not (p1 > 0.0 and p2 > 0.0 and math.isfinite(p1) and math.isfinite(p2)):
            raise ValueError(f"initial pressures must be positive and finite, got p1 = {p1!r}, p2 = {p2!r}")
        v1, v2 = self._volumes(x0)
        self._y[:] = 0.0
        self._y[[0, 2, 3]] = x0, p1 * v1, p2 * v2
        self._last_good[:] = self._y
        self._ueff[:] = self.params.valves.null_voltage
        self._t = 0.0
        self._hnext[:] = self.params.period, 0.0, 0.0  # the pairs first try one step per period
        self._delay.clear()

    def set_state(self, state: np.ndarray) -> None:
        """Put the plant in the public state [x [m], v [m/s], p1 [Pa], p2 [Pa], w [m]] without a reset.

        For prediction-error identification (:mod:`rig_experiments.identification`): a simulation
        re-initialised from measurements at the start of each window. Time, the valve state (lag,
        dead-time line) and the valve mass and boundary work go on as they were.
        """
        s = np.asarray(state, dtype=float)
        stroke = self.params.cylinder.stroke
        if s.shape != (5,) or not np.all(np.isfinite(s)):
            raise ValueError(f"state must be 5 finite numbers [x, v, p1, p2, w], got {state!r}")
        if not (0.0 <= s[0] <= stroke and s[2] > 0.0 and s[3] > 0.0):
            raise ValueError(f"state {s!r}: x must lie in [0, {stroke!r}] m and the pressures be positive")
        v1, v2 = self._volumes(float(s[0]))
        self._y[[0, 1, 2, 3, 4]] = s[0], s[1], s[2] * v1, s[3] * v2, s[4]
        self._last_good[:] = self._y

    def step(self, u: np.ndarray, h: float) -> np.ndarray:
        """Advance by ``h`` [s] with valve voltages ``u`` = [u1, u2] [V] held; returns the clamped command.

        Commands outside [voltage_min, voltage_max] are clamped; the caller compares the returned
        array with ``u`` to report the saturation. Raises :class:`CommandError` for a bad command
        or step and :class:`PlantDivergedError` if the state becomes non-finite or unphysical.
        """
        u = np.asarray(u, dtype=float)
        if u.shape != (2,):
            raise CommandError(f"valve command must be 2 finite voltages, got {u!r}")
        if not (h > 0.0 and math.isfinite(h)):
            raise CommandError(f"step h = {h!r} s must be positive and finite")
        if self._held:
            n = self._n_rk4 if h == self._period or self._adaptive else self._substeps(h)
            status = _step_held(self._st, u, h, n, self._const)
        else:
            status = self._step_delayed(u, h)
        applied = self._st[_ST_APPLIED:_ST_WORK].copy()
        if status:
            self._raise(status, u, applied)
        self._t += h
        return applied

    def _raise(self, status: int, u: np.ndarray, applied: np.ndarray) -> None:
        """The error of a failed step's status; a diverged step restores the last good state."""
        if status == _BAD_COMMAND:
            raise CommandError(f"valve command must be 2 finite voltages, got {u!r}")
        bad = self._y.copy()
        self._y[:] = self._last_good
        raise PlantDivergedError(f"hust plant diverged at t = {self._t:.6f} s (status {status}): "
                                 f"internal state [x, v, E1, E2, w, ...] = {bad!r}, command {applied!r}")

    # Views of the state array, made on each access, so that copy.deepcopy and pickle of a model
    # give a model whose views are its own (views kept as attributes would be copied as arrays).
    @property
    def _y(self) -> np.ndarray:
        return self._st[_ST_Y:_ST_GOOD]

    @property
    def _last_good(self) -> np.ndarray:
        return self._st[_ST_GOOD:_ST_UEFF]

    @property
    def _ueff(self) -> np.ndarray:
        return self._st[_ST_UEFF:_ST_HNEXT]

    @property
    def _hnext(self) -> np.ndarray:
        return self._st[_ST_HNEXT:_ST_APPLIED]

    @property
    def _applied(self) -> np.ndarray:
        return self._st[_ST_APPLIED:_ST_WORK]

    @property
    def _work(self) -> np.ndarray:
        return self._st[_ST_WORK:].reshape((_WORK_ROWS, _NY))

    def _substeps(self, h: float) -> int:
        return max(1, math.ceil(h / self.params.integrator.max_substep - 1e-9))

    def _step_delayed(self, u: np.ndarray, h: float) -> int:
        """One step with the valve dead time: the command history replayed (RK4: per sub-step; pairs: exactly)."""
        if not (math.isfinite(u[0]) and math.isfinite(u[1])):
            return _BAD_COMMAND
        applied = np.minimum(np.maximum(u, self._u_lo), self._u_hi)
        self._applied[:] = applied
        self._last_good[:] = self._y
        self._delay.push(self._t, applied)
        dead = self.params.valves.dead_time
        if self._adaptive:
            segments = self._delay.segments(self._t - dead, h, 1e-9 * h)  # 1e-9: rounding of t
            return _advance_adaptive(self._y, self._ueff, segments, self._prm, self._lg, self._tab,
                                     self._ctl, self._hnext, self._work)
        n = self._substeps(h)
        sub = h / n
        delayed = self._delay.lookup(self._t + sub * np.arange(n) - dead + 1e-9 * sub)
        return _advance(self._y, self._ueff, delayed, sub, n, self._prm, self._lg, self._work)

    def _volumes(self, x: float) -> tuple[float, float]:
        cyl = self.params.cylinder
        return (cyl.dead_volume_cap + cyl.area_cap * x,
                cyl.dead_volume_rod + cyl.area_rod * (cyl.stroke - x))

    @property
    def state(self) -> np.ndarray:
        """Copy of the state [x [m], v [m/s], p1 [Pa], p2 [Pa], w [m]]."""
        v1, v2 = self._volumes(self._y[0])
        return np.array([self._y[0], self._y[1], self._y[2] / v1, self._y[3] / v2, self._y[4]])

    @property
    def t(self) -> float:
        """Simulated time since the last reset [s]."""
        return self._t

    @property
    def valve_mass(self) -> np.ndarray:
        """Mass that entered chambers 1 and 2 through their valves since the reset [kg] (negative: out)."""
        return self._y[5:7].copy()

    @property
    def boundary_work(self) -> np.ndarray:
        """Work int p dV done by chambers 1 and 2 on the piston since the reset [J]."""
        return self._y[7:9].copy()

    @property
    def integrator_steps(self) -> tuple[int, int]:
        """Accepted and rejected steps of an adaptive pair since the reset (0, 0 for RK4)."""
        return int(self._hnext[1]), int(self._hnext[2])

    @property
    def valve_voltages(self) -> np.ndarray:
        """Effective valve voltages after dead time and lag [V] (the command itself when both are off)."""
        return self._ueff.copy()

    def truth(self) -> dict[str, float]:
        """True plant signals: position [m], velocity [m/s], p1, p2 [Pa abs], friction [N], bristle [m]."""
        x, v, p1, p2, w = (float(s) for s in self.state)
        wdot = lugre.bristle_rate(v, w, self._lg)
        friction = lugre.friction_force(v, w, wdot, self._lg)
        return {"position": x, "velocity": v, "p1": p1, "p2": p2, "friction": float(friction), "bristle": w}

    def derivatives(self, state: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Continuous right-hand side d/dt [x, v, p1, p2, w] at ``state`` for valve voltages ``u`` [V].

        ``u`` is clamped like a command and taken as the effective valve voltages (no lag or dead
        time); for reference solutions with ``scipy.integrate.solve_ivp``.
        """
        s = np.asarray(state, dtype=float)
        uc = np.minimum(np.maximum(np.asarray(u, dtype=float), self._u_lo), self._u_hi)
        return _rhs_pressure(s, float(uc[0]), float(uc[1]), self._prm, self._lg)
