"""Meng 2014 under plant mismatch: C1 against C2 as the zju plant moves away from the controllers' copy.

Draws the plant from the ``mismatch`` (or ``rig``) scenario of plant_nodes/config/scenarios.yaml at
each ``--scales`` value (0 = nominal, 1 = the cited ranges) under ``--seeds`` seeds, runs C1 and C2
on each draw for two rows of Table 2 (0.125 sin(pi t) with 1.88 kg and 5.04 kg), and writes
robustness.json, robustness.md and robustness.png to ``--out`` (docs/zju.md "## Under plant mismatch").
The draws of a controller and a row run as one batch of plants (``--per-run``: one run at a time; the
same rows; the ``rig`` scenario's runs, with the DS1103's delay, always go one at a time).

    .venv/bin/python scripts/zju_robustness.py --out docs/figures/zju_robustness
    .venv/bin/python scripts/zju_robustness.py --short --out /tmp/zju_robustness
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Sequence
from pathlib import Path

from msgs_bridge.errors import ParameterError
from plant_nodes.scenarios import draw_scenario
from rig_experiments.robustness_cli import positive_int, scales
from rig_experiments.studies.meng2014_robustness import SHORT, StudyConfig, run_study, write


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    parser.add_argument("--short", action="store_true", help="a small grid for the tests")
    parser.add_argument("--scales", type=scales, default=None, help="mismatch scales, comma-separated")
    parser.add_argument("--seeds", type=positive_int, default=None, help="draws per scale (scale 0 runs once)")
    parser.add_argument("--scenario", default="mismatch", choices=("mismatch", "rig"), help="the drawn plant")
    parser.add_argument("--per-run", action="store_true",
                        help="one closed loop per run instead of the draws of a controller and a row as one batch")
    args = parser.parse_args(argv)
    config = SHORT if args.short else StudyConfig()
    config = dataclasses.replace(config, scenario=args.scenario,
                                 **({"scales": tuple(args.scales)} if args.scales else {}),
                                 **({"seeds": args.seeds} if args.seeds is not None else {}))
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"--out {args.out} exists and is not a directory")
    try:
        draw_scenario("zju", config.scenario, seed=0, scale=max(config.scales))  # refuse a bad scale first
    except ParameterError as exc:
        parser.error(str(exc))

    def report(case: dict) -> None:
        print(f"{case['row']:30s} scale {case['scale']:<4g} seed {case['seed']} {case['controller']}: "
              f"e1M {case['e1M_m'] * 1e3:6.2f} mm  e1rms {case['e1rms_m'] * 1e3:6.3f} mm", flush=True)

    print(write(run_study(config, report, batched=not args.per_run), config, args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
