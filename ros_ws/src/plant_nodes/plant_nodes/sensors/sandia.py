"""Sensors of the sandia slewing beam: hub encoder, hub tachometer, two-axis tip accelerometer.

- Encoder on the motor shaft: ``encoder_counts`` counts per motor turn (after quadrature decoding),
  so the hub angle is read on a grid of 2 pi / (counts Ng) rad (floor of the true angle, as a
  counter does); no noise.
- Tachometer: hub velocity [rad/s] through an analog channel (range, ADC, calibration error, noise
  of :class:`plant_nodes.sensors.analog.AnalogSensors`).
- Tip accelerometer: the specific force along its own two in-plane axes (tangential: the bending
  direction, radial: along the beam), which rotate with the tip slope; it includes the
  centripetal and Coriolis terms of the rotating frame and, in a vertical slew, gravity
  (:meth:`plant_nodes.models.sandia.SandiaModel.tip`). Each axis is an analog channel.

Calibration errors and noise are off by default (ideal sensors, as in the paper's simulation) and
come from one seeded ``numpy.random.Generator``: same seed, same readings.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from msgs_bridge.params import param
from plant_nodes.sensors.analog import AnalogSensors, ChannelParams


@dataclass(frozen=True)
class SandiaSensorParams:
    """Sensor set of the sandia rig (one ``sensors`` group of ``config/sandia.yaml``)."""

    calibration_error: bool = param(doc="draw a fixed calibration error per analog channel")
    noise: bool = param(doc="add white noise to the analog channels")
    seed: int = param(doc="seed of the generator for calibration errors and noise", low=0)
    encoder_counts: int = param(unit="counts/rev", doc="motor-shaft encoder counts per motor turn (x4)",
                                low=1)
    tachometer: ChannelParams  # hub velocity, rad/s
    accel_tangential: ChannelParams  # tip accelerometer, bending axis, m/s^2
    accel_radial: ChannelParams  # tip accelerometer, axis along the beam, m/s^2

    def __post_init__(self) -> None:
        self.tachometer.validate("tachometer")
        self.accel_tangential.validate("accel_tangential")
        self.accel_radial.validate("accel_radial")


def encoder_step(params: SandiaSensorParams, gear_ratio: float) -> float:
    """The encoder's grid at the hub [rad]: 2 pi / (counts Ng)."""
    return 2.0 * math.pi / (params.encoder_counts * gear_ratio)


def analog_bank(params: SandiaSensorParams, rng: np.random.Generator) -> AnalogSensors:
    """The analog channels [tachometer, accel_tangential, accel_radial], calibration errors drawn from ``rng``
    (which then draws their noise); shared with the batch (:mod:`plant_nodes.models.sandia_batch`)."""
    return AnalogSensors((params.tachometer, params.accel_tangential, params.accel_radial),
                         calibration_error=params.calibration_error, noise=params.noise, rng=rng)


class TipKinematics(Protocol):
    """What the sensors need of the model: the tip signals of a state (``SandiaModel.tip``)."""

    n_modes: int

    def tip(self, state: np.ndarray) -> np.ndarray:
        """[w, w', w'', slope, a_t, a_r, f_t, f_r] at ``state``."""


class SandiaSensors:
    """Encoder, tachometer and tip accelerometer; ``sample(state or truth, t) -> {channel: value}``."""

    NAMES = ("hub_angle", "hub_velocity", "accel_tangential", "accel_radial")

    def __init__(self, params: SandiaSensorParams, gear_ratio: float, model: TipKinematics, *,
                 rng: np.random.Generator | None = None) -> None:
        """Sensors of ``model`` (gear ``gear_ratio``); ``rng`` defaults to ``default_rng(params.seed)``."""
        self.params = params
        self.model = model
        self.angle_step = encoder_step(params, gear_ratio)
        self._rng = np.random.default_rng(params.seed) if rng is None else rng
        self._bank = analog_bank(params, self._rng)
        self._velocity_index = model.n_modes + 1
        self._values = np.empty(3)

    def encoder(self, angle: float) -> float:
        """Encoder reading [rad] of a true hub angle [rad]."""
        return math.floor(angle / self.angle_step) * self.angle_step

    def sample(self, truth: np.ndarray | Mapping[str, Any], t: float | None = None) -> dict[str, float]:
        """Readings {hub_angle [rad], hub_velocity [rad/s], accel_tangential, accel_radial [m/s^2]}.

        ``truth`` is the model's ``state`` (with its held voltage) or its ``truth()`` mapping; ``t``
        is accepted for the common sensor protocol (no sandia sensor depends on it).
        """
        values = self._values
        if isinstance(truth, Mapping):
            angle = float(truth["hub_angle"])
            values[0], values[1], values[2] = (truth["hub_velocity"], truth["accel_tangential"],
                                               truth["accel_radial"])
        else:
            state = np.asarray(truth, dtype=float)
            tip = self.model.tip(state)
            angle = float(state[0])
            values[0], values[1], values[2] = state[self._velocity_index], tip[6], tip[7]
        readings = self._bank.measure(values)
        return {"hub_angle": self.encoder(angle), "hub_velocity": float(readings[0]),
                "accel_tangential": float(readings[1]), "accel_radial": float(readings[2])}


def make_sensors(params: Any, model: TipKinematics, *, rng: np.random.Generator | None = None) -> SandiaSensors:
    """The rig's sensors for a plant parameter set (its ``sensors`` group and gear ratio), bound to ``model``."""
    return SandiaSensors(params.sensors, params.motor.gear_ratio, model, rng=rng)
