#!/usr/bin/env python3
"""Identify a rig's uncertain parameters from a bag of its sensors and commands (docs/identification.md).

    python scripts/identify.py runs/ident/bag --rig hust --out runs/ident_fit
    python scripts/identify.py runs/ident --rig hust --out runs/ident_fit --validate runs/other
    python scripts/run_experiment.py --rig hust --plant-overrides "$(cat runs/ident_fit/estimates.yaml)" ...
    python scripts/identify.py --rig hust --experiment      # the run_experiment.py command of the excitation run
    python scripts/identify.py runs/zju_identification --rig zju --out runs/zju_fit
    python scripts/identify.py runs/autarep_identification --rig autarep --out runs/arm_fit
    python scripts/identify.py runs/sandia_identification --rig sandia --out runs/sandia_fit

Reads only the rig's sensor topics and its command topic (never the ground truth), fits the rig's own
model in prediction-error (multiple-shooting) form and writes into ``--out``: ``estimates.yaml`` (dotted
plant overrides, for ``run_experiment.py --plant-overrides``), ``report.md`` and ``report.json`` (the
estimates with their intervals, the measured against predicted RMS per signal, residual statistics),
and PNG figures (sandia: also the beam's modal frequencies and damping ratios derived from the estimates,
with intervals, and a frequency-domain cross-check). A parameter whose interval is wider than its value
is reported as not identifiable.
Bad input (a bag without the needed topics, of another rig, too short or without excitation, a rig not
supported yet, a malformed override or bound) is a message naming it and exit status 2.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from msgs_bridge.errors import BagError, ParameterError
from msgs_bridge.params import parse_yaml
from rig_experiments.identification.config import load_identification_params
from rig_experiments.identification.data import IdentificationInputError
from rig_experiments.identification.identify import UnsupportedRigError, check_supported, identify
from rig_experiments.identification.report import write_report
from rig_experiments.outputs import output_directory

BAD_INPUT = 2


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag", nargs="?", type=Path, help="the bag (a run directory or its bag/)")
    parser.add_argument("--rig", required=True, help="the rig the bag was recorded on")
    parser.add_argument("--out", type=output_directory, help="directory for the estimates, report and figures")
    parser.add_argument("--plant-overrides", default="",
                        help="YAML mapping of dotted plant parameters known for this rig (e.g. its supply pressure): "
                             "the fit starts from the rig's YAML with them and keeps the unfitted ones fixed")
    parser.add_argument("--bounds", default="",
                        help="YAML mapping parameter -> [low, high], factors on the starting value, replacing the "
                             "config's bounds (e.g. \"{lugre.sigma0: [0.1, 10]}\")")
    parser.add_argument("--config", type=Path, default=None,
                        help="the tool's parameter file (default: rig_experiments' config/identification.yaml)")
    parser.add_argument("--command-delay-samples", type=int, default=None, metavar="N",
                        help="samples from a command's stamp to the period it drives, replacing the config's (a "
                             "rig's I/O timing: 1 for the hust rig profile's USB single-point I/O)")
    parser.add_argument("--validate", type=Path, nargs="*", default=[], metavar="BAG",
                        help="other bags of the same plant, predicted by the starting and the identified model")
    parser.add_argument("--profile", nargs="+", default=[], metavar="NAME",
                        help="fitted parameters to give a profile-likelihood interval (some ten refits each), which "
                             "then stands for the linearised one")
    parser.add_argument("--experiment", action="store_true",
                        help="print the run_experiment.py command of the rig's identification run and exit")
    args = parser.parse_args(argv)
    if not args.experiment and (args.bag is None or args.out is None):
        parser.error("a BAG and --out are required (or --experiment)")
    return args


def mapping(text: str, what: str) -> dict:
    if not text:
        return {}
    value = parse_yaml(text, what)
    if not isinstance(value, dict):
        raise ParameterError(f"{what} must be a YAML mapping, got {text!r}")
    return value


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        check_supported(args.rig)
        if args.experiment:
            params = load_identification_params(args.rig, args.config)
            print(shlex.join(["python", "scripts/run_experiment.py", "--rig", args.rig, *params.experiment,
                              "--out", f"runs/{args.rig}_identification"]))
            return 0
        ident = identify(args.bag, args.rig, overrides=mapping(args.plant_overrides, "--plant-overrides"),
                         bounds=mapping(args.bounds, "--bounds"), config=args.config, validation=args.validate,
                         command_delay_samples=args.command_delay_samples, profile=args.profile)
    except (ParameterError, IdentificationInputError, BagError, UnsupportedRigError, LookupError) as exc:
        print(f"identify: {exc}", file=sys.stderr)
        return BAD_INPUT
    files = write_report(ident, args.out)
    for e in ident.result.estimates:
        flag = "" if e.identifiable else "   NOT IDENTIFIABLE"
        print(f"  {e.name:<36} {e.value:12.5g} +- {e.half_width:<10.3g} {e.unit}{flag}")
    for note in ident.notes:
        print(f"identify: note: {note}", file=sys.stderr)
    print(f"estimates in {files['estimates']}, report in {files['markdown']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
