"""The zju batch: each plant equals the single plant with its parameters and seed, bit for bit."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from msgs_bridge.errors import ParameterError
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models.zju import ZjuModel, ZjuParams, load_zju_params
from plant_nodes.models.zju_batch import TRUTH_NAMES, ZjuBatch, ZjuBatchSensors
from plant_nodes.sensors.analog_batch import NOISE_BLOCK
from plant_nodes.sensors.zju import ZjuSensors, make_sensors

N_PLANTS, N_PERIODS = 5, 300  # 300 periods: past one noise block (256), so the refill is covered too
FAULT = (0.05, 0.15, 0.002)  # plant 1's scripted position fault: start, end [s], step [m]


def _plant_params(i: int) -> ZjuParams:
    """Plant i: its own mass, supply, friction, valve area and seed; spool dynamics on plants 2 and 4,
    noise and calibration errors on, a scripted position fault on plant 1."""
    overrides = {"load.mass": 1.88 + 0.4 * i, "pneumatics.supply_pressure": 5e5 + 2e4 * i,
                 "friction.sigma0": 1e6 * (1.0 + 0.15 * i), "valve.max_area": 2e-5 * (1.0 + 0.1 * i),
                 "valve.spool_dynamics": i % 2 == 0 and i > 0, "sensors.noise": True,
                 "sensors.calibration_error": i % 2 == 0, "sensors.seed": 31 + i}
    if i == 1:
        overrides.update({"sensors.position_fault_start": FAULT[0], "sensors.position_fault_end": FAULT[1],
                          "sensors.position_fault_step": FAULT[2]})
    return load_zju_params(overrides=overrides)


def _commands(n_plants: int, n_periods: int) -> np.ndarray:
    """Commands (periods, plants, 1) about the null, some beyond the valve's range (clamped)."""
    rng = np.random.default_rng(5)
    return 5.0 + 6.0 * np.sin(np.linspace(0.0, 10.0, n_periods))[:, None, None] * rng.uniform(
        0.3, 1.2, (1, n_plants, 1))


def _sensors(params: list[ZjuParams]) -> ZjuBatchSensors:
    return ZjuBatchSensors([p.sensors for p in params], [p.pneumatics.atmospheric_pressure for p in params])


def test_every_plant_equals_the_single_plant() -> None:
    params = [_plant_params(i) for i in range(N_PLANTS)]
    batch, sensors = ZjuBatch(params), _sensors(params)
    singles = [ZjuModel(p) for p in params]
    single_sensors = [make_sensors(p) for p in params]
    starts = np.linspace(-0.1, 0.1, N_PLANTS)
    batch.reset(starts)
    for model, x0 in zip(singles, starts, strict=True):
        model.reset(x0=float(x0))
    u = _commands(N_PLANTS, N_PERIODS)
    h = params[0].period
    faulted = 0
    for k in range(N_PERIODS):
        t = np.full(N_PLANTS, k * h)
        readings = sensors.sample(batch.truth_array(), t)
        for i, (model, bank) in enumerate(zip(singles, single_sensors, strict=True)):
            expected = bank.sample(model.truth(), k * h)
            assert_array_equal(readings[i], [expected[n] for n in ZjuSensors.NAMES], err_msg=f"plant {i}, k {k}")
        faulted += FAULT[0] <= k * h < FAULT[1]
        applied = batch.step(u[k], h)
        for i, model in enumerate(singles):
            assert_array_equal(applied[i], model.step(u[k, i], h), err_msg=f"plant {i}, k {k}")
    truth = batch.truth_array()
    for i, model in enumerate(singles):
        assert_array_equal(batch.state[i], model.state)
        expected = model.truth()
        assert_array_equal(truth[i], [expected[name] for name in TRUTH_NAMES])
        assert_array_equal(batch.models[i].valve_mass, model.valve_mass)
        assert_array_equal(batch.models[i].spool, model.spool) if params[i].valve.spool_dynamics else None
    assert batch.diverged.size == 0
    assert N_PERIODS > NOISE_BLOCK and faulted > 50  # the noise refill and the fault window were crossed
    assert (u.max() > 10.0) and (u.min() < 0.0)  # and the clamp


def test_a_diverged_plant_is_reported_and_frozen_and_the_others_go_on() -> None:
    good = load_zju_params()
    bad = load_zju_params(overrides={"integrator.max_substep": 0.05, "cylinder.dead_volume_a": 1e-9})
    batch, single = ZjuBatch([good, bad, good]), ZjuModel(good)
    u, h = np.full((3, 1), 10.0), 0.05  # a far too long RK4 sub-step on plant 1's tiny chamber
    for _ in range(40):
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
    revived = ZjuModel(good)  # with the new parameters' sub-steps (max_substep 1.25e-4 s, not 0.05 s)
    revived.reset(x0=0.1)
    for _ in range(3):
        batch.step(np.full((3, 1), 6.0), good.period)
        revived.step(np.array([6.0]), good.period)
    assert_array_equal(batch.state[1], revived.state)


def test_bad_input_is_named() -> None:
    p = load_zju_params()
    patm = p.pneumatics.atmospheric_pressure
    with pytest.raises(ParameterError, match="batch size must be an integer of at least 1"):
        ZjuBatch([])
    with pytest.raises(ParameterError, match="batch size"):
        ZjuBatchSensors([], [])
    with pytest.raises(ParameterError, match="one value per plant"):
        ZjuBatchSensors([p.sensors, p.sensors], [patm])
    with pytest.raises(ParameterError, match=r"plant 1's sensors.seed must be a non-negative integer, got -2"):
        ZjuBatchSensors([p.sensors, replace(p.sensors, seed=-2)], [patm, patm])
    with pytest.raises(ParameterError, match="period"):
        ZjuBatch([p, load_zju_params(overrides={"period": 0.002})])
    with pytest.raises(ParameterError, match="plant 1's parameters must be ZjuParams"):
        ZjuBatch([p, {"load.mass": 1.0}])  # type: ignore[list-item]
    batch = ZjuBatch([p, p])
    with pytest.raises(ParameterError, match=r"one position or one per plant \(2\), got shape \(3,\)"):
        batch.reset([0.0, 0.1, 0.2])
    with pytest.raises(CommandError, match=r"shape \(2, 1\)"):
        batch.step(np.zeros((2, 2)), p.period)
    with pytest.raises(CommandError, match=r"plants \[1\]"):
        batch.step(np.array([[5.0], [np.nan]]), p.period)
    with pytest.raises(CommandError, match="step h"):
        batch.step(np.full((2, 1), 5.0), float("nan"))


def test_a_masked_plant_is_not_stepped_and_a_step_other_than_the_period_takes_the_single_plants_substeps() -> None:
    p = load_zju_params()
    batch, single = ZjuBatch([p, p]), ZjuModel(p)
    before = batch.state[1]
    for h in (p.period / 3, 2.5 * p.period):
        batch.step(np.array([[7.0], [7.0]]), h, mask=np.array([True, False]))
        single.step(np.array([7.0]), h)
        assert_array_equal(batch.state[0], single.state)
    assert_array_equal(batch.state[1], before)
    assert batch.t.tolist() == [p.period / 3 + 2.5 * p.period, 0.0]
