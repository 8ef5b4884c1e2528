"""The identification tool's parameters: ``config/identification.yaml``, one node section per rig.

Loaded into the frozen :class:`IdentificationParams`; ``bounds`` given on the command line replace
the YAML's for the parameters they name (factors on the starting value, like the YAML's).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from msgs_bridge.errors import ParameterError
from msgs_bridge.params import load_parameters, param, positive
from msgs_bridge.share import config_file

PACKAGE = "rig_experiments"
CONFIG_NAME = "identification.yaml"
NODE_OF_RIG = "{rig}_identification"
CALIBRATION_TERMS = ("offset", "gain")  # what a sensor's calibration error is made of (plant_nodes.sensors.analog)


@dataclass(frozen=True)
class VelocityFilter:
    """Savitzky-Golay derivative of the measured position: the velocity a window starts from."""

    samples: int = param(unit="samples", doc="filter length (odd)", low=3)
    order: int = param(unit="1", doc="polynomial order", low=1)

    def __post_init__(self) -> None:
        if self.samples % 2 == 0 or self.order >= self.samples:
            raise ParameterError(f"velocity_filter: samples = {self.samples} must be odd and above order = "
                                 f"{self.order}")


@dataclass(frozen=True)
class Scales:
    """Expected residual per kind of signal: the weights of the fit."""

    position: float = positive("m", "expected position residual")
    velocity: float = positive("m/s", "expected velocity residual (rigs with a velocity sensor)")
    pressure: float = positive("Pa", "expected pressure residual")


@dataclass(frozen=True)
class Excitation:
    """What a bag must show before anything is fitted. The units are the pneumatic rigs'; a rig with its own
    check reads them in its own (autarep: rad, rad/s and N m of torque command, its predictor's check)."""

    min_duration: float = positive("s", "intact samples needed")
    min_travel: float = positive("m", "range of the measured position needed")
    min_reversals: int = param(unit="1", doc="changes of the direction of motion needed", low=0)
    reversal_velocity: float = positive("m/s", "a direction counts once the filtered velocity exceeds this")
    min_valve_span: float = positive("V", "span each valve command must cover about its null")


@dataclass(frozen=True)
class LeastSquares:
    """Options of ``scipy.optimize.least_squares`` (method trf, bounded)."""

    max_nfev: int = param(unit="1", doc="residual evaluations at most, per run", low=1)
    continuations: int = param(unit="1", low=0,
                               doc="runs more, each from where the last ended, while a run ends at max_nfev "
                                   "(a fresh trust region; 0: none)")
    ftol: float = positive("1", "relative tolerance on the cost")
    xtol: float = positive("1", "relative tolerance on the parameters")
    gtol: float = positive("1", "tolerance on the gradient")
    diff_step: float = positive("1", "relative finite-difference step")


@dataclass(frozen=True)
class Estimate:
    """The parameters fitted (dotted plant names) and their bounds, factors on the starting value."""

    names: tuple[str, ...] = param(doc="dotted plant parameters to estimate")
    low: tuple[float, ...] = param(unit="1", doc="lower bound, factor on the starting value")
    high: tuple[float, ...] = param(unit="1", doc="upper bound, factor on the starting value")

    def __post_init__(self) -> None:
        if not self.names or not len(self.names) == len(self.low) == len(self.high):
            raise ParameterError(f"estimate: names, low and high need one entry each per parameter, got "
                                 f"{len(self.names)}, {len(self.low)}, {len(self.high)}")
        if len(set(self.names)) != len(self.names):
            raise ParameterError(f"estimate.names lists a parameter twice: {list(self.names)}")
        for name, lo, hi in zip(self.names, self.low, self.high, strict=True):
            check_bound(name, lo, hi)

    def bounds_of(self, name: str) -> tuple[float, float]:
        i = self.names.index(name)
        return self.low[i], self.high[i]


@dataclass(frozen=True)
class Calibration:
    """The sensors whose calibration error is fitted with the parameters: per channel an offset and a gain
    error, as the emulator's analog sensors draw them (plant_nodes.sensors.analog: reading = ref + (1 + gain)
    (value - ref) + offset, ref the bottom of the measuring range)."""

    channels: tuple[str, ...] = param(doc="predicted channels whose calibration is fitted (none: [])")
    terms: tuple[str, ...] = param(doc="what is fitted per channel: offset, gain (its gain error), or both")
    offset_bound: float = positive("1", "bound of a fitted offset, in the channel's scales")
    gain_bound: float = positive("1", "bound of a fitted gain error (0.05 = 5 %)")
    offset_resolution: float = positive("1", "an offset whose interval half-width is below this many scales is "
                                             "identifiable, however small its value")
    gain_resolution: float = positive("1", "a gain error whose half-width is below this is identifiable")

    def __post_init__(self) -> None:
        if len(set(self.channels)) != len(self.channels):
            raise ParameterError(f"calibration.channels lists a channel twice: {list(self.channels)}")
        if not self.terms or len(set(self.terms)) != len(self.terms) or not set(self.terms) <= set(CALIBRATION_TERMS):
            raise ParameterError(f"calibration.terms: expected one or both of {list(CALIBRATION_TERMS)}, once each, "
                                 f"got {list(self.terms)}")


@dataclass(frozen=True)
class IdentificationParams:
    """Node ``<rig>_identification`` of ``config/identification.yaml``."""

    experiment: tuple[str, ...] = param(doc="run_experiment.py options (after --rig) of the identification run")
    validation_experiment: tuple[str, ...] = param(doc="run_experiment.py options of the validation's other run")
    validation_plant_overrides: str = param(doc="YAML mapping of plant parameters the validation's runs pin after "
                                                "the scenario's draw and the fit is told (a rig's known values)")
    window_samples: int = param(unit="samples", doc="samples per prediction window", low=2)
    substeps: int = param(unit="1", doc="RK4 sub-steps per period in the fit", low=1)
    command_delay_samples: int = param(unit="samples", doc="samples from a command's stamp to the period it drives",
                                       low=0)
    window_velocity_bound: float = positive("m/s", "bound of each window's fitted start velocity")
    node_bound: float = positive("1", "bound of a measured node variable's offset from its reading, in scales")
    velocity_filter: VelocityFilter
    scales: Scales
    confidence: float = param(unit="1", doc="level of the reported intervals", low=0.5, high=0.999)
    autocorrelation_lag: int = param(unit="samples", doc="lags of the interval inflation; 0 = none", low=0)
    excitation: Excitation
    rate_tolerance: float = param(unit="1", doc="relative tolerance on the sample rates", low=0.0,
                                  low_exclusive=True, high=0.5)
    least_squares: LeastSquares
    estimate: Estimate
    calibration: Calibration


def check_bound(name: str, low: Any, high: Any) -> None:
    """A bound is two finite factors on the starting value, 0 < low <= 1 <= high (the start inside)."""
    for value in (low, high):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ParameterError(f"bound of '{name}': expected two finite numbers [low, high], got [{low!r}, {high!r}]")
    if not 0.0 < low <= 1.0 <= high:
        raise ParameterError(f"bound of '{name}': expected factors on the starting value with 0 < low <= 1 <= high, "
                             f"got [{low!r}, {high!r}]")


def default_config() -> Path:
    return config_file(PACKAGE, CONFIG_NAME)


def load_identification_params(rig: str, path: str | Path | None = None,
                               bounds: Mapping[str, Any] | None = None) -> IdentificationParams:
    """The rig's section (ParameterError when the file has none: the rig is not supported) with ``bounds``
    (name -> [low, high] factors) replacing the YAML's for the parameters they name."""
    params = load_parameters(IdentificationParams, path or default_config(), NODE_OF_RIG.format(rig=rig))
    return with_bounds(params, bounds or {})


def with_bounds(params: IdentificationParams, bounds: Mapping[str, Any]) -> IdentificationParams:
    """``params`` with the bounds of the named parameters replaced; an unknown name or a bad pair is an error."""
    estimate = params.estimate
    low, high = list(estimate.low), list(estimate.high)
    for name, pair in bounds.items():
        if name not in estimate.names:
            raise ParameterError(f"bound of '{name}': not an estimated parameter (estimated: "
                                 f"{', '.join(estimate.names)})")
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise ParameterError(f"bound of '{name}': expected [low, high], got {pair!r}")
        check_bound(name, *pair)
        i = estimate.names.index(name)
        low[i], high[i] = float(pair[0]), float(pair[1])
    return replace(params, estimate=replace(estimate, low=tuple(low), high=tuple(high)))
