"""The identification's window predictions as one batch of plants against window by window, in one process.

For each rig (``--rigs``), a recording of ``--seconds`` of the rig's own model driven open loop
(tests/rig_experiments/simulated_recordings.py; the arithmetic of a prediction is the same as on a bag's),
its predictor with the batch form (:meth:`ShootingPredictor.new_batch`) and without it, alternated for
``--rounds`` rounds of ``--predicts`` predictions each, best round kept: ms per prediction and the ratio.
The two predictions are checked equal (bit for bit).

``fit``: hust's whole fit (:func:`rig_experiments.identification.fit.fit`, the config's 13 parameters and
its calibration terms, ``--max-nfev`` of least_squares' evaluations, each with its finite-difference
Jacobian, a prediction per column group) both ways on the hust recording, alternated for ``--rounds`` rounds,
best kept; the two fits' estimates are checked equal. The fit's linear algebra is the same in both.

    python benchmarks/identification_batch.py [--rigs hust,zju,sandia,autarep] [--seconds 2.5] [--rounds 3]
        [--predicts 10] [--max-nfev 4]
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from machine import machine_description, write_figures

from msgs_bridge.params import describe, flatten
from rig_experiments.identification import fit as fitting
from rig_experiments.identification.config import load_identification_params
from rig_experiments.identification.identify import PREDICTORS
from rig_experiments.identification.shooting import ShootingPredictor
from tests.rig_experiments.simulated_recordings import RECORDINGS

OUT = Path(__file__).resolve().parent / "results" / "identification_batch.json"


def predictors(rig: str, seconds: float, max_nfev: int | None = None) -> tuple[ShootingPredictor, ShootingPredictor]:
    """(batched, window by window) predictors of ``rig`` on one simulated recording."""
    params = load_identification_params(rig)
    if max_nfev is not None:
        params = replace(params, least_squares=replace(params.least_squares, max_nfev=max_nfev, continuations=0))
    recording = RECORDINGS[rig](seconds)
    kind = PREDICTORS[rig]
    one_by_one = type(f"{kind.__name__}WindowByWindow", (kind,), {"new_batch": lambda self, plant, size: None})
    return kind(recording, {}, params), one_by_one(recording, {}, params)


def start_values(predictor: ShootingPredictor) -> dict[str, float]:
    flat = flatten(predictor.starting_params(predictor.base))
    return {name: float(flat[name]) for name in predictor.params.estimate.names}


def time_predicts(predictor: ShootingPredictor, values: dict[str, float], count: int) -> float:
    """Seconds per prediction over ``count`` predictions."""
    nodes = predictor.node_guess
    start = time.perf_counter()
    for _ in range(count):
        predictor.predict(values, nodes)
    return (time.perf_counter() - start) / count


def measure_predict(rig: str, seconds: float, rounds: int, count: int) -> dict[str, Any]:
    batched, single = predictors(rig, seconds)
    values = start_values(batched)
    if not np.array_equal(batched.predict(values, batched.node_guess), single.predict(values, single.node_guess)):
        raise AssertionError(f"{rig}: the batched prediction differs from the window-by-window one")
    best = {"batched": np.inf, "window_by_window": np.inf}
    for _ in range(rounds):
        best["window_by_window"] = min(best["window_by_window"], time_predicts(single, values, count))
        best["batched"] = min(best["batched"], time_predicts(batched, values, count))
    row = {"samples": len(batched.recording.t), "windows": batched.windows,
           "window_samples": batched.params.window_samples,
           "ms_per_predict": {k: v * 1e3 for k, v in best.items()},
           "speedup": best["window_by_window"] / best["batched"]}
    print(f"{rig:8s} {row['samples']:6d} samples {row['windows']:4d} windows: window by window "
          f"{row['ms_per_predict']['window_by_window']:8.2f} ms, batched {row['ms_per_predict']['batched']:8.2f} ms"
          f" per prediction, {row['speedup']:.2f}x")
    return row


def run_fit(predictor: ShootingPredictor) -> tuple[fitting.FitResult, float]:
    units = {name: unit for name, _, unit, _ in describe(type(predictor.starting_params(predictor.base)))}
    start = time.perf_counter()
    result, _nodes = fitting.fit(predictor.problem(), start_values(predictor), units, predictor.params,
                                 predictor.signals, predictor.ORDERED, predictor.calibration_terms())
    return result, time.perf_counter() - start


def measure_fit(seconds: float, max_nfev: int, rounds: int) -> dict[str, Any]:
    batched, single = predictors("hust", seconds, max_nfev)
    for predictor in (batched, single):  # the compiled code loaded before the clock starts
        predictor.predict(start_values(predictor), predictor.node_guess)
    single_s = batched_s = np.inf
    for _ in range(rounds):
        fit_single, seconds_single = run_fit(single)
        fit_batched, seconds_batched = run_fit(batched)
        single_s, batched_s = min(single_s, seconds_single), min(batched_s, seconds_batched)
        if fit_single.values != fit_batched.values:
            raise AssertionError("hust: the batched fit's estimates differ from the window-by-window fit's")
    row = {"parameters": len(fit_batched.values), "evaluations": fit_batched.nfev,
           "seconds": {"window_by_window": single_s, "batched": batched_s}, "speedup": single_s / batched_s}
    print(f"hust fit, {row['parameters']} parameters, {row['evaluations']} evaluations: window by window "
          f"{single_s:.2f} s, batched {batched_s:.2f} s, {row['speedup']:.2f}x")
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rigs", default="hust,zju,sandia,autarep")
    ap.add_argument("--seconds", type=float, default=2.5, help="length of each simulated recording [s]")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--predicts", type=int, default=10, help="predictions per round and form")
    ap.add_argument("--max-nfev", type=int, default=4, help="least_squares' evaluations in the hust fit (0: no fit)")
    args = ap.parse_args(argv)
    result: dict[str, Any] = {"machine": machine_description(), "seconds": args.seconds, "rounds": args.rounds,
                              "predicts": args.predicts, "predict": {}}
    for rig in args.rigs.split(","):
        result["predict"][rig] = measure_predict(rig, args.seconds, args.rounds, args.predicts)
    if args.max_nfev > 0:
        result["fit"] = measure_fit(args.seconds, args.max_nfev, args.rounds)
    write_figures(result, OUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
