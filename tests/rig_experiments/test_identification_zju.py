"""Identification of the zju rig from a bag (issue 19): a real lock-step bag of a drawn plant with sensor noise
on, identified back within the reported intervals with the zju model in multiple-shooting form, and with the
sensors' calibration errors drawn, fitted with the plant; bad input for
zju refused (exit 2). The hust bags given with --rig zju are refused in test_identification.py."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from controller_nodes.reference_params import ReferenceParams
from plant_nodes.models.zju import load_zju_params
from rig_experiments.identification.identify import Identification, identify, working_errors
from rig_experiments.identification.zju import ZjuPredictor
from tests.helpers import free_domain
from tests.rig_experiments.identification_support import (
    SCRIPT,
    cli,
    copy_bag,
    estimates_around_truth,
    fast_config,
    record_run,
    truth_of,
)

pytestmark = pytest.mark.timeout(300)

SEED = 3  # the mismatch draw (plant_nodes/config/scenarios.yaml ranges)
EXPERIMENT = ReferenceParams(reference="centred_sine", offset=0.0, amplitude=0.1, frequency=0.5)  # the config's
FITTED = ("friction.sigma2", "friction.alpha_c", "valve.max_area", "valve.null_voltage", "load.mass")
CALIBRATION_TERMS = tuple(f"calibration.{c}.{term}" for c in ("velocity", "pa", "pb") for term in ("offset", "gain"))
PINNED = ("friction.sigma0", "friction.sigma1", "friction.alpha_s", "friction.stribeck_velocity")


def pinned_overrides() -> dict[str, float]:
    """What the short test bag's plant keeps at the YAML's after the draw (so that the fast fit of FITTED
    alone may hold the others at the YAML's), and the load force the validation pins too."""
    friction = load_zju_params().friction
    flat = {name: float(getattr(friction, name.split(".")[1])) for name in PINNED}
    return {**flat, "load.external_force": 0.0}


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2 s lock-step run of the identification experiment on the drawn plant, sensor noise on."""
    plant = yaml.safe_dump({**pinned_overrides(), "sensors.noise": True}, default_flow_style=True).strip()
    with free_domain():
        return record_run(tmp_path_factory.mktemp("identification_zju") / "fit", "zju", "c2", EXPERIMENT, 2.0,
                          plant_overrides=plant, scenario_seed=SEED)


@pytest.fixture(scope="module")
def fitted(bag: Path, tmp_path_factory: pytest.TempPathFactory) -> Identification:
    """FITTED only, in at most 20 evaluations."""
    config = fast_config(tmp_path_factory.mktemp("config"), "zju", 20, FITTED)
    return identify(bag, "zju", overrides={"load.external_force": 0.0}, config=config)


def test_the_drawn_plant_is_identified_within_the_reported_intervals(fitted: Identification, bag: Path) -> None:
    truth = truth_of(bag, "zju")  # the sensors' calibration errors are off: their terms' truth is 0
    by_name = estimates_around_truth(fitted, truth)
    assert set(by_name) == {*FITTED, *CALIBRATION_TERMS}
    assert all(e.identifiable for e in by_name.values())
    # the draw moved the valve's null and the mass away from the YAML; the intervals exclude the start
    for name in ("valve.null_voltage", "load.mass"):
        e = by_name[name]
        assert not e.low <= e.start <= e.high, name
    assert fitted.result.cost < 0.05 * fitted.result.cost_start
    stats = {p.label: p.statistics() for p in fitted.predictions}
    for signal in ("position", "velocity", "pa", "pb"):
        assert stats["identified"][signal]["rms"] < 0.5 * stats["start"][signal]["rms"], signal
    # at the noise floor: 15 um, 0.3 mm/s, 500 Pa (plant_nodes/config/zju.yaml sensors)
    assert stats["identified"]["position"]["rms"] < 3e-5
    assert stats["identified"]["velocity"]["rms"] < 6e-4


@pytest.fixture(scope="module")
def calibrated_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The same run with the sensors' calibration errors drawn (sensor seed 0: -9.2 and -9.7 kPa on the chambers,
    -2.3 mm/s on the velocity output)."""
    plant = yaml.safe_dump({**pinned_overrides(), "sensors.noise": True, "sensors.calibration_error": True},
                           default_flow_style=True).strip()
    with free_domain():
        return record_run(tmp_path_factory.mktemp("identification_zju_calibrated") / "fit", "zju", "c2", EXPERIMENT,
                          2.0, plant_overrides=plant, scenario_seed=SEED)


def test_the_sensors_calibration_is_fitted_with_the_plant(calibrated_bag: Path,
                                                          tmp_path_factory: pytest.TempPathFactory) -> None:
    truth = truth_of(calibrated_bag, "zju")
    root = tmp_path_factory.mktemp("config_calibrated")
    fit = identify(calibrated_bag, "zju", overrides={"load.external_force": 0.0},
                   config=fast_config(root, "zju", 20, FITTED))
    by_name = {e.name: e for e in fit.result.estimates}
    assert set(by_name) == {*FITTED, *CALIBRATION_TERMS}
    # every true value within two half-widths and most inside (a 95 % interval may miss one of eleven)
    misses = [n for n, e in by_name.items() if not e.low <= truth[n] <= e.high]
    assert all(abs(by_name[n].value - truth[n]) < 2.0 * by_name[n].half_width for n in by_name), misses
    assert len(misses) <= 1, misses
    predictor = ZjuPredictor(fit.recording, {"load.external_force": 0.0}, fit.params)
    # a model's window starts guessed under the fitted values, calibration terms and all (what predicting a
    # validation bag with the identified model does first)
    assert predictor.problem(fit.result.values).nuisance_start.size == predictor.windows * len(predictor.NODES)
    errors = working_errors(predictor, fit.result)  # what each sensor reads off where it works
    assert [e.channel for e in errors] == ["velocity", "pa", "pb"]
    for error in errors:
        channel = error.channel
        arm = error.reading - predictor.calibration_reference(channel)
        true = truth[f"calibration.{channel}.offset"] + arm * truth[f"calibration.{channel}.gain"]
        assert abs(error.error - true) <= error.half_width, (error, true)
    identified = {p.label: p.statistics() for p in fit.predictions}["identified"]
    assert identified["pa"]["rms"] < 550.0 and identified["pb"]["rms"] < 550.0  # the 500 Pa noise
    assert identified["velocity"]["rms"] < 3.3e-4  # its 0.3 mm/s noise
    # the same bag without the calibration: the offsets go into the plant, most intervals miss the truth
    plain = identify(calibrated_bag, "zju", overrides={"load.external_force": 0.0},
                     config=fast_config(root, "zju", 20, FITTED, calibrated=[], name="plain.yaml"))
    outside = [e.name for e in plain.result.estimates if not e.low <= truth[e.name] <= e.high]
    assert len(outside) >= 3, outside
    assert {p.label: p.statistics() for p in plain.predictions}["identified"]["pa"]["rms"] > 2000.0


def test_a_profile_interval_is_given_where_asked_and_stands_for_the_linearised_one(
        bag: Path, capsys, tmp_path: Path) -> None:
    config = fast_config(tmp_path, "zju", 20, FITTED, calibrated=[])
    code, err = cli(capsys, bag, "--rig", "zju", "--out", tmp_path / "out", "--config", config,
                    "--plant-overrides", "{load.external_force: 0.0}", "--profile", "valve.null_voltage")
    assert code == 0, err
    assert "valve.null_voltage's profile interval is [" in err
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    null = report["fit"]["estimates"]["valve.null_voltage"]
    profile = null["profile"]
    assert profile is not None and not (profile["open_low"] or profile["open_high"])
    # a well-determined parameter: the cost is near quadratic, so the profile is near the linearised interval
    assert profile["low"] == pytest.approx(null["low"], abs=0.2 * null["half_width"])
    assert profile["high"] == pytest.approx(null["high"], abs=0.2 * null["half_width"])
    assert profile["low"] <= truth_of(bag)["valve.null_voltage"] <= profile["high"]
    assert report["fit"]["estimates"]["load.mass"]["profile"] is None  # only where asked
    assert "(profile [" in (tmp_path / "out" / "estimates.yaml").read_text()


def test_a_profile_of_a_parameter_not_fitted_is_refused_before_the_bag_is_read(capsys, tmp_path: Path) -> None:
    code, err = cli(capsys, tmp_path / "no_such_bag", "--rig", "zju", "--out", tmp_path / "out", "--profile",
                    "cylinder.stroke")
    assert code == 2 and "--profile: 'cylinder.stroke' is not fitted (fitted: friction.sigma0" in err, err


# ---- bad input -------------------------------------------------------------------------------------
def test_a_zju_bag_without_a_needed_topic_names_it(bag: Path, capsys, tmp_path: Path) -> None:
    broken = copy_bag(bag, tmp_path / "bag", drop=("/zju/pressure/chamber_b",))
    code, err = cli(capsys, broken, "--rig", "zju", "--out", tmp_path / "out")
    assert code == 2 and "lacks the topics" in err and "/zju/pressure/chamber_b" in err


def test_a_zju_bag_given_as_hust_is_refused(bag: Path, capsys, tmp_path: Path) -> None:
    code, err = cli(capsys, bag, "--rig", "hust", "--out", tmp_path / "out")
    assert code == 2 and "is a run of rig 'zju', not of 'hust'" in err


def test_a_bound_of_a_zju_parameter_not_fitted_is_refused(bag: Path, capsys, tmp_path: Path) -> None:
    code, err = cli(capsys, bag, "--rig", "zju", "--out", tmp_path / "out", "--bounds", "{cylinder.area: [0.5, 2]}")
    assert code == 2 and "not an estimated parameter" in err
    code, err = cli(capsys, bag, "--rig", "zju", "--out", tmp_path / "out", "--plant-overrides", "{valve.nosuch: 1}")
    assert code == 2 and "unknown parameter 'valve.nosuch'" in err


def test_the_zju_identification_experiment_is_printed() -> None:
    done = subprocess.run([sys.executable, str(SCRIPT), "--rig", "zju", "--experiment"], capture_output=True,
                          text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    assert "run_experiment.py --rig zju --controller c2 --reference centred_sine" in done.stdout
    assert "--duration 4" in done.stdout
