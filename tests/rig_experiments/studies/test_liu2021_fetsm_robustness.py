"""Liu 2021 Table 8 and the mismatch study (scripts/fetsm_robustness.py, docs/fetsm.md "Table 8 and robustness").

Full runs: the script. Here: the windows and the readings on known signals, the mismatch draws and their
refusals, one nominal FETSM run's Table 8 cell and one payload run at the values they produce, the tables'
aggregation, and the CLI's errors.
"""

from __future__ import annotations

import inspect
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from controller_nodes.errors import ParameterError
from rig_experiments.studies import liu2021_fetsm_robustness as lr
from rig_experiments.studies.mismatch_robustness import relative_draw

pytest.importorskip("plant_nodes.models.two_link")

SCRIPT = Path(__file__).resolve().parents[3] / "scripts" / "fetsm_robustness.py"


def test_half_maximum_window_of_a_gaussian_and_of_a_sine() -> None:
    t = np.arange(0.0, 10.0, 1e-3)
    gauss = 10.0 * np.exp(-2.0 * (t - 5.0) ** 2)
    [(a, b)] = lr.windows(t, gauss, 0.5, 1.0)
    half = math.sqrt(math.log(2.0) / 2.0)  # exp(-2 x^2) = 1/2
    assert t[a] == pytest.approx(5.0 - half, abs=2e-3) and t[b - 1] == pytest.approx(5.0 + half, abs=2e-3)
    sine = 10.0 * np.sin(t)
    ranges = lr.windows(t, sine, 0.5, 1.0)  # abs(sin t) >= 1/2 from t = 1 s: [1, 5pi/6], [7pi/6, 11pi/6], ...
    assert len(ranges) == 4 and t[ranges[0][0]] == pytest.approx(1.0)
    assert t[ranges[1][0]] == pytest.approx(7 * math.pi / 6, abs=2e-3)
    assert lr.windows(t, np.zeros_like(t), 0.5, 1.0) == []


def test_table8_readings_on_a_known_error() -> None:
    t = np.arange(0.0, 10.0, 1e-3)
    delta = np.column_stack([np.sin(t), np.exp(-2.0 * (t - 5.0) ** 2)])
    error = np.column_stack([1e-3 * np.sin(t) * t, np.where(t < 1.0, 1.0, 2e-5 * delta[:, 1])])
    cells = lr.table8_cells(t, error, delta, [[0.0, 5.0], [0.0, 5.0]], lr.Table8Params(fraction=0.5, settle=1.0))
    assert cells["settled"][1] == pytest.approx(2e-5)  # the initial 1.0 before settle is left out
    assert cells["peaks"][1] == pytest.approx(2e-5)
    peaks = [max(abs(1e-3 * np.sin(t[a:b]) * t[a:b])) for a, b in lr.windows(t, delta[:, 0], 0.5, 1.0)]
    assert cells["peaks"][0] == pytest.approx(np.mean(peaks))
    first, second = (t >= 1.0) & (t < 5.0), t >= 5.0
    assert cells["intervals"][0] == pytest.approx(np.mean([np.max(np.abs(error[first, 0])),
                                                          np.max(np.abs(error[second, 0]))]))


def test_mass_draws_stay_in_range_repeat_and_refuse_nonphysical_magnitudes() -> None:
    nominal = lr.nominal_masses()
    assert nominal == {"arm.mass1": 2.0, "arm.mass2": 2.0}  # plant_nodes/config/two_link.yaml (Liu §4.1)
    draws = [lr.mass_draw(seed, 0.25) for seed in range(20)]
    values = np.array([[d["arm.mass1"], d["arm.mass2"]] for d in draws])
    assert np.all((values >= 1.5) & (values <= 2.5)) and values.std() > 0.1
    assert lr.mass_draw(3, 0.25) == draws[3] and lr.mass_draw(3, 0.0) == nominal
    assert lr.payload(0.5) == {"arm.mass2": 2.5}
    with pytest.raises(ParameterError, match=r"magnitude 1.0 must lie in \[0, 1\)"):
        lr.mass_draw(0, 1.0)
    with pytest.raises(ParameterError, match="seed 'x' must be an integer"):
        relative_draw("x", 0.1, nominal, (("arm.mass1",),))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"no nominal value for 'arm\.mass3'"):
        relative_draw(0, 0.1, nominal, (("arm.mass3",),))
    with pytest.raises(ParameterError, match=r"masses\.magnitudes"):
        lr.load_robustness_params(overrides={"masses.magnitudes": [0.5, 1.2]})
    with pytest.raises(ParameterError, match="payloads"):
        lr.load_robustness_params(overrides={"payloads": [-1.0]})


@pytest.fixture(scope="module")
def params() -> lr.RobustnessParams:
    return lr.load_robustness_params()


def _spec(params: lr.RobustnessParams, law: str, axis: str, magnitude: float, plant: dict) -> dict:
    return {"law": law, "case": "curve1", "axis": axis, "magnitude": magnitude, "seed": 0, "plant": plant,
            "reading": {"fraction": params.table8.fraction, "settle": params.table8.settle}, "keep": False}


def test_nominal_fetsm_rides_its_layer_and_a_payload_breaks_the_sliding_mode(params: lr.RobustnessParams) -> None:
    """Table 8, curve 1: the FETSM's disturbance error is its fuzzy layer's, 2 sigma max|delta| / kappa
    (2e-5 x 10 / 10.2 = 1.96e-5 on joint 1, 0.20x the paper's 9.74e-5); 0.5 kg on m2 adds 8.8 N m of
    gravity the laws do not know, kappa is exceeded and the errors grow to 0.1 and 3.3 rad."""
    nominal = lr.run_one(_spec(params, "fetsm", "nominal", 0.0, {}))
    assert nominal["table8"]["peaks"][0] == pytest.approx(1.9484e-5, rel=1e-3)
    assert nominal["table8"]["peaks"][0] == pytest.approx(2e-5 * 10.0 / 10.2, rel=0.01)
    assert nominal["table8"]["peaks"][1] == pytest.approx(1.8293e-5, rel=1e-3)
    loaded = lr.run_one(_spec(params, "fetsm", "payload", 0.5, lr.payload(0.5)))
    assert loaded["table8"]["peaks"] == pytest.approx([0.10193, 3.3017], rel=1e-3)


def test_tables_aggregate_the_runs() -> None:
    def run(law: str, case: str, axis: str, magnitude: float, seed: int, value: float) -> dict:
        return {"law": law, "case": case, "axis": axis, "magnitude": magnitude, "seed": seed,
                "table8": {r: [value, 2 * value] for r in lr.READINGS}, "average_error_rad": [value, value]}

    runs = [run(law, case, "nominal", 0.0, 0, v) for law, v in (("fetsm", 1.0), ("etsm", 2.0), ("esm", 4.0))
            for case in ("curve1", "curve2")]
    runs += [run(law, case, "masses", 0.1, s, v * (1 + s)) for s in (0, 1)
             for law, v in (("fetsm", 3.0), ("etsm", 2.0), ("esm", 4.0)) for case in ("curve1", "curve2")]
    t8 = lr.table8(runs)["peaks"]
    assert t8["rows"]["fetsm"]["ours"] == [1.0, 2.0, 1.0, 2.0] and t8["rows"]["fetsm"]["overall"] == 1.5
    assert t8["fetsm_gain"]["etsm"] == pytest.approx(0.5) and t8["fetsm_gain"]["esm"] == pytest.approx(0.75)
    [row] = lr.curves(runs)["masses"]
    assert row["fetsm"]["table8"] == {"median": 6.75, "min": 4.5, "max": 9.0}
    assert row["fetsm_beats_etsm"] == 0.0 and row["fetsm_beats_esm"] == 1.0


def _slice(params: lr.RobustnessParams) -> list[dict]:
    """Curve 1's runs of the nominal plant, two mass magnitudes of two draws each, a payload and a scaled
    disturbance (FETSM and ESM) and the FETSM layer diagnostic, every run at the rig's period (the study's
    diagnostic one: a tenth of the samples of the study's)."""
    items = lr.specs(params, ("nominal", "masses", "payload", "diagnostics", "disturbance"), ("fetsm", "esm"))
    period = params.diagnostics.period
    return [{**s, "period": period} for s in items if s["case"] == "curve1" and s["axis"] != lr.DIAGNOSTIC_PERIOD]


def test_batched_study_rows_equal_the_per_run_path() -> None:
    """run_specs' batches (the runs of a law, a case and a period as the plants of one batch) give the
    per-run path's rows (liu2021_fetsm.simulate per run), in its order, bit for bit."""
    params = lr.load_robustness_params(overrides={"masses.magnitudes": [0.1, 0.25], "masses.seeds": 2,
                                                  "payloads": [0.1], "disturbance_scales": [1.5]})
    items = _slice(params)
    assert {s["axis"] for s in items} == {"nominal", "masses", "payload", lr.DIAGNOSTIC_LAYER, "disturbance"}
    assert len(lr._parts(items)) == 3  # FETSM, ESM, and FETSM with the diagnostic layer: three batches
    batched = lr.run_specs(items, processes=1)
    per_run = lr.run_specs(items, processes=1, batched=False)
    assert [(r["law"], r["axis"], r["magnitude"], r["seed"]) for r in batched] == [
        (s["law"], s["axis"], s["magnitude"], s["seed"]) for s in items]
    assert json.dumps(batched) == json.dumps(per_run)  # every float's repr, the nominal runs' traces too
    figures = [json.dumps([r["table8"], r["average_error_rad"]]) for r in batched]
    assert len(set(figures)) == len(figures)  # every run differs, so a plant given another's draw would show
    assert inspect.signature(lr.run_study).parameters["batched"].default is True  # unless told otherwise


@pytest.mark.parametrize(("argv", "message"), [
    (["--axes", "masses,bogus"], "unknown axis 'bogus'"),
    (["--seeds", "0"], "0 must be >= 1"),
    (["--seeds", "two"], "'two' is not an integer"),
    (["--config", "/nonexistent.yaml"], "no such file"),
])
def test_cli_refuses_bad_options_before_any_run(tmp_path: Path, argv: list[str], message: str) -> None:
    done = subprocess.run([sys.executable, str(SCRIPT), "--out", str(tmp_path / "out"), *argv],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()
