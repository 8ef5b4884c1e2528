"""Paper controllers on the hust and zju batch forms: the robustness studies per run and batched, the cost per
plant-period.

Two measurements of hust, in one process (one core), alternated for ``--rounds`` rounds, best round kept:

- ``study``: a slice of the hust robustness study (:mod:`rig_experiments.studies.tran2021_hust_robustness`):
  the exact copy and ``--draws`` mismatch draws at scale 1, the three laws, the 1 Hz sine and the step cut to
  ``--step-seconds``, run by ``run_specs(..., processes=1)`` one run at a time (``per_run``) and as one batch
  per law and case (``batched``); the rows of the two are checked equal. ``--full``: the whole study instead
  (117 runs, the YAML's parameters) on ``--processes`` worker processes, written to ``batch_study_full.json``.
- ``loop`` N (N in ``--sizes``): ``--periods`` periods of N plants (mismatch draw i, sensor seed i, noise on)
  under mss_lugre on the 1 Hz sine: N ``Rig.build`` + ``run_closed_loop`` against one ``run_closed_loops`` of
  N plants (building the plants inside both: the parameters' YAML, the models, the sensors), per plant-period;
  and the law alone (its reset and steps on the recorded measurements), which neither form makes faster.

``--study zju`` measures the zju study instead (:mod:`rig_experiments.studies.meng2014_robustness`), a
slice of it alternated in the same way: both rows, the nominal plant and ``--draws`` mismatch draws at scale
1, C1 and C2, runs of ``--zju-seconds`` (the study's: 20 s) with the figures over their second half, by
``run_study(..., batched=False)`` and as one batch per controller and row; written to
``batch_study_zju.json``.

``--study two_link`` and ``--study autarep`` measure the arms' studies the same way, by their ``run_specs``
per run and batched, on one process, written to ``batch_study_two_link.json`` and
``batch_study_autarep.json``:

- two_link (:mod:`rig_experiments.studies.liu2021_fetsm_robustness`): curve 1 under FETSM at the study's
  period (0.1 ms, 10.26 s a run), the nominal arm and ``--draws`` mass draws at each of the YAML's
  magnitudes (default 1: six runs, one batch);
- autarep (:mod:`rig_experiments.studies.ali2021_autarep_robustness`): the elbow step and the waist sine at
  the YAML's lengths, ISMC with and without LuGre, the exact copy and ``--draws`` friction draws at scale 1,
  each at the YAML's payloads (default 3 draws: 32 runs, four batches).

    python benchmarks/batch_study.py [--rounds 2] [--draws 6] [--step-seconds 2] [--full] [--processes 1]
        [--sizes 1,10,100] [--periods 1000]
    python benchmarks/batch_study.py --study zju [--rounds 2] [--draws 6] [--zju-seconds 4]
    python benchmarks/batch_study.py --study two_link [--rounds 2] [--draws 1]
    python benchmarks/batch_study.py --study autarep [--rounds 2] [--draws 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_description, write_figures

from controller_nodes.registry import make_controller
from plant_nodes.rig import Rig
from plant_nodes.scenarios import draw_scenario
from rig_experiments.batch_loop import run_closed_loops
from rig_experiments.closed_loop import run_closed_loop
from rig_experiments.studies import ali2021_autarep_robustness as ar
from rig_experiments.studies import liu2021_fetsm_robustness as lr
from rig_experiments.studies import meng2014_robustness as mr
from rig_experiments.studies import tran2021_hust as th
from rig_experiments.studies import tran2021_hust_robustness as hr

RESULTS = Path(__file__).resolve().parent / "results" / "batch_study.json"
RESULTS_FULL = RESULTS.with_name("batch_study_full.json")  # --full
RESULTS_ZJU = RESULTS.with_name("batch_study_zju.json")  # --study zju
ZJU_SCALE = 1.0  # the slice's draws: the cited ranges
AUTAREP_SCALE = 1.0  # the autarep slice's draws: the cited ranges
TWO_LINK_LAW, TWO_LINK_CASE = "fetsm", "curve1"  # the two_link slice: the paper's law on Table 5's first case
DEFAULT_DRAWS = {"hust": 6, "zju": 6, "two_link": 1, "autarep": 3}  # --draws unless given
LAW = "mss_lugre"  # the printed MSS + LuGre: the observer's extra work on MSS's (the costlier paper law)
SINE = th.Case(hr.FAST, "sine", 1.0, 2.0)
STROKE_M = 0.3  # config/hust.yaml's cylinder.stroke
WARM_UP_PERIODS = 20  # compiles (or loads) the batch's kernels before any timing


def study_items(draws: int, step_s: float) -> list[dict[str, Any]]:
    """The slice: the exact copy and ``draws`` draws at scale 1, three laws, the step (``step_s``) and 1 Hz sine."""
    params = hr.load_robustness_params(overrides={"friction.scales": [1.0], "friction.seeds": draws,
                                                  "step_duration": step_s, "step_window": step_s / 2})
    return [s for s in hr.specs(params) if s["case"].name != hr.SLOW]


def full_items() -> list[dict[str, Any]]:
    """The whole study at the YAML's parameters (config/robustness.yaml, node hust_robustness)."""
    return hr.specs(hr.load_robustness_params())


def time_study(items: list[dict[str, Any]], batched: bool, processes: int) -> tuple[float, list[dict[str, Any]]]:
    start = time.perf_counter()
    rows = hr.run_specs(items, processes=processes, batched=batched)
    return time.perf_counter() - start, rows


def zju_config(draws: int, seconds: float) -> mr.StudyConfig:
    """The zju slice: both rows, the nominal plant and ``draws`` draws at scale 1, ``seconds`` runs."""
    return dataclasses.replace(mr.StudyConfig(), scales=(0.0, ZJU_SCALE), seeds=draws, duration_s=seconds,
                               window_s=seconds / 2)


def time_zju_study(config: mr.StudyConfig, batched: bool) -> tuple[float, list[dict[str, Any]]]:
    start = time.perf_counter()
    rows = mr.run_study(config, batched=batched)
    return time.perf_counter() - start, rows


def best_of_alternated(rounds: int, timed: Any) -> dict[str, float]:
    """The best of ``rounds`` rounds of ``timed(batched)`` per run then batched; their rows checked equal."""
    best = {"per_run": float("inf"), "batched": float("inf")}
    for _ in range(rounds):
        per_run, rows_single = timed(False)
        batched, rows_batch = timed(True)
        if json.dumps(rows_single) != json.dumps(rows_batch):
            raise RuntimeError("the batched study's rows differ from the per-run path's")
        best = {"per_run": min(best["per_run"], per_run), "batched": min(best["batched"], batched)}
    return best


def zju_main(args: argparse.Namespace) -> int:
    """The zju slice per run against batched; its figures to batch_study_zju.json."""
    machine = machine_description()
    period = make_controller("zju", mr.CONTROLLERS[0]).spec.period_s  # the plants step at the laws' period
    warm = zju_config(1, WARM_UP_PERIODS * period)
    time_zju_study(warm, True)
    time_zju_study(warm, False)
    config = zju_config(args.draws, args.zju_seconds)
    study = best_of_alternated(args.rounds, lambda batched: time_zju_study(config, batched))
    runs = len(mr.runs(config))
    periods_run = runs * round(config.duration_s / period)
    print(f"zju study slice: {runs} runs, {periods_run} plant-periods: per run {study['per_run']:.2f} s, "
          f"batched {study['batched']:.2f} s, x{study['per_run'] / study['batched']:.2f}")
    write_figures({"machine": machine, "load_average_end": machine_description()["load_average"],
                   "args": vars(args), "config": {**dataclasses.asdict(config), "rows": [r.name for r in config.rows]},
                   "study": {"runs": runs, "plant_periods": periods_run, "seconds": study,
                             "speedup": study["per_run"] / study["batched"]}}, RESULTS_ZJU)
    return 0


def two_link_items(draws: int) -> list[dict[str, Any]]:
    """The two_link slice: curve 1, FETSM, the nominal arm and ``draws`` mass draws per YAML magnitude."""
    params = lr.load_robustness_params(overrides={"masses.seeds": draws})
    return [s for s in lr.specs(params, ("nominal", "masses"), (TWO_LINK_LAW,)) if s["case"] == TWO_LINK_CASE]


def autarep_items(draws: int) -> list[dict[str, Any]]:
    """The autarep slice: the exact copy and ``draws`` draws at scale 1, the YAML's payloads and lengths."""
    params = ar.load_robustness_params(overrides={"friction.scales": [AUTAREP_SCALE], "friction.seeds": draws})
    return ar.specs(params)


def arm_main(args: argparse.Namespace) -> int:
    """An arm study's slice per run against batched (run_specs on this process); figures to its JSON."""
    module, items = (lr, two_link_items(args.draws)) if args.study == "two_link" else (ar, autarep_items(args.draws))
    machine = machine_description()
    module.run_specs(items[:1], processes=1)  # the batch's kernels compiled (or loaded) before any timing
    module.run_specs(items[:1], processes=1, batched=False)

    def timed(batched: bool) -> tuple[float, list[dict[str, Any]]]:
        start = time.perf_counter()
        rows = module.run_specs(items, processes=1, batched=batched)
        return time.perf_counter() - start, rows

    study = best_of_alternated(args.rounds, timed)
    batches = len(module._parts(items))
    print(f"{args.study} study slice: {len(items)} runs in {batches} batches: per run {study['per_run']:.2f} s, "
          f"batched {study['batched']:.2f} s, x{study['per_run'] / study['batched']:.2f}")
    write_figures({"machine": machine, "load_average_end": machine_description()["load_average"],
                   "args": vars(args), "study": {"runs": len(items), "batches": batches, "seconds": study,
                                                 "speedup": study["per_run"] / study["batched"]}},
                  RESULTS.with_name(f"batch_study_{args.study}.json"))
    return 0


def plants(n: int) -> list[dict[str, Any]]:
    return [{**draw_scenario("hust", "mismatch", i, 1.0).overrides, "sensors.noise": True, "sensors.seed": i}
            for i in range(n)]


def time_single(overrides: list[dict[str, Any]], periods: int) -> float:
    """Seconds of ``periods`` periods of each plant by Rig.build and run_closed_loop."""
    laws = [make_controller("hust", LAW) for _ in overrides]
    reference = SINE.reference(STROKE_M)
    start = time.perf_counter()
    for o, law in zip(overrides, laws, strict=True):
        run_closed_loop(Rig.build("hust", overrides=o), law, reference, n_periods=periods)
    return time.perf_counter() - start


def time_batch(overrides: list[dict[str, Any]], periods: int) -> tuple[float, list[Any]]:
    """Seconds of one run_closed_loops of the plants (building the batch included), and its results."""
    laws = [make_controller("hust", LAW) for _ in overrides]
    start = time.perf_counter()
    results = run_closed_loops("hust", laws, SINE.reference(STROKE_M), n_periods=periods, plant_overrides=overrides)
    return time.perf_counter() - start, results


def time_laws(results: list[Any], periods: int) -> float:
    """Seconds of the laws alone: fresh instances reset and stepped on the recorded measurements and references."""
    reference = SINE.reference(STROKE_M)
    refs = [reference.derivatives(float(t)) for t in results[0].t]
    inputs = [r.measurement.tolist() for r in results]
    laws = [make_controller("hust", LAW) for _ in results]
    start = time.perf_counter()
    for law, ys in zip(laws, inputs, strict=True):
        law.reset(0.0, ys[0])
        for k in range(periods):
            law.step(float(results[0].t[k]), ys[k], refs[k])
    return time.perf_counter() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--draws", type=int, help="mismatch draws of the study slice (plus the copy; two_link: per "
                        f"magnitude); default {DEFAULT_DRAWS}")
    parser.add_argument("--step-seconds", type=float, default=2.0, help="the slice's step run (the study's: 6 s)")
    parser.add_argument("--full", action="store_true", help="the whole study instead of the slice")
    parser.add_argument("--processes", type=int, default=1, help="worker processes of the study (1: this one)")
    parser.add_argument("--sizes", default="1,10,100", help="batch sizes of the loop measurement")
    parser.add_argument("--periods", type=int, default=1000, help="periods of the loop measurement")
    parser.add_argument("--study", choices=tuple(DEFAULT_DRAWS), default="hust",
                        help="which study (all but hust: the study slice only)")
    parser.add_argument("--zju-seconds", type=float, default=4.0, help="the zju slice's runs (the study's: 20 s)")
    args = parser.parse_args()
    if args.draws is None:
        args.draws = DEFAULT_DRAWS[args.study]
    if args.study == "zju":
        return zju_main(args)
    if args.study in ("two_link", "autarep"):
        return arm_main(args)
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    machine = machine_description()
    time_batch(plants(1), WARM_UP_PERIODS)
    time_single(plants(1), WARM_UP_PERIODS)
    items = full_items() if args.full else study_items(args.draws, args.step_seconds)
    study = best_of_alternated(args.rounds, lambda batched: time_study(items, batched, args.processes))
    periods_run = sum(round(s["case"].duration_s / th.load_hust_params().period) for s in items)
    what = "study (full)" if args.full else "study slice"
    print(f"{what}: {len(items)} runs, {periods_run} plant-periods: per run {study['per_run']:.2f} s, "
          f"batched {study['batched']:.2f} s, x{study['per_run'] / study['batched']:.2f}")
    loop = {}
    for n in sizes:
        overrides = plants(n)
        best = {"single": float("inf"), "batch": float("inf"), "law": float("inf")}
        for _ in range(args.rounds):
            single = time_single(overrides, args.periods)
            batch, results = time_batch(overrides, args.periods)
            law = time_laws(results, args.periods)
            best = {"single": min(best["single"], single), "batch": min(best["batch"], batch),
                    "law": min(best["law"], law)}
        per = {k: v / (n * args.periods) * 1e6 for k, v in best.items()}
        loop[str(n)] = {"us_per_plant_period": per, "speedup": best["single"] / best["batch"]}
        print(f"N = {n:4d}: per plant-period single {per['single']:.1f} us, batch {per['batch']:.1f} us "
              f"(x{best['single'] / best['batch']:.2f}), of which the law alone {per['law']:.1f} us")
    write_figures({"machine": machine, "load_average_end": machine_description()["load_average"],
                   "args": vars(args), "law": LAW,
                   "study": {"runs": len(items), "plant_periods": periods_run, "seconds": study,
                             "speedup": study["per_run"] / study["batched"]},
                   "loop": loop}, RESULTS_FULL if args.full else RESULTS)
    return 0


if __name__ == "__main__":
    sys.exit(main())
