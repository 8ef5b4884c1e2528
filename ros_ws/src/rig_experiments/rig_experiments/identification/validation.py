"""Validation of the identification on the emulator (docs/identification.md): bags of drawn plants with
sensor noise on, identified back, their true values compared with the intervals, and another trajectory of
the same plant predicted by the identified and the nominal model.

The true values come from the bag's run metadata (``scenario.values``), read here and never by the
estimator (:mod:`.identify` reads only the rig's sensor and command topics).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from msgs_bridge.bags.reader import open_bag
from msgs_bridge.errors import ParameterError
from msgs_bridge.params import parse_yaml
from rig_experiments.compare import bag_path_of
from rig_experiments.experiment import ExperimentSpec, run_experiment
from rig_experiments.identification.identify import PREDICTORS, Identification, identify
from rig_experiments.identification.report import UNITS, write_report

VALIDATION_SCENARIOS = ("mismatch", "rig")  # plant_nodes/config/scenarios.yaml: the draws a validation can run on
NOISE_SEED_OFFSET = 1000  # the other run's sensor-noise seed is the draw's seed plus this (a different noise)
SpecOf = Callable[[Sequence[str], Path], ExperimentSpec]  # run_experiment.py options -> spec


@dataclass(frozen=True)
class SeedResult:
    seed: int
    identification: Identification
    truth: dict[str, float]

    def rows(self) -> list[dict[str, Any]]:
        return [{"parameter": e.name, "true": self.truth[e.name], "start": e.start, "estimate": e.value,
                 "half_width": e.half_width, "unit": e.unit, "identifiable": e.identifiable,
                 "profile": None if e.profile is None else [e.profile.low, e.profile.high],
                 "inside": e.holds(self.truth[e.name])} for e in self.identification.result.estimates]

    def prediction_rms(self) -> dict[str, dict[str, dict[str, float]]]:
        """{bag kind: {model: {signal: RMS}}}, bag kinds 'fit' and 'other'."""
        out: dict[str, dict[str, dict[str, float]]] = {}
        fitted_bag = str(self.identification.recording.path)
        for p in self.identification.predictions:
            kind = "fit" if p.bag == fitted_bag else "other"
            out.setdefault(kind, {})[p.label] = {k: v["rms"] for k, v in p.statistics().items()}
        return out


def truth_of(bag: Path, rig: str | None = None) -> dict[str, float]:
    """The drawn plant of a run: its run metadata's scenario values, each replaced by the run's own plant
    override of it where it has one (the plant node applies the draw, then the overrides: the autarep
    validation's payload, drawn but run at 0 kg); with ``rig``, also the calibration errors its sensors
    were drawn (the rig predictor's ``true_calibration`` of the run's plant parameters)."""
    metadata = open_bag(bag_path_of(bag)).run_metadata or {}
    drawn = dict(metadata.get("scenario", {}).get("values", {}))
    text = metadata.get("plant_overrides") or ""
    own = parse_yaml(text, "the run's plant overrides") if text else {}
    truth = {name: float(own.get(name, value)) for name, value in drawn.items()}
    if rig is not None and "plant_parameters" in metadata:
        truth.update(PREDICTORS[rig].true_calibration(metadata["plant_parameters"]))
    return truth


def record(spec: ExperimentSpec) -> Path:
    result = run_experiment(spec)
    if result.exit_code != 0:
        raise RuntimeError(f"the validation run {spec.out} failed: {result.message}")
    return spec.out


def known_overrides(text: str) -> dict[str, Any]:
    """The config's ``validation_plant_overrides``: a YAML mapping of dotted plant parameters."""
    value = parse_yaml(text, "validation_plant_overrides")
    if not isinstance(value, dict):
        raise ParameterError(f"validation_plant_overrides must be a YAML mapping, got {text!r}")
    return value


def flow(mapping: dict[str, Any]) -> str:
    """``mapping`` as a one-line YAML mapping (a --plant-overrides value)."""
    return yaml.safe_dump(mapping, default_flow_style=True, width=10**6).strip()


def validate_seed(rig: str, seed: int, out: Path, runs: Path, spec_of: SpecOf, fit_args: Sequence[str],
                  other_args: Sequence[str], known: dict[str, Any] | None = None, *, scenario: str = "mismatch",
                  config: str | Path | None = None, command_delay_samples: int | None = None,
                  profile: Sequence[str] = ()) -> SeedResult:
    """Record (into ``runs``) the identification run and another trajectory on the ``scenario`` draw ``seed``
    (noise on, the other run with another noise seed; ``known`` plant parameters pinned after the draw),
    identify from the first (told ``known``, with the identification ``config`` and ``command_delay_samples``),
    predict the second, and write the report with the truth into ``out``. ``profile``: the fitted names
    given profile-likelihood intervals (:func:`.identify.identify`), which the truth is then checked against."""
    if scenario not in VALIDATION_SCENARIOS:
        raise ParameterError(f"validation scenario {scenario!r} is not one of {list(VALIDATION_SCENARIOS)}")
    known = dict(known or {})
    predictor = PREDICTORS[rig]
    base = ["--scenario", scenario, "--scenario-seed", str(seed)]
    fit_sensors, other_sensors = sensor_seeds(rig, seed, scenario)
    fit_bag = record(spec_of([*fit_args, *base, "--plant-overrides",
                              flow({**known, **predictor.NOISE, **fit_sensors})], runs / "fit_run"))
    other_bag = record(spec_of([*other_args, *base, "--plant-overrides",
                                flow({**known, **predictor.NOISE, **other_sensors})], runs / "other_run"))
    ident = identify(fit_bag, rig, overrides=known, config=config, validation=[other_bag],
                     command_delay_samples=command_delay_samples, profile=profile)
    truth = truth_of(fit_bag, rig)
    write_report(ident, out, truth)
    return SeedResult(seed, ident, truth)


def sensor_seeds(rig: str, seed: int, scenario: str) -> tuple[dict[str, int], dict[str, int]]:
    """The plant overrides of the sensors' seed in the fit run and the other run of draw ``seed``.

    ``mismatch``: the fit run keeps the YAML's seed, the other run has another (another noise). ``rig``: the
    rig scenario draws a rig, its sensors' calibration errors included, and the emulator seeds a sensor set's
    calibration and noise together; a rig's sensors keep their calibration from run to run, so both runs of
    a draw have its sensors, seeded by the draw's seed (their noise sequence repeats; the trajectories differ).
    """
    name = PREDICTORS[rig].NOISE_SEED
    if scenario == "rig":
        return {name: seed}, {name: seed}
    return {}, {name: seed + NOISE_SEED_OFFSET}


def summary_markdown(results: Sequence[SeedResult]) -> str:
    lines = ["| seed | parameter | true | estimate | 95 % half-width | inside | identifiable |",
             "|---|---|---|---|---|---|---|"]
    for r in results:
        for row in r.rows():
            profile = "" if row["profile"] is None else " (profile [{:.4g}, {:.4g}])".format(*row["profile"])
            lines.append(f"| {r.seed} | `{row['parameter']}` | {row['true']:.4g} | {row['estimate']:.4g} | "
                         f"{row['half_width']:.3g} {row['unit']}{profile} | {'yes' if row['inside'] else '**no**'} | "
                         f"{'yes' if row['identifiable'] else 'no'} |")
    channels = results[0].identification.predictions[0].channels if results else ()
    lines += ["", "| seed | bag | model | " + " | ".join(f"{c} RMS [{UNITS[c][0]}]" for c in channels) + " |",
              "|---|---|---|" + "---|" * len(channels)]
    for r in results:
        for kind, models in r.prediction_rms().items():
            for model, rms in models.items():
                lines.append(f"| {r.seed} | {kind} | {model} | "
                             + " | ".join(f"{rms[c] * UNITS[c][1]:.3f}" for c in channels) + " |")
    return "\n".join(lines) + "\n"
