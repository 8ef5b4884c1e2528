"""Ali 2021 on the AUTAREP arm: ISMC with and without LuGre compensation under plant friction mismatch and payload.

Runs the study of :mod:`rig_experiments.studies.ali2021_autarep_robustness` (parameters: node
``autarep_robustness`` of ``rig_experiments/config/robustness.yaml``) on worker processes and writes to
``--out``: ``robustness.json`` (every run's metrics and the advantage of compensation per mismatch),
``robustness.md`` and ``compensation_advantage.png``. The draws of a law and a case run as one batch of
arms (``--per-run``: one run at a time; the same rows).

    .venv/bin/python scripts/autarep_robustness.py --out docs/figures/autarep_robustness
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence

from rig_experiments.robustness_cli import add_common_arguments, checked_params, scales
from rig_experiments.studies import ali2021_autarep_robustness as ar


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
    params = checked_params(parser, args, ar.load_robustness_params, overrides)
    start = time.monotonic()
    runs = ar.run_study(params, args.processes, batched=not args.per_run)
    adv = ar.advantage(runs)
    args.out.mkdir(parents=True, exist_ok=True)
    lost = {p: {f: ar.lost_from(rows) for f, rows in per.items()} for p, per in adv.items()}
    (args.out / "robustness.json").write_text(json.dumps(
        {"params": {"friction": params.friction.__dict__, "payloads": params.payloads,
                    "step_duration": params.step_duration, "sine_duration": params.sine_duration},
         "advantage": adv, "compensation_not_always_better_from": lost,
         "sine_max_error_ratio_by_friction_level": ar.level_points(runs, "base sine", "max_error_rad"),
         "runs": runs}, indent=1, default=str) + "\n")
    lines = [f"- {p}, {f}: {'never' if m is None else f'scale {m:g}'}"
             for p, per in lost.items() for f, m in per.items()]
    text = (ar.advantage_markdown(adv) + "\nCompensation not better in every draw from (scale):\n\n"
            + "\n".join(lines))
    (args.out / "robustness.md").write_text(text + "\n")
    ar.advantage_figure(adv, args.out / "compensation_advantage.png", runs)
    print(text)
    print(f"{len(runs)} runs in {time.monotonic() - start:.0f} s; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
