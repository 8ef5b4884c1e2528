"""Meng 2014 under plant mismatch (rig_experiments.studies.meng2014_robustness, scripts/zju_robustness.py).

The full grid is the script's job (docs/zju.md "## Under plant mismatch"); here the short grid checks
that the study runs each draw on both controllers, that scale 0 is the nominal plant of Table 2, that
the RLSE estimates are set beside the drawn plant's truth, that the batched study (the draws of a
controller and a row as one batch) gives the per-run path's rows, and the script's errors.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import runpy
import subprocess
import sys
from pathlib import Path

import pytest

from plant_nodes.scenarios import draw_scenario
from rig_experiments.studies import meng2014_robustness as mr
from rig_experiments.studies.meng2014_robustness import SHORT, run_case, run_study, summary, true_theta
from rig_experiments.studies.meng2014_zju import ROWS, run_row

SCRIPT = Path(__file__).resolve().parents[3] / "scripts" / "zju_robustness.py"


@pytest.fixture(scope="module")
def cases() -> list[dict]:
    return run_study(SHORT)


def test_scale_zero_is_table_2s_nominal_plant(cases: list[dict]) -> None:
    nominal = [c for c in cases if c["scale"] == 0.0]
    assert {c["controller"] for c in nominal} == {"c1", "c2"} and {c["seed"] for c in nominal} == {0}
    for case in nominal:
        row = run_row(case["controller"], ROWS[1], SHORT.duration_s, SHORT.window_s)
        assert case["e1rms_m"] == row["e1rms_m"] and case["e1M_m"] == row["e1M_m"]


def test_every_draw_runs_both_controllers_on_one_plant_and_is_summarised(cases: list[dict]) -> None:
    drawn = [c for c in cases if c["scale"] == 1.0]
    assert len(drawn) == 2 * SHORT.seeds and drawn[0]["plant"] == drawn[1]["plant"]
    rows = summary(cases)
    assert [(r["scale"], r["draws"]) for r in rows] == [(0.0, 1), (1.0, SHORT.seeds)]
    one = rows[1]
    assert one["c1_wins"] == int(drawn[0]["e1rms_m"] < drawn[1]["e1rms_m"])
    assert one["c1_over_c2_e1rms"] == pytest.approx(drawn[0]["e1rms_m"] / drawn[1]["e1rms_m"], rel=1e-12)
    # The short grid's figures as main produces them (4 s runs, last 2 s; not a Table 2 figure).
    assert drawn[0]["e1rms_m"] == pytest.approx(2.412946915e-4, rel=1e-6)


def test_the_estimates_are_set_beside_the_drawn_plants_truth() -> None:
    case = run_case("c1", ROWS[1], 1.0, 0, SHORT)
    draw = draw_scenario("zju", "mismatch", seed=0, scale=1.0)
    assert case["theta_true"] == true_theta(draw.values)
    assert case["theta_true"]["theta1"] == draw.values["friction.sigma0"]
    assert case["theta_true"]["theta3"] == draw.values["friction.sigma1"] + draw.values["friction.sigma2"]
    assert case["theta_true"]["theta4"] == -draw.values["load.external_force"]
    assert set(case["theta_final"]) == {"theta1", "theta2", "theta3", "theta4"}
    heavy = run_case("c2", ROWS[4], 1.0, 0, SHORT)
    factor = draw.values["load.mass"] / 1.88
    assert heavy["plant"]["load.mass"] == pytest.approx(5.04 * factor, rel=1e-12)  # the load row keeps its load


def test_batched_study_rows_equal_the_per_run_path() -> None:
    """Both rows, the nominal plant and three draws at scale 2 (each controller and row one batch of four
    plants): every row's figures and estimates equal the per-run path's, bit for bit, in its order."""
    config = dataclasses.replace(SHORT, scales=(0.0, 2.0), seeds=3, rows=(ROWS[1], ROWS[4]), duration_s=1.0,
                                 window_s=0.5)
    reported: list[dict] = []
    batched = run_study(config, reported.append)
    per_run = run_study(config, batched=False)
    assert [(c["row"], c["scale"], c["seed"], c["controller"]) for c in batched] == [
        (r.row.name, r.scale, r.seed, r.controller) for r in mr.runs(config)]
    for b, p in zip(batched, per_run, strict=True):  # row by row: a plant given another's draw shows here
        assert json.dumps(b) == json.dumps(p), (b["row"], b["scale"], b["seed"], b["controller"])
    assert len({c["e1rms_m"] for c in batched}) == len(batched)  # every run differs, so a swap would show
    assert reported == batched  # on_case in the study's order
    assert inspect.signature(run_study).parameters["batched"].default is True


def test_the_rig_scenarios_draws_run_one_at_a_time() -> None:
    """The rig scenario's DS1103 delay is not the batch's ideal timing: those runs take the per-run path."""
    assert not mr.batchable(draw_scenario("zju", "rig", seed=0, scale=1.0))
    assert mr.batchable(draw_scenario("zju", "mismatch", seed=0, scale=1.0))
    config = dataclasses.replace(SHORT, scales=(1.0,), scenario="rig", duration_s=0.3, window_s=0.1)
    assert json.dumps(run_study(config)) == json.dumps(run_study(config, batched=False))


def test_the_script_writes_the_study(tmp_path: Path) -> None:
    main = runpy.run_path(str(SCRIPT))["main"]
    assert main(["--short", "--scales", "0,0.5", "--out", str(tmp_path)]) == 0
    document = json.loads((tmp_path / "robustness.json").read_text())
    assert main(["--short", "--scales", "0,0.5", "--per-run", "--out", str(tmp_path / "per_run")]) == 0
    assert json.loads((tmp_path / "per_run" / "robustness.json").read_text()) == document
    assert [r["scale"] for r in document["summary"]] == [0.0, 0.5]
    assert (tmp_path / "robustness.png").stat().st_size > 0
    assert (tmp_path / "robustness_estimates.png").stat().st_size > 0
    assert "C1's final RLSE estimates" in (tmp_path / "robustness.md").read_text()


@pytest.mark.parametrize(("options", "expected"), [
    (["--scales", "0,-1"], "finite numbers >= 0"),
    (["--scales", "a,b"], "not a comma-separated list of numbers"),
    (["--seeds", "0"], "0 must be >= 1"),
    (["--scenario", "nominal"], "invalid choice"),
])
def test_bad_options_are_refused(tmp_path: Path, options: list[str], expected: str) -> None:
    completed = subprocess.run([sys.executable, str(SCRIPT), "--out", str(tmp_path / "o"), *options],
                               capture_output=True, text=True, timeout=120)
    assert completed.returncode == 2 and expected in completed.stderr, completed.stderr
