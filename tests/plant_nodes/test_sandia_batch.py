"""The sandia batch: each beam equals the single beam with its parameters and seed, bit for bit."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from msgs_bridge.errors import ParameterError
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models.sandia import SandiaModel, SandiaParams, load_sandia_params
from plant_nodes.models.sandia_batch import SandiaBatch, SandiaBatchSensors, truth_names
from plant_nodes.scenarios import ScenarioChoice, draw_choice
from plant_nodes.sensors.analog_batch import NOISE_BLOCK
from plant_nodes.sensors.sandia import SandiaSensors, make_sensors

N_PLANTS, N_PERIODS = 5, 3000  # 3 s of rig time: a slew each way, and past a dozen noise blocks (256 periods)
VOLTS = 12.0  # V, the slew's peak: beyond the amplifier's +/-10 V, so every plant clamps at times
NARROW = 4.0  # V, plant 4's amplifier range +/-: it clamps most of the time


def _plant_params(i: int) -> SandiaParams:
    """Beam i: its own mismatch draw (seed i) and sensor seed, noise and calibration errors on (plant 0 ideal);
    plant 2's armature open, plant 3 slewing in the vertical plane, plant 4 with a narrow amplifier and twice
    the RK4 sub-steps."""
    overrides: dict[str, object] = {**draw_choice("sandia", ScenarioChoice("mismatch", i, 1.0)).overrides,
                                    "sensors.noise": i > 0, "sensors.calibration_error": i > 0,
                                    "sensors.seed": 40 + i}
    if i == 2:
        overrides["motor.open_circuit"] = True
    if i == 3:
        overrides["plane"] = "vertical"
    if i == 4:
        base = load_sandia_params()
        overrides.update({"amplifier.voltage_min": -NARROW, "amplifier.voltage_max": NARROW,
                          "integrator.max_substep": base.integrator.max_substep / 2})
    return load_sandia_params(overrides=overrides)


def _volts(n_plants: int, n_periods: int) -> np.ndarray:
    """Voltages (periods, plants, 1): a slew out and back per plant, beyond the amplifier's range at its peaks."""
    rng = np.random.default_rng(5)
    t = np.linspace(0.0, 2.0 * np.pi, n_periods)[:, None, None]
    return VOLTS * np.sin(t + rng.uniform(0.0, 1.0, (1, n_plants, 1)))


def _singles(params: list[SandiaParams]) -> tuple[list[SandiaModel], list[SandiaSensors]]:
    models = [SandiaModel(p) for p in params]
    return models, [make_sensors(p, m) for p, m in zip(params, models, strict=True)]


def _batch(params: list[SandiaParams]) -> tuple[SandiaBatch, SandiaBatchSensors]:
    return SandiaBatch(params), SandiaBatchSensors([p.sensors for p in params], [p.motor.gear_ratio for p in params])


def _run_and_compare(batch: SandiaBatch, sensors: SandiaBatchSensors, models: list[SandiaModel],
                     banks: list[SandiaSensors], u: np.ndarray) -> None:
    """Step the batch and the single plants with ``u`` (periods, plants, 1), readings and commands equal."""
    h = batch.period
    for k in range(u.shape[0]):
        readings = sensors.sample(batch.truth_array())
        for i, (model, bank) in enumerate(zip(models, banks, strict=True)):
            expected = bank.sample(model.truth())
            assert_array_equal(readings[i], [expected[n] for n in SandiaSensors.NAMES], err_msg=f"plant {i}, k {k}")
        applied = batch.step(u[k], h)
        for i, model in enumerate(models):
            assert_array_equal(applied[i], model.step(u[k, i], h), err_msg=f"plant {i}, k {k}")


def _assert_plants_equal(batch: SandiaBatch, models: list[SandiaModel]) -> None:
    truth = batch.truth_array()
    for i, model in enumerate(models):
        expected = model.truth()
        assert list(expected) == list(batch.truth_names)
        assert_array_equal(batch.state[i], model.state, err_msg=f"plant {i}")
        assert_array_equal(truth[i], list(expected.values()), err_msg=f"plant {i}")
        assert_array_equal(batch.models[i].state, model.state)  # the adopted model reads the batch's row
        assert batch.clamped_steps[i] == model.clamped_steps
        assert batch.t[i] == model.t


def test_every_beam_equals_the_single_beam() -> None:
    params = [_plant_params(i) for i in range(N_PLANTS)]
    batch, sensors = _batch(params)
    models, banks = _singles(params)
    starts = np.linspace(0.0, 0.8, N_PLANTS)  # the vertical beam (plant 3) starts at 0.6 rad: gravity acts
    batch.reset(starts)
    for model, x0 in zip(models, starts, strict=True):
        model.reset(x0=float(x0))
    _run_and_compare(batch, sensors, models, banks, _volts(N_PLANTS, N_PERIODS))
    _assert_plants_equal(batch, models)
    assert batch.diverged.size == 0 and N_PERIODS > NOISE_BLOCK
    assert (batch.clamped_steps > 0).all() and batch.clamped_steps[4] > batch.clamped_steps[0]
    assert (np.abs(batch.state[[0, 1, 3, 4], 0] - starts[[0, 1, 3, 4]]) > 1.0).all()  # the hubs slewed, but
    assert batch.state[2, 0] == starts[2]  # not plant 2's, whose armature is open (no torque, horizontal plane)
    assert batch.truth_array()[2, batch.truth_names.index("motor_current")] == 0.0


def test_reset_plant_with_new_parameters_and_other_steps() -> None:
    params = [_plant_params(i) for i in range(3)]
    batch, sensors = _batch(params)
    models, banks = _singles(params)
    u = _volts(3, 400)
    _run_and_compare(batch, sensors, models, banks, u[:200])
    new = load_sandia_params(overrides={"tip.mass": 0.1, "plane": "vertical", "sensors.noise": True,
                                        "sensors.seed": 99})
    batch.reset_plant(1, 0.5, new)
    sensors.reset_plant(1, new.sensors, new.motor.gear_ratio)
    models[1] = SandiaModel(new)
    models[1].reset(x0=0.5)
    banks[1] = make_sensors(new, models[1])
    assert batch.t[1] == 0.0 and batch.clamped_steps[1] == 0 and batch.params[1] is new
    _run_and_compare(batch, sensors, models, banks, u[200:])
    _assert_plants_equal(batch, models)
    for h in (batch.period / 3, 2.5 * batch.period):  # a step other than the period: the single's sub-steps
        batch.step(u[0], h)
        for i, model in enumerate(models):
            model.step(u[0, i], h)
        _assert_plants_equal(batch, models)


def test_a_diverged_beam_is_reported_and_frozen_and_the_others_go_on() -> None:
    good = load_sandia_params()
    batch, single = SandiaBatch([good, good, good]), SandiaModel(good)
    h = good.period
    u = np.full((3, 1), 5.0)
    u[1] = np.inf  # not refused for a plant masked out
    batch.step(u, h, mask=np.array([True, False, True]))
    single.step(u[0], h)
    u[1] = 1e300  # clamped to the amplifier's 10 V: no divergence
    batch.step(u, h)
    single.step(u[0], h)
    assert batch.diverged.size == 0 and batch.t.tolist() == [2 * h, h, 2 * h]
    unbounded = load_sandia_params(overrides={"amplifier.voltage_min": -1e308, "amplifier.voltage_max": 1e308})
    batch.reset_plant(1, None, unbounded)
    u[1] = 1e308  # a torque of some 5e307 N m: the hub's acceleration overflows within the period
    batch.step(u, h)
    single.step(u[0], h)
    assert batch.diverged.tolist() == [1] and batch.failed.tolist() == [False, True, False]
    failed = batch.failed
    frozen = batch.state[1]
    assert np.isfinite(frozen).all() and frozen[-1] == 0.0  # the state before the failed period, kept
    batch.step(u, h)
    single.step(u[0], h)
    assert_array_equal(batch.state[1], frozen)
    assert failed.tolist() == [False, True, False] and batch.failed.tolist() == [False, False, False]
    assert_array_equal(batch.state[0], single.state)
    assert_array_equal(batch.state[2], single.state)
    with pytest.raises(PlantDivergedError, match=r"sandia batch: plants \[1\] diverged"):
        batch.check()
    with pytest.raises(PlantDivergedError, match="diverged"):  # what the single plant does with it
        SandiaModel(unbounded).step(np.array([1e308]), h)
    batch.reset_plant(1, None, good)
    assert batch.diverged.size == 0


def test_bad_input_is_named() -> None:
    p = load_sandia_params()
    with pytest.raises(ParameterError, match="SandiaBatch: the batch size must be an integer of at least 1"):
        SandiaBatch([])
    with pytest.raises(ParameterError, match="SandiaBatchSensors: the batch size"):
        SandiaBatchSensors([], [])
    with pytest.raises(ParameterError, match="plant 1's parameters must be SandiaParams, got dict"):
        SandiaBatch([p, {"tip.mass": 0.1}])  # type: ignore[list-item]
    with pytest.raises(ParameterError, match="plant 0's parameters must be SandiaParams"):
        SandiaBatch([p.sensors])  # type: ignore[list-item]
    with pytest.raises(ParameterError, match=r"plant 1's period 0\.002 s is not plant 0's 0\.001 s"):
        SandiaBatch([p, load_sandia_params(overrides={"period": 0.002})])
    with pytest.raises(ParameterError, match="plant 1 has 4 modes, plant 0 3"):
        SandiaBatch([p, load_sandia_params(overrides={"beam.modes": 4})])
    with pytest.raises(ParameterError, match=r"gear_ratio must have one value per plant \(2\)"):
        SandiaBatchSensors([p.sensors, p.sensors], [p.motor.gear_ratio])
    with pytest.raises(ParameterError, match="plant 1's sensors must be SandiaSensorParams, got float"):
        SandiaBatchSensors([p.sensors, 0.5], [1.0, 1.0])  # type: ignore[list-item]
    with pytest.raises(ParameterError, match=r"plant 1's sensors.seed must be a non-negative integer, got 1.5"):
        SandiaBatchSensors([p.sensors, replace(p.sensors, seed=1.5)], [1.0, 1.0])
    batch = SandiaBatch([p, p])
    with pytest.raises(ParameterError, match="plant 1 has 2 modes"):
        batch.reset_plant(1, None, load_sandia_params(overrides={"beam.modes": 2}))
    with pytest.raises(ParameterError, match=r"one position or one per plant \(2\), got shape \(3,\)"):
        batch.reset([0.0, 0.1, 0.2])
    with pytest.raises(CommandError, match=r"sandia batch must have shape \(2, 1\) \(V per plant\), got shape \(2,\)"):
        batch.step(np.zeros(2), p.period)
    with pytest.raises(CommandError, match=r"not finite for plants \[1\]"):
        batch.step(np.array([[0.0], [np.nan]]), p.period)
    with pytest.raises(CommandError, match="step h"):
        batch.step(np.zeros((2, 1)), -1.0)
    assert batch.t.tolist() == [0.0, 0.0] and truth_names(1)[-5:] == ("q1", "q1_rate", "motor_current",
                                                                     "hub_torque", "voltage")
