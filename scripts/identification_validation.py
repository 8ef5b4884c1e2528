#!/usr/bin/env python3
"""Validate the identification on the emulator: drawn plants identified back, another trajectory predicted.

    python scripts/identification_validation.py --rig hust --seeds 3 5 8 --out docs/figures/identification

Per seed of the rig's ``mismatch`` scenario, with sensor noise on: the identification run and the
validation run of ``config/identification.yaml`` (``experiment``, ``validation_experiment``; the second with
another noise seed) are recorded over topics, the first is identified, the second predicted by the nominal
and the identified model. Writes per seed ``OUT/seed_N/report/`` (the report, with the true values in the
estimates' figure) and ``OUT/summary.md``, ``OUT/summary.json``: true values against the intervals, and
prediction RMS. The bags go to ``--runs`` (default: a temporary directory, removed at the end). Runs over
ROS 2 topics (lock-step); each seed takes about a minute on two cores (docs/identification.md).
"""

from __future__ import annotations

import argparse
import json
import runpy
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from msgs_bridge.errors import ParameterError
from rig_experiments.experiment import ExperimentSpec
from rig_experiments.identification.config import load_identification_params
from rig_experiments.identification.identify import UnsupportedRigError, check_supported, with_command_delay
from rig_experiments.identification.validation import (
    VALIDATION_SCENARIOS,
    known_overrides,
    summary_markdown,
    validate_seed,
)
from rig_experiments.outputs import output_directory

RUN_EXPERIMENT = Path(__file__).resolve().parent / "run_experiment.py"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rig", default="hust")
    parser.add_argument("--seeds", type=int, nargs="+", default=[3, 5, 8])
    parser.add_argument("--out", type=output_directory, required=True, help="reports and summary")
    parser.add_argument("--runs", type=output_directory, default=None, help="keep the recorded runs here")
    parser.add_argument("--scenario", choices=VALIDATION_SCENARIOS, default="mismatch",
                        help="the plant scenario drawn per seed: mismatch (the fitted parameters drawn), or rig "
                             "(that plus what the rig adds: calibration errors, valve dynamics, I/O timing)")
    parser.add_argument("--config", type=Path, default=None,
                        help="the identification config (default: rig_experiments' config/identification.yaml)")
    parser.add_argument("--command-delay-samples", type=int, default=None, metavar="N",
                        help="the fit's command delay, replacing the config's (1 for the hust rig's I/O timing)")
    parser.add_argument("--profile", nargs="+", default=[], metavar="NAME",
                        help="fitted parameters given a profile-likelihood interval, which the truth is checked "
                             "against")
    parser.add_argument("--known", default="",
                        help="YAML mapping of plant parameters the runs pin and the fit is told, beside the "
                             "config's validation_plant_overrides (a rig's measured valve lag, say)")
    args = parser.parse_args(argv)
    try:
        check_supported(args.rig)
        params = with_command_delay(load_identification_params(args.rig, args.config), args.command_delay_samples)
        known = {**known_overrides(params.validation_plant_overrides),
                 **(known_overrides(args.known) if args.known else {})}
    except (ParameterError, UnsupportedRigError, LookupError) as exc:
        print(f"identification_validation: {exc}", file=sys.stderr)
        return 2
    cli = runpy.run_path(str(RUN_EXPERIMENT))  # the run options exactly as run_experiment.py reads them

    def spec_of(options: Sequence[str], out: Path) -> ExperimentSpec:
        return cli["spec_from"](cli["parse_args"](["--rig", args.rig, *options, "--out", str(out)]), None)

    with tempfile.TemporaryDirectory() as scratch:
        runs = args.runs or Path(scratch)
        results = [validate_seed(args.rig, seed, args.out / f"seed_{seed}", runs / f"seed_{seed}", spec_of,
                                 params.experiment, params.validation_experiment, known, scenario=args.scenario,
                                 config=args.config, command_delay_samples=args.command_delay_samples,
                                 profile=args.profile)
                   for seed in args.seeds]
    text = summary_markdown(results)
    (args.out / "summary.md").write_text(text)
    (args.out / "summary.json").write_text(json.dumps(
        [{"seed": r.seed, "parameters": r.rows(), "prediction_rms": r.prediction_rms()} for r in results], indent=2))
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
