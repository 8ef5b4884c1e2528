"""Tran 2021 on the hust cylinder: MSS, the printed MSS + LuGre and the tuned variant under plant friction mismatch.

Runs the study of :mod:`rig_experiments.studies.tran2021_hust_robustness` (parameters: node
``hust_robustness`` of ``rig_experiments/config/robustness.yaml``) on worker processes and writes to
``--out``: ``robustness.json`` (every run's metrics and the curves), ``robustness.md`` and
``friction_mismatch.png`` (each figure of the three controllers against the mismatch, spread over seeds).
The draws of a law and a case run as one batch of plants (``--per-run``: one run at a time; the same rows).

    .venv/bin/python scripts/hust_robustness.py --out docs/figures/hust_robustness
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence

from rig_experiments.robustness_cli import add_common_arguments, checked_params, scales
from rig_experiments.studies import tran2021_hust_robustness as hr


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: run the study, write the JSON, the markdown and the figure to --out."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_common_arguments(parser, "draws per scale instead of the YAML's")
    parser.add_argument("--scales", type=scales, help="mismatch scenario scales, comma-separated, each > 0")
    parser.add_argument("--per-run", action="store_true",
                        help="one closed loop per run instead of the draws of a law and a case as one batch")
    args = parser.parse_args(argv)
    overrides = {k: v for k, v in (("friction.seeds", args.seeds), ("friction.scales", args.scales))
                 if v is not None}
    params = checked_params(parser, args, hr.load_robustness_params, overrides)
    start = time.monotonic()
    runs = hr.run_study(params, args.processes, batched=not args.per_run)
    curves = hr.curves(runs)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "robustness.json").write_text(json.dumps(
        {"params": {"friction": params.friction.__dict__, "step_duration": params.step_duration,
                    "step_window": params.step_window, "sine_periods": params.sine_periods},
         "curves": curves, "runs": runs}, indent=1, default=str) + "\n")
    text = hr.curves_markdown(curves)
    (args.out / "robustness.md").write_text(text)
    hr.curves_figure(curves, args.out / "friction_mismatch.png")
    print(text)
    print(f"{len(runs)} runs in {time.monotonic() - start:.0f} s; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
