"""The sandia flexible beam in prediction-error form (:mod:`.shooting`): the beam's modal frequencies and damping
from the tip accelerometer, the hub encoder and tachometer, and the recorded motor voltage.

Method, and why. The plant is :class:`plant_nodes.models.sandia.SandiaModel` itself (assumed modes of a
clamped-free beam on a DC-motor hub, docs/sandia.md "Equations"), run in multiple shooting like the other
rigs: the bag is cut into windows of ``window_samples`` (0.5 s); each starts from node variables fitted with
the parameters, the hub angle and velocity pinned by the encoder and tachometer readings at the window start
(errors in variables, as zju's), the modal coordinates q_i and rates q_i', which nothing measures, free
(guessed 0); the model is stepped with the recorded voltage and its hub angle, hub velocity and tangential
tip specific force (what the accelerometer reads, ``SandiaModel.tip``) predict the next samples.

- A prediction-error fit of the model, not a frequency-domain fit: the voltage is known exactly, the sensor
  noise is white (so the closed loop does not bias it), and a lightly damped (0.2 %) beam rings for tens of
  seconds, so the phase of every mode over a window pins its frequency far better than the 0.24 Hz bins a
  6 s record gives a spectrum. A simulation of the whole bag from rest would do as well in principle, but
  its cost has one valley per cycle of phase error of the third mode (15 Hz: a 1.5 % error is a cycle in
  6 s); 0.5 s windows keep the start within one valley (0.23 cycle at a 3 % error). The damping shows as
  the decay of each mode within a window and from window to window (each window's start is free, so only
  the decay inside windows counts: it is weakly determined, and the intervals say so).
- The beam's YAML is parameterised by physics, not per-mode frequencies: f_i = (beta_i L)^2 sqrt(EI / rho A)
  / (2 pi L^2) for the clamped beam, shifted by the tip mass and (with the hub free) by the hub inertia. So
  the fit estimates what the YAML holds and the ``mismatch`` scenario draws: ``beam.youngs_modulus``,
  ``beam.damping_ratio``, ``hub.inertia``, ``motor.torque_constant``, ``tip.mass`` (config
  ``sandia_identification.estimate``); the estimates are a valid ``--plant-overrides`` of the sandia rig as
  they stand. The modal frequencies and damping ratios are reported as derived quantities
  (:func:`modal_properties`: the clamped beam's modes and the free-hub modes of the voltage-driven plant,
  which the motor's back-EMF damps), each with its interval by the delta method from the fit's covariance.
- Cross-check: the voltage-to-tip-acceleration frequency response from the bag (``scipy.signal.csd`` over
  ``welch``, H1), its peaks near each identified free-hub frequency (:func:`spectral_peaks`).

A parameter the excitation does not determine (half-width above its value) is reported not identifiable by
the shared fit (:mod:`.fit`). The tip mass starts at ``tip_mass_start`` when the YAML's is 0 (a log-parameter
cannot start at 0), unless ``--plant-overrides`` gives it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from scipy import signal

from msgs_bridge.interfaces import RigInterface
from msgs_bridge.params import from_mapping, load_parameters, param, positive
from plant_nodes.models.sandia import SandiaModel, SandiaParams, load_sandia_params, matrices_of
from plant_nodes.models.sandia_batch import SandiaBatch
from plant_nodes.sensors.sandia import analog_bank
from rig_experiments.identification import fit as fitting
from rig_experiments.identification.config import IdentificationParams, default_config
from rig_experiments.identification.data import IdentificationInputError, Recording, refuse_if_short
from rig_experiments.identification.shooting import CALIBRATION_PREFIX, ShootingPredictor

SETTINGS_NODE = "sandia_beam_identification"
CHANNELS = ("hub_angle", "hub_velocity", "accel_tangential")
CHANNEL_UNITS = {"hub_angle": "rad", "hub_velocity": "rad/s", "accel_tangential": "m/s^2"}
ANALOG_CHANNEL_OF = {"hub_velocity": "tachometer", "accel_tangential": "accel_tangential"}  # the sensors' names
ANALOG_ORDER = ("tachometer", "accel_tangential", "accel_radial")  # plant_nodes.sensors.sandia.analog_bank's
SCALE_OF = {c: c for c in CHANNELS}  # each channel's field of BeamScales
TIP_SPECIFIC_FORCE = 6  # index of the tangential specific force in SandiaModel.tip's output
LINEARISATION_STEP = 1e-7  # state step of the finite-difference linearisation at rest (the model is smooth there)
DERIVED_STEP = 1e-5  # relative step of the derived quantities' gradients in the fitted values


@dataclass(frozen=True)
class BeamScales:
    hub_angle: float = positive("rad", "expected hub angle residual")
    hub_velocity: float = positive("rad/s", "expected hub velocity residual")
    accel_tangential: float = positive("m/s^2", "expected tangential tip acceleration residual")


@dataclass(frozen=True)
class BeamExcitation:
    min_hub_travel: float = positive("rad", "range of the encoder reading needed")
    min_accel_std: float = positive("m/s^2", "standard deviation of the tangential tip acceleration needed")
    min_voltage_span: float = positive("V", "span of the motor command needed")


@dataclass(frozen=True)
class BeamSpectrum:
    segment: int = param(unit="samples", doc="samples per Welch segment", low=16)
    peak_band: float = param(unit="1", doc="a peak is searched within this relative band of the model's frequency",
                             low=0.0, low_exclusive=True, high=0.9)


@dataclass(frozen=True)
class BeamSettings:
    """Node ``sandia_beam_identification`` of ``config/identification.yaml``."""

    tip_mass_start: float = positive("kg", "the fit's start of the tip mass when the YAML's is 0")
    scales: BeamScales
    modal_bound: float = positive("m", "bound of a window's start modal coordinate")
    modal_rate_bound: float = positive("m/s", "bound of a window's start modal rate")
    excitation: BeamExcitation
    spectrum: BeamSpectrum


def load_beam_settings(path: str | Path | None = None) -> BeamSettings:
    return load_parameters(BeamSettings, path or default_config(), SETTINGS_NODE)


def starting_params(overrides: Mapping[str, Any]) -> SandiaParams:
    """The rig's YAML with the user's overrides, the tip mass at ``tip_mass_start`` if both leave it at 0."""
    return load_sandia_params(overrides=start_overrides(overrides) or None)


def start_overrides(overrides: Mapping[str, Any]) -> dict[str, Any]:
    given = dict(overrides)
    if "tip.mass" not in given and load_sandia_params(overrides=given or None).tip.mass == 0.0:
        given["tip.mass"] = load_beam_settings().tip_mass_start
    return given


class SandiaPredictor(ShootingPredictor):
    """Window-wise predictions of a sandia recording's hub angle, hub velocity and tangential tip acceleration."""

    RIG = "sandia"
    CHANNELS = CHANNELS
    SCALE_OF = SCALE_OF
    CALIBRATABLE = tuple(ANALOG_CHANNEL_OF)  # the tachometer and the accelerometer; the encoder counts

    def __init__(self, recording: Recording, base: Mapping[str, Any], params: IdentificationParams) -> None:
        self.settings = load_beam_settings()
        self.start_base = start_overrides(base)
        plant = load_sandia_params(overrides=self.start_base or None)
        n = plant.beam.modes
        self.NODES = ("hub_angle", "hub_velocity", *(f"q{i + 1}" for i in range(n)),
                      *(f"q{i + 1}_rate" for i in range(n)))
        self.n_modes = n
        # the encoder reads the floor of the hub angle on a grid of one count: its mean is the angle - count / 2
        self.count = 2.0 * math.pi / (plant.sensors.encoder_counts * plant.motor.gear_ratio)
        self._model: SandiaModel | None = None
        super().__init__(recording, base, params)

    @classmethod
    def starting_params(cls, overrides: Mapping[str, Any]) -> SandiaParams:
        return starting_params(overrides)

    def scale_of(self, channel: str) -> float:
        return float(getattr(self.settings.scales, channel))

    def plant_params(self, values: Mapping[str, float]) -> SandiaParams:
        period = self.recording.period
        return load_sandia_params(overrides={**self.start_base, **values, "period": period,
                                             "integrator.max_substep": period / self.params.substeps})

    def new_model(self, plant: SandiaParams) -> SandiaModel:
        self._model = SandiaModel(plant)
        return self._model

    def unmeasured_node(self, name: str, values: Mapping[str, float] | None = None) -> tuple[np.ndarray, float,
                                                                                              float]:
        """A modal coordinate or rate: guessed 0 (the beam straight and still), within the config's bounds."""
        bound = self.settings.modal_rate_bound if name.endswith("_rate") else self.settings.modal_bound
        return np.zeros(len(self.recording.t)), -bound, bound

    def start_state(self, model: SandiaModel, measured: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        n = self.n_modes
        theta, rate = float(nodes[0]) + 0.5 * self.count, float(nodes[1])
        return np.concatenate([[theta], nodes[2:2 + n], [rate], nodes[2 + n:2 + 2 * n]])

    def outputs(self, state: np.ndarray) -> tuple[float, ...]:
        assert self._model is not None
        n = self.n_modes
        tip = self._model.tip(state)
        return float(state[0]) - 0.5 * self.count, float(state[n + 1]), float(tip[TIP_SPECIFIC_FORCE])

    def new_batch(self, plant: SandiaParams, size: int) -> SandiaBatch:
        return SandiaBatch([plant] * size)

    def batch_outputs(self, batch: SandiaBatch) -> np.ndarray:
        """The hub angle as the encoder's mean reads it, the hub velocity and the tangential specific force."""
        truth = batch.truth_array()
        out = truth[:, [batch.truth_names.index(name) for name in CHANNELS]]
        out[:, 0] -= 0.5 * self.count
        return out

    def initial_velocity(self) -> np.ndarray:
        return self.recording.channel("hub_velocity").copy()

    def channel_unit(self, channel: str) -> str:
        return CHANNEL_UNITS[channel]

    def calibration_reference(self, channel: str) -> float:
        """The bottom of the analog channel's range, where the emulator's gain error reads true (the tachometer's
        -20 rad/s, the accelerometer's -10 g: plant_nodes.sensors.analog); the encoder has no calibration."""
        return float(getattr(self._start_sensors, ANALOG_CHANNEL_OF[channel]).range_low)

    @cached_property
    def _start_sensors(self) -> Any:
        """The start plant's sensor group (read once: the references are asked at every prediction)."""
        return load_sandia_params(overrides=self.start_base or None).sensors

    @classmethod
    def true_calibration(cls, plant_parameters: Mapping[str, Any]) -> dict[str, float]:
        """The calibration the emulator drew for a run's tachometer and tangential accelerometer (0 when off)."""
        plant = from_mapping(SandiaParams, plant_parameters)
        bank = analog_bank(plant.sensors, np.random.default_rng(plant.sensors.seed))
        out = {}
        for channel, name in ANALOG_CHANNEL_OF.items():
            i = ANALOG_ORDER.index(name)
            out[f"{CALIBRATION_PREFIX}{channel}.offset"] = float(bank.offset[i])
            out[f"{CALIBRATION_PREFIX}{channel}.gain"] = float(bank.gain_error[i])
        return out

    @classmethod
    def check_excitation(cls, recording: Recording, interface: RigInterface, params: IdentificationParams) -> None:
        """IdentificationInputError when the bag is too short or does not slew the hub and ring the beam."""
        need = load_beam_settings().excitation
        where = f"bag {recording.path}"
        refuse_if_short(where, recording.duration, params.excitation.min_duration)
        theta = recording.channel("hub_angle")
        travel = float(theta.max() - theta.min())
        if travel < need.min_hub_travel:
            raise IdentificationInputError(f"{where}: no excitation, the hub turns over {travel:.4f} rad, at least "
                                           f"{need.min_hub_travel:g} rad are needed")
        accel = float(np.std(recording.channel("accel_tangential")))
        if accel < need.min_accel_std:
            raise IdentificationInputError(f"{where}: no excitation of the beam, the tangential tip acceleration "
                                           f"varies by {accel:.4f} m/s^2 (std), at least {need.min_accel_std:g} "
                                           "m/s^2 are needed")
        u = recording.u[:, 0]
        span = float(u.max() - u.min())
        if span < need.min_voltage_span:
            raise IdentificationInputError(f"{where}: no excitation, the motor command spans {span:.3f} V, at least "
                                           f"{need.min_voltage_span:g} V are needed")

    @classmethod
    def report_extras(cls, ident: Any) -> dict[str, Any]:
        """The modal frequencies and damping ratios of the start and the identified plant, with intervals, and
        the frequency-domain cross-check: for report.md, report.json and estimates.yaml's comments."""
        return modal_report(ident)


# ---- modal quantities ----------------------------------------------------------------------------------
def _pairs(eigenvalues: np.ndarray) -> list[tuple[float, float]]:
    """(frequency [Hz], damping ratio) of the oscillatory eigenvalues (positive imaginary part), by frequency."""
    lam = eigenvalues[eigenvalues.imag > 1e-9]
    lam = lam[np.argsort(np.abs(lam))]
    return [(float(abs(v)) / (2.0 * math.pi), float(-v.real / abs(v))) for v in lam]


def modal_properties(plant: SandiaParams) -> dict[str, list[tuple[float, float]]]:
    """Natural frequencies [Hz] and damping ratios of the linearised plant at rest: ``clamped`` (hub locked: the
    beam's own modes with its tip mass) and ``free_hub`` (the plant as the recorded voltage drives it, the motor
    connected: hub and beam coupled, the back-EMF damping the hub)."""
    mm = matrices_of(plant)
    n = plant.beam.modes
    minv = np.linalg.inv(mm.mass)
    zeta = plant.beam.damping_ratio
    c = np.diag(2.0 * zeta * np.sqrt(np.diag(mm.stiffness) * np.diag(mm.mass)))
    clamped = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ mm.stiffness, -minv @ c]])
    model = SandiaModel(plant)
    size = model.size
    a = np.empty((size, size))
    for j in range(size):
        step = np.zeros(size)
        step[j] = LINEARISATION_STEP
        a[:, j] = (model.derivatives(step, 0.0) - model.derivatives(-step, 0.0)) / (2.0 * LINEARISATION_STEP)
    return {"clamped": _pairs(np.linalg.eigvals(clamped)), "free_hub": _pairs(np.linalg.eigvals(a))}


def _flat_modal(plant: SandiaParams) -> np.ndarray:
    props = modal_properties(plant)
    return np.array([v for kind in ("clamped", "free_hub") for pair in props[kind] for v in pair])


def derived_intervals(base: Mapping[str, Any], values: Mapping[str, float], covariance: np.ndarray | None,
                      q: float) -> tuple[np.ndarray, np.ndarray]:
    """The modal quantities (flat: clamped f, zeta per mode, then free-hub) at ``values`` and their half-widths by
    the delta method (``q`` sigma) from the fitted values' ``covariance`` (NaN without one)."""
    names = list(values)

    def at(v: Mapping[str, float]) -> np.ndarray:
        return _flat_modal(load_sandia_params(overrides={**base, **v}))

    centre = at(values)
    if covariance is None:
        return centre, np.full(centre.shape, math.nan)
    grad = np.empty((centre.size, len(names)))
    for j, name in enumerate(names):
        h = DERIVED_STEP * abs(values[name])
        grad[:, j] = (at({**values, name: values[name] + h}) - at({**values, name: values[name] - h})) / (2.0 * h)
    var = np.einsum("ij,jk,ik->i", grad, covariance, grad)
    return centre, q * np.sqrt(np.maximum(var, 0.0))


def spectral_peaks(recording: Recording, frequencies: list[float], settings: BeamSettings) -> list[dict[str, float]]:
    """Per model frequency, the peak of the bag's voltage -> tangential tip acceleration response (H1 =
    S_uy / S_uu, Welch, Hann) within ``peak_band`` of it, refined by a parabola through the log-magnitude, the
    coherence there and the half-power damping when the peak is wider than two bins (else NaN: unresolved)."""
    u = recording.u[:, 0]
    y = recording.channel("accel_tangential")
    fs = 1.0 / recording.period
    nperseg = min(settings.spectrum.segment, len(u))
    f, suu = signal.welch(u, fs, nperseg=nperseg)
    _, suy = signal.csd(u, y, fs, nperseg=nperseg)
    _, coh = signal.coherence(u, y, fs, nperseg=nperseg)
    mag = np.abs(suy) / np.maximum(suu, 1e-300)
    df = float(f[1] - f[0])
    out = []
    band = settings.spectrum.peak_band
    for f0 in frequencies:
        inside = np.flatnonzero((f >= f0 * (1 - band)) & (f <= f0 * (1 + band)))
        if inside.size < 3:
            out.append({"model_hz": f0, "peak_hz": math.nan, "coherence": math.nan, "zeta": math.nan,
                        "resolution_hz": df})
            continue
        k = int(inside[np.argmax(mag[inside])])
        peak = float(f[k])
        if 0 < k < len(f) - 1:
            a, b, c = np.log(mag[k - 1:k + 2])
            denom = a - 2 * b + c
            peak += 0.5 * df * (a - c) / denom if denom != 0 else 0.0
        half = mag[k] / math.sqrt(2.0)
        lo, hi = k, k
        while lo > 0 and mag[lo] > half:
            lo -= 1
        while hi < len(f) - 1 and mag[hi] > half:
            hi += 1
        width = float(f[hi] - f[lo])
        zeta = width / (2.0 * peak) if hi - lo > 2 else math.nan
        out.append({"model_hz": f0, "peak_hz": peak, "coherence": float(coh[k]), "zeta": zeta, "resolution_hz": df})
    return out


def modal_report(ident: Any) -> dict[str, Any]:
    """The derived modal table (start and identified, with the identified one's intervals) and the cross-check."""
    result = ident.result
    q = fitting.normal_quantile(result.confidence)
    base = start_overrides(ident.overrides)
    plant = [i for i, e in enumerate(result.estimates) if not e.signed]  # the sensors' calibration moves no mode
    start_values = {result.estimates[i].name: result.estimates[i].start for i in plant}
    values = {result.estimates[i].name: result.values[result.estimates[i].name] for i in plant}
    covariance = None if result.covariance is None else result.covariance[np.ix_(plant, plant)]
    start, _ = derived_intervals(base, start_values, None, q)
    value, half = derived_intervals(base, values, covariance, q)
    n = len(value) // 4
    rows = []
    for k, kind in enumerate(("clamped", "free_hub")):
        for i in range(n):
            j = 2 * (k * n + i)
            rows.append({"kind": kind, "mode": i + 1, "start_hz": start[j], "hz": value[j], "hz_half_width": half[j],
                         "start_zeta": start[j + 1], "zeta": value[j + 1], "zeta_half_width": half[j + 1],
                         "zeta_identifiable": bool(math.isfinite(half[j + 1]) and half[j + 1] <= abs(value[j + 1]))})
    free = [r["hz"] for r in rows if r["kind"] == "free_hub"]
    peaks = spectral_peaks(ident.recording, free, load_beam_settings())
    level = f"{result.confidence:.0%}"
    md = ["", "## Modes (derived from the estimates)", "",
          "Clamped: the beam's own modes with the hub locked (its tip mass included); free hub: the modes of the "
          "plant the recorded voltage drives (hub and beam coupled, the motor's back-EMF damping the hub). "
          f"Intervals ({level}) by the delta method from the fit's covariance.", "",
          f"| modes | mode | start f [Hz] | f [Hz] +- {level} | start zeta | zeta +- {level} |",
          "|---|---|---|---|---|---|"]
    for r in rows:
        flag = "" if r["zeta_identifiable"] else " (not identifiable)"
        md.append(f"| {r['kind']} | {r['mode']} | {r['start_hz']:.4f} | {r['hz']:.4f} +- {r['hz_half_width']:.2g} | "
                  f"{r['start_zeta']:.4g} | {r['zeta']:.4g} +- {r['zeta_half_width']:.2g}{flag} |")
    md += ["", "Frequency-domain cross-check (scipy.signal: H1 = S_uy / S_uu of voltage -> tangential tip "
           f"acceleration, Welch segments of {peaks[0]['resolution_hz']:.3g} Hz bins if any): the peak within "
           f"+-{load_beam_settings().spectrum.peak_band:.0%} of each identified free-hub frequency.", "",
           "| mode | identified f [Hz] | spectral peak [Hz] | coherence | half-power zeta |", "|---|---|---|---|---|"]
    for i, p in enumerate(peaks):
        zeta = "unresolved (narrower than 2 bins)" if not math.isfinite(p["zeta"]) else f"{p['zeta']:.3g}"
        md.append(f"| {i + 1} | {p['model_hz']:.4f} | {p['peak_hz']:.4f} | {p['coherence']:.3f} | {zeta} |")
    comments = ["# derived modal frequencies (identified, +- " + level + "): "
                + ", ".join(f"{r['kind']} {r['mode']}: {r['hz']:.4f} +- {r['hz_half_width']:.2g} Hz" for r in rows)]
    return {"json": {"modes": rows, "spectral_peaks": peaks}, "markdown": md, "yaml_comments": comments}


__all__ = ["BeamSettings", "SandiaPredictor", "derived_intervals", "load_beam_settings", "modal_properties",
           "spectral_peaks", "starting_params"]
