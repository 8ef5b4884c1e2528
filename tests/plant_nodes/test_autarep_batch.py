"""The autarep batch: each arm equals the single arm with its parameters and seed, bit for bit."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from msgs_bridge.errors import ParameterError
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models.autarep import AutarepModel, AutarepParams, load_autarep_params
from plant_nodes.models.autarep_batch import AutarepBatch, AutarepBatchSensors, truth_names
from plant_nodes.scenarios import ScenarioChoice, draw_choice
from plant_nodes.sensors.analog_batch import NOISE_BLOCK
from plant_nodes.sensors.autarep import AutarepSensors, make_sensors

N_PLANTS, N_PERIODS = 4, 3000  # 3 s of rig time: three swings each way, and past a dozen noise blocks
ACCELEROMETER = {"sensors.accelerometer.enabled": True}
# joint torques [N m]: beyond the drives' 56.25 N m (joints 1-3) and 22.5 N m (wrist) at the peaks, so that the
# drives saturate, and well beyond the LuGre breakaway torque (8.9 N m) and gravity, so that the joints slide
AMPLITUDE = np.array([70.0, 70.0, 70.0, 30.0, 30.0])
SWINGS = 3.0  # sine periods over the run


def _plant_params(i: int, extra: dict[str, object] | None = None) -> AutarepParams:
    """Arm i: its own mismatch draw (seed i; plant 0 nominal) and sensor seed, accelerometer noise on but on
    plant 0; plant 1 with the wrist differential, plant 2 with the passive sigma1 decay, plant 3 with two RK4
    sub-steps a period."""
    overrides: dict[str, object] = {"sensors.accelerometer.noise": i > 0, "sensors.seed": 40 + i,
                                    **(extra if extra is not None else ACCELEROMETER)}
    if i > 0:
        overrides.update(draw_choice("autarep", ScenarioChoice("mismatch", i, 1.0)).overrides)
    overrides.update({1: {"actuators.wrist_differential": True}, 2: {"friction.sigma1_decay": True},
                      3: {"integrator.substeps": 2}}.get(i, {}))
    return load_autarep_params(overrides=overrides)


def _torques(n_plants: int, n_periods: int) -> np.ndarray:
    """Commands (periods, plants, 5): a sine per joint and plant, phases drawn, swinging each joint both ways."""
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 2.0 * np.pi * SWINGS, n_periods)[:, None, None]
    return AMPLITUDE * np.sin(t + rng.uniform(0.0, 2.0 * np.pi, (1, n_plants, 5)))


def _singles(params: list[AutarepParams]) -> tuple[list[AutarepModel], list[AutarepSensors]]:
    models = [AutarepModel(p) for p in params]
    return models, [make_sensors(p, m) for p, m in zip(params, models, strict=True)]


def _batch(params: list[AutarepParams]) -> tuple[AutarepBatch, AutarepBatchSensors]:
    return AutarepBatch(params), AutarepBatchSensors([p.sensors for p in params], params[0].robot.joints)


def _run_and_compare(batch: AutarepBatch, sensors: AutarepBatchSensors, models: list[AutarepModel],
                     banks: list[AutarepSensors], u: np.ndarray) -> np.ndarray:
    """Step the batch and the single plants with ``u`` (periods, plants, 5), readings and applied commands
    equal; returns the joint velocities of the run (periods, plants, 5)."""
    h = batch.period
    velocities = np.empty_like(u)
    for k in range(u.shape[0]):
        readings = sensors.sample(batch.truth_array())
        for i, (model, bank) in enumerate(zip(models, banks, strict=True)):
            expected = bank.sample(model.truth())
            assert_array_equal(readings[i], [expected[n] for n in sensors.names], err_msg=f"plant {i}, k {k}")
        applied = batch.step(u[k], h)
        for i, model in enumerate(models):
            assert_array_equal(applied[i], model.step(u[k, i], h), err_msg=f"plant {i}, k {k}")
        velocities[k] = batch.state[:, 5:10]
    return velocities


def _assert_plants_equal(batch: AutarepBatch, models: list[AutarepModel]) -> None:
    truth = batch.truth_array()
    for i, model in enumerate(models):
        expected = model.truth()
        assert list(expected) == list(truth_names(model.joints, True))
        assert batch.truth_names == truth_names(model.joints, model.params.sensors.accelerometer.enabled)
        assert_array_equal(batch.state[i], model.state, err_msg=f"plant {i}")
        assert_array_equal(truth[i], [expected[name] for name in batch.truth_names], err_msg=f"plant {i}")
        assert_array_equal(batch.models[i].state, model.state)  # the adopted model reads the batch's row
        assert_array_equal(batch.clamped[i], model.clamped)
        assert batch.t[i] == model.t


def test_every_arm_equals_the_single_arm() -> None:
    params = [_plant_params(i) for i in range(N_PLANTS)]
    batch, sensors = _batch(params)
    models, banks = _singles(params)
    starts = np.linspace(-0.3, 0.3, N_PLANTS)
    batch.reset(starts)
    for model, x0 in zip(models, starts, strict=True):
        model.reset(x0=float(x0))
    velocities = _run_and_compare(batch, sensors, models, banks, _torques(N_PLANTS, N_PERIODS))
    _assert_plants_equal(batch, models)
    assert batch.diverged.size == 0 and N_PERIODS > NOISE_BLOCK
    assert sensors.names[-3:] == ("accel_x", "accel_y", "accel_z")
    assert (batch.clamped > 0).all()  # every drive saturated at times
    assert ((velocities > 0.1).any(axis=0) & (velocities < -0.1).any(axis=0)).all()  # every joint slid both ways


def test_reset_plant_with_new_parameters_the_pwm_drive_and_other_steps() -> None:
    pwm = {"actuators.mode": "pwm"}  # duties beyond [-1, 1] at the peaks: clipped and counted
    params = [_plant_params(i, pwm) for i in range(3)]
    batch, sensors = _batch(params)
    models, banks = _singles(params)
    u = _torques(3, 400) / AMPLITUDE * 1.5
    _run_and_compare(batch, sensors, models, banks, u[:200])
    new = load_autarep_params(overrides={"robot.payload": 1.0, "sensors.seed": 99, **pwm})
    batch.reset_plant(1, [0.2, -0.4, 0.5, 0.1, -0.2], new)
    sensors.reset_plant(1, new.sensors)
    models[1] = AutarepModel(new)
    models[1].reset(x0=[0.2, -0.4, 0.5, 0.1, -0.2])
    banks[1] = make_sensors(new, models[1])
    assert batch.t[1] == 0.0 and (batch.clamped[1] == 0).all() and batch.params[1] is new
    _run_and_compare(batch, sensors, models, banks, u[200:])
    _assert_plants_equal(batch, models)
    assert (batch.clamped > 0).any(axis=1).all()
    assert batch.truth_names == truth_names(new.robot.joints, False)  # no accelerometer: no tool signals
    for h in (batch.period / 3, 2.5 * batch.period):  # a step other than the period: the single's sub-steps
        batch.step(u[0], h)
        for i, model in enumerate(models):
            model.step(u[0, i], h)
        _assert_plants_equal(batch, models)


def test_a_diverged_arm_is_reported_and_frozen_and_the_others_go_on() -> None:
    good = load_autarep_params()
    batch, single = AutarepBatch([good, good, good]), AutarepModel(good)
    h = good.period
    u = np.full((3, 5), 5.0)
    u[1] = np.inf  # not refused for a plant masked out
    batch.step(u, h, mask=np.array([True, False, True]))
    single.step(u[0], h)
    u[1] = 1e300  # saturated at the drives' limits: no divergence
    batch.step(u, h)
    single.step(u[0], h)
    assert batch.diverged.size == 0 and batch.t.tolist() == [2 * h, h, 2 * h]
    unbounded = load_autarep_params(overrides={"actuators.current_limit": 1e308, "actuators.supply_voltage": 1e308})
    batch.reset_plant(1, None, unbounded)
    u[1] = 1e308  # joint torques of 1e308 N m: the Coriolis terms overflow within the period
    batch.step(u, h)
    single.step(u[0], h)
    assert batch.diverged.tolist() == [1] and batch.failed.tolist() == [False, True, False]
    failed, frozen = batch.failed, batch.state[1]
    assert_array_equal(frozen, np.zeros(15))  # the state before the failed period, kept
    assert_array_equal(batch.models[1].command, np.zeros(5))  # and its held command, and its clip counts
    assert (batch.clamped[1] == 0).all()
    batch.step(u, h)
    single.step(u[0], h)
    assert_array_equal(batch.state[1], frozen)
    assert failed.tolist() == [False, True, False] and batch.failed.tolist() == [False, False, False]
    assert_array_equal(batch.state[0], single.state)
    assert_array_equal(batch.state[2], single.state)
    with pytest.raises(PlantDivergedError, match=r"autarep batch: plants \[1\] diverged"):
        batch.check()
    with pytest.raises(PlantDivergedError, match="diverged"):  # what the single plant does with it
        AutarepModel(unbounded).step(np.full(5, 1e308), h)
    batch.reset_plant(1, None, good)
    assert batch.diverged.size == 0


def test_bad_input_is_named() -> None:
    p = load_autarep_params()
    with pytest.raises(ParameterError, match="AutarepBatch: the batch size must be an integer of at least 1"):
        AutarepBatch([])
    with pytest.raises(ParameterError, match="AutarepBatchSensors: the batch size"):
        AutarepBatchSensors([], p.robot.joints)
    with pytest.raises(ParameterError, match="plant 1's parameters must be AutarepParams, got dict"):
        AutarepBatch([p, {"robot.payload": 0.5}])  # type: ignore[list-item]
    with pytest.raises(ParameterError, match=r"plant 1's period 0\.002 s is not plant 0's 0\.001 s"):
        AutarepBatch([p, load_autarep_params(overrides={"period": 0.002})])
    with pytest.raises(ParameterError, match=r"plant 1's actuators\.mode 'pwm' is not plant 0's 'torque'"):
        AutarepBatch([p, load_autarep_params(overrides={"actuators.mode": "pwm"})])
    with pytest.raises(ParameterError, match=r"plant 1's sensors\.accelerometer\.enabled True is not plant 0's False"):
        AutarepBatch([p, load_autarep_params(overrides=ACCELEROMETER)])
    with pytest.raises(ParameterError, match="plant 1's sensors must be AutarepSensorParams, got float"):
        AutarepBatchSensors([p.sensors, 0.5], p.robot.joints)  # type: ignore[list-item]
    with pytest.raises(ParameterError, match="plant 1's sensors: counts_per_rev needs 5 values"):
        AutarepBatchSensors([p.sensors, replace(p.sensors, counts_per_rev=(100, 100))], p.robot.joints)
    with pytest.raises(ParameterError, match=r"plant 1's sensors: accelerometer\.enabled True is not plant 0's False"):
        AutarepBatchSensors([p.sensors, load_autarep_params(overrides=ACCELEROMETER).sensors], p.robot.joints)
    with pytest.raises(ParameterError, match=r"plant 1's sensors.seed must be a non-negative integer, got -1"):
        AutarepBatchSensors([p.sensors, replace(p.sensors, seed=-1)], p.robot.joints)
    batch = AutarepBatch([p, p])
    with pytest.raises(ParameterError, match=r"plant 1's actuators\.mode 'pwm'"):
        batch.reset_plant(1, None, load_autarep_params(overrides={"actuators.mode": "pwm"}))
    with pytest.raises(CommandError, match=r"autarep batch must have shape \(2, 5\) \(five joint commands per "
                                           r"plant\), got shape \(2, 2\)"):
        batch.step(np.zeros((2, 2)), p.period)
    with pytest.raises(CommandError, match=r"not finite for plants \[1\]"):
        batch.step(np.array([np.zeros(5), [0.0, 0.0, np.nan, 0.0, 0.0]]), p.period)
    with pytest.raises(CommandError, match="step h"):
        batch.step(np.zeros((2, 5)), -1.0)
    with pytest.raises(ValueError, match="outside the joint limits"):
        batch.reset_plant(0, [0.0, 3.0, 0.0, 0.0, 0.0])
    tool = AutarepBatchSensors([load_autarep_params(overrides=ACCELEROMETER).sensors], p.robot.joints)
    with pytest.raises(ParameterError, match="needs the tool's specific force"):
        tool.sample(AutarepBatch([p]).truth_array())
    assert batch.t.tolist() == [0.0, 0.0] and (batch.clamped == 0).all()


def test_reset_takes_one_angle_one_per_plant_or_five_per_plant() -> None:
    p = load_autarep_params()
    batch = AutarepBatch([p, p])
    batch.reset(0.2)
    assert_array_equal(batch.state[:, :5], np.full((2, 5), 0.2))
    batch.reset([0.1, -0.1])
    assert_array_equal(batch.state[:, :5], [[0.1] * 5, [-0.1] * 5])
    five = np.array([[0.1, -0.2, 0.3, -0.4, 0.5], [0.0, 0.1, 0.0, 0.1, 0.0]])
    batch.reset(five)
    assert_array_equal(batch.state[:, :5], five)
    assert_array_equal(batch.state[:, 5:], np.zeros((2, 10)))
    with pytest.raises(ParameterError, match=r"x0 must be one angle, one per plant \(2,\) or five per plant "
                                             r"\(2, 5\), got shape \(3,\)"):
        batch.reset([0.0, 0.1, 0.2])
