"""Ali 2021 under friction mismatch and payload (scripts/autarep_robustness.py, docs/autarep.md "Robustness").

Full runs: the script. Here: the friction draws and their refusals, a short configuration (1.5 s elbow
step, 3 s waist sine, one draw at scale 2) whose figures are checked at the values it produces, the
advantage table built from it, and the CLI's errors.
"""

from __future__ import annotations

import inspect
import json
import subprocess
import sys
from pathlib import Path

import pytest

from controller_nodes.errors import ParameterError
from rig_experiments.studies import ali2021_autarep_robustness as ar

pytest.importorskip("pinocchio")

SCRIPT = Path(__file__).resolve().parents[3] / "scripts" / "autarep_robustness.py"
SHORT = {"friction.scales": [2.0], "friction.seeds": 1, "payloads": [0.0], "step_duration": 1.5,
         "sine_duration": 3.0}


def test_friction_draws_are_the_scenarios_friction_within_its_scaled_ranges() -> None:
    nominal = ar.nominal_friction()
    assert nominal["friction.static_torque"] == 8.875 and nominal["friction.sigma0"] == 2750.0  # Ali Table 1
    for seed in range(6):
        d = ar.friction_draw(seed, 2.0)
        assert d.keys() == nominal.keys()  # friction only: no torque constant, no payload
        for key in ("friction.sigma0", "friction.sigma1", "friction.sigma2", "friction.static_torque"):
            assert 0.7 ** 2 <= d[key] / nominal[key] <= 1.3 ** 2  # scenarios.yaml's +-30 %, a factor f -> f ** 2
        assert d["friction.static_torque"] / d["friction.coulomb_torque"] == pytest.approx(8.875 / 6.975275)
    everything = ar.friction_draw(0, 1.0, "all")
    assert "actuators.torque_constant" in everything and "robot.payload" not in everything
    with pytest.raises(ParameterError, match="each must be > 0"):
        ar.load_robustness_params(overrides={"friction.scales": [0.0, 1.0]})
    with pytest.raises(ParameterError, match="draw"):
        ar.load_robustness_params(overrides={"friction.draw": "bogus"})
    with pytest.raises(ParameterError, match="payloads"):
        ar.load_robustness_params(overrides={"payloads": [-0.5]})


def test_batched_study_rows_equal_the_per_run_path() -> None:
    """run_specs' batches (the draws of a law and a case, with and without the payload, as the plants of one
    batch) give the per-run path's rows (ali2021_autarep.simulate per run), in its order, bit for bit."""
    params = ar.load_robustness_params(overrides={**SHORT, "friction.seeds": 2, "friction.draw": "all",
                                                  "payloads": [0.0, 1.0]})
    items = ar.specs(params)
    assert len(ar._parts(items)) == 4  # two laws x two cases
    batched = ar.run_specs(items, processes=1)
    per_run = ar.run_specs(items, processes=1, batched=False)
    assert [(r["law"], r["case"], r["magnitude"], r["seed"], r["payload"]) for r in batched] == [
        (s["law"], s["case"].name, s["magnitude"], s["seed"], s["payload"]) for s in items]
    assert json.dumps(batched) == json.dumps(per_run)  # every float's repr
    figures = [json.dumps(r["metrics"]) for r in batched]
    assert len(set(figures)) == len(figures)  # every run differs, so a plant given another's draw would show
    assert inspect.signature(ar.run_study).parameters["batched"].default is True  # unless told otherwise


@pytest.fixture(scope="module")
def runs() -> list[dict]:
    return ar.run_study(ar.load_robustness_params(overrides=SHORT), processes=1)


def test_short_study_figures_at_the_values_they_produce(runs: list[dict]) -> None:
    """Exact copy: compensation settles the elbow step faster (0.950 vs 1.082 s) and cuts the sine's
    max error 3.4x; with the plant's friction drawn at scale 2 (seed 0: the Stribeck level 0.50x) the
    sine's advantage shrinks to 1.19x."""
    adv = ar.advantage(runs)["payload 0 kg"]
    step = adv["elbow step: settling_time_s"]
    assert step[0]["ismc_lugre"]["median"] == pytest.approx(0.950, abs=1e-9)
    assert step[0]["ismc"]["median"] == pytest.approx(1.082, abs=1e-9)
    sine = adv["base sine: max_error_rad"]
    assert [r["magnitude"] for r in sine] == [0.0, 2.0]
    assert sine[0]["ratio"]["median"] == pytest.approx(3.417, rel=1e-3)
    assert sine[1]["ratio"]["median"] == pytest.approx(1.186, rel=1e-3)
    assert sine[1]["compensation_better"] == 1.0 and ar.lost_from(sine) is None
    mismatched = next(r for r in runs if r["magnitude"] == 2.0)
    assert mismatched["plant"]["friction.static_torque"] == pytest.approx(4.473, rel=1e-3)
    points = sorted(ar.level_points(runs, "base sine", "max_error_rad"), key=lambda p: p["magnitude"])
    assert [p["level"] for p in points] == pytest.approx([1.0, 4.473 / 8.875], rel=1e-3)
    assert points[1]["ratio"] == pytest.approx(1.186, rel=1e-3)
    assert "| base sine: max_error_rad (mrad) | 2 | 1 |" in ar.advantage_markdown(ar.advantage(runs))


def test_a_compensated_run_that_never_settles_counts_as_lost() -> None:
    def run(law: str, settling: float | None) -> dict:
        return {"law": law, "case": "elbow step", "magnitude": 3.0, "seed": 0, "payload": 1.0,
                "metrics": {"settling_time_s": settling}}

    [row] = ar.advantage([run("ismc_lugre", None), run("ismc", 0.95)])["payload 1 kg"]["elbow step: settling_time_s"]
    assert row["ratio"]["median"] == 0.0 and row["compensation_better"] == 0.0
    assert row["never_settled"] == {"ismc_lugre": 1, "ismc": 0}


@pytest.mark.parametrize(("argv", "message"), [
    (["--scales", "1,0"], "each must be > 0"),
    (["--scales", "a"], "not a comma-separated list of numbers"),
    (["--seeds", "-1"], "-1 must be >= 1"),
    (["--processes", "1.5"], "'1.5' is not an integer"),
])
def test_cli_refuses_bad_options_before_any_run(tmp_path: Path, argv: list[str], message: str) -> None:
    done = subprocess.run([sys.executable, str(SCRIPT), "--out", str(tmp_path / "out"), *argv],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()
