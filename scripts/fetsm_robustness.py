"""Liu 2021 Table 8 (robustness) reproduced, and FETSM / ETSM / ESM under a mismatched two-link arm.

Runs the study of :mod:`rig_experiments.studies.liu2021_fetsm_robustness` (parameters: node
``fetsm_robustness`` of ``rig_experiments/config/robustness.yaml``) in worker processes and writes to
``--out``: ``robustness.json`` (every run's figures, Table 8 paper / ours / ratio, the curves),
``robustness.md``, ``table8_errors.png`` (abs(e) against time with Table 8's windows, the paper's Fig. 7)
and ``robustness_curves.png`` (the overall Table 8 figure of each law against each mismatch axis).
The runs of a law, a case and a period run as one batch of arms (``--per-run``: one run at a time; the
same rows).

    .venv/bin/python scripts/fetsm_robustness.py --out docs/figures/fetsm_robustness
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence

from rig_experiments.robustness_cli import add_common_arguments, checked_params
from rig_experiments.studies import liu2021_fetsm_robustness as lr


def _axes(text: str) -> tuple[str, ...]:
    names = tuple(a for a in text.split(",") if a)
    unknown = [a for a in names if a not in lr.AXES]
    if unknown or not names:
        raise argparse.ArgumentTypeError(f"unknown axis '{(unknown or [text])[0]}' (axes: {', '.join(lr.AXES)})")
    return names


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: run the study, write the JSON, the markdown and the two figures to --out."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_common_arguments(parser, "mass draws per magnitude instead of the YAML's")
    parser.add_argument("--axes", type=_axes, default=lr.AXES, help=f"comma-separated, of {','.join(lr.AXES)}")
    parser.add_argument("--per-run", action="store_true",
                        help="one closed loop per run instead of the runs of a law, a case and a period as one batch")
    args = parser.parse_args(argv)
    params = checked_params(parser, args, lr.load_robustness_params, {"masses.seeds": args.seeds} if args.seeds else {})
    start = time.monotonic()
    runs = lr.run_study(params, args.processes, args.axes, batched=not args.per_run)
    t8, curves = lr.table8(runs), lr.curves(runs)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "robustness.json").write_text(json.dumps(
        {"params": {"axes": list(args.axes), "table8": params.table8.__dict__,
                    "masses": params.masses.__dict__, "payloads": params.payloads,
                    "disturbance_scales": params.disturbance_scales, "diagnostics": params.diagnostics.__dict__},
         "table8": t8, "curves": curves,
         "runs": [{k: v for k, v in r.items() if k != "trace"} for r in runs]}, indent=1) + "\n")
    text = ("## Table 8, paper / ours / ratio\n\n" + lr.table8_markdown(t8)
            + "\n## Under mismatch (peaks reading)\n\n" + lr.curves_markdown(curves))
    (args.out / "robustness.md").write_text(text)
    if "nominal" in args.axes:
        lr.error_figure(runs, params, args.out / "table8_errors.png")
    if any(a in args.axes for a in ("masses", "payload", "disturbance")) and "nominal" in args.axes:
        lr.curves_figure(curves, args.out / "robustness_curves.png")
    print(text)
    print(f"{len(runs)} runs in {time.monotonic() - start:.0f} s; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
