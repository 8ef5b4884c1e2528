"""The hust plant's open-loop verification runs and their tight reference (``solve_ivp`` LSODA).

Three runs of held valve voltages, each from a stated start (:class:`OpenLoopRun`):

* ``mixed``: 2 s mid-stroke of valve steps, both valves charging, both exhausting, then a biased
  2 Hz sine (the Eq. 10 command form u = null ± du);
* ``near_stop``: 1 s of steps and a biased 5 Hz sine 0.3 to 18 mm off the cap-end stop, where
  chamber 1 is small and stiff;
* ``blocked``: 0.4 s with the piston held at x = L by chamber 1 at ps while the small rod-side
  chamber charges and exhausts.

The voltages and start pressures follow from the parameters (null voltage, range, areas, supply),
so a run stays meaningful under parameter overrides.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from plant_nodes.models.hust import HustModel, HustParams

Command = Callable[[float], np.ndarray]

REFERENCE_METHOD = "LSODA"
REFERENCE_RTOL = 1e-9
REFERENCE_ATOL = (1e-12, 1e-10, 1e-5, 1e-5, 1e-13)  # x [m], v [m/s], p1, p2 [Pa], w [m]


@dataclass(frozen=True)
class OpenLoopRun:
    """A held-voltage run: its command u(t) [V], start x0 [m], p1, p2 [Pa abs] (at rest) and duration [s]."""

    name: str
    command: Command
    x0: float
    p1: float
    p2: float
    duration: float


def mixed_command(null: float) -> Command:
    """Valve steps, both valves charging (t 0.55-0.70 s), both exhausting (0.70-0.85 s), a biased 2 Hz sine."""
    def command(t: float) -> np.ndarray:
        common = 1.5 if 0.55 <= t < 0.70 else -1.5 if 0.70 <= t < 0.85 else 0.0
        if t < 0.05 or 0.30 <= t < 0.85:
            du = 0.0
        elif t < 0.15:
            du = 1.0
        elif t < 0.30:
            du = -1.0
        else:
            du = 0.8 * math.sin(2 * math.pi * 2.0 * (t - 0.85)) + 0.1
        return np.array([null + du + common, null - du + common])
    return command


def near_stop_command(null: float) -> Command:
    """Steps of ±0.6 V, then a biased 5 Hz sine, in the push-pull form null ± du."""
    def command(t: float) -> np.ndarray:
        if t < 0.02 or 0.12 <= t < 0.3:
            du = 0.0
        elif t < 0.12:
            du = 0.6 if t < 0.06 else -0.6
        else:
            du = 0.5 * math.sin(2 * math.pi * 5.0 * (t - 0.3)) - 0.15
        return np.array([null + du, null - du])
    return command


def blocked_command(null: float, low: float, high: float) -> Command:
    """Valve 1 fully open to supply; valve 2 cycles every 50 ms: open to supply, half, open to exhaust, half."""
    levels = (high, null + 0.5, low, null - 0.5)

    def command(t: float) -> np.ndarray:
        return np.array([high, levels[int(t / 0.05) % 4]])
    return command


def open_loop_runs(params: HustParams) -> tuple[OpenLoopRun, ...]:
    """The three verification runs for ``params``; mixed and near_stop start with the piston force-balanced."""
    valves, cyl, gas = params.valves, params.cylinder, params.pneumatics
    null = valves.null_voltage
    return (
        OpenLoopRun("mixed", mixed_command(null), 0.5 * cyl.stroke, 2.5e5, 2.5e5 * cyl.area_cap / cyl.area_rod,
                    2.0),
        OpenLoopRun("near_stop", near_stop_command(null), 0.004, 2e5 * cyl.area_rod / cyl.area_cap, 2e5, 1.0),
        OpenLoopRun("blocked", blocked_command(null, valves.voltage_min, valves.voltage_max), cyl.stroke,
                    gas.supply_pressure, gas.atmospheric_pressure, 0.4),
    )


def simulate(model: HustModel, command: Command, duration: float) -> tuple[np.ndarray, list[np.ndarray]]:
    """Step ``model`` at its period for ``duration`` [s]; its states (the start first) and the held commands."""
    h = model.params.period
    states, commands = [model.state], []
    for i in range(round(duration / h)):
        u = command(i * h)
        model.step(u, h)
        states.append(model.state)
        commands.append(u)
    return np.array(states), commands


def reference(model: HustModel, start: np.ndarray, calls: Sequence[tuple[np.ndarray, float]]) -> np.ndarray:
    """The tight solution over the held commands ``calls`` [(u [V], h [s])] from ``start`` [x, v, p1, p2, w].

    Integrates ``model.derivatives`` (the valves as commanded: no lag or dead time) interval by interval.
    """
    atol = np.array(REFERENCE_ATOL)
    out, s, t = [np.asarray(start, dtype=float)], np.asarray(start, dtype=float), 0.0
    for u, h in calls:
        sol = solve_ivp(lambda _t, y, u=u: model.derivatives(y, u), (t, t + h), s,
                        method=REFERENCE_METHOD, rtol=REFERENCE_RTOL, atol=atol)
        s, t = sol.y[:, -1], t + h
        out.append(s)
    return np.array(out)
