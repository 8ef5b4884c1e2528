"""Sensors of the hust rig (Tran 2021): the piston position and the two chamber pressures, at the USB-4711.

Analog channels as :mod:`plant_nodes.sensors.analog` models them; :func:`make_sensors` is the rig's
sensor factory (the style every rig's sensor module follows).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from msgs_bridge.params import param
from plant_nodes.sensors.analog import AnalogSensors, ChannelParams

if TYPE_CHECKING:
    from plant_nodes.models.hust import HustParams

_HUST_STATE_CHANNELS = np.array([0, 2, 3])  # x, p1, p2 of the hust state [x, v, p1, p2, w]


@dataclass(frozen=True)
class HustSensorParams:
    """Sensors of the hust rig: one position channel and two identical pressure channels (gauge)."""

    calibration_error: bool = param(doc="draw a fixed calibration error per sensor from its accuracy class")
    noise: bool = param(doc="add white noise to every reading")
    seed: int = param(doc="seed of the generator for calibration errors and noise", low=0)
    position: ChannelParams  # piston position sensor (NOVOTECHNIK LWH0300), m
    pressure: ChannelParams  # chamber pressure sensors p1 and p2 (SMC PSE540), Pa gauge

    def __post_init__(self) -> None:
        self.position.validate("position")
        self.pressure.validate("pressure")


class HustSensors:
    """Position and the two chamber pressures of the hust rig, as the USB-4711 reads them.

    The SMC PSE540 measures gauge pressure (SMC rates the PSE53x/54x analog sensors as gauge: 1 V
    at 0 MPa, 5 V at 1 MPa); the plant's pressures are absolute, so a pressure is measured as
    ``p - patm`` and the reading is returned as ``reading + patm`` (absolute Pa), with the plant's
    own ``patm``. A chamber below the atmosphere therefore reads patm (the range starts at 0 gauge).
    """

    NAMES = ("position", "p1", "p2")

    def __init__(self, params: HustSensorParams, atmospheric_pressure: float, *,
                 rng: np.random.Generator | None = None) -> None:
        """Sensors from ``params``; ``rng`` defaults to ``numpy.random.default_rng(params.seed)``."""
        self.params = params
        self._patm = float(atmospheric_pressure)
        self._rng = np.random.default_rng(params.seed) if rng is None else rng
        self._bank = AnalogSensors((params.position, params.pressure, params.pressure),
                                   calibration_error=params.calibration_error, noise=params.noise,
                                   rng=self._rng, gauge=(0.0, self._patm, self._patm))

    @property
    def calibration(self) -> tuple[np.ndarray, np.ndarray]:
        """The calibration errors drawn per channel (``NAMES`` order): offsets (m, Pa) and gain errors (1)."""
        return self._bank.offset.copy(), self._bank.gain_error.copy()

    def sample(self, truth: np.ndarray | Mapping[str, Any], t: float | None = None) -> dict[str, float]:
        """Readings {position [m], p1, p2 [Pa abs]} of a state [x, v, p1, p2, w] or a truth() dict.

        ``t`` (the sample time) is accepted for the common sensor protocol; no hust sensor uses it.
        """
        if isinstance(truth, Mapping):
            values = np.array([truth["position"], truth["p1"], truth["p2"]], dtype=float)
        else:
            values = np.asarray(truth, dtype=float)[_HUST_STATE_CHANNELS]
        return dict(zip(self.NAMES, self._bank.measure(values).tolist(), strict=True))


def make_sensors(params: HustParams, model: Any = None, *, rng: np.random.Generator | None = None) -> HustSensors:
    """The sensors of a hust plant parameter set (its ``sensors`` group and its ``patm``); ``model`` is unused."""
    return HustSensors(params.sensors, params.pneumatics.atmospheric_pressure, rng=rng)
