"""Sensors of the zju rig (Meng 2014): MTS position and velocity, three FESTO SDET pressures, at the DS1103.

Analog channels as :mod:`plant_nodes.sensors.analog` models them; :func:`make_sensors` is the rig's
sensor factory.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from msgs_bridge.errors import ParameterError
from msgs_bridge.params import param
from plant_nodes.sensors.analog import AnalogSensors, ChannelParams

if TYPE_CHECKING:
    from plant_nodes.models.zju import ZjuParams


@dataclass(frozen=True)
class ZjuSensorParams:
    """Sensors of the zju rig through the DS1103's 16-bit ADC: MTS position and velocity, three FESTO SDET."""

    calibration_error: bool = param(doc="draw a fixed calibration error per sensor from its accuracy class")
    noise: bool = param(doc="add white noise to every reading")
    seed: int = param(doc="seed of the generator for calibration errors and noise", low=0)
    position_fault_step: float = param(unit="m", doc="step added to the position signal in the fault window; 0 = off")
    position_fault_start: float = param(unit="s", doc="sample time at which the position step is added")
    position_fault_end: float = param(unit="s", doc="sample time at which the position step is removed")
    position: ChannelParams  # MTS magnetostrictive position output, m (origin at mid-stroke)
    velocity: ChannelParams  # MTS velocity output, m/s
    pressure: ChannelParams  # FESTO SDET on chambers A, B and the supply tank, Pa gauge

    def __post_init__(self) -> None:
        self.position.validate("position")
        self.velocity.validate("velocity")
        self.pressure.validate("pressure")
        if not self.position_fault_start <= self.position_fault_end:
            raise ParameterError(f"position_fault_start = {self.position_fault_start!r} must not exceed "
                                 f"position_fault_end = {self.position_fault_end!r}")


class ZjuSensors:
    """Position, velocity and the pressures of chambers A, B and the supply of the zju rig, at the DS1103.

    The SDET sensors are read as gauge pressures like the hust rig's (``p - patm`` measured, the
    reading returned as ``reading + patm``, absolute Pa). The supply reading uses the truth's
    ``ps`` when given, else the ``supply_pressure`` passed here. The scripted sensor fault of the
    paper's disturbance test (Fig. 20: a step on the position output from 7.7 s to 12.7 s) adds
    ``position_fault_step`` to the sensed position for sample times ``t`` in [start, end).
    """

    NAMES = ("position", "velocity", "pa", "pb", "ps")

    def __init__(self, params: ZjuSensorParams, atmospheric_pressure: float, supply_pressure: float, *,
                 rng: np.random.Generator | None = None) -> None:
        """Sensors from ``params``; ``rng`` defaults to ``numpy.random.default_rng(params.seed)``."""
        self.params = params
        self._patm, self._ps = float(atmospheric_pressure), float(supply_pressure)
        self._rng = np.random.default_rng(params.seed) if rng is None else rng
        self._bank = AnalogSensors((params.position, params.velocity, params.pressure, params.pressure,
                                    params.pressure), calibration_error=params.calibration_error,
                                   noise=params.noise, rng=self._rng,
                                   gauge=(0.0, 0.0, self._patm, self._patm, self._patm))

    @property
    def calibration(self) -> tuple[np.ndarray, np.ndarray]:
        """The calibration errors drawn per channel (``NAMES`` order): offsets (m, m/s, Pa) and gain errors (1)."""
        return self._bank.offset.copy(), self._bank.gain_error.copy()

    def sample(self, truth: np.ndarray | Mapping[str, Any], t: float | None = None) -> dict[str, float]:
        """Readings {position [m], velocity [m/s], pa, pb, ps [Pa abs]} of truth() or a state [x, v, pa, pb, z].

        ``t`` [s] is the sample time, needed only for the scripted position fault (None: no fault).
        """
        if isinstance(truth, Mapping):
            values = np.array([truth["position"], truth["velocity"], truth["pa"], truth["pb"],
                               truth.get("ps", self._ps)], dtype=float)
        else:
            state = np.asarray(truth, dtype=float)
            values = np.array([state[0], state[1], state[2], state[3], self._ps])
        p = self.params
        if t is not None and p.position_fault_step != 0.0 and p.position_fault_start <= t < p.position_fault_end:
            values[0] += p.position_fault_step
        return dict(zip(self.NAMES, self._bank.measure(values).tolist(), strict=True))


def make_sensors(params: ZjuParams, model: Any = None, *, rng: np.random.Generator | None = None) -> ZjuSensors:
    """The rig's sensors for a parameter set: its ``sensors`` group, its patm and ps; ``model`` is unused."""
    gas = params.pneumatics
    return ZjuSensors(params.sensors, gas.atmospheric_pressure, gas.supply_pressure, rng=rng)
