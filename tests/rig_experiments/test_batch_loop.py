"""Closed loops on a rig's batch form: every plant's result equals run_closed_loop's for its parameters, bit for bit."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from controller_nodes.registry import make_controller
from msgs_bridge.errors import ParameterError
from plant_nodes.errors import PlantDivergedError
from plant_nodes.rig import Rig
from plant_nodes.scenarios import draw_scenario
from rig_experiments.batch_loop import run_closed_loops
from rig_experiments.closed_loop import ClosedLoopResult, run_closed_loop
from rig_experiments.studies import tran2021_hust as th
from rig_experiments.studies import tran2021_hust_robustness as hr

N_PERIODS = 2500  # 2.9 s of the hust rig: the step's rise and standstill, most of a 1 Hz sine's three periods
STROKE_M = 0.3  # config/hust.yaml's cylinder.stroke
SINE = th.Case("sine 1 Hz", "sine", 1.0, 3.0)
STEP = th.Case("step 0.25 m", "step", 0.25, 3.0)
# a plant that diverges in its fifth period: one RK4 step per period on a 0.1 ml cap-side dead volume
DIVERGING = {"integrator.max_substep": 0.00116, "cylinder.dead_volume_cap": 1e-7}
DIVERGED_PERIOD = 4
# N m; drive limits below the about 64 and 16 N m the laws hold the arm with on liu2021's first case: the clamp acts
TORQUE_LIMITS_NM = [40.0, 10.0]
DISTURBANCE_PEAK_S = 6.0  # s; Table 5's Gaussian peaks at 5 s (liu2021's curve 1): a run past it


def _plants(rig: str = "hust") -> list[dict[str, Any]]:
    """The nominal plant and three mismatch draws (friction only, at scale 2, and everything at scale 1), with
    noisy sensors seeded per plant."""
    draws = ([{}, hr.friction_draw(1, 2.0), hr.friction_draw(2, 2.0), hr.friction_draw(3, 1.0, "all")]
             if rig == "hust" else [{}, *(draw_scenario(rig, "mismatch", s, 1.0).overrides for s in (1, 2))])
    return [{"sensors.noise": True, "sensors.calibration_error": True, "sensors.seed": 10 + i, **d}
            for i, d in enumerate(draws)]


def assert_same(batch: ClosedLoopResult, single: ClosedLoopResult, truth_names: Any = None) -> None:
    """Every array of the two results equal, bit for bit; the truth of ``truth_names`` (default: all)."""
    for name in ("t", "y", "r", "u", "measurement"):
        assert_array_equal(getattr(batch, name), getattr(single, name), err_msg=name, strict=True)
    names = single.truth.keys() if truth_names is None else truth_names
    assert set(batch.truth) == set(names)
    for name in names:
        assert_array_equal(batch.truth[name], single.truth[name], err_msg=name, strict=True)
    assert batch.signals.keys() == single.signals.keys()
    for name, values in single.signals.items():
        assert_array_equal(batch.signals[name], values, err_msg=name, strict=True)
    assert batch.stats == single.stats


def _single(rig: str, law: str, overrides: Mapping[str, Any], case: Any, n: int = N_PERIODS) -> ClosedLoopResult:
    built = Rig.build(rig, overrides=overrides)
    reference = case.reference(built.params.cylinder.stroke) if rig == "hust" else case
    return run_closed_loop(built, make_controller(rig, law), reference, n_periods=n)


@pytest.mark.parametrize("law", ["mss", "mss_lugre"])
@pytest.mark.parametrize("case", [SINE, STEP], ids=["sine", "step"])
def test_hust_plants_equal_their_single_loops(law: str, case: th.Case) -> None:
    plants = _plants()
    results = run_closed_loops("hust", [make_controller("hust", law) for _ in plants], case.reference(STROKE_M),
                               n_periods=N_PERIODS, plant_overrides=plants)
    assert len(results) == len(plants)
    for result, overrides in zip(results, plants, strict=True):
        assert_same(result, _single("hust", law, overrides, case))
    assert not np.array_equal(results[0].y, results[1].y)  # the plants differ, and so do their runs


def test_mixed_laws_and_references_in_one_batch() -> None:
    """Each plant its own law and reference (the batch shares one period, nothing else)."""
    laws, cases = ["mss", "mss_lugre_tuned", "mss_lugre"], [SINE, STEP, STEP]
    plants = _plants()[:3]
    references = [c.reference(STROKE_M) for c in cases]
    results = run_closed_loops("hust", [make_controller("hust", law) for law in laws], references,
                               n_periods=500, plant_overrides=plants)
    for result, law, case, overrides in zip(results, laws, cases, plants, strict=True):
        assert_same(result, _single("hust", law, overrides, case, 500))


def test_a_channel_the_sensors_lack_is_read_from_the_truth_as_run_closed_loop_reads_it() -> None:
    """MSS on the measured velocity (an oracle study's law): hust's sensors give none, the truth does."""
    overrides = {"velocity.estimator": "measured"}
    plants = _plants()[:2]
    laws = [make_controller("hust", "mss", overrides) for _ in plants]
    assert "velocity" in [c.name for c in laws[0].spec.inputs]
    results = run_closed_loops("hust", laws, STEP.reference(STROKE_M), n_periods=500, plant_overrides=plants,
                               x0=None)
    for result, o in zip(results, plants, strict=True):
        built = Rig.build("hust", overrides=o)
        single = run_closed_loop(built, make_controller("hust", "mss", overrides), STEP.reference(STROKE_M),
                                 n_periods=500, x0=None)
        assert_same(result, single)


def test_zju_plants_equal_their_single_loops() -> None:
    """zju's timed sensors (a scripted position fault in one plant) and its batch's truth signals."""
    from plant_nodes.models.zju_batch import TRUTH_NAMES
    from rig_experiments.studies.meng2014_zju import Row

    plants = _plants("zju")
    plants[1].update({"sensors.position_fault_step": 0.002, "sensors.position_fault_start": 0.3,
                      "sensors.position_fault_end": 0.6})
    reference = Row("sine", "sine", 3.14, 1.88).reference()
    results = run_closed_loops("zju", [make_controller("zju", "c1") for _ in plants], reference, n_periods=1000,
                               plant_overrides=plants)
    for result, overrides in zip(results, plants, strict=True):
        assert_same(result, _single("zju", "c1", overrides, reference, 1000), TRUTH_NAMES)


def _liu_runs(case: str, period: float) -> tuple[Any, dict[str, Any], dict[str, Any], tuple[float, ...]]:
    """liu2021_fetsm.simulate's pieces of ``case`` at ``period``: the reference, law and plant overrides, start."""
    from rig_experiments.studies import liu2021_fetsm as fs

    study = fs.load_study_params()
    return (fs.reference(study, case), {"period": period, "velocity.estimator": study.velocity},
            {**fs.plant_overrides(study, case), "period": period}, tuple(study.case(case).start))


@pytest.mark.parametrize("law", ["fetsm", "esm"])
def test_two_link_plants_equal_their_single_loops(law: str) -> None:
    """The arm as liu2021_fetsm.simulate runs it (torques as computed, a period override, the study's
    diagnostic one, a tuple start): Table 5's time-dependent disturbances (each plant's from its own time, one
    plant's scaled), the models' torque clamp (one plant's drives weaker), the mismatch draws' masses. The
    encoders are noise-free (nothing to seed); one plant gets a coarser one."""
    from plant_nodes.models.two_link_batch import TRUTH_NAMES
    from rig_experiments.studies import liu2021_fetsm as fs
    from rig_experiments.studies import liu2021_fetsm_robustness as lr

    case = fs.CASES[0]
    reference, law_overrides, base, start = _liu_runs(case, lr.load_robustness_params().diagnostics.period)
    study = fs.load_study_params()
    plants = [base, *({**base, **draw_scenario("two_link", "mismatch", s, 1.0).overrides} for s in (1, 2)),
              {**base, **lr.disturbance_scaled(study, case, 2.0), "encoders.counts_per_rev": 4096},
              {**base, "actuator.torque_max": TORQUE_LIMITS_NM}]
    n = round(DISTURBANCE_PEAK_S / base["period"])
    laws = [make_controller("two_link", law, law_overrides) for _ in plants]
    results = run_closed_loops("two_link", laws, reference, n_periods=n, plant_overrides=plants, x0=start,
                               actuator="ideal")
    for result, overrides in zip(results, plants, strict=True):
        single = run_closed_loop(Rig.build("two_link", overrides=overrides, actuator="ideal"),
                                 make_controller("two_link", law, law_overrides), reference, n_periods=n, x0=start)
        assert_same(result, single, TRUTH_NAMES)
    assert not np.array_equal(results[0].truth["disturbance1"], results[3].truth["disturbance1"])
    assert np.abs(results[0].truth["disturbance1"]).max() > 0.0  # the disturbance acts in the window
    assert (np.abs(results[4].u) > TORQUE_LIMITS_NM).any(axis=0).all()  # the model clamped both joints' torques


def test_two_link_plants_from_their_own_starts() -> None:
    """A list of one (q1, q2) start per plant, each plant's the single loop's from it."""
    from rig_experiments.studies import liu2021_fetsm as fs

    reference, law_overrides, base, start = _liu_runs(fs.CASES[0], 0.001)
    starts = [start, tuple(q + 0.01 for q in start)]
    laws = [make_controller("two_link", "fetsm", law_overrides) for _ in starts]
    results = run_closed_loops("two_link", laws, reference, n_periods=500, plant_overrides=[base] * 2, x0=starts,
                               actuator="ideal")
    for result, x0 in zip(results, starts, strict=True):
        single = run_closed_loop(Rig.build("two_link", overrides=base, actuator="ideal"),
                                 make_controller("two_link", "fetsm", law_overrides), reference, n_periods=500,
                                 x0=x0)
        assert_same(result, single, results[0].truth.keys())
    assert results[0].truth["q1"][0] != results[1].truth["q1"][0]


@pytest.mark.parametrize("run", ["ismc_lugre", "ctc_pd_lugre"])
def test_autarep_plants_equal_their_single_loops(run: str) -> None:
    """The arm as ali2021_autarep.simulate runs it (torques as computed, from q = 0): friction and full mismatch
    draws, a payload, the tool accelerometer on with its noise seeded per plant (its truth needs each plant's
    kinematics; the laws read the encoders only), the start a number for every joint."""
    from controller_nodes.joint_references import JointLimits
    from rig_experiments.studies import ali2021_autarep as aa
    from rig_experiments.studies import ali2021_autarep_robustness as ar

    noisy = {"sensors.accelerometer.enabled": True, "sensors.accelerometer.noise": True}
    draws = [{}, ar.friction_draw(1, 1.0), {**ar.friction_draw(2, 2.0, "all"), "robot.payload": 1.0}]
    plants = [{**d, **noisy, "sensors.seed": 10 + i} for i, d in enumerate(draws)]
    model = Rig.build("autarep", actuator="ideal").model
    case = aa.Case("elbow step", "step", 2, aa.ERROR_TIME_S)
    reference = case.reference(JointLimits(aa.JOINTS, tuple(model.lower), tuple(model.upper)))
    controller, overrides = aa.RUNS[run]
    laws = [make_controller("autarep", controller, overrides) for _ in plants]
    n = round(case.duration_s / laws[0].spec.period_s)
    results = run_closed_loops("autarep", laws, reference, n_periods=n, plant_overrides=plants, x0=0.0,
                               actuator="ideal")
    for result, o in zip(results, plants, strict=True):
        single = run_closed_loop(Rig.build("autarep", overrides=o, actuator="ideal"),
                                 make_controller("autarep", controller, overrides), reference, n_periods=n, x0=0.0)
        assert_same(result, single)
    assert "tool_fx" in results[0].truth  # the tool's truth, which the accelerometer needs, per plant
    assert not np.array_equal(results[0].u, results[1].u)


def test_autarep_five_joint_start_is_every_plants_in_a_batch_of_five() -> None:
    """A tuple of five angles is one start for every plant, as run_closed_loop takes it, also in a batch of five
    plants (where AutarepBatch.reset would read an (N,) array as one angle per plant)."""
    from controller_nodes.joint_references import JointLimits
    from rig_experiments.studies import ali2021_autarep as aa
    from rig_experiments.studies import ali2021_autarep_robustness as ar

    start = aa.QUINTIC_GOAL  # the study's move's goal: inside the limits
    plants = [ar.friction_draw(seed, 1.0) for seed in range(len(start))]
    model = Rig.build("autarep", actuator="ideal").model
    reference = aa.Case("quintic", "quintic", 0, aa.ERROR_TIME_S).reference(
        JointLimits(aa.JOINTS, tuple(model.lower), tuple(model.upper)))
    laws = [make_controller("autarep", "ismc_lugre") for _ in plants]
    results = run_closed_loops("autarep", laws, reference, n_periods=200, plant_overrides=plants, x0=start,
                               actuator="ideal")
    for result, o in zip(results, plants, strict=True):
        single = run_closed_loop(Rig.build("autarep", overrides=o, actuator="ideal"),
                                 make_controller("autarep", "ismc_lugre"), reference, n_periods=200, x0=start)
        assert_same(result, single, result.truth.keys())  # the joints' truth: the tool's needs the accelerometer on
        assert_array_equal(result.truth["waist"][:1], [start[0]])


def test_a_diverged_plant_raises_by_default_naming_it_and_the_period() -> None:
    plants = [{}, DIVERGING, {}]
    with pytest.raises(PlantDivergedError, match=rf"in period {DIVERGED_PERIOD} .*plants \[1\] diverged"):
        run_closed_loops("hust", [make_controller("hust", "mss") for _ in plants], STEP.reference(STROKE_M),
                         n_periods=50, plant_overrides=plants)
    with pytest.raises(PlantDivergedError):  # as the single loop does
        _single("hust", "mss", DIVERGING, STEP, 50)


def test_a_diverged_plant_truncated_on_request_and_marked_the_others_complete() -> None:
    plants = [{}, DIVERGING, {"sensors.noise": True}]
    results = run_closed_loops("hust", [make_controller("hust", "mss") for _ in plants], STEP.reference(STROKE_M),
                               n_periods=50, plant_overrides=plants, on_diverged="truncate")
    diverged = results[1]
    assert diverged.t.size == DIVERGED_PERIOD and diverged.stats["diverged"]["period"] == DIVERGED_PERIOD
    assert "plants [1] diverged" in diverged.stats["diverged"]["message"]
    single = _single("hust", "mss", DIVERGING, STEP, DIVERGED_PERIOD)  # the periods before the failed one
    stats = {k: v for k, v in diverged.stats.items() if k != "diverged"}
    assert_same(ClosedLoopResult(**{**diverged.__dict__, "stats": single.stats}), single)
    assert stats["steps"] == DIVERGED_PERIOD + 1  # the law ran the failed period's step; the plant did not take it
    for i in (0, 2):
        assert "diverged" not in results[i].stats
        assert_same(results[i], _single("hust", "mss", plants[i], STEP, 50))


def _mss(n: int = 1, **overrides: Any) -> list[Any]:
    return [make_controller("hust", "mss", overrides or None) for _ in range(n)]


@pytest.mark.parametrize(("call", "message"), [
    (lambda: run_closed_loops("hust", [], STEP.reference(STROKE_M), n_periods=10),
     "batch size must be an integer of at least 1"),
    (lambda: run_closed_loops("hust", _mss(2), STEP.reference(STROKE_M), n_periods=10, plant_overrides=[{}]),
     r"plant_overrides must be one mapping per controller \(2\), got 1 mappings"),
    (lambda: run_closed_loops("hust", _mss(2), [STEP.reference(STROKE_M)] * 3, n_periods=10),
     "3 references for 2 controllers"),
    (lambda: run_closed_loops("hust", [*_mss(1), *_mss(1, period=0.002)], STEP.reference(STROKE_M), n_periods=10),
     r"periods differ: controller 1 runs at 0.002 s, controller 0 at 0.00116 s"),
    (lambda: run_closed_loops("hust", _mss(2, period=0.002), STEP.reference(STROKE_M), n_periods=10),
     r"the controllers' period 0.002 s is not the rig's 0.00116 s"),
    (lambda: run_closed_loops("hust", _mss(1) * 2, STEP.reference(STROKE_M), n_periods=10),
     "a controller instance appears twice"),
    (lambda: run_closed_loops("sandia", _mss(1), STEP.reference(STROKE_M), n_periods=10),
     "rig 'sandia' has no batch closed loop"),
    (lambda: run_closed_loops("hust", _mss(2), STEP.reference(STROKE_M), n_periods=10, x0=[0.0] * 3),
     "x0 is a list of 3 starts for 2 plants"),
    (lambda: run_closed_loops("hust", _mss(1), STEP.reference(STROKE_M), n_periods=10, io_timing_profile="rig"),
     "ideal I/O timing only, got profile 'rig'"),
    (lambda: run_closed_loops("hust", _mss(1), STEP.reference(STROKE_M), n_periods=10,
                              io_timing={"command_delay": 1.0}), "command_delay 1.0"),
    (lambda: run_closed_loops("hust", _mss(1), STEP.reference(STROKE_M), n_periods=10,
                              plant_overrides=[{"valves.dead_time": 0.005}]), "valve dead time"),
    (lambda: run_closed_loops("hust", _mss(1), STEP.reference(STROKE_M), n_periods=0), "n_periods must be"),
    (lambda: run_closed_loops("hust", _mss(1), STEP.reference(STROKE_M), n_periods=10, on_diverged="ignore"),
     "on_diverged must be one of"),
])
def test_bad_input_is_refused_naming_the_thing(call: Any, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        call()
