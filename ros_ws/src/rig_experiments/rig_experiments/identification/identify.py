"""Identify a rig's uncertain parameters from a bag, and predict other bags with the result.

:func:`identify` reads the bag (:mod:`.data`), checks its rates and excitation, fits the rig's model
in prediction-error form (the rig's predictor of :data:`PREDICTORS`, on :mod:`.shooting`; :mod:`.fit`)
from the rig's YAML with the caller's overrides, and compares the fitted model's predictions with the
starting model's on the same bag and on any ``validation`` bags (other trajectories of the same
plant). Rigs without a predictor are refused (:class:`UnsupportedRigError`), never given a made-up
result.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from msgs_bridge.errors import ParameterError
from msgs_bridge.interfaces import rig_interface
from msgs_bridge.params import describe, flatten
from rig_experiments.identification import fit as fitting
from rig_experiments.identification.autarep import AutarepPredictor
from rig_experiments.identification.config import IdentificationParams, load_identification_params
from rig_experiments.identification.data import Recording, read_recording
from rig_experiments.identification.hust import HustPredictor
from rig_experiments.identification.sandia import SandiaPredictor
from rig_experiments.identification.shooting import CALIBRATION_PREFIX, ShootingPredictor
from rig_experiments.identification.zju import ZjuPredictor

PREDICTORS: dict[str, type[ShootingPredictor]] = {"hust": HustPredictor, "zju": ZjuPredictor,
                                                   "autarep": AutarepPredictor, "sandia": SandiaPredictor}
SUPPORTED_RIGS = tuple(PREDICTORS)
CORRELATION_LAGS = (1, 5)  # residual autocorrelation reported at these lags and at one window (samples)


class UnsupportedRigError(ValueError):
    """A rig the tool has no predictor for yet."""


@dataclass(frozen=True)
class Prediction:
    """A model's window predictions of one bag: per signal RMS error, residual mean, std and autocorrelation."""

    label: str
    bag: str
    t: np.ndarray = field(repr=False)
    measured: np.ndarray = field(repr=False)
    predicted: np.ndarray = field(repr=False)
    mask: np.ndarray = field(repr=False)
    channels: tuple[str, ...]
    window: int

    def residual(self, i: int) -> np.ndarray:
        return (self.predicted[:, i] - self.measured[:, i])[self.mask]

    def statistics(self) -> dict[str, dict[str, float]]:
        out = {}
        for i, name in enumerate(self.channels):
            r = self.residual(i)
            lags = (*CORRELATION_LAGS, self.window)
            rho = fitting.autocorrelation(r, max(lags))
            out[name] = {"rms": float(np.sqrt(np.mean(r ** 2))), "mean": float(r.mean()), "std": float(r.std()),
                         **{f"autocorrelation_lag_{k}": float(rho[k]) for k in lags}}
        return out


@dataclass(frozen=True)
class Identification:
    rig: str
    recording: Recording
    params: IdentificationParams
    overrides: dict[str, Any]
    result: fitting.FitResult
    predictions: tuple[Prediction, ...]  # start and identified model on the bag, then on each validation bag
    notes: tuple[str, ...]
    # a rig's own report sections (its predictor's report_extras): 'json', 'markdown' lines, 'yaml_comments'
    extras: dict[str, Any] = field(default_factory=dict)

    def estimates_yaml(self) -> str:
        """The estimates as dotted plant overrides, for ``run_experiment.py --plant-overrides "$(cat FILE)"``."""
        lines = [f"# {self.rig} parameters identified from {self.recording.path} by scripts/identify.py",
                 f"# ({self.result.confidence:.0%} intervals; a parameter marked 'not identifiable' holds the fit's",
                 "# value, which the bag does not determine).",
                 "# Use: run_experiment.py --plant-overrides \"$(cat FILE)\""]
        for e in self.result.estimates:
            tag = "" if e.identifiable else ", NOT IDENTIFIABLE from this bag"
            if not e.signed:
                profile = "" if e.profile is None else f" (profile [{e.profile.low:.6g}, {e.profile.high:.6g}])"
                lines.append(f"{e.name}: {e.value!r}  # +- {e.half_width:.4g} {e.unit}{profile}{tag}")
        calibration = [e for e in self.result.estimates if e.signed]
        if calibration:
            lines.append("# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads "
                         "ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):")
            lines += [f"#   {e.name}: {e.value:.6g} +- {e.half_width:.3g} {e.unit}"
                      + ("" if e.identifiable else ", NOT IDENTIFIABLE from this bag") for e in calibration]
        lines += [f"# caveat: {c}" for c in PREDICTORS[self.rig].CAVEATS]
        lines += self.extras.get("yaml_comments", [])
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class WorkingError:
    """A calibrated sensor's fitted error at its mean working reading, offset and gain error together, with its
    interval (from the fit's covariance of the pair): the combination the bag pins when the two trade."""

    channel: str
    reading: float
    error: float
    half_width: float
    unit: str


def working_errors(predictor: ShootingPredictor, result: fitting.FitResult) -> list[WorkingError]:
    """Per calibrated channel with both terms fitted: its error at the recording's mean reading of it."""
    names = [e.name for e in result.estimates]
    q = fitting.normal_quantile(result.confidence)
    out = []
    for channel in predictor.params.calibration.channels:
        offset, gain = f"{CALIBRATION_PREFIX}{channel}.offset", f"{CALIBRATION_PREFIX}{channel}.gain"
        if offset not in names or gain not in names or result.covariance is None:
            continue
        reading = float(np.mean(predictor.recording.channel(channel)))
        arm = reading - predictor.calibration_reference(channel)  # what the gain error multiplies
        i, j = names.index(offset), names.index(gain)
        c = result.covariance
        variance = c[i, i] + arm * arm * c[j, j] + 2.0 * arm * c[i, j]
        out.append(WorkingError(channel, reading, float(result.values[offset] + arm * result.values[gain]),
                                q * float(np.sqrt(max(variance, 0.0))), predictor.channel_unit(channel)))
    return out


def with_command_delay(params: IdentificationParams, samples: int | None) -> IdentificationParams:
    """``params`` with ``command_delay_samples`` replaced (None: as they are); a negative or non-integer count is
    a ParameterError."""
    if samples is None:
        return params
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 0:
        raise ParameterError(f"command delay: expected a whole number of samples >= 0, got {samples!r}")
    return replace(params, command_delay_samples=samples)


def problem_of(predictor: ShootingPredictor) -> fitting.Problem:
    """The fit's problem of a recording's window predictions (:meth:`.ShootingPredictor.problem`)."""
    return predictor.problem()


def check_profile(profile: Sequence[str], params: IdentificationParams) -> None:
    """ParameterError for a profile name the fit does not fit (its parameters and calibration terms)."""
    c = params.calibration
    fitted = [*params.estimate.names, *(f"{CALIBRATION_PREFIX}{ch}.{t}" for ch in c.channels for t in c.terms)]
    for name in profile:
        if name not in fitted:
            raise ParameterError(f"--profile: {name!r} is not fitted (fitted: {', '.join(fitted)})")


def check_supported(rig: str) -> None:
    rig_interface(rig)  # an unknown rig is a LookupError naming the known ones
    if rig not in SUPPORTED_RIGS:
        raise UnsupportedRigError(f"identification is not supported for rig '{rig}' yet (supported: "
                                  f"{', '.join(SUPPORTED_RIGS)})")


def identify(bag: str | Path, rig: str, *, overrides: Mapping[str, Any] | None = None,
             bounds: Mapping[str, Any] | None = None, config: str | Path | None = None,
             validation: Sequence[str | Path] = (), command_delay_samples: int | None = None,
             profile: Sequence[str] = ()) -> Identification:
    """Fit ``rig``'s uncertain parameters to ``bag``; predict ``validation`` bags with the start and the fit.

    ``command_delay_samples`` replaces the config's (a rig whose I/O applies a command periods after its
    sample: the hust rig profile's USB single-point I/O, one). The fitted names in ``profile`` also get a
    profile-likelihood interval (:func:`.fit.profile_interval`: some ten constrained refits each), which
    then stands for their interval: where the cost is far from quadratic, the linearised one misleads
    (zju's Stribeck pair, docs/identification.md)."""
    check_supported(rig)
    params = with_command_delay(load_identification_params(rig, config, bounds), command_delay_samples)
    overrides = dict(overrides or {})
    predictor_type = PREDICTORS[rig]
    predictor_type.check_calibration(params)  # a config the rig cannot fit: before any reading
    start_params = predictor_type.starting_params(overrides)  # a bad override: ParameterError, before any reading
    flat = flatten(start_params)
    unknown = [n for n in params.estimate.names if n not in flat]
    if unknown:
        raise ParameterError(f"estimate.names: the {rig} plant has no parameter {unknown[0]!r}")
    check_profile(profile, params)  # before any reading
    interface = rig_interface(rig)
    recording = read_recording(bag, rig, params)
    predictor_type.check_excitation(recording, interface, params)
    validations = []
    for other in validation:
        validations.append(read_recording(other, rig, params))
    notes = [f"bag {r.path} was cut short ({r.damage}): the {r.duration:.3f} s of intact samples were used"
             for r in (recording, *validations) if not r.complete]
    predictor = predictor_type(recording, overrides, params)
    start = {n: float(flat[n]) for n in params.estimate.names}
    units = {name: unit for name, _, unit, _ in describe(type(start_params))}
    result, fitted_starts = fitting.fit(problem_of(predictor), start, units, params, predictor.signals,
                                        predictor.ORDERED, predictor.calibration_terms(), profile)
    predictions = []
    for rec in (recording, *validations):
        p = predictor if rec is recording else predictor_type(rec, overrides, params)
        for label, values in (("start", start), ("identified", result.values)):
            # each model with its own best window starts (the fit's own on the fitted bag)
            same = rec is recording and label == "identified"
            starts = p.nodes_of(fitted_starts if same else fitting.fit_nuisance(p.problem(values), values, params),
                                values)
            predictions.append(Prediction(label, str(rec.path), rec.t, p.measured, p.predict(values, starts),
                                          p.predicted, p.CHANNELS, params.window_samples))
    notes += [f"{e.name}'s profile interval is [{e.profile.low:.4g}, {e.profile.high:.4g}] {e.unit}"
              + (" (open: a bound of the fit reached)" if e.profile.open_low or e.profile.open_high else "")
              + f", the linearised one [{e.low:.4g}, {e.high:.4g}] ({e.profile.refits} refits)"
              for e in result.estimates if e.profile is not None]
    notes += [f"{e.name} is not identifiable from this bag: its {result.confidence:.0%} interval half-width "
              f"{e.half_width:.3g} {e.unit} exceeds its value {e.value:.3g}"
              + (f" and the resolution {e.resolution:.3g} {e.unit}" if e.signed else "") for e in result.estimates
              if not e.identifiable]
    notes += [f"the {c.channel} sensor reads {c.error:+.4g} +- {c.half_width:.3g} {c.unit} off at its mean working "
              f"reading {c.reading:.6g} {c.unit} (offset and gain error together: what the fit can tell of it)"
              for c in working_errors(predictor, result)]
    notes += [f"{e.name} ended at a bound of the fit ({e.value:.4g} {e.unit}): widen it (--bounds) or doubt it"
              for e in result.estimates if e.at_bound]
    notes += predictor_type.CAVEATS
    ident = Identification(rig, recording, params, overrides, result, tuple(predictions), tuple(notes))
    return replace(ident, extras=predictor_type.report_extras(ident))
