"""Identification of the autarep arm from a bag (issue 19): a real lock-step bag of a drawn plant (the
encoders' quantisation is its sensor error), identified back within the reported intervals with the arm's
model in multiple-shooting form; bad input for autarep refused (exit 2)."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from controller_nodes.reference_params import ReferenceParams
from msgs_bridge.interfaces import rig_interface
from plant_nodes.models.autarep import load_autarep_params
from rig_experiments.identification.autarep import AutarepPredictor
from rig_experiments.identification.config import load_identification_params
from rig_experiments.identification.data import IdentificationInputError, read_recording
from rig_experiments.identification.identify import Identification, identify
from rig_experiments.identification.validation import truth_of as validation_truth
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

SEED = 3  # the mismatch draw (plant_nodes/config/scenarios.yaml ranges)
EXPERIMENT = ReferenceParams(reference="joint_sine", joint="elbow", amplitude=0.3, frequency=0.5)  # the config's
FITTED = ("friction.sigma2", "friction.coulomb_torque")
PINNED = ("friction.sigma0", "friction.sigma1", "friction.static_torque", "friction.stribeck_velocity")


def pinned_overrides() -> dict[str, float]:
    """What the short test bag's plant keeps at the YAML's after the draw (so that the fast fit of FITTED alone
    may hold the others at the YAML's), and the payload the validation pins too."""
    friction = load_autarep_params().friction
    return {**{name: float(getattr(friction, name.split(".")[1])) for name in PINNED}, "robot.payload": 0.0}


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2 s lock-step run of the identification experiment on the drawn plant."""
    plant = yaml.safe_dump({**pinned_overrides(), **AutarepPredictor.NOISE}, default_flow_style=True).strip()
    with free_domain():
        return record_run(tmp_path_factory.mktemp("identification_autarep") / "fit", "autarep", "ctc_pd",
                          EXPERIMENT, 2.0, plant_overrides=plant, scenario_seed=SEED)


@pytest.fixture(scope="module")
def fitted(bag: Path, tmp_path_factory: pytest.TempPathFactory) -> Identification:
    """FITTED only, in at most 15 evaluations."""
    config = fast_config(tmp_path_factory.mktemp("config"), "autarep", 15, FITTED)
    return identify(bag, "autarep", overrides=pinned_overrides(), config=config)


def test_the_drawn_arm_is_identified_within_the_reported_intervals(fitted: Identification, bag: Path) -> None:
    truth = truth_of(bag)
    by_name = estimates_around_truth(fitted, truth)
    assert set(by_name) == set(FITTED)
    assert all(e.identifiable for e in by_name.values())
    # the draw moved the Coulomb level away from the YAML's; its interval excludes the start
    e = by_name["friction.coulomb_torque"]
    assert not e.low <= e.start <= e.high
    assert fitted.result.cost < fitted.result.cost_start
    stats = {p.label: p.statistics() for p in fitted.predictions}
    # the moving elbow at about its encoder's quantisation, 0.10 mrad (step / sqrt(12))
    assert stats["identified"]["elbow"]["rms"] < 2e-4
    assert stats["identified"]["elbow"]["rms"] <= stats["start"]["elbow"]["rms"]


def test_the_validations_truth_is_what_the_plant_ran_with(bag: Path) -> None:
    """The draw, with the run's own plant overrides of it (the plant applies them last)."""
    drawn, ran = truth_of(bag), validation_truth(bag)
    assert set(ran) == set(drawn)
    for name in drawn:
        expected = pinned_overrides().get(name, drawn[name])
        assert ran[name] == expected, name
    assert drawn["robot.payload"] != 0.0 and ran["robot.payload"] == 0.0


def test_every_autarep_fit_says_its_intervals_are_too_narrow(fitted: Identification) -> None:
    """What the validation found (docs/identification.md 'autarep') travels with every fit."""
    assert any("the autarep intervals are too narrow" in note for note in fitted.notes)
    text = fitted.estimates_yaml()
    assert "# caveat: the autarep intervals are too narrow" in text
    assert set(yaml.safe_load(text)) == set(FITTED)  # still a plain override mapping


def test_the_excitation_checks_are_the_arms(bag: Path) -> None:
    params = load_identification_params("autarep")
    interface = rig_interface("autarep")
    recording = read_recording(bag, "autarep", params)
    AutarepPredictor.check_excitation(recording, interface, params)  # the experiment passes
    still = dataclasses.replace(recording, y=np.broadcast_to(recording.y[:1], recording.y.shape).copy())
    with pytest.raises(IdentificationInputError, match=r"no joint moves over 20 mrad \(spans: waist 0.00"):
        AutarepPredictor.check_excitation(still, interface, params)
    elbow = recording.channels.index("elbow")
    one_way = recording.u.copy()
    one_way[:, elbow] = np.abs(one_way[:, elbow]) + 1.0
    with pytest.raises(IdentificationInputError, match="joint elbow: its torque command elbow_torque spans"):
        AutarepPredictor.check_excitation(dataclasses.replace(recording, u=one_way), interface, params)


# ---- bad input -------------------------------------------------------------------------------------
def test_an_autarep_bag_without_its_joint_states_names_the_topic(bag: Path, capsys, tmp_path: Path) -> None:
    broken = copy_bag(bag, tmp_path / "bag", drop=("/autarep/joint_states",))
    code, err = cli(capsys, broken, "--rig", "autarep", "--out", tmp_path / "out")
    assert code == 2 and "lacks the topics" in err and "/autarep/joint_states" in err
    broken = copy_bag(bag, tmp_path / "bag2", drop=("/autarep/command",))
    code, err = cli(capsys, broken, "--rig", "autarep", "--out", tmp_path / "out")
    assert code == 2 and "lacks the topics" in err and "/autarep/command" in err


def test_an_autarep_bag_given_as_hust_is_refused(bag: Path, capsys, tmp_path: Path) -> None:
    code, err = cli(capsys, bag, "--rig", "hust", "--out", tmp_path / "out")
    assert code == 2 and "is a run of rig 'autarep', not of 'hust'" in err
    code, err = cli(capsys, bag, "--rig", "autarep", "--out", tmp_path / "out", "--bounds",
                    "{friction.nosuch: [0.5, 2]}")
    assert code == 2 and "not an estimated parameter" in err


def test_the_autarep_identification_experiment_is_printed() -> None:
    done = subprocess.run([sys.executable, str(SCRIPT), "--rig", "autarep", "--experiment"], capture_output=True,
                          text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    assert "run_experiment.py --rig autarep --controller ctc_pd --reference joint_sine --joint elbow" in done.stdout
    assert "--duration 4" in done.stdout
