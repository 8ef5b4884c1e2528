"""Tran 2021 under friction mismatch (scripts/hust_robustness.py, docs/hust.md "Robustness to friction mismatch").

Full runs: the script. Here: the draws and their refusals, a 2 s step and the 1 Hz sine of the three
controllers on the exact copy and one draw at scale 2, checked at the values they produce, the curves
built from them, and the CLI's errors.
"""

from __future__ import annotations

import inspect
import json
import subprocess
import sys
from pathlib import Path

import pytest

from controller_nodes.errors import ParameterError
from rig_experiments.studies import tran2021_hust_robustness as hr

SCRIPT = Path(__file__).resolve().parents[3] / "scripts" / "hust_robustness.py"


def test_draws_are_the_scenarios_friction_and_keep_fst_over_fcl() -> None:
    nominal = hr.nominal_friction()
    assert nominal["lugre.positive.static_force"] == 30.0 and nominal["lugre.negative.static_force"] == 25.0
    d = hr.friction_draw(1, 1.0)
    assert d.keys() == nominal.keys()  # lugre.* only: not the mass nor the valve coefficients
    for side in ("positive", "negative"):
        assert (d[f"lugre.{side}.static_force"] / d[f"lugre.{side}.coulomb_force"]
                == pytest.approx(nominal[f"lugre.{side}.static_force"] / nominal[f"lugre.{side}.coulomb_force"]))
        assert 0.7 <= d[f"lugre.{side}.static_force"] / nominal[f"lugre.{side}.static_force"] <= 1.3
    assert {"cylinder.mass", "valves.coefficient_supply"} <= hr.friction_draw(1, 1.0, "all").keys()
    with pytest.raises(ParameterError, match="each must be > 0"):
        hr.load_robustness_params(overrides={"friction.scales": [-1.0]})
    with pytest.raises(ParameterError, match=r"step_window 6\.0 s must be shorter"):
        hr.load_robustness_params(overrides={"step_window": 6.0})


@pytest.fixture(scope="module")
def runs() -> list[dict]:
    params = hr.load_robustness_params(overrides={"step_duration": 2.0, "step_window": 1.0,
                                                  "friction.scales": [2.0], "friction.seeds": 1})
    return [hr.run_one(s) for s in hr.specs(params) if s["case"].name != hr.SLOW]


def test_short_runs_at_the_values_they_produce(runs: list[dict]) -> None:
    """The tuned variant against MSS on the step and the 1 Hz sine, exact copy and one draw at scale 2."""
    c = hr.curves(runs)
    step = c[f"{hr.STEP}: e_max_ss"]
    assert step[0]["mss"]["median"] == pytest.approx(4.736e-3, rel=1e-3)
    assert step[0]["mss_lugre_tuned"]["median"] == pytest.approx(1.953e-4, rel=1e-3)
    fast = c[f"{hr.FAST}: e_max_ss"]
    assert fast[0]["mss_lugre_tuned"]["median"] == pytest.approx(4.029e-3, rel=1e-3)
    assert fast[1]["mss_lugre_tuned"]["median"] == pytest.approx(6.959e-3, rel=1e-3)
    assert fast[1]["mss"]["median"] == pytest.approx(1.178e-2, rel=1e-3)
    assert fast[1]["tuned_beats_mss"] == 1.0 and fast[1]["tuned_beats_mss_lugre"] == 1.0
    assert c[f"{hr.SLOW}: e_max_ss"][0]["mss"]["median"] is None  # not run here
    assert "| sine 1 Hz: e_max_ss (mm) | 2 | 1 |" in hr.curves_markdown(c)


def test_batched_study_rows_equal_the_per_run_path() -> None:
    """run_study's batches (the draws of a law and a case as the plants of one batch, on two worker processes)
    give the per-run path's rows, in its order, bit for bit; a run with a valve dead time goes per run."""
    params = hr.load_robustness_params(overrides={"step_duration": 1.0, "step_window": 0.5, "friction.scales": [2.0],
                                                  "friction.seeds": 2, "friction.draw": "all"})
    items = [s for s in hr.specs(params) if s["case"].name != hr.SLOW]
    items.append({**items[-1], "seed": 99, "plant": {"valves.dead_time": 0.002}})
    assert not hr.batchable(items[-1]) and all(hr.batchable(s) for s in items[:-1])
    batched = hr.run_specs(items, processes=2)
    per_run = hr.run_specs(items, processes=1, batched=False)
    assert [(r["controller"], r["case"], r["seed"]) for r in batched] == [
        (s["controller"], s["case"].name, s["seed"]) for s in items]
    assert json.dumps(batched) == json.dumps(per_run)  # NaN-safe, every float's repr
    assert inspect.signature(hr.run_study).parameters["batched"].default is True  # unless told otherwise


@pytest.mark.parametrize(("argv", "message"), [
    (["--scales", "0"], "each must be > 0"),
    (["--seeds", "x"], "'x' is not an integer"),
    (["--config", "/nonexistent.yaml"], "no such file"),
])
def test_cli_refuses_bad_options_before_any_run(tmp_path: Path, argv: list[str], message: str) -> None:
    done = subprocess.run([sys.executable, str(SCRIPT), "--out", str(tmp_path / "out"), *argv],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()
