"""The press batch: each press equals the single press with its parameters and seed, bit for bit."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from msgs_bridge.errors import ParameterError
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models.press import PressModel, PressParams, load_press_params
from plant_nodes.models.press_batch import TRUTH_NAMES, PressBatch, PressBatchSensors
from plant_nodes.scenarios import ScenarioChoice, draw_choice
from plant_nodes.sensors.analog_batch import NOISE_BLOCK
from plant_nodes.sensors.press import NAMES, PressSensors, make_sensors

N_PLANTS = 5
N_PERIODS = 3100  # 3.1 s: two strokes of 1.5 s, each with its blanking pulse (0.3-1.3 s), into the third
FORCE_LIMIT = 5.0e4  # N on plant 3, so that its commands are clamped often


def _plant_params(i: int) -> PressParams:
    """Press i: the mismatch scenario drawn under seed i, its own sensor seed; the noise groups and the
    calibration errors on or off per plant (plant 1 without accelerometer noise, plant 2 without reference
    noise, plant 4 without either), plant 3's actuator limited, plant 4 with one sub-step a period."""
    overrides: dict[str, Any] = {**draw_choice("press", ScenarioChoice("mismatch", i, 1.0)).overrides,
                                 "sensors.seed": 40 + i, "sensors.calibration_error": i % 2 == 0,
                                 "sensors.acceleration_noise": i not in (1, 4),
                                 "sensors.reference_noise": i not in (2, 4)}
    if i == 3:
        overrides["actuator.force_limit"] = FORCE_LIMIT
    if i == 4:
        overrides["integrator.max_substep"] = 1e-3
    return load_press_params(overrides=overrides)


def _forces(n_plants: int, n_periods: int, seed: int = 5) -> np.ndarray:
    """Actuator commands (periods, plants, 1): a swept sine of up to 400 kN (beyond every force limit) and
    a random part, so that the frame is driven over its modes and the clamp acts."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_periods)[:, None, None] * 1e-3
    sweep = np.sin(2.0 * np.pi * (5.0 + 20.0 * t) * t) * rng.uniform(5e4, 4e5, (1, n_plants, 1))
    return sweep + rng.normal(0.0, 2e4, (n_periods, n_plants, 1))


def _singles(params: list[PressParams]) -> tuple[list[PressModel], list[PressSensors]]:
    return [PressModel(p) for p in params], [make_sensors(p) for p in params]


def _assert_period(batch: PressBatch, sensors: PressBatchSensors, models: list[PressModel],
                   banks: list[PressSensors], plants: list[int], k: int) -> np.ndarray:
    """The batch's truth and readings of ``plants`` equal the single plants' at period k; the truth rows."""
    truth = batch.truth_array()
    readings = sensors.sample(truth)
    for i in plants:
        expected = models[i].truth()
        assert_array_equal(truth[i], [expected[name] for name in TRUTH_NAMES], err_msg=f"truth, plant {i}, k {k}")
        reading = banks[i].sample(expected)
        assert_array_equal(readings[i], [reading[name] for name in NAMES], err_msg=f"readings, plant {i}, k {k}")
    return truth.copy()


def test_every_press_equals_the_single_press() -> None:
    params = [_plant_params(i) for i in range(N_PLANTS)]
    batch, sensors = PressBatch(params), PressBatchSensors([p.sensors for p in params])
    models, banks = _singles(params)
    u = _forces(N_PLANTS, N_PERIODS)
    h = params[0].period
    blanking = np.zeros(N_PERIODS)
    for k in range(N_PERIODS):
        truth = _assert_period(batch, sensors, models, banks, list(range(N_PLANTS)), k)
        blanking[k] = truth[0, TRUTH_NAMES.index("blanking_force")]
        applied = batch.step(u[k], h)
        for i, model in enumerate(models):
            assert_array_equal(applied[i], model.step(u[k, i], h), err_msg=f"applied, plant {i}, k {k}")
    for i, model in enumerate(models):
        assert_array_equal(batch.state[i], model.state)
        assert_array_equal(batch.models[i].state, model.state)  # the plant's own view of its row
        assert batch.t[i] == model.t == batch.models[i].t
        assert batch.clamped_steps[i] == model.clamped_steps == batch.models[i].clamped_steps
    pulses = np.flatnonzero(np.diff((blanking > 0.0).astype(int)) == 1)
    assert len(pulses) == 2 and blanking.max() > 2e5  # two blanking pulses, near the 269 kN peak
    assert batch.clamped_steps[3] > N_PERIODS / 2 and batch.clamped_steps[0] > 0
    assert N_PERIODS > 2 * NOISE_BLOCK and batch.diverged.size == 0


def test_a_step_other_than_the_period_takes_the_single_plants_substeps() -> None:
    params = [_plant_params(0), _plant_params(4)]
    batch, (models, _banks) = PressBatch(params), _singles(params)
    for h in (params[0].period / 3, 2.5 * params[0].period, params[0].period):
        for _ in range(20):
            batch.step(np.array([[1e4], [-2e4]]), h)
            for i, model in enumerate(models):
                model.step(np.array([1e4 if i == 0 else -2e4]), h)
        for i, model in enumerate(models):
            assert_array_equal(batch.state[i], model.state, err_msg=f"plant {i}, h {h}")


def test_reset_plant_takes_new_parameters_and_seed() -> None:
    params = [_plant_params(i) for i in range(3)]
    batch, sensors = PressBatch(params), PressBatchSensors([p.sensors for p in params])
    models, banks = _singles(params)
    u = _forces(3, 600, seed=8)
    h = params[0].period
    for k in range(300):
        _assert_period(batch, sensors, models, banks, [0, 1, 2], k)
        batch.step(u[k], h)
        for i, model in enumerate(models):
            model.step(u[k, i], h)
    new = load_press_params(overrides={"frame.stiffness": 2.5e9, "actuator.force_limit": FORCE_LIMIT,
                                       "integrator.max_substep": 5e-4, "sensors.seed": 99,
                                       "sensors.calibration_error": True})
    batch.reset_plant(1, [1e-5, -2e-5, 0.0], new)
    sensors.reset_plant(1, new.sensors)
    models[1], banks[1] = PressModel(new), make_sensors(new)
    models[1].reset(x0=[1e-5, -2e-5, 0.0])
    assert batch.params[1] is new and batch.t[1] == 0.0 and batch.clamped_steps[1] == 0
    for k in range(300, 600):
        _assert_period(batch, sensors, models, banks, [0, 1, 2], k)
        applied = batch.step(u[k], h)
        for i, model in enumerate(models):
            assert_array_equal(applied[i], model.step(u[k, i], h), err_msg=f"plant {i}, k {k}")
    for i, model in enumerate(models):
        assert_array_equal(batch.state[i], model.state)
    assert batch.clamped_steps[1] == models[1].clamped_steps > 0


def test_a_diverged_press_is_reported_and_frozen_and_the_others_go_on() -> None:
    good = load_press_params()
    batch, single = PressBatch([good, good, good]), PressModel(good)
    h = good.period
    u = np.zeros((3, 1))
    u[1] = np.inf  # not refused for a plant masked out
    batch.step(u, h, mask=np.array([True, False, True]))
    single.step(u[0], h)
    assert batch.t.tolist() == [h, 0.0, h] and batch.diverged.size == 0
    batch.reset_plant(1, 1e307)  # so displaced that Phi's stiffness terms (~300 1/s) overflow to inf
    u[1] = 0.0
    batch.step(u, h)
    single.step(u[0], h)
    assert batch.diverged.tolist() == [1] and batch.failed.tolist() == [False, True, False]
    assert np.isfinite(batch.state[1]).all()  # the state before the failed period, kept
    frozen = batch.state[1]
    assert frozen[0] == 1e307 and batch.t[1] == 0.0
    batch.step(u, h)
    single.step(u[0], h)
    assert_array_equal(batch.state[1], frozen)
    assert not batch.failed.any()  # failed marks the period's failures; diverged the frozen plants
    assert_array_equal(batch.state[0], single.state)
    assert_array_equal(batch.state[2], single.state)
    with pytest.raises(PlantDivergedError, match=r"press batch: plants \[1\] diverged"):
        batch.check()
    batch.reset_plant(1)
    assert batch.diverged.size == 0 and not batch.state[1, :6].any()


def test_bad_input_is_named() -> None:
    p = load_press_params()
    with pytest.raises(ParameterError, match="PressBatch: the batch size must be an integer of at least 1"):
        PressBatch([])
    with pytest.raises(ParameterError, match="PressBatchSensors: the batch size"):
        PressBatchSensors([])
    with pytest.raises(ParameterError, match="plant 1's parameters must be PressParams, got dict"):
        PressBatch([p, {"mass.frame": 1.0}])  # type: ignore[list-item]
    with pytest.raises(ParameterError, match=r"plant 1's period 0.0005 s is not plant 0's 0.001 s"):
        PressBatch([p, load_press_params(overrides={"period": 5e-4})])
    with pytest.raises(ParameterError, match="plant 1's sensors must be PressSensorParams, got PressParams"):
        PressBatchSensors([p.sensors, p])  # type: ignore[list-item]
    with pytest.raises(ParameterError, match=r"plant 1's sensors.seed must be a non-negative integer, got -3"):
        PressBatchSensors([p.sensors, replace(p.sensors, seed=-3)])
    batch = PressBatch([p, p])
    with pytest.raises(ParameterError, match="plant 0's parameters must be PressParams"):
        batch.reset_plant(0, None, p.sensors)  # type: ignore[arg-type]
    with pytest.raises(CommandError, match=r"press batch must have shape \(2, 1\) \(force per plant\), got shape "
                                           r"\(2,\)"):
        batch.step(np.zeros(2), p.period)
    with pytest.raises(CommandError, match=r"shape \(2, 1\)"):
        batch.step(np.zeros((3, 1)), p.period)
    with pytest.raises(CommandError, match=r"not finite for plants \[1\]"):
        batch.step(np.array([[0.0], [np.nan]]), p.period)
    with pytest.raises(CommandError, match="step h"):
        batch.step(np.zeros((2, 1)), float("nan"))
    with pytest.raises(ValueError, match="initial state must be finite"):
        batch.reset_plant(0, np.inf)
