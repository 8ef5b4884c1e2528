"""The hust batch: each plant equals the single plant with its parameters and seed, bit for bit."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from msgs_bridge.errors import ParameterError
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models.hust import HustModel, HustParams, load_hust_params
from plant_nodes.models.hust_batch import HustBatch, HustBatchSensors
from plant_nodes.sensors.analog_batch import NOISE_BLOCK
from plant_nodes.sensors.hust import HustSensors

N_PLANTS, N_PERIODS = 6, 300  # 300 periods: past one noise block (256), so the refill is covered too
PS, PATM = 5e5, 1e5


def _plant_params(i: int, method: str) -> HustParams:
    """Plant i: its own mass, supply, friction, seed, with noise and calibration errors on."""
    return load_hust_params(overrides={
        "integrator.method": method, "cylinder.mass": 1.0 + 0.3 * i, "pneumatics.supply_pressure": 4e5 + 2e4 * i,
        "lugre.sigma0": 8e3 * (1.0 + 0.1 * i), "sensors.noise": True, "sensors.calibration_error": i % 2 == 0,
        "sensors.seed": 17 + i})


def _commands(n_plants: int, n_periods: int) -> np.ndarray:
    """Commands (periods, plants, 2) sweeping both valves, some beyond the range (clamped)."""
    rng = np.random.default_rng(3)
    return 2.5 + 3.0 * np.sin(np.linspace(0.0, 12.0, n_periods))[:, None, None] * rng.uniform(
        0.2, 1.0, (1, n_plants, 2)) * np.array([1.0, -1.0])


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_every_plant_equals_the_single_plant(method: str) -> None:
    params = [_plant_params(i, method) for i in range(N_PLANTS)]
    batch, sensors = HustBatch(params), HustBatchSensors([p.sensors for p in params],
                                                         [p.pneumatics.atmospheric_pressure for p in params])
    singles = [HustModel(p) for p in params]
    single_sensors = [HustSensors(p.sensors, p.pneumatics.atmospheric_pressure) for p in params]
    starts = np.linspace(0.0, 0.3, N_PLANTS)
    batch.reset(starts)
    for model, x0 in zip(singles, starts, strict=True):
        model.reset(x0=float(x0))
    u = _commands(N_PLANTS, N_PERIODS)
    h = params[0].period
    for k in range(N_PERIODS):
        readings = sensors.sample(batch.truth_array())
        for i, (model, bank) in enumerate(zip(singles, single_sensors, strict=True)):
            expected = bank.sample(model.truth())
            assert_array_equal(readings[i], [expected[n] for n in HustSensors.NAMES], err_msg=f"plant {i}, k {k}")
        applied = batch.step(u[k], h)
        for i, model in enumerate(singles):
            assert_array_equal(applied[i], model.step(u[k, i], h))
    truth = batch.truth_array()
    for i, model in enumerate(singles):
        assert_array_equal(batch.state[i], model.state)
        assert_array_equal(truth[i], list(model.truth().values()))
        assert_array_equal(batch.models[i].valve_mass, model.valve_mass)
    assert batch.diverged.size == 0
    assert N_PERIODS > NOISE_BLOCK


def test_a_diverged_plant_is_reported_and_frozen_and_the_others_go_on() -> None:
    good = load_hust_params(overrides={"integrator.method": "rk4"})
    bad = load_hust_params(overrides={"integrator.method": "rk4", "integrator.max_substep": 0.01,
                                      "cylinder.dead_volume_rod": 1e-10})
    batch, single = HustBatch([good, bad, good]), HustModel(good)
    batch.models[1].reset(0.3, PS, PATM)
    u, h = np.full((3, 2), 5.0), 0.01  # a far too long RK4 sub-step on plant 1's tiny chamber
    for _ in range(100):
        batch.step(u, h)
        single.step(u[0], h)
    assert batch.diverged.tolist() == [1]
    assert batch.status[1] != 0
    assert np.isfinite(batch.state[1]).all()  # the last good state, kept
    frozen = batch.state[1]
    batch.step(u, h)
    single.step(u[0], h)
    assert_array_equal(batch.state[1], frozen)
    assert_array_equal(batch.state[0], single.state)
    assert_array_equal(batch.state[2], single.state)
    with pytest.raises(PlantDivergedError, match=r"plants \[1\]"):
        batch.check()
    batch.reset_plant(1, 0.1, good)
    assert batch.diverged.size == 0


def test_bad_input_is_named() -> None:
    p = load_hust_params()
    with pytest.raises(ParameterError, match="batch size must be an integer of at least 1"):
        HustBatch([])
    with pytest.raises(ParameterError, match="batch size"):
        HustBatchSensors([], [])
    with pytest.raises(ParameterError, match="one value per plant"):
        HustBatchSensors([p.sensors, p.sensors], [PATM])
    with pytest.raises(ParameterError, match=r"plant 1's sensors.seed must be a non-negative integer, got 1.5"):
        HustBatchSensors([p.sensors, replace(p.sensors, seed=1.5)], [PATM, PATM])
    with pytest.raises(ParameterError, match="period"):
        HustBatch([p, load_hust_params(overrides={"period": 0.001})])
    with pytest.raises(ParameterError, match="dead time"):
        HustBatch([load_hust_params(overrides={"valves.dead_time": 0.005})])
    batch = HustBatch([p, p])
    with pytest.raises(ParameterError, match=r"one position or one per plant \(2\), got shape \(3,\)"):
        batch.reset([0.0, 0.1, 0.2])
    with pytest.raises(ParameterError, match="plant 1's parameters must be HustParams"):
        HustBatch([p, {"cylinder.mass": 1.0}])  # type: ignore[list-item]
    with pytest.raises(CommandError, match=r"shape \(2, 2\)"):
        batch.step(np.zeros((3, 2)), p.period)
    with pytest.raises(CommandError, match=r"plants \[1\]"):
        batch.step(np.array([[2.5, 2.5], [np.nan, 2.5]]), p.period)
    with pytest.raises(CommandError, match="step h"):
        batch.step(np.full((2, 2), 2.5), -1.0)


def test_a_step_other_than_the_period_takes_the_single_plants_substeps() -> None:
    p = load_hust_params(overrides={"integrator.method": "rk4"})
    batch, single = HustBatch([p]), HustModel(p)
    for h in (p.period / 3, 2.5 * p.period):
        batch.step(np.array([[4.0, 1.0]]), h)
        single.step(np.array([4.0, 1.0]), h)
        assert_array_equal(batch.state[0], single.state)
