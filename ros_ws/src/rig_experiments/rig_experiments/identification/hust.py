"""The hust model in prediction-error form (:mod:`.shooting`): :class:`plant_nodes.models.hust.HustModel`
driven by the recorded valve commands, its state re-initialised from the measured position and pressures
every window.

At the start of each window the model is put at the measured x, p1, p2, a window-start velocity v0
(no sensor measures it: it is fitted with the parameters, one per window, starting from the
Savitzky-Golay derivative of the position) and the bristle deflection at its steady state for v0.

The pressure sensors are gauge sensors (plant_nodes.sensors.hust): a calibration error reads true at the
atmosphere, the reference of their 0-1 MPa gauge range.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from typing import Any

import numpy as np

from msgs_bridge.params import from_mapping
from plant_nodes.models import lugre
from plant_nodes.models.hust import HustModel, HustParams, load_hust_params
from plant_nodes.models.hust_batch import HustBatch
from plant_nodes.sensors.hust import HustSensors
from rig_experiments.identification.shooting import CALIBRATION_PREFIX, ShootingPredictor

CHANNELS = ("position", "p1", "p2")  # the sensors predicted, in the recording's order
SCALE_OF = {"position": "position", "p1": "pressure", "p2": "pressure"}
OUTPUT_ENTRIES = [0, 2, 3]  # CHANNELS in the model's public state [x, v, p1, p2, w]


def starting_params(overrides: Mapping[str, Any]) -> HustParams:
    """The rig's YAML with the user's overrides: where the fit starts and what it keeps fixed."""
    return load_hust_params(overrides=dict(overrides) or None)


class HustPredictor(ShootingPredictor):
    """Window-wise predictions of a hust recording's x, p1, p2."""

    RIG = "hust"
    CHANNELS = CHANNELS
    SCALE_OF = SCALE_OF
    ORDERED = (("static_force", "coulomb_force"),)  # per direction, Fst >= Fcl (Tran 2021 Eq. 8)
    CALIBRATABLE = CHANNELS  # three analog sensors (plant_nodes.sensors.hust)

    @classmethod
    def starting_params(cls, overrides: Mapping[str, Any]) -> HustParams:
        return starting_params(overrides)

    @cached_property
    def _start(self) -> HustParams:
        return starting_params(self.base)

    def calibration_reference(self, channel: str) -> float:
        """The bottom of the channel's range: 0 m, and the atmosphere (0 Pa gauge) for p1 and p2."""
        sensors, patm = self._start.sensors, self._start.pneumatics.atmospheric_pressure
        if channel == "position":
            return float(sensors.position.range_low)
        return float(patm + sensors.pressure.range_low)

    @classmethod
    def true_calibration(cls, plant_parameters: Mapping[str, Any]) -> dict[str, float]:
        """The calibration terms the emulator drew for a run's sensors (its run metadata's ``plant_parameters``):
        what a validation compares the fitted ``calibration.*`` terms with (0 with calibration errors off)."""
        plant = from_mapping(HustParams, plant_parameters)
        offsets, gains = HustSensors(plant.sensors, plant.pneumatics.atmospheric_pressure).calibration
        return {**{f"{CALIBRATION_PREFIX}{c}.offset": float(offsets[i]) for i, c in enumerate(CHANNELS)},
                **{f"{CALIBRATION_PREFIX}{c}.gain": float(gains[i]) for i, c in enumerate(CHANNELS)}}

    def plant_params(self, values: Mapping[str, float]) -> HustParams:
        period = self.recording.period
        return load_hust_params(overrides={**self.base, **values, "period": period,
                                           "integrator.max_substep": period / self.params.substeps})

    def new_model(self, plant: HustParams) -> HustModel:
        return HustModel(plant)

    def new_batch(self, plant: HustParams, size: int) -> HustBatch | None:
        """The windows as one :class:`HustBatch`, unless the valves carry a state across windows (a lag or a
        dead time, which the single model runs on from window to window)."""
        if plant.valves.lag_time_constant > 0.0 or plant.valves.dead_time > 0.0:
            return None
        return HustBatch([plant] * size)

    def start_state(self, model: HustModel, measured: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        v0 = float(nodes[0])
        x0 = min(max(float(measured[0]), 0.0), model.params.cylinder.stroke)
        w0 = lugre.steady_state_deflection(v0, model.params.lugre.as_array())
        return np.array([x0, v0, measured[1], measured[2], w0])

    def outputs(self, state: np.ndarray) -> tuple[float, ...]:
        return tuple(float(state[i]) for i in OUTPUT_ENTRIES)

    def batch_outputs(self, batch: HustBatch) -> np.ndarray:
        return batch.state[:, OUTPUT_ENTRIES]
