"""Accuracy against cost of the hust plant's integrators (``integrator.method``), in one process.

Cost: every ``HustModel.step`` call of the closed P loop of ``plant_step.py`` (0.5 Hz sine, the
piston sliding, reversing and sticking), per method, the methods alternated over ``--rounds``
rounds so that a change of machine load hits all of them; median and p99 per 1.16 ms period.

Accuracy: the largest error of position and chamber pressures against a tight reference
(``solve_ivp`` LSODA, rtol 1e-9, on ``HustModel.derivatives`` over the same held commands), on

* the paper's trajectories: Tran 2021's MSS + LuGre law in closed loop (in process, sensors and
  DAC as over topics) on the short step 0.25 m and sine 0.5 Hz cases of ``hust_table.py --short``;
  the reference integrates the commands that each method's own run applied;
* the open-loop verification runs of ``plant_nodes.verification.hust``, which the model tests
  (``tests/plant_nodes/test_hust_model.py``) hold every method to: valve steps and a sine
  mid-stroke, the same near the cap-end stop, a blocked chamber charged and exhausted at the stop.

Relative errors are the largest error divided by the largest magnitude of the reference signal.

Variants: the three methods with the YAML's settings, and dopri5 at the ``--sweep`` tolerances.
The paper runs' step cost (each ``step`` call timed inside the closed loop) is given beside the P
loop's, because the paper's sliding-mode laws make the pairs take more steps per period.

    .venv/bin/python benchmarks/integrators.py [--steps 20000] [--rounds 3] [--sweep 1e-5,1e-7]
        [--out benchmarks/results/integrators.json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import numba
import numpy as np
from plant_step import cpu_model, summary, time_plant

from plant_nodes.models.hust import METHODS, HustModel, HustParams, load_hust_params
from plant_nodes.verification.hust import (
    REFERENCE_ATOL,
    REFERENCE_METHOD,
    REFERENCE_RTOL,
    open_loop_runs,
    reference,
)

DEFAULT_OUT = Path(__file__).resolve().parent / "results" / "integrators.json"
REFERENCE = {"method": REFERENCE_METHOD, "rtol": REFERENCE_RTOL, "atol": list(REFERENCE_ATOL)}  # x, v, p1, p2, w
ACCURACY_TARGET = 1e-3  # issue 20: within 1e-3 relative of the tight reference
COST_TARGET_US = 3.0  # issue 20: plant step median
RUN_LABELS = {"mixed": "mixed (valve steps, sine)", "near_stop": "near the cap-end stop",
              "blocked": "blocked chamber at the stop"}  # the result file's names of the verification runs


def errors(model: HustModel, states: np.ndarray, ref: np.ndarray, periods: int) -> dict[str, float]:
    """Largest absolute and relative error of position and pressures, and the pair's steps per period."""
    ex = float(np.abs(states[:, 0] - ref[:, 0]).max())
    ep = float(np.abs(states[:, 2:4] - ref[:, 2:4]).max())
    accepted, rejected = model.integrator_steps
    return {"position_m": ex, "pressure_pa": ep,
            "position_rel": ex / float(np.abs(ref[:, 0]).max()),
            "pressure_rel": ep / float(np.abs(ref[:, 2:4]).max()),
            "steps_per_period": accepted / periods, "rejected_per_period": rejected / periods}


def recording(model: HustModel) -> list[tuple[np.ndarray, float]]:
    """Record every (command, step) since the model's last reset, the states in ``model.trace`` and
    each call's duration [ns] in ``model.call_ns``."""
    calls: list[tuple[np.ndarray, float]] = []
    step, reset = model.step, model.reset
    model.trace, model.call_ns = [model.state], []  # type: ignore[attr-defined]

    def recorded_step(u: np.ndarray, h: float) -> np.ndarray:
        calls.append((np.array(u, dtype=float), h))
        start = time.perf_counter_ns()
        applied = step(u, h)
        model.call_ns.append(time.perf_counter_ns() - start)  # type: ignore[attr-defined]
        model.trace.append(model.state)  # type: ignore[attr-defined]
        return applied

    def recorded_reset(*args: Any, **kwargs: Any) -> None:
        reset(*args, **kwargs)
        calls.clear()
        model.trace, model.call_ns = [model.state], []  # type: ignore[attr-defined]

    model.step, model.reset = recorded_step, recorded_reset  # type: ignore[method-assign]
    return calls


def open_loop_accuracy(params: HustParams) -> dict[str, dict[str, float]]:
    """Errors on the model test's open-loop runs."""
    out = {}
    for run in open_loop_runs(params):
        model = HustModel(params)
        calls = recording(model)
        model.reset(run.x0, run.p1, run.p2)
        h = params.period
        for i in range(round(run.duration / h)):
            model.step(run.command(i * h), h)
        ref = reference(model, model.trace[0], calls)
        out[RUN_LABELS[run.name]] = errors(model, np.array(model.trace), ref, len(calls))
    return out


def paper_accuracy(overrides: dict[str, Any]) -> dict[str, dict[str, float]]:
    """Errors on the paper's short cases with MSS + LuGre in closed loop."""
    from controller_nodes.registry import make_controller
    from plant_nodes.rig import Rig
    from rig_experiments.closed_loop import run_closed_loop
    from rig_experiments.studies.tran2021_hust import RIG, SHORT

    out = {}
    for case in SHORT:
        law = make_controller(RIG, "mss_lugre")
        rig = Rig.build(RIG, overrides={"period": law.spec.period_s, **overrides})
        calls = recording(rig.model)
        run_closed_loop(rig, law, case.reference(rig.params.cylinder.stroke),
                        n_periods=round(case.duration_s / law.spec.period_s))
        trace = np.array(rig.model.trace)
        ref = reference(rig.model, trace[0], calls)
        run = errors(rig.model, trace, ref, len(calls))
        run["step_cost"] = summary(np.array(rig.model.call_ns[1000:]))  # after numba's first calls
        out[f"MSS + LuGre, {case.name}, {case.duration_s:g} s"] = run
    return out


def variants(sweep: list[float]) -> dict[str, dict[str, Any]]:
    """Overrides of each variant: the three methods as configured, then dopri5 at the ``sweep`` tolerances.

    A sweep tolerance r sets rtol = r and the absolute tolerances in the YAML's proportions
    (x: r/10 m, v: r m/s, p: 1e5 r Pa, w: 1e-3 r m).
    """
    out: dict[str, dict[str, Any]] = {m: {"integrator.method": m} for m in METHODS}
    for r in sweep:
        out[f"dopri5 rtol {r:g}"] = {"integrator.method": "dopri5", "integrator.rtol": r,
                                     "integrator.atol_position": r / 10, "integrator.atol_velocity": r,
                                     "integrator.atol_pressure": r * 1e5, "integrator.atol_bristle": r * 1e-3}
    return out


def costs(runs: dict[str, dict[str, Any]], steps: int, rounds: int) -> dict[str, dict[str, float]]:
    """Per-period cost of each variant in the P loop, the variants alternated over ``rounds``."""
    warmup = 1000
    samples: dict[str, list[np.ndarray]] = {name: [] for name in runs}
    for _ in range(rounds):
        for name, overrides in runs.items():
            samples[name].append(time_plant(load_hust_params(overrides=overrides), steps, warmup))
    return {name: summary(np.concatenate(s)) for name, s in samples.items()}


def worst(acc: dict[str, dict[str, Any]]) -> float:
    """Largest relative error over the runs."""
    return max(max(e["position_rel"], e["pressure_rel"]) for e in acc.values())


def paper_cost(acc: dict[str, dict[str, Any]]) -> float:
    """Median step cost over the paper runs [us] (the larger of the two cases)."""
    return max((e["step_cost"]["median_us"] for e in acc.values() if "step_cost" in e), default=math.nan)


def main() -> None:
    """Run the benchmark, print the accuracy-against-cost table and write it as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="timed plant steps per variant and round")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of the alternated cost measurement")
    parser.add_argument("--sweep", default="1e-5,1e-7", help="extra dopri5 tolerances (comma-separated, '' none)")
    parser.add_argument("--skip-paper", action="store_true", help="leave out the closed-loop paper cases")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON result file")
    args = parser.parse_args()
    try:
        sweep = [float(r) for r in args.sweep.split(",") if r]
    except ValueError:
        parser.error(f"--sweep must be comma-separated numbers, got {args.sweep!r}")
    if any(not r > 0.0 for r in sweep):
        parser.error(f"--sweep tolerances must be positive, got {args.sweep!r}")
    runs = variants(sweep)
    cost = costs(runs, args.steps, args.rounds)
    accuracy: dict[str, Any] = {}
    for name, overrides in runs.items():
        acc = open_loop_accuracy(load_hust_params(overrides=overrides))
        if not args.skip_paper:
            acc.update(paper_accuracy(overrides))
        accuracy[name] = acc
        print(f"{name}: accuracy done", flush=True)
    rk4 = cost["rk4"]["median_us"]
    result = {
        "benchmark": "hust integrators: per-period cost and accuracy against a tight reference",
        "command": "benchmarks/integrators.py " + " ".join(sys.argv[1:]),
        "machine": {"platform": platform.platform(), "cpu": cpu_model(), "cores": os.cpu_count(),
                    "python": sys.version.split()[0], "numpy": np.__version__, "numba": numba.__version__,
                    "load_average": os.getloadavg()},
        "reference": REFERENCE,
        "variants": {name: load_hust_params(overrides=o).integrator.__dict__ for name, o in runs.items()},
        "cost": cost,
        "cost_ratio_to_rk4": {name: rk4 / c["median_us"] for name, c in cost.items()},
        "accuracy": accuracy,
        "worst_relative_error": {name: worst(a) for name, a in accuracy.items()},
        "paper_step_median_us": {name: paper_cost(a) for name, a in accuracy.items()},
        "targets": {"median_us": COST_TARGET_US, "relative_error": ACCURACY_TARGET},
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"{result['machine']['cpu']}, load {result['machine']['load_average'][0]:.1f}")
    print(f"{'variant':18s} {'P loop median':>13s} {'p99':>7s} {'rk4/x':>6s} {'paper median':>12s}  worst rel. error")
    for name in runs:
        c = cost[name]
        print(f"{name:18s} {c['median_us']:10.2f} us {c['p99_us']:7.2f} {rk4 / c['median_us']:6.2f} "
              f"{result['paper_step_median_us'][name]:9.2f} us  {result['worst_relative_error'][name]:.2e}")
    for name in runs:
        for run, e in accuracy[name].items():
            print(f"  {name:17s} {run:30s} x {e['position_m']:.2e} m ({e['position_rel']:.1e})  "
                  f"p {e['pressure_pa']:.2e} Pa ({e['pressure_rel']:.1e})  "
                  f"steps/period {e['steps_per_period']:.2f} (+{e['rejected_per_period']:.3f} rejected)"
                  + (f"  step median {e['step_cost']['median_us']:.2f} us" if "step_cost" in e else ""))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
