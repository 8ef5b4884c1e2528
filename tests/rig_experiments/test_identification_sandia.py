"""Identification of the sandia beam from a bag (issue 19): a real lock-step bag of a drawn beam with sensor noise
on, its physical parameters identified back within the reported intervals from the tip accelerometer, encoder and
tachometer (never the ground truth), the modal frequencies derived and cross-checked against the bag's spectrum;
bad input for sandia refused (exit 2)."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest
import yaml

from controller_nodes.reference_params import ReferenceParams
from msgs_bridge.bags.reader import open_bag
from plant_nodes.models.sandia import load_sandia_params
from plant_nodes.sensors.sandia import analog_bank
from rig_experiments.identification.config import load_identification_params
from rig_experiments.identification.data import read_recording
from rig_experiments.identification.identify import Identification, identify
from rig_experiments.identification.report import write_report
from rig_experiments.identification.sandia import SandiaPredictor, modal_properties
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

pytestmark = pytest.mark.timeout(400)

SEED = 3  # the mismatch draw (plant_nodes/config/scenarios.yaml: E, damping ratio, hub inertia, Kt, tip mass)
SLEW = ReferenceParams(reference="multistep", targets=(0.8, 0.1), times=(0.0, 1.5))  # the config's, shortened
STILL = ReferenceParams(reference="step", target=0.0)  # the hub held where it starts: nothing rings


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Real lock-step runs on the drawn beam, noise on: two slews of the SMC (3 s), and the hub held still."""
    root = tmp_path_factory.mktemp("identification_sandia")
    runs = {"fit": ("smc", SLEW, 3.0), "still": ("pid", STILL, 1.5)}
    with free_domain():
        return {name: record_run(root / name, "sandia", controller, reference, duration,
                                 plant_overrides="{sensors.noise: true}", scenario_seed=SEED)
                for name, (controller, reference, duration) in runs.items()}


@pytest.fixture(scope="module")
def fitted(bags: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> Identification:
    """At most 40 evaluations (20 left this 3 s bag's E 0.15 % off, outside its interval; 40 brought every
    true value inside)."""
    return identify(bags["fit"], "sandia", config=fast_config(tmp_path_factory.mktemp("config"), "sandia", 40))


def test_the_drawn_beam_is_identified_within_the_reported_intervals(fitted: Identification,
                                                                    bags: dict[str, Path]) -> None:
    truth = truth_of(bags["fit"])
    by_name = estimates_around_truth(fitted, truth)
    assert set(by_name) == {"beam.youngs_modulus", "beam.damping_ratio", "hub.inertia", "motor.torque_constant",
                            "tip.mass"}
    assert all(e.identifiable for e in by_name.values())
    # the draw moved E by -2.5 % and the damping by -15 % (seed 3): the intervals exclude the YAML's values
    for name in ("beam.youngs_modulus", "beam.damping_ratio"):
        e = by_name[name]
        assert not e.low <= e.start <= e.high, name
    stats = {p.label: p.statistics() for p in fitted.predictions}
    for channel in ("hub_angle", "hub_velocity", "accel_tangential"):
        assert stats["identified"][channel]["rms"] < 0.7 * stats["start"][channel]["rms"], channel
    # at the noise floor: 0.02 m/s^2 and 2 mrad/s (plant_nodes/config/sandia.yaml sensors)
    assert stats["identified"]["accel_tangential"]["rms"] < 0.025
    assert stats["identified"]["hub_velocity"]["rms"] < 0.0025


def test_the_modes_are_derived_and_the_spectrum_agrees(fitted: Identification, bags: dict[str, Path]) -> None:
    truth = truth_of(bags["fit"])
    true_modes = modal_properties(load_sandia_params(overrides=truth))
    modes = fitted.extras["json"]["modes"]
    for row in modes:
        f_true, zeta_true = true_modes[row["kind"]][row["mode"] - 1]
        assert abs(row["hz"] - f_true) <= row["hz_half_width"], row
        assert abs(row["zeta"] - zeta_true) <= row["zeta_half_width"], row
    for peak in fitted.extras["json"]["spectral_peaks"]:  # an independent estimate from the same bag
        assert abs(peak["peak_hz"] - peak["model_hz"]) < 2 * peak["resolution_hz"], peak


def test_the_report_holds_the_modes_and_the_estimates_are_plant_overrides(fitted: Identification,
                                                                          tmp_path: Path) -> None:
    files = write_report(fitted, tmp_path / "out")
    overrides = yaml.safe_load(files["estimates"].read_text())
    plant = load_sandia_params(overrides=overrides)  # a valid --plant-overrides of the sandia rig
    assert plant.beam.youngs_modulus == overrides["beam.youngs_modulus"]
    assert "free_hub 1:" in files["estimates"].read_text()
    text = files["markdown"].read_text()
    assert "## Modes (derived from the estimates)" in text and "Frequency-domain cross-check" in text
    data = json.loads(files["json"].read_text())
    assert len(data["rig_specific"]["modes"]) == 6
    assert files["fit"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ---- bad input -------------------------------------------------------------------------------------
def test_a_bag_without_the_accelerometer_names_it(bags, capsys, tmp_path: Path) -> None:
    broken = copy_bag(bags["fit"], tmp_path / "bag", drop=("/sandia/tip/imu",))
    code, err = cli(capsys, broken, "--rig", "sandia", "--out", tmp_path / "out")
    assert code == 2 and "lacks the topics" in err and "/sandia/tip/imu" in err


def test_a_bag_of_another_rig_given_as_sandia_is_refused(bags, capsys, tmp_path: Path) -> None:
    metadata = {**open_bag(bags["fit"] / "bag").run_metadata, "rig": "hust"}
    relabelled = copy_bag(bags["fit"], tmp_path / "bag", metadata=metadata)
    code, err = cli(capsys, relabelled, "--rig", "sandia", "--out", tmp_path / "out")
    assert code == 2 and "is a run of rig 'hust', not of 'sandia'" in err
    code, err = cli(capsys, bags["fit"], "--rig", "hust", "--out", tmp_path / "out")
    assert code == 2 and "is a run of rig 'sandia', not of 'hust'" in err


def test_a_bag_without_excitation_is_refused(bags, capsys, tmp_path: Path) -> None:
    code, err = cli(capsys, bags["still"], "--rig", "sandia", "--out", tmp_path / "out")
    assert code == 2 and "no excitation" in err and "hub turns over" in err


def test_the_sandia_identification_experiment_is_printed() -> None:
    done = subprocess.run([sys.executable, str(SCRIPT), "--rig", "sandia", "--experiment"], capture_output=True,
                          text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    assert "run_experiment.py --rig sandia --controller smc --reference multistep" in done.stdout
    assert "--duration 6" in done.stdout


def test_the_tachometer_and_accelerometer_calibration_maps_both_ways(bags, tmp_path: Path) -> None:
    """With the beam's analog channels calibrated (off by default): their references are the bottoms of their
    ranges, a reading mapped back and forth is itself, and the validation's truth is the drawn error."""
    config = fast_config(tmp_path, "sandia", 3, calibrated=("hub_velocity", "accel_tangential"))
    params = load_identification_params("sandia", config)
    predictor = SandiaPredictor(read_recording(bags["fit"], "sandia", params), {}, params)
    sensors = load_sandia_params().sensors
    assert predictor.calibration_reference("hub_velocity") == sensors.tachometer.range_low
    assert predictor.calibration_reference("accel_tangential") == sensors.accel_tangential.range_low
    offsets, gains = np.array([0.0, 0.07, -0.5]), np.array([0.0, 0.002, -0.004])
    back = predictor.as_read(predictor.true_values(predictor.measured, offsets, gains), offsets, gains)
    assert np.allclose(back, predictor.measured, rtol=0.0, atol=1e-12)
    drawn = load_sandia_params(overrides={"sensors.calibration_error": True, "sensors.seed": 3})
    truth = SandiaPredictor.true_calibration(asdict(drawn))
    bank = analog_bank(drawn.sensors, np.random.default_rng(3))
    assert truth["calibration.hub_velocity.offset"] == bank.offset[0] != 0.0
    assert truth["calibration.accel_tangential.gain"] == bank.gain_error[1] != 0.0
