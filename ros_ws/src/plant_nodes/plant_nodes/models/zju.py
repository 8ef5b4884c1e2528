"""zju: the Zhejiang pneumatic rig of Meng, Tao, Liu, Zhu 2014, a rodless cylinder on one 5/3 servo valve.

Description
    A FESTO DGC-25-500 rodless cylinder (chambers A and B, origin at mid-stroke, x positive
    towards B) driven by one FESTO MPYE-5-1/8-HF-010B proportional 5/3 valve. Piston (Eq. 1)::

        m x'' = (pa - pb) A - Ff - FL

    with LuGre friction, sigma0 factored out of the Stribeck function (Eq. 2, ``g`` in metres)::

        Ff = sigma0 z + sigma1 z' + sigma2 x',  z' = x' - |x'| z / g(x'),
        g(v) = alpha_c + (alpha_s - alpha_c) exp(-(v / xs)^2)

    evaluated by the shared kernel :mod:`plant_nodes.models.lugre` with Fc = sigma0 alpha_c,
    Fs = sigma0 alpha_s and exponent 2 (then q(v) / sigma0 = g(v) and w = z exactly).

    Chambers (Eq. 3-6), i = A, B, polytropic temperature, heat exchange with the barrel::

        Ti = Ts (pi / pbal)^((n - 1) / n),  pbal = balance_ratio ps
        pi' = gamma R / Vi (qin Ts - qout Ti) - gamma pi Vi' / Vi + (gamma - 1) / Vi Qi
        Qi = h Shi (Ts - Ti),  h = h_charging if the net valve flow into i is >= 0 else h_discharging
        VA = V0A + A (L/2 + x),  VB = V0B + A (L/2 - x),  ShA/B = 2 A + pi D (L/2 +/- x)

    Valve (Eq. 7-9): through a path of orifice area a from pu to pd <= pu, r = pd / pu,

        q = a Cd(r) C1 pu / sqrt(Tu) phi(r),  Cd(r) = c0 + c1 r + c2 r^2,
        phi = 1 (r <= pr),  sqrt(1 - ((r - pr) / (1 - pr))^2) (pr < r < lam),
        phi(lam) (1 - r) / (1 - lam) (lam <= r <= 1),
        C1 = sqrt(gamma / R (2 / (gamma + 1))^((gamma + 1) / (gamma - 1))) = 0.04042 (paper: 0.0404)

    and the same law with the roles swapped when pd > pu (reverse flow; the chamber is then
    upstream at Ti, the supply or the atmosphere at Ts). Flow into a chamber is ``qin`` and enters
    at Ts; flow out is ``qout`` and leaves at Ti. Each chamber has a supply path and an exhaust
    path. Orifice areas against the voltage u (the paper's Fig. 3 is not in the text; emulator
    default, see ``docs/zju.md``)::

        open(s) = Amax clip((s - delta) / (u_full - delta), 0, 1)
        A: supply = a_leak_in + open(u - u0), exhaust = a_leak_out + open(u0 - u)
        B: supply = a_leak_in + open(u0 - u), exhaust = a_leak_out + open(u - u0)

    so u > u0 drives the piston towards +x. Spool dynamics (``valve.spool_dynamics``, off by default
    as in the paper, which neglects them): the orifices follow the spool position us of the MPYE's
    internal position loop, ``us'' = wn^2 (u - us) - 2 zeta wn us'`` (wn = 2 pi fn, unit static
    gain), in place of u. With the spool at null only the leakage paths are
    open; their in/out area ratio (1.1883) puts the held chambers at pbal = 0.8077 ps, where
    Ti = Ts. The paper's modelling-error terms f, d1, d2 are zero here.

    End stops at x = -L/2 and x = +L/2 are inelastic (as for hust): velocity set to zero,
    position projected back after each sub-step, no acceleration into the stop, volumes never
    below the dead volumes; the bristle state is left as it was.

    Integration: classical RK4 on [x, v, EA, EB, z] with Ei = pi Vi, sub-steps of at most
    ``integrator.max_substep``, input held over the call. With Ui = Ei / (gamma - 1) the
    chamber equation is the first law ``Ui' = Hi' - Wi' + Qi`` (enthalpy in cp (qin Ts - qout Ti),
    boundary work pi Vi'); RK4 integrates Hi, Wi, the heat and the valve mass alongside, so
    ``Ui - Ui(0) = Hi - Wi + Qi`` holds to round-off.

Inputs
    u = [u]: valve voltage [V], clamped to [voltage_min, voltage_max] = [0, 10]; null u0 (5.0 V).
Outputs
    :meth:`ZjuModel.truth`: position [m], velocity [m/s], pa, pb, ps [Pa abs], friction [N],
    bristle [m], ta, tb [K]. Measured outputs: :class:`plant_nodes.sensors.zju.ZjuSensors`.
States
    x in [-L/2, L/2] [m], v [m/s], pa, pb [Pa abs], z [m] (the public state); internally EA, EB [J]
    in place of the pressures, the balance accumulators and the spool state us [V], us' [V/s]
    (:attr:`ZjuModel.spool`).
Parameters
    :class:`ZjuParams`, loaded from ``config/zju.yaml`` (node ``zju_plant``) by :func:`load_zju_params`.
Sources
    D. Meng, G. Tao, H. Liu, X. Zhu, "Adaptive robust motion trajectory tracking control of pneumatic
    cylinders with LuGre model-based friction compensation", Chin. J. Mech. Eng. 27(4):802-815, 2014,
    Eq. 1-9 and Table 1. Area law, leakage, laminar segment and end stops are emulator defaults
    (``docs/zju.md``, "Model").
"""

from __future__ import annotations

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
from plant_nodes.models.lugre import LugreBranch, LugreParams
from plant_nodes.sensors.zju import ZjuSensorParams
from plant_nodes.share import plant_config

NODE_NAME = "zju_plant"
CONFIG_NAME = "zju.yaml"


@dataclass(frozen=True)
class LoadParams:
    """Run options: the lumped moving mass and a constant external load force (Eq. 1)."""

    mass: float = param(unit="kg", doc="m, lumped mass of piston, slider and load (1.88; 5.04 with 3.16 kg)",
                        low=0.0, low_exclusive=True)
    external_force: float = param(unit="N", doc="FL, constant external load force opposing +x")


@dataclass(frozen=True)
class CylinderParams:
    """FESTO DGC-25-500 rodless cylinder (Table 1)."""

    area: float = param(unit="m^2", doc="A, piston area (both chambers)", low=0.0, low_exclusive=True)
    bore: float = param(unit="m", doc="D, bore, for the heat-transfer surface (Eq. 6)", low=0.0,
                        low_exclusive=True)
    stroke: float = param(unit="m", doc="L, stroke; the end stops are at -L/2 and +L/2", low=0.0,
                          low_exclusive=True)
    dead_volume_a: float = param(unit="m^3", doc="V01, dead volume of chamber A", low=0.0, low_exclusive=True)
    dead_volume_b: float = param(unit="m^3", doc="V02, dead volume of chamber B", low=0.0, low_exclusive=True)


@dataclass(frozen=True)
class PneumaticParams:
    """Air, supply, exhaust and the chamber thermodynamics (Eq. 3, 5)."""

    supply_pressure: float = param(unit="Pa", doc="ps, supply pressure (absolute)", low=0.0,
                                   low_exclusive=True)
    atmospheric_pressure: float = param(unit="Pa", doc="patm, exhaust pressure (absolute)", low=0.0,
                                        low_exclusive=True)
    temperature: float = param(unit="K", doc="Ts, supply and barrel temperature", low=0.0, low_exclusive=True)
    gas_constant: float = param(unit="J/(kg K)", doc="R, specific gas constant of air", low=0.0,
                                low_exclusive=True)
    heat_capacity_ratio: float = param(unit="1", doc="gamma, ratio of specific heats", low=1.0,
                                       low_exclusive=True)
    polytropic_exponent: float = param(unit="1", doc="n of the chamber temperature law (Eq. 3)", low=1.0)
    balance_ratio: float = param(unit="1", doc="pbal / ps, reference of the temperature law (Eq. 3)",
                                 low=0.0, high=1.0, low_exclusive=True)
    heat_transfer_charging: float = param(unit="W/(m^2 K)", doc="h while the chamber charges", low=0.0)
    heat_transfer_discharging: float = param(unit="W/(m^2 K)", doc="h while the chamber discharges", low=0.0)


@dataclass(frozen=True)
class ValveParams:
    """MPYE-5-1/8-HF-010B: command range, area law (default for the paper's Fig. 3), flow law (Eq. 7-9)."""

    voltage_min: float = param(unit="V", doc="lowest setpoint; commands are clamped to it")
    voltage_max: float = param(unit="V", doc="highest setpoint; commands are clamped to it")
    null_voltage: float = param(unit="V", doc="u0, spool centred (not exactly 5 V on the rig)")
    overlap: float = param(unit="V", doc="delta, spool overlap either side of the null", low=0.0)
    full_open_voltage: float = param(unit="V", doc="|u - u0| at which a path reaches max_area", low=0.0,
                                     low_exclusive=True)
    max_area: float = param(unit="m^2", doc="Amax, orifice area of a fully open path", low=0.0)
    leakage_area_supply: float = param(unit="m^2", doc="supply-path area left at null", low=0.0)
    leakage_area_exhaust: float = param(unit="m^2", doc="exhaust-path area left at null", low=0.0)
    critical_ratio: float = param(unit="1", doc="pr, critical pressure ratio", low=0.0, high=1.0,
                                  low_exclusive=True)
    laminar_ratio: float = param(unit="1", doc="lam, pressure ratio above which the flow is linear in dp",
                                 low=0.0, high=1.0, low_exclusive=True)
    discharge_c0: float = param(unit="1", doc="Cd = c0 + c1 r + c2 r^2 (Eq. 9)")
    discharge_c1: float = param(unit="1", doc="Cd coefficient of r = pd / pu")
    discharge_c2: float = param(unit="1", doc="Cd coefficient of r^2")
    spool_dynamics: bool = param(doc="second-order spool response (True) or the paper's instant spool (False)")
    spool_frequency: float = param(unit="Hz", doc="fn, natural frequency of the spool's closed position loop",
                                   low=0.0, low_exclusive=True)
    spool_damping: float = param(unit="1", doc="zeta, damping ratio of the spool's closed position loop",
                                 low=0.0, low_exclusive=True)

    def __post_init__(self) -> None:
        if not self.voltage_min < self.null_voltage < self.voltage_max:
            raise ParameterError(f"valve.null_voltage = {self.null_voltage!r} must lie inside (voltage_min, "
                                 f"voltage_max) = ({self.voltage_min!r}, {self.voltage_max!r})")
        if not self.overlap < self.full_open_voltage:
            raise ParameterError(f"valve.overlap = {self.overlap!r} must be below "
                                 f"valve.full_open_voltage = {self.full_open_voltage!r}")
        if not self.critical_ratio < self.laminar_ratio < 1.0:
            raise ParameterError(f"valve.laminar_ratio = {self.laminar_ratio!r} must lie between "
                                 f"valve.critical_ratio = {self.critical_ratio!r} and 1")
        for r in (0.0, 0.5, 1.0):
            if self.discharge_c0 + self.discharge_c1 * r + self.discharge_c2 * r * r <= 0.0:
                raise ParameterError(f"valve.discharge_c0..c2 give Cd <= 0 at r = {r}")


@dataclass(frozen=True)
class FrictionParams:
    """LuGre with sigma0 factored out (Eq. 2, Table 1: theta1 = sigma0, theta2 = sigma1, theta3 = sigma1 + sigma2)."""

    sigma0: float = param(unit="N/m", doc="bristle stiffness", low=0.0, low_exclusive=True)
    sigma1: float = param(unit="N s/m", doc="bristle damping", low=0.0)
    sigma2: float = param(unit="N s/m", doc="viscous coefficient", low=0.0)
    alpha_c: float = param(unit="m", doc="Coulomb level of g; Fc = sigma0 alpha_c", low=0.0, low_exclusive=True)
    alpha_s: float = param(unit="m", doc="stiction level of g; Fs = sigma0 alpha_s", low=0.0, low_exclusive=True)
    stribeck_velocity: float = param(unit="m/s", doc="xs, Stribeck velocity", low=0.0, low_exclusive=True)

    def __post_init__(self) -> None:
        if self.alpha_c > self.alpha_s:
            raise ParameterError(f"friction.alpha_c = {self.alpha_c!r} exceeds friction.alpha_s = "
                                 f"{self.alpha_s!r}")

    def as_lugre(self) -> LugreParams:
        """The same friction in the shared kernel's terms (Fc = sigma0 alpha_c, Fs = sigma0 alpha_s, n = 2)."""
        branch = LugreBranch(static_force=self.sigma0 * self.alpha_s, coulomb_force=self.sigma0 * self.alpha_c,
                             stribeck_velocity=self.stribeck_velocity, stribeck_exponent=2.0,
                             viscous=self.sigma2)
        return LugreParams(sigma0=self.sigma0, sigma1=self.sigma1, positive=branch, negative=branch)


@dataclass(frozen=True)
class IntegratorParams:
    """Fixed-step integration inside one call of :meth:`ZjuModel.step`."""

    max_substep: float = param(unit="s", doc="longest RK4 sub-step; a step of h takes ceil(h / max_substep)",
                               low=0.0, low_exclusive=True)


@dataclass(frozen=True)
class ZjuParams:
    """All parameters of the zju plant (node ``zju_plant``)."""

    period: float = param(unit="s", doc="control period of the rig (DS1103 sample time)", low=0.0,
                          low_exclusive=True)
    load: LoadParams
    cylinder: CylinderParams
    pneumatics: PneumaticParams
    valve: ValveParams
    friction: FrictionParams
    integrator: IntegratorParams
    sensors: ZjuSensorParams

    def __post_init__(self) -> None:
        gas = self.pneumatics
        if not gas.supply_pressure > gas.atmospheric_pressure:
            raise ParameterError(f"pneumatics.supply_pressure = {gas.supply_pressure!r} must exceed "
                                 f"pneumatics.atmospheric_pressure = {gas.atmospheric_pressure!r}")

    @property
    def balance_pressure(self) -> float:
        """pbal = balance_ratio ps [Pa abs]."""
        return self.pneumatics.balance_ratio * self.pneumatics.supply_pressure


def load_zju_params(path: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> ZjuParams:
    """Load :class:`ZjuParams` from ``path`` (default: :func:`default_config`), node ``zju_plant``.

    ``overrides`` maps dotted names (``"load.mass"``) to values.
    """
    if path is None:
        path = default_config()
    return load_parameters(ZjuParams, path, NODE_NAME, overrides=overrides)


def default_config() -> Path:
    """The package's ``config/zju.yaml``."""
    return plant_config(CONFIG_NAME)


def flow_constant(gamma: float, gas_constant: float) -> float:
    """C1 of Eq. 8 [sqrt(K) s/m]: sqrt(gamma / R (2 / (gamma + 1))^((gamma + 1) / (gamma - 1)))."""
    return math.sqrt(gamma / gas_constant * (2.0 / (gamma + 1.0)) ** ((gamma + 1.0) / (gamma - 1.0)))


# ---- packed parameters for the compiled kernels -------------------------------------------------
(_M, _FL, _A, _PID, _L, _V0A, _V0B, _PS, _PATM, _TS, _CP, _GM1, _PBAL, _EXPT, _HC, _HD, _U0, _DELTA,
 _SPAN, _AMAX, _LIN, _LOUT, _PR, _LAM, _PHILAM, _C1, _CD0, _CD1, _CD2, _SPOOL, _WN, _ZETA, _SIZE) = range(33)
_NY = 15  # x, v, EA, EB, z, HA, HB, WA, WB, QA, QB, MA, MB, us, us'
_US, _USD = 13, 14  # spool position as its setpoint voltage [V] and its rate [V/s]
_OK, _NONFINITE, _NONPOSITIVE = 0, 1, 2


def _pack(p: ZjuParams) -> np.ndarray:
    """Parameters and derived constants in the layout of the ``_M`` ... ``_CD2`` indices."""
    load, cyl, gas, valve = p.load, p.cylinder, p.pneumatics, p.valve
    g, n, pr, lam = gas.heat_capacity_ratio, gas.polytropic_exponent, valve.critical_ratio, valve.laminar_ratio
    out = np.empty(_SIZE)
    out[[_M, _FL, _A, _PID, _L, _V0A, _V0B]] = (load.mass, load.external_force, cyl.area, math.pi * cyl.bore,
                                                cyl.stroke, cyl.dead_volume_a, cyl.dead_volume_b)
    out[[_PS, _PATM, _TS]] = gas.supply_pressure, gas.atmospheric_pressure, gas.temperature
    out[_CP] = g * gas.gas_constant / (g - 1.0)
    out[_GM1] = g - 1.0
    out[_PBAL], out[_EXPT] = p.balance_pressure, (n - 1.0) / n
    out[_HC], out[_HD] = gas.heat_transfer_charging, gas.heat_transfer_discharging
    out[[_U0, _DELTA, _SPAN, _AMAX, _LIN, _LOUT]] = (valve.null_voltage, valve.overlap,
                                                     valve.full_open_voltage - valve.overlap, valve.max_area,
                                                     valve.leakage_area_supply, valve.leakage_area_exhaust)
    out[_PR], out[_LAM] = pr, lam
    out[_PHILAM] = math.sqrt(1.0 - ((lam - pr) / (1.0 - pr)) ** 2)
    out[_C1] = flow_constant(g, gas.gas_constant)
    out[[_CD0, _CD1, _CD2]] = valve.discharge_c0, valve.discharge_c1, valve.discharge_c2
    out[_SPOOL] = 1.0 if valve.spool_dynamics else 0.0
    out[_WN], out[_ZETA] = 2.0 * math.pi * valve.spool_frequency, valve.spool_damping
    return out


# ---- compiled physics ---------------------------------------------------------------------------
@njit(cache=True)
def _path_flow(pu: float, pd: float, tu: float, area: float, prm: np.ndarray) -> float:
    """Mass flow [kg/s] of Eq. 7 from ``pu`` to ``pd`` <= ``pu`` [Pa] at upstream ``tu`` [K] through ``area``."""
    r = pd / pu
    cd = prm[_CD0] + (prm[_CD1] + prm[_CD2] * r) * r  # Eq. 9
    pr, lam = prm[_PR], prm[_LAM]
    if r <= pr:
        phi = 1.0
    elif r < lam:
        s = (r - pr) / (1.0 - pr)
        phi = math.sqrt(1.0 - s * s)
    else:
        phi = prm[_PHILAM] * (1.0 - r) / (1.0 - lam)
    return area * cd * prm[_C1] * pu / math.sqrt(tu) * phi


@njit(cache=True)
def _signed_flow(p_src: float, p: float, t: float, area: float, prm: np.ndarray) -> float:
    """Flow [kg/s] into a chamber at ``p`` [Pa], ``t`` [K] from a source at ``p_src`` and Ts (negative: out)."""
    if p_src >= p:
        return _path_flow(p_src, p, prm[_TS], area, prm)
    return -_path_flow(p, p_src, t, area, prm)


@njit(cache=True)
def _opening(s: float, prm: np.ndarray) -> float:
    """Area [m^2] a path opens by for a spool offset ``s`` = +/-(u - u0) [V] (overlap, linear, saturated)."""
    f = (s - prm[_DELTA]) / prm[_SPAN]
    return prm[_AMAX] * min(max(f, 0.0), 1.0)


@njit(cache=True)
def _chamber(p: float, vol_rate: float, a_sup: float, a_exh: float, surface: float,
             prm: np.ndarray, out: np.ndarray, k: int) -> None:
    """Rates of one chamber (k = 2: A, 3: B) into ``out``: E' at k, then H', W', Q', M' at k + 3, 5, 7, 9."""
    t = prm[_TS] * (p / prm[_PBAL]) ** prm[_EXPT]  # Eq. 3, polytropic temperature
    m_s = _signed_flow(prm[_PS], p, t, a_sup, prm)
    m_e = _signed_flow(prm[_PATM], p, t, a_exh, prm)
    q_in = max(m_s, 0.0) + max(m_e, 0.0)
    q_out = max(-m_s, 0.0) + max(-m_e, 0.0)
    h = prm[_HC] if q_in >= q_out else prm[_HD]
    heat = h * surface * (prm[_TS] - t)  # Eq. 5
    enthalpy = prm[_CP] * (q_in * prm[_TS] - q_out * t)
    work = p * vol_rate
    out[k] = prm[_GM1] * (enthalpy - work + heat)  # (pV)' = (gamma - 1) (H' - p V' + Q)
    out[k + 3], out[k + 5], out[k + 7], out[k + 9] = enthalpy, work, heat, q_in - q_out


@njit(cache=True)
def _rhs(y: np.ndarray, u: float, prm: np.ndarray, lg: np.ndarray, out: np.ndarray) -> None:
    """Time derivative of y = [x, v, EA, EB, z, HA, HB, WA, WB, QA, QB, MA, MB, us, us'] into ``out`` (Eq. 1-9).

    ``u`` is the command [V]. With the spool dynamics on, the orifices follow the spool position
    us of ``us'' = wn^2 (u - us) - 2 zeta wn us'`` (unit static gain); off, they follow u itself.
    """
    x, v, z = y[0], y[1], y[4]
    if prm[_SPOOL] > 0.0:
        wn = prm[_WN]
        out[_US] = y[_USD]
        out[_USD] = wn * (wn * (u - y[_US]) - 2.0 * prm[_ZETA] * y[_USD])
        u = y[_US]
    else:
        out[_US], out[_USD] = 0.0, 0.0
    half = 0.5 * prm[_L]
    xc = min(max(x, -half), half)
    va = prm[_V0A] + prm[_A] * (half + xc)  # Eq. 4
    vb = prm[_V0B] + prm[_A] * (half - xc)
    pa, pb = y[2] / va, y[3] / vb
    zdot = lugre.bristle_rate(v, z, lg)
    force = (pa - pb) * prm[_A] - lugre.friction_force(v, z, zdot, lg) - prm[_FL]
    acc = force / prm[_M]  # Eq. 1
    if (x <= -half and v <= 0.0 and acc < 0.0) or (x >= half and v >= 0.0 and acc > 0.0):
        acc = 0.0  # held against an end stop
    vol_rate = v * prm[_A] if xc == x else 0.0  # VA' (VB' = -VA'); the chambers stop at the stops
    fwd, rev = _opening(u - prm[_U0], prm), _opening(prm[_U0] - u, prm)
    _chamber(pa, vol_rate, prm[_LIN] + fwd, prm[_LOUT] + rev, 2.0 * prm[_A] + prm[_PID] * (half + xc),
             prm, out, 2)
    _chamber(pb, -vol_rate, prm[_LIN] + rev, prm[_LOUT] + fwd, 2.0 * prm[_A] + prm[_PID] * (half - xc),
             prm, out, 3)
    out[0], out[1], out[4] = v, acc, zdot


@njit(cache=True)
def _rhs_pressure(s: np.ndarray, u: float, prm: np.ndarray, lg: np.ndarray) -> np.ndarray:
    """Time derivative of [x, v, pa, pb, z] (Eq. 3 in its pressure form), or of [..., us, us'].

    With 5 entries the spool sits at ``u`` (no spool dynamics); with 7 the spool state follows
    the command ``u`` (the caller checks that the spool dynamics are on).
    """
    half = 0.5 * prm[_L]
    xc = min(max(s[0], -half), half)
    va = prm[_V0A] + prm[_A] * (half + xc)
    vb = prm[_V0B] + prm[_A] * (half - xc)
    y = np.zeros(_NY)
    y[0], y[1], y[2], y[3], y[4] = s[0], s[1], s[2] * va, s[3] * vb, s[4]
    if s.shape[0] == 7:
        y[_US], y[_USD] = s[5], s[6]
    else:
        y[_US] = u  # the spool at the command, at rest: _rhs then sees the valve at u
    d = np.empty(_NY)
    _rhs(y, u, prm, lg, d)
    out = np.empty(s.shape[0])
    out[0], out[1], out[4] = d[0], d[1], d[4]
    out[2] = (d[2] - d[7]) / va  # p' = (E' - p V') / V
    out[3] = (d[3] - d[8]) / vb
    if s.shape[0] == 7:
        out[5], out[6] = d[_US], d[_USD]
    return out


@njit(cache=True)
def _project_stops(y: np.ndarray, half: float) -> None:
    if y[0] <= -half:
        y[0] = -half
        y[1] = max(y[1], 0.0)
    elif y[0] >= half:
        y[0] = half
        y[1] = min(y[1], 0.0)


@njit(cache=True)
def _advance(y: np.ndarray, u: float, h: float, n: int, prm: np.ndarray, lg: np.ndarray,
             work: np.ndarray) -> int:
    """``n`` RK4 sub-steps of ``h`` [s] on ``y`` in place with the valve at ``u`` [V]; a status code."""
    k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4]
    half = 0.5 * prm[_L]
    for _ in range(n):
        _rhs(y, u, prm, lg, k1)
        for j in range(_NY):
            tmp[j] = y[j] + 0.5 * h * k1[j]
        _rhs(tmp, u, prm, lg, k2)
        for j in range(_NY):
            tmp[j] = y[j] + 0.5 * h * k2[j]
        _rhs(tmp, u, prm, lg, k3)
        for j in range(_NY):
            tmp[j] = y[j] + h * k3[j]
        _rhs(tmp, u, prm, lg, k4)
        for j in range(_NY):
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        _project_stops(y, half)
        for j in range(_NY):
            if not math.isfinite(y[j]):
                return _NONFINITE
        if y[2] <= 0.0 or y[3] <= 0.0:
            return _NONPOSITIVE
    return _OK


# ---- the model ----------------------------------------------------------------------------------
class ZjuModel:
    """The zju plant: ``reset``, ``step(u, h)``, ``state``, ``truth()``, ``derivatives``; deterministic."""

    def __init__(self, params: ZjuParams) -> None:
        """Model with the parameters ``params`` (see :func:`load_zju_params`), reset to mid-stroke at pbal."""
        self.params = params
        self._prm = _pack(params)
        self._lg = params.friction.as_lugre().as_array()
        self._y = np.zeros(_NY)
        self._last_good = np.zeros(_NY)
        self._work = np.zeros((5, _NY))
        self._u_lo, self._u_hi = params.valve.voltage_min, params.valve.voltage_max
        self._t = 0.0
        self.reset()

    def reset(self, x0: float = 0.0, pa: float | None = None, pb: float | None = None) -> None:
        """Piston at rest at ``x0`` [m] (0 = mid-stroke) with ``pa``, ``pb`` [Pa abs] (None: pbal), z = 0.

        The spool starts centred (at the null voltage) and at rest. pbal is where the chambers settle
        with the valve at null; the time and the balance accumulators restart at 0.
        """
        half, pbal = 0.5 * self.params.cylinder.stroke, self.params.balance_pressure
        pa = pbal if pa is None else float(pa)
        pb = pbal if pb is None else float(pb)
        if not -half <= x0 <= half:
            raise ValueError(f"x0 = {x0!r} m is outside the stroke [{-half!r}, {half!r}]")
        if not (pa > 0.0 and pb > 0.0 and math.isfinite(pa) and math.isfinite(pb)):
            raise ValueError(f"initial pressures must be positive and finite, got pa = {pa!r}, pb = {pb!r}")
        va, vb = self.volumes(x0)
        self._y[:] = 0.0
        self._y[[0, 2, 3]] = x0, pa * va, pb * vb
        self._y[_US] = self.params.valve.null_voltage  # spool centred and at rest
        self._last_good[:] = self._y
        self._applied = self.params.valve.null_voltage
        self._t = 0.0

    def set_state(self, state: np.ndarray) -> None:
        """Put the plant in the public state [x [m], v [m/s], pa [Pa], pb [Pa], z [m]] without a reset.

        For prediction-error identification (:mod:`rig_experiments.identification`): a simulation
        re-initialised from measurements at the start of each window. Time, the spool state and the
        balance accumulators (enthalpy, work, heat, valve mass) go on as they were.
        """
        s = np.asarray(state, dtype=float)
        half = 0.5 * self.params.cylinder.stroke
        if s.shape != (5,) or not np.all(np.isfinite(s)):
            raise ValueError(f"state must be 5 finite numbers [x, v, pa, pb, z], got {state!r}")
        if not (-half <= s[0] <= half and s[2] > 0.0 and s[3] > 0.0):
            raise ValueError(f"state {s!r}: x must lie in [{-half!r}, {half!r}] m and the pressures be positive")
        va, vb = self.volumes(float(s[0]))
        self._y[[0, 1, 2, 3, 4]] = s[0], s[1], s[2] * va, s[3] * vb, s[4]
        self._last_good[:] = self._y

    def step(self, u: np.ndarray, h: float) -> np.ndarray:
        """Advance by ``h`` [s] with the valve voltage ``u`` = [u] [V] held; returns the clamped command.

        A voltage outside [voltage_min, voltage_max] is clamped; compare the returned array with
        ``u`` to report the saturation. Raises :class:`CommandError` for a bad command or step
        and :class:`PlantDivergedError` if the state becomes non-finite or unphysical.
        """
        u = np.asarray(u, dtype=float)
        if u.shape != (1,) or not math.isfinite(u[0]):
            raise CommandError(f"valve command must be 1 finite voltage, got {u!r}")
        if not (h > 0.0 and math.isfinite(h)):
            raise CommandError(f"step h = {h!r} s must be positive and finite")
        applied = min(max(float(u[0]), self._u_lo), self._u_hi)
        n = max(1, math.ceil(h / self.params.integrator.max_substep - 1e-9))
        self._last_good[:] = self._y
        status = _advance(self._y, applied, h / n, n, self._prm, self._lg, self._work)
        if status != _OK:
            bad = self._y.copy()
            self._y[:] = self._last_good
            raise PlantDivergedError(f"zju plant diverged at t = {self._t:.6f} s (status {status}): internal "
                                     f"state [x, v, EA, EB, z, ...] = {bad!r}, command {applied!r} V")
        self._applied = applied
        self._t += h
        return np.array([applied])

    def volumes(self, x: float) -> tuple[float, float]:
        """Chamber volumes VA, VB [m^3] at position ``x`` [m] (Eq. 4, clipped to the stroke)."""
        cyl = self.params.cylinder
        half = 0.5 * cyl.stroke
        xc = min(max(x, -half), half)
        return cyl.dead_volume_a + cyl.area * (half + xc), cyl.dead_volume_b + cyl.area * (half - xc)

    def temperatures(self, pa: float, pb: float) -> tuple[float, float]:
        """Chamber temperatures TA, TB [K] of the polytropic law (Eq. 3) at ``pa``, ``pb`` [Pa abs]."""
        gas = self.params.pneumatics
        e = (gas.polytropic_exponent - 1.0) / gas.polytropic_exponent
        pbal = self.params.balance_pressure
        return gas.temperature * (pa / pbal) ** e, gas.temperature * (pb / pbal) ** e

    @property
    def state(self) -> np.ndarray:
        """Copy of the state [x [m], v [m/s], pa [Pa], pb [Pa], z [m]]."""
        va, vb = self.volumes(self._y[0])
        return np.array([self._y[0], self._y[1], self._y[2] / va, self._y[3] / vb, self._y[4]])

    @property
    def t(self) -> float:
        """Simulated time since the last reset [s]."""
        return self._t

    @property
    def spool(self) -> np.ndarray:
        """Spool position as its setpoint voltage [V] and its rate [V/s].

        With the spool dynamics off the spool is where the last command put it, at rest.
        """
        if self.params.valve.spool_dynamics:
            return self._y[_US:_USD + 1].copy()
        return np.array([self._applied, 0.0])

    @property
    def valve_mass(self) -> np.ndarray:
        """Net mass that entered chambers A and B through the valve since the reset [kg]."""
        return self._y[11:13].copy()

    @property
    def enthalpy_in(self) -> np.ndarray:
        """Enthalpy cp (qin Ts - qout Ti) carried into A and B since the reset [J]."""
        return self._y[5:7].copy()

    @property
    def boundary_work(self) -> np.ndarray:
        """Work int p dV done by A and B on the piston since the reset [J]."""
        return self._y[7:9].copy()

    @property
    def heat_in(self) -> np.ndarray:
        """Heat int Q dt from the barrel into A and B since the reset [J] (Eq. 5)."""
        return self._y[9:11].copy()

    def truth(self) -> dict[str, float]:
        """True signals: position [m], velocity [m/s], pa, pb, ps [Pa abs], friction [N], bristle [m], ta, tb [K],
        spool [V] (the spool position as its setpoint voltage, see :attr:`spool`)."""
        x, v, pa, pb, z = (float(s) for s in self.state)
        zdot = lugre.bristle_rate(v, z, self._lg)
        friction = float(lugre.friction_force(v, z, zdot, self._lg))
        ta, tb = self.temperatures(pa, pb)
        return {"position": x, "velocity": v, "pa": pa, "pb": pb, "ps": self.params.pneumatics.supply_pressure,
                "friction": friction, "bristle": z, "ta": ta, "tb": tb, "spool": float(self.spool[0])}

    def derivatives(self, state: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Continuous right-hand side d/dt [x, v, pa, pb, z] at ``state`` for the valve voltage ``u`` [V].

        ``u`` (shape (1,)) is clamped like a command; for reference solutions with ``solve_ivp``. With
        5 entries the spool is taken to sit at ``u``. With the spool dynamics on, ``state`` may also
        be [x, v, pa, pb, z, us, us'] (see :attr:`spool`): then the spool follows ``u``.
        """
        s = np.asarray(state, dtype=float)
        if s.shape not in ((5,), (7,)):
            raise ValueError(f"state must have 5 entries (or 7 with the spool), got shape {s.shape}")
        if s.shape == (7,) and not self.params.valve.spool_dynamics:
            raise ValueError("a 7-entry state needs valve.spool_dynamics: true")
        uc = min(max(float(np.asarray(u, dtype=float).reshape(-1)[0]), self._u_lo), self._u_hi)
        return _rhs_pressure(s, uc, self._prm, self._lg)
