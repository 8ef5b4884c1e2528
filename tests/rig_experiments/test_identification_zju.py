"""Identification of the zju rig from a bag (issue 19): a real lock-step bag of a drawn plant with sensor noise
on, identified back within the reported intervals with the zju model in multiple-shooting form; bad input for
zju refused (exit 2). The hust bags given with --rig zju are refused in test_identification.py."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from controller_nodes.reference_params import ReferenceParams
from plant_nodes.models.zju import load_zju_params
from rig_experiments.identification.identify import Identification, identify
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
    truth = truth_of(bag)
    by_name = estimates_around_truth(fitted, truth)
    assert set(by_name) == set(FITTED)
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
