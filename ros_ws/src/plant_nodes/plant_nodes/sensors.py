"""Sensor models: measuring range, output voltage, ADC quantisation, calibration error, seeded noise.

Each analog channel maps the true quantity through this chain::

    y_s = y + offset + gain (y - range_low) + noise      fixed calibration error, white noise
    y_s = clip(y_s, range_low, range_high)               the sensor output saturates at its range
    volts = output_low + (y_s - range_low) * (output_high - output_low) / (range_high - range_low)
    code = clip(round((volts - adc_low) / lsb), 0, 2**bits - 1),  lsb = (adc_high - adc_low) / 2**bits
    reading = the nominal inverse of the voltage map applied to adc_low + code * lsb

so a reading is always on the ADC's code grid, and the quantisation step in the quantity's unit is
``lsb * (range_high - range_low) / (output_high - output_low)`` (0.146 mm for the LWH0300 and
1.22 kPa for the PSE540 on the USB-4711's +/-10 V range). A reading can lie outside the range by
less than one step where the end of the range falls between two codes.

The calibration error is drawn once per sensor from its accuracy class ``a`` (fraction of full
scale FS): offset uniform in +/- a FS / 2 and gain error uniform in +/- a / 2, so that the error
stays within +/- a FS over the whole range. White noise is Gaussian with ``noise_std``. Both are
off by default (the paper's simulation has ideal sensors) and both come from one
``numpy.random.Generator`` (passed in, or seeded from the parameters): the same seed gives the
same readings, bit for bit.

Pressure sensors of the hust rig measure gauge pressure (see :class:`HustSensors`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit

from msgs_bridge.errors import ParameterError
from msgs_bridge.params import param

if TYPE_CHECKING:
    from plant_nodes.models.hust import HustParams

_MAX_BITS = 24
_HUST_STATE_CHANNELS = np.array([0, 2, 3])  # x, p1, p2 of the hust state [x, v, p1, p2, w]
# rows of AnalogSensors' table of per-channel constants
_OFFSET, _GAIN, _LOW, _HIGH, _OUT_LOW, _VOLTS_PER_UNIT, _ADC_LOW, _LSB, _TOP, _GAUGE = range(10)


@dataclass(frozen=True)
class ChannelParams:
    """One analog sensor and the ADC channel that reads it (quantity in its own SI unit)."""

    range_low: float = param(unit="quantity", doc="lower end of the measuring range")
    range_high: float = param(unit="quantity", doc="upper end of the measuring range")
    output_low: float = param(unit="V", doc="sensor output at range_low")
    output_high: float = param(unit="V", doc="sensor output at range_high")
    adc_low: float = param(unit="V", doc="lower end of the ADC input range")
    adc_high: float = param(unit="V", doc="upper end of the ADC input range")
    adc_bits: int = param(unit="bit", doc="ADC resolution", low=1, high=_MAX_BITS)
    accuracy: float = param(unit="1 (fraction of FS)", doc="accuracy class, bound of the calibration error",
                            low=0.0, high=1.0)
    noise_std: float = param(unit="quantity", doc="standard deviation of the white noise when on", low=0.0)

    def validate(self, name: str) -> None:
        """Raise ParameterError, naming ``name.field``, unless every low end is below its high end."""
        for low, high in (("range_low", "range_high"), ("output_low", "output_high"),
                          ("adc_low", "adc_high")):
            if not getattr(self, low) < getattr(self, high):
                raise ParameterError(f"{name}.{low} = {getattr(self, low)!r} must be below "
                                     f"{name}.{high} = {getattr(self, high)!r}")

    @property
    def step(self) -> float:
        """Quantisation step in the quantity's unit (one ADC code)."""
        lsb = (self.adc_high - self.adc_low) / 2**self.adc_bits
        return lsb * (self.range_high - self.range_low) / (self.output_high - self.output_low)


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


class AnalogSensors:
    """A bank of analog channels sampled together; vectorised over channels.

    ``gauge`` (one value per channel, default 0) is the reference a channel measures against: the
    chain sees ``value - gauge`` and the reading is returned plus ``gauge`` (a gauge pressure sensor
    read back as an absolute pressure).
    """

    def __init__(self, channels: Sequence[ChannelParams], *, calibration_error: bool, noise: bool,
                 rng: np.random.Generator, gauge: Sequence[float] | None = None) -> None:
        """Build the bank; calibration errors are drawn here from ``rng``, noise later at each sample."""
        for i, channel in enumerate(channels):
            channel.validate(f"channel {i}")
        def col(name: str) -> np.ndarray:
            return np.array([getattr(c, name) for c in channels], dtype=float)

        n = len(channels)
        low, high = col("range_low"), col("range_high")
        out_low = col("output_low")
        adc_low = col("adc_low")
        self._noise_std = col("noise_std") if noise else None
        self._no_noise = np.zeros(n)
        self._rng = rng
        full_scale = high - low
        if calibration_error:
            accuracy = col("accuracy")
            self.offset = accuracy * full_scale * (rng.random(n) - 0.5)
            self.gain_error = accuracy * (rng.random(n) - 0.5)
        else:
            self.offset = np.zeros(n)
            self.gain_error = np.zeros(n)
        reference = np.zeros(n) if gauge is None else np.array(gauge, dtype=float).reshape(n)
        # one table, a row per constant, so the compiled chain takes four arguments, not twelve
        self._table = np.ascontiguousarray(np.stack([
            self.offset, self.gain_error, low, high, out_low, (col("output_high") - out_low) / full_scale,
            adc_low, (col("adc_high") - adc_low) / 2.0 ** col("adc_bits"), 2.0 ** col("adc_bits") - 1.0,
            reference]))
        self.offset, self.gain_error = self._table[_OFFSET], self._table[_GAIN]  # views: the chain reads these

    def measure(self, values: np.ndarray) -> np.ndarray:
        """Readings for the true ``values`` (one per channel, in the quantities' units)."""
        noise = self._no_noise
        if self._noise_std is not None:
            noise = self._noise_std * self._rng.standard_normal(len(noise))
        out = np.empty(len(noise))
        _measure(np.asarray(values, dtype=float), noise, self._table, out)
        return out


@njit(cache=True)
def _measure(values: np.ndarray, noise: np.ndarray, table: np.ndarray, out: np.ndarray) -> None:
    """The chain of the module docstring, channel by channel, into ``out`` (``table``: AnalogSensors')."""
    for i in range(values.shape[0]):
        low, vpu, adc_low, lsb = table[_LOW, i], table[_VOLTS_PER_UNIT, i], table[_ADC_LOW, i], table[_LSB, i]
        value = values[i] - table[_GAUGE, i]
        sensed = value + table[_OFFSET, i] + table[_GAIN, i] * (value - low) + noise[i]
        sensed = min(max(sensed, low), table[_HIGH, i])
        volts = table[_OUT_LOW, i] + (sensed - low) * vpu
        code = min(max(np.rint((volts - adc_low) / lsb), 0.0), table[_TOP, i])
        out[i] = low + (adc_low + code * lsb - table[_OUT_LOW, i]) / vpu + table[_GAUGE, i]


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

    @classmethod
    def from_params(cls, params: HustParams, *, rng: np.random.Generator | None = None) -> HustSensors:
        """Sensors of a hust plant parameter set (its ``sensors`` group and its ``patm``)."""
        return cls(params.sensors, params.pneumatics.atmospheric_pressure, rng=rng)

    def sample(self, truth: np.ndarray | Mapping[str, Any], t: float | None = None) -> dict[str, float]:
        """Readings {position [m], p1, p2 [Pa abs]} of a state [x, v, p1, p2, w] or a truth() dict.

        ``t`` (the sample time) is accepted for the common sensor protocol; no hust sensor uses it.
        """
        if isinstance(truth, Mapping):
            values = np.array([truth["position"], truth["p1"], truth["p2"]], dtype=float)
        else:
            values = np.asarray(truth, dtype=float)[_HUST_STATE_CHANNELS]
        return dict(zip(self.NAMES, self._bank.measure(values).tolist(), strict=True))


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
