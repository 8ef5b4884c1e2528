"""Identification from a bag (issue 19): real bags of the emulator, a drawn plant identified back within its
intervals, another trajectory predicted better than by the nominal model, and every bad input refused."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from controller_nodes.reference_params import ReferenceParams
from msgs_bridge.bags.reader import open_bag
from msgs_bridge.params import parse_yaml
from plant_nodes.models.hust import load_hust_params
from rig_experiments.experiment import ExperimentSpec, validate
from rig_experiments.identification.config import load_identification_params
from rig_experiments.identification.data import read_recording
from rig_experiments.identification.hust import HustPredictor
from rig_experiments.identification.identify import Identification, identify, working_errors
from rig_experiments.identification.report import write_report
from tests.helpers import free_domain
from tests.rig_experiments.identification_support import (
    ROOT,
    SCRIPT,
    cli,
    copy_bag,
    estimates_around_truth,
    fast_config,
    record_run,
    truth_of,
)

pytestmark = pytest.mark.timeout(400)

SEED = 3  # the mismatch draw identified (plant_nodes/config/scenarios.yaml ranges)
NOISE = "{sensors.noise: true}"
EXPERIMENT = ReferenceParams(reference="sine", offset=0.15, amplitude=0.1, frequency=0.25)  # config's experiment
OTHER = ReferenceParams(reference="multistep", targets=(0.1, 0.2, 0.12), times=(0.0, 0.5, 1.0))
CLOSED = ("{segments.kind: [hold], segments.start: [0.0], segments.value: [0.0], segments.frequency: [0.0], "
          "segments.bias: [0.0]}")  # the open-loop programme with both valves closed: nothing moves
VALVE_AREAS = ("valves.coefficient_supply", "valves.coefficient_exhaust")  # a fast fit of these alone


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Three real lock-step runs on the same drawn plant with sensor noise on: the identification experiment,
    another trajectory (other sensor-noise seed too), and a run with the valves closed."""
    root = tmp_path_factory.mktemp("identification")
    runs = {"fit": ("mss_lugre", EXPERIMENT, 2.5, NOISE, ""),
            "other": ("mss_lugre", OTHER, 1.5, "{sensors.noise: true, sensors.seed: 7}", ""),
            "still": ("openloop", OTHER, 1.2, NOISE, CLOSED)}
    with free_domain():
        return {name: record_run(root / name, "hust", controller, reference, duration, plant_overrides=plant,
                                 controller_overrides=law, scenario_seed=SEED)
                for name, (controller, reference, duration, plant, law) in runs.items()}


@pytest.fixture(scope="module")
def fitted(bags: dict[str, Path]) -> Identification:
    return identify(bags["fit"], "hust", validation=[bags["other"]])


def test_the_drawn_plant_is_identified_within_the_reported_intervals(fitted: Identification, bags) -> None:
    truth = truth_of(bags["fit"], "hust")
    by_name = estimates_around_truth(fitted, truth)
    # the bag pins the valves, the mass, the Coulomb and viscous levels: intervals well inside the draw's ranges
    pinned = {"valves.coefficient_supply": 0.02, "valves.coefficient_exhaust": 0.02, "cylinder.mass": 0.05,
              "lugre.positive.viscous": 0.1, "lugre.positive.coulomb_force": 0.25}  # relative half-widths at most
    for name, relative in pinned.items():
        assert by_name[name].identifiable, name
        assert by_name[name].half_width < relative * by_name[name].value, name
    assert fitted.result.cost < 0.05 * fitted.result.cost_start
    # the start (the YAML) is outside the interval of the valve areas: the fit moved them to the truth
    supply = by_name["valves.coefficient_supply"]
    assert not supply.low <= supply.start <= supply.high
    for e in by_name.values():  # nothing is silently unidentifiable
        assert e.identifiable == (e.half_width <= max(abs(e.value), e.resolution))
        assert e.identifiable or any(n.startswith(f"{e.name} is not identifiable") for n in fitted.notes)


def test_the_identified_model_predicts_another_trajectory_better_than_the_nominal(fitted: Identification,
                                                                                   bags) -> None:
    other = [p for p in fitted.predictions if Path(p.bag).parent == bags["other"]]
    stats = {p.label: p.statistics() for p in other}
    for signal in ("position", "p1", "p2"):
        assert stats["identified"][signal]["rms"] < 0.5 * stats["start"][signal]["rms"], signal
    assert stats["identified"]["position"]["rms"] < 5e-4  # m: a few ADC codes, over 46 ms windows


def test_the_report_and_the_estimates_yaml_that_run_experiment_accepts(fitted: Identification, bags,
                                                                        tmp_path: Path) -> None:
    files = write_report(fitted, tmp_path)
    text = files["estimates"].read_text()
    overrides = parse_yaml(text)
    assert set(overrides) == {e.name for e in fitted.result.estimates if not e.signed}
    assert {e.name for e in fitted.result.estimates if e.signed} == {f"calibration.{c}.{term}" for c in ("p1", "p2")
                                                                     for term in ("offset", "gain")}
    assert "# The sensors' calibration errors" in text  # reported, as comments: not plant parameters
    spec = ExperimentSpec(rig="hust", controller="mss", reference=EXPERIMENT, duration=1.0, out=tmp_path / "run",
                          plant_overrides=text)
    validate(spec)  # the plant builds with the estimates (what run_experiment.py --plant-overrides does first)
    assert load_hust_params(overrides=overrides).cylinder.mass == fitted.result.values["cylinder.mass"]
    report = json.loads(files["json"].read_text())
    assert report["bag_complete"] is True and report["fit"]["estimates"]["cylinder.mass"]["identifiable"]
    assert {p["model"] for p in report["predictions"]} == {"start", "identified"}
    assert "not identifiable" in files["markdown"].read_text() or all(e.identifiable for e in fitted.result.estimates)
    for kind in ("fit", "validation_1", "estimates_figure"):
        assert files[kind].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ---- sensor calibration ----------------------------------------------------------------------------
COULOMB = ("lugre.positive.coulomb_force", "lugre.negative.coulomb_force")
CALIBRATED_SENSORS = "{sensors.noise: true, sensors.calibration_error: true, sensors.seed: 3}"


@pytest.fixture(scope="module")
def calibrated_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The identification experiment on the same drawn plant, its sensors with calibration errors (sensor seed 3:
    p1 and p2 read -5.3 and +6.0 kPa off at the atmosphere, with gain errors of -0.8 and -0.1 %; 5.1 N of force
    on the piston in all (o1 A1 - o2 A2), as much as either Coulomb level)."""
    with free_domain():
        return record_run(tmp_path_factory.mktemp("calibrated") / "run", "hust", "mss_lugre", EXPERIMENT, 2.5,
                          plant_overrides=CALIBRATED_SENSORS, scenario_seed=SEED)


def test_the_pressure_sensors_calibration_is_fitted_and_keeps_friction_true(calibrated_bag: Path,
                                                                            tmp_path: Path) -> None:
    truth = truth_of(calibrated_bag, "hust")
    assert truth["calibration.p1.offset"] < -5e3 < 5e3 < truth["calibration.p2.offset"]  # the draw meant here
    calibrated = identify(calibrated_bag, "hust", config=fast_config(tmp_path, "hust", 60))
    plant = {e.name: e for e in calibrated.result.estimates if not e.signed}
    estimates_around_truth(replace(calibrated, result=replace(calibrated.result, estimates=tuple(plant.values()))),
                           truth)
    errors = working_errors(HustPredictor(calibrated.recording, {}, calibrated.params), calibrated.result)
    assert [e.channel for e in errors] == ["p1", "p2"]
    patm = load_hust_params().pneumatics.atmospheric_pressure
    for e in errors:  # each sensor's error at its mean working reading, offset and gain together, pinned
        true = truth[f"calibration.{e.channel}.offset"] + truth[f"calibration.{e.channel}.gain"] * (e.reading - patm)
        print(e, f"true {true:.0f} Pa")
        resolution = calibrated.params.calibration.offset_resolution * calibrated.params.scales.pressure
        assert abs(e.error - true) <= e.half_width < resolution, e  # inside, and known to the offsets' resolution
        assert any(n.startswith(f"the {e.channel} sensor reads") for n in calibrated.notes)
    # the same fit told nothing of the sensors: their errors go into the Coulomb levels, with narrow intervals
    blind = identify(calibrated_bag, "hust", config=fast_config(tmp_path, "hust", 60, calibrated=(), name="blind.yaml"))
    wrong = [e.name for e in blind.result.estimates if e.name in COULOMB and not e.low <= truth[e.name] <= e.high]
    assert wrong, [(e.name, e.value, e.half_width, truth[e.name]) for e in blind.result.estimates]


@pytest.mark.parametrize(("rig", "channel", "expected"), [
    ("hust", "velocity", "calibration.channels: hust predicts ['position', 'p1', 'p2'], not 'velocity'"),
    ("zju", "ps", "calibration.channels: zju predicts ['position', 'velocity', 'pa', 'pb'], not 'ps'"),
    ("autarep", "waist", "calibration.channels: autarep cannot fit the calibration of 'waist' (it can for: none of"),
    ("sandia", "hub_angle", "sandia cannot fit the calibration of 'hub_angle' (it can for: hub_velocity, accel_"),
])
def test_a_calibration_of_a_channel_the_fit_cannot_calibrate_is_refused(bags, capsys, tmp_path: Path, rig: str,
                                                                         channel: str, expected: str) -> None:
    """Refused before the bag is read: the zju, autarep and sandia cases on a hust bag, before the bag's rig is
    checked."""
    config = fast_config(tmp_path, rig, 3, calibrated=(channel,))
    code, err = cli(capsys, bags["fit"], "--rig", rig, "--out", tmp_path / "out", "--config", config)
    assert code == 2 and expected in err, err


# ---- bad input -------------------------------------------------------------------------------------
def test_rigs_not_supported_yet_and_unknown_rigs_are_refused(capsys, tmp_path: Path) -> None:
    for rig in ("two_link", "press"):
        code, err = cli(capsys, tmp_path, "--rig", rig, "--out", tmp_path / "out")
        assert code == 2 and f"not supported for rig '{rig}' yet" in err
    code, err = cli(capsys, tmp_path, "--rig", "nosuch", "--out", tmp_path / "out")
    assert code == 2 and "nosuch" in err


def test_an_unusable_or_missing_out_is_refused_before_reading_the_bag(capsys, tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for args in ((tmp_path, "--rig", "hust", "--out", blocker), (tmp_path, "--rig", "hust")):
        with pytest.raises(SystemExit) as exited:
            cli(capsys, *args)
        assert exited.value.code == 2 and "--out" in capsys.readouterr().err


def test_the_script_runs_on_its_own_and_prints_the_identification_experiment() -> None:
    done = subprocess.run([sys.executable, str(SCRIPT), "--rig", "hust", "--experiment"], capture_output=True,
                          text=True, timeout=120, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert "run_experiment.py --rig hust --controller mss_lugre --reference sine" in done.stdout


def test_a_bag_without_the_needed_topics_names_them(bags, capsys, tmp_path: Path) -> None:
    bag = copy_bag(bags["fit"], tmp_path / "bag", drop=("/hust/pressure/chamber2",))
    code, err = cli(capsys, bag, "--rig", "hust", "--out", tmp_path / "out")
    assert code == 2 and "lacks the topics" in err and "/hust/pressure/chamber2" in err
    assert "/hust/position" not in err.split("that identifying")[0]


def test_a_bag_of_another_rig_is_refused(bags, capsys, tmp_path: Path) -> None:
    metadata = {**open_bag(bags["fit"] / "bag").run_metadata, "rig": "zju"}
    bag = copy_bag(bags["fit"], tmp_path / "bag", metadata=metadata)
    code, err = cli(capsys, bag, "--rig", "hust", "--out", tmp_path / "out")
    assert code == 2 and "is a run of rig 'zju', not of 'hust'" in err


def cut(source: Path, target: Path, fraction: float) -> Path:
    """The bag as a crash leaves it: its MCAP file cut at ``fraction`` of its bytes, no metadata.yaml."""
    target.mkdir()
    mcap = next((source / "bag").glob("*.mcap"))
    data = mcap.read_bytes()
    (target / mcap.name).write_bytes(data[: int(len(data) * fraction)])
    return target


def test_a_bag_cut_short_by_a_crash_is_used_as_far_as_it_is_intact_and_said_so(bags, capsys,
                                                                                tmp_path: Path) -> None:
    bag = cut(bags["fit"], tmp_path / "bag", 0.75)
    code, err = cli(capsys, bag, "--rig", "hust", "--out", tmp_path / "out", "--config",
                    fast_config(tmp_path, "hust", 3, VALVE_AREAS, {name: (0.3, 3.0) for name in VALVE_AREAS}))
    assert code == 0, err
    assert "was cut short" in err and "of intact samples were used" in err
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["bag_complete"] is False and report["bag_damage"]
    # the intact prefix is what was used: the uncut bag's first samples, and fewer of them (how many a cut keeps
    # depends on where the chunks fall, so the figure is the uncut bag's, not a fixed one)
    params = load_identification_params("hust")
    whole, intact = read_recording(bags["fit"], "hust", params), read_recording(bag, "hust", params)
    assert 1.0 < intact.duration < whole.duration and report["duration_s"] == pytest.approx(intact.duration, abs=1e-3)
    assert (intact.y == whole.y[: len(intact.t)]).all()
    assert report["fit"]["estimates"]["valves.coefficient_supply"]["identifiable"]


def test_a_bag_too_short_or_without_excitation_is_refused(bags, capsys, tmp_path: Path) -> None:
    short = cut(bags["fit"], tmp_path / "short", 0.2)
    code, err = cli(capsys, short, "--rig", "hust", "--out", tmp_path / "out")
    assert code == 2 and "s of intact samples, at least 1 s are needed" in err, err
    # a cut may leave one topic a single message (whole chunks survive): that is too short, not a rate error
    single = copy_bag(bags["fit"], tmp_path / "single", lose=("/hust/position", range(1, 10**6)))
    code, err = cli(capsys, single, "--rig", "hust", "--out", tmp_path / "out")
    assert code == 2 and "holds 0.000 s of intact samples, at least 1 s are needed" in err, err
    code, err = cli(capsys, bags["still"], "--rig", "hust", "--out", tmp_path / "out")
    assert code == 2 and "no excitation" in err and "the piston moves over" in err


@pytest.mark.parametrize(("option", "value", "expected"), [
    ("--bounds", "{lugre.sigma0: [2.0, 1.0]}", "bound of 'lugre.sigma0'"),
    ("--bounds", "{lugre.sigma0: [0.5]}", "expected [low, high]"),
    ("--bounds", "{cylinder.stroke: [0.5, 2.0]}", "not an estimated parameter"),
    ("--bounds", "{lugre.sigma0: [0.5, 2.0]", "--bounds is not valid YAML"),
    ("--plant-overrides", "{lugre.nosuch: 1.0}", "unknown parameter 'lugre.nosuch'"),
    ("--plant-overrides", "[1, 2]", "--plant-overrides must be a YAML mapping"),
    ("--command-delay-samples", "-1", "command delay: expected a whole number of samples >= 0, got -1"),
])
def test_a_malformed_override_or_bound_is_refused(bags, capsys, tmp_path: Path, option: str, value: str,
                                                  expected: str) -> None:
    code, err = cli(capsys, bags["fit"], "--rig", "hust", "--out", tmp_path / "out", option, value)
    assert code == 2 and expected in err, err


def test_a_bag_with_missing_samples_or_the_wrong_rate_is_refused(bags, capsys, tmp_path: Path) -> None:
    bag = copy_bag(bags["fit"], tmp_path / "gap", lose=("/hust/position", range(1000, 1010)))
    code, err = cli(capsys, bag, "--rig", "hust", "--out", tmp_path / "out")
    assert code == 2 and "topic /hust/position misses samples: 1 gap(s)" in err
    bag = copy_bag(bags["fit"], tmp_path / "half", lose=("/hust/pressure/chamber1", range(1, 10**6, 2)))
    code, err = cli(capsys, bag, "--rig", "hust", "--out", tmp_path / "out")
    assert code == 2 and "topic /hust/pressure/chamber1 is sampled every 2.32 ms, the rig's period is 1.16 ms" in err


def test_a_hust_bag_given_as_zju_is_refused(bags, capsys, tmp_path: Path) -> None:
    code, err = cli(capsys, bags["fit"], "--rig", "zju", "--out", tmp_path / "out")
    assert code == 2 and "is a run of rig 'hust', not of 'zju'" in err
    # without its run metadata (a real rig's bag), the zju topics it lacks are named
    metadata = {k: v for k, v in open_bag(bags["fit"] / "bag").run_metadata.items() if k not in ("rig", "namespace")}
    bag = copy_bag(bags["fit"], tmp_path / "bag", metadata=metadata)
    code, err = cli(capsys, bag, "--rig", "zju", "--out", tmp_path / "out")
    assert code == 2 and "lacks the topics" in err and "/zju/pressure/chamber_a" in err
