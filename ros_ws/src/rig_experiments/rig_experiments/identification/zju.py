"""The zju model in prediction-error form (:mod:`.shooting`): :class:`plant_nodes.models.zju.ZjuModel`
(Meng 2014 Eq. 1-9, LuGre friction Eq. 2) driven by the recorded valve voltage, its state
re-initialised from the measured position, velocity and chamber pressures every window.

The rig measures every state entry but the bristle deflection (the MTS sensor's position and velocity
outputs, the SDET chamber pressures), so each window starts from node variables x0, v0, pa0, pb0
fitted with the parameters and pinned by their readings at the window's start (:mod:`.shooting`):
the readings' noise (500 Pa on a pressure moves the carriage by millimetres per second within a
window) is not taken for a friction or valve error. The bristle deflection z, which nothing
measures, is a node variable too (as z / alpha_s), guessed at its steady state sgn(v) g(v) for the
velocity reading (Eq. 2 with z' = 0): under the C2 law's bang-bang valve the carriage reverses
faster than z settles, and a window started at the steady state errs by up to 10 velocity-noise
levels over its first steps with the true parameters. The supply pressure reading is not predicted:
the model holds ps at the YAML's (or the overrides') value.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from typing import Any

import numpy as np

from msgs_bridge.params import from_mapping
from plant_nodes.models import lugre
from plant_nodes.models.zju import ZjuModel, ZjuParams, load_zju_params
from plant_nodes.models.zju_batch import ZjuBatch
from plant_nodes.sensors.zju import ZjuSensors
from rig_experiments.identification.shooting import CALIBRATION_PREFIX, ShootingPredictor


def starting_params(overrides: Mapping[str, Any]) -> ZjuParams:
    """The rig's YAML with the user's overrides: where the fit starts and what it keeps fixed."""
    return load_zju_params(overrides=dict(overrides) or None)


CHANNELS = ("position", "velocity", "pa", "pb")  # the sensors predicted (not ps: the model holds it)
SCALE_OF = {"position": "position", "velocity": "velocity", "pa": "pressure", "pb": "pressure"}


class ZjuPredictor(ShootingPredictor):
    """Window-wise predictions of a zju recording's position, velocity, pa and pb."""

    RIG = "zju"
    CHANNELS = CHANNELS
    SCALE_OF = SCALE_OF
    NODES = (*CHANNELS, "bristle")  # the measured ones pinned by their readings; "bristle": z / alpha_s
    ORDERED = (("alpha_s", "alpha_c"),)  # the stiction level of g above the Coulomb level (Eq. 2)
    CALIBRATABLE = CHANNELS  # four analog sensors through the DS1103's ADC (plant_nodes.sensors.zju)

    @classmethod
    def starting_params(cls, overrides: Mapping[str, Any]) -> ZjuParams:
        return starting_params(overrides)

    @cached_property
    def _start(self) -> ZjuParams:
        return starting_params(self.base)

    def calibration_reference(self, channel: str) -> float:
        """The bottom of the channel's measuring range: -0.25 m (the MTS's stroke, origin at mid-stroke), its
        velocity output's -1 m/s, and the atmosphere (0 Pa gauge) for pa and pb, as the emulator takes a
        gain error (plant_nodes.sensors.analog)."""
        sensors, patm = self._start.sensors, self._start.pneumatics.atmospheric_pressure
        if channel in ("position", "velocity"):
            return float(getattr(sensors, channel).range_low)
        return float(patm + sensors.pressure.range_low)

    @classmethod
    def true_calibration(cls, plant_parameters: Mapping[str, Any]) -> dict[str, float]:
        """The calibration terms the emulator drew for a run's sensors (its run metadata's ``plant_parameters``);
        0 with calibration errors off. The supply sensor's, which the model does not read, are left out."""
        plant = from_mapping(ZjuParams, plant_parameters)
        gas = plant.pneumatics
        offsets, gains = ZjuSensors(plant.sensors, gas.atmospheric_pressure, gas.supply_pressure).calibration
        index = [ZjuSensors.NAMES.index(c) for c in CHANNELS]
        return {**{f"{CALIBRATION_PREFIX}{c}.offset": float(offsets[i]) for c, i in zip(CHANNELS, index, strict=True)},
                **{f"{CALIBRATION_PREFIX}{c}.gain": float(gains[i]) for c, i in zip(CHANNELS, index, strict=True)}}

    def plant_params(self, values: Mapping[str, float]) -> ZjuParams:
        period = self.recording.period
        return load_zju_params(overrides={**self.base, **values, "period": period,
                                          "integrator.max_substep": period / self.params.substeps})

    def new_model(self, plant: ZjuParams) -> ZjuModel:
        return ZjuModel(plant)

    def unmeasured_node(self, name: str, values: Mapping[str, float] | None = None) -> tuple[np.ndarray, float,
                                                                                              float]:
        """The bristle deflection as z / alpha_s, within [-1, 1] (|z| <= alpha_s holds on every LuGre
        trajectory from rest, Eq. 2); guessed at its steady state sgn(v) g(v) / alpha_s for the
        velocity reading, with the parameter ``values`` (None: the starting ones)."""
        if name != "bristle":
            return super().unmeasured_node(name, values)
        plant = self.starting_params(self.base) if values is None else self.plant_params(self.split(values)[0])
        friction = plant.friction  # of the plant values alone, not the sensors' calibration terms
        lg = friction.as_lugre().as_array()
        ratio = [lugre.steady_state_deflection(float(v), lg) / friction.alpha_s
                 for v in self.recording.channel("velocity")]
        return np.asarray(ratio), -1.0, 1.0

    def new_batch(self, plant: ZjuParams, size: int) -> ZjuBatch | None:
        """The windows as one :class:`ZjuBatch`, unless the spool's dynamics carry its state across windows."""
        return None if plant.valve.spool_dynamics else ZjuBatch([plant] * size)

    def start_state(self, model: ZjuModel, measured: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        x0, v0, pa, pb, ratio = (float(n) for n in nodes)
        half = 0.5 * model.params.cylinder.stroke
        x0 = min(max(x0, -half), half)
        return np.array([x0, v0, pa, pb, ratio * model.params.friction.alpha_s])

    def outputs(self, state: np.ndarray) -> tuple[float, ...]:
        return float(state[0]), float(state[1]), float(state[2]), float(state[3])

    def batch_outputs(self, batch: ZjuBatch) -> np.ndarray:
        return batch.state[:, : len(CHANNELS)]  # the public state [x, v, pa, pb, z] begins with CHANNELS

    def initial_velocity(self) -> np.ndarray:
        """The velocity sensor's reading."""
        return self.recording.channel("velocity").copy()
