"""The two-link batch: each arm equals the single arm with its parameters, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from msgs_bridge.errors import ParameterError
from plant_nodes.errors import CommandError, PlantDivergedError
from plant_nodes.models.two_link import TwoLinkModel, TwoLinkParams, load_two_link_params
from plant_nodes.models.two_link_batch import TRUTH_NAMES, TwoLinkBatch, TwoLinkBatchEncoders
from plant_nodes.sensors.encoders import JointEncoders

N_PLANTS, N_PERIODS = 5, 400
TORQUE_MAX = 150.0  # N m on plant 3, so that its drives saturate


def _plant_params(i: int) -> TwoLinkParams:
    """Arm i: its own masses, disturbance and encoder resolution (plant 0 ideal), plant 3's drives limited,
    plant 4 with two RK4 sub-steps a period."""
    overrides = {"arm.mass1": 2.0 + 0.3 * i, "arm.mass2": 2.0 - 0.2 * i,
                 "disturbance.joint1.sine_amplitude": 3.0 * i, "encoders.counts_per_rev": 0 if i == 0 else 4096 * i}
    if i == 3:
        overrides["actuator.torque_max"] = [TORQUE_MAX, TORQUE_MAX]
    if i == 4:
        overrides["integrator.max_substep"] = 0.0005
    return load_two_link_params(overrides=overrides)


def _torques(n_plants: int, n_periods: int) -> np.ndarray:
    """Torques (periods, plants, 2) holding the arm up and swinging it, beyond plant 3's limit at times."""
    rng = np.random.default_rng(2)
    swing = np.sin(np.linspace(0.0, 8.0, n_periods))[:, None, None] * rng.uniform(100.0, 600.0, (1, n_plants, 2))
    return swing + np.array([60.0, 15.0])


def test_every_arm_equals_the_single_arm() -> None:
    params = [_plant_params(i) for i in range(N_PLANTS)]
    batch, encoders = TwoLinkBatch(params), TwoLinkBatchEncoders([p.encoders for p in params])
    singles = [TwoLinkModel(p) for p in params]
    single_encoders = [JointEncoders(("q1", "q2"), p.encoders) for p in params]
    batch.reset()
    u = _torques(N_PLANTS, N_PERIODS)
    h = params[0].period
    for k in range(N_PERIODS):
        readings = encoders.sample(batch.truth_array())
        for i, (model, bank) in enumerate(zip(singles, single_encoders, strict=True)):
            expected = bank.sample(model.truth())
            assert_array_equal(readings[i], [expected["q1"], expected["q2"]], err_msg=f"plant {i}, k {k}")
        applied = batch.step(u[k], h)
        for i, model in enumerate(singles):
            assert_array_equal(applied[i], model.step(u[k, i], h), err_msg=f"plant {i}, k {k}")
    truth = batch.truth_array()
    for i, model in enumerate(singles):
        assert_array_equal(batch.state[i], model.state)
        expected = model.truth()
        assert_array_equal(truth[i], [expected[name] for name in TRUTH_NAMES])
        assert batch.t[i] == model.t
    assert np.abs(u[:, 3]).max() > TORQUE_MAX  # plant 3's drives saturated
    assert batch.diverged.size == 0


def test_a_diverged_arm_is_reported_and_frozen_and_the_others_go_on() -> None:
    good = load_two_link_params()
    batch, single = TwoLinkBatch([good, good, good]), TwoLinkModel(good)
    batch.reset()
    u = np.zeros((3, 2))
    u[1] = np.inf  # not refused for a plant masked out
    batch.step(u, good.period, mask=np.array([True, False, True]))
    single.step(u[0], good.period)
    u[1] = 1e300  # clamped to the drives' 3000 N m: no divergence
    batch.step(u, good.period)
    single.step(u[0], good.period)
    assert batch.diverged.size == 0 and batch.t.tolist() == [2 * good.period, good.period, 2 * good.period]
    big = load_two_link_params(overrides={"actuator.torque_max": [1e308, 1e308]})
    batch.reset_plant(1, None, big)
    for _ in range(3):
        batch.step(np.array([[0.0, 0.0], [1e308, 1e308], [0.0, 0.0]]), good.period)
        single.step(np.zeros(2), good.period)
    assert batch.diverged.tolist() == [1]
    assert np.isfinite(batch.state[1]).all()  # the state before the failed period, kept
    frozen = batch.state[1]
    batch.step(np.zeros((3, 2)), good.period)
    single.step(np.zeros(2), good.period)
    assert_array_equal(batch.state[1], frozen)
    assert_array_equal(batch.state[0], single.state)
    assert_array_equal(batch.state[2], single.state)
    with pytest.raises(PlantDivergedError, match=r"plants \[1\]"):
        batch.check()
    batch.reset_plant(1, None, good)
    assert batch.diverged.size == 0


def test_bad_input_is_named() -> None:
    p = load_two_link_params()
    with pytest.raises(ParameterError, match="batch size must be an integer of at least 1"):
        TwoLinkBatch([])
    with pytest.raises(ParameterError, match="batch size"):
        TwoLinkBatchEncoders([])
    with pytest.raises(ParameterError, match="plant 1's encoders must be JointEncoderParams"):
        TwoLinkBatchEncoders([p.encoders, 4096])  # type: ignore[list-item]
    with pytest.raises(ParameterError, match="period"):
        TwoLinkBatch([p, load_two_link_params(overrides={"period": 0.002})])
    with pytest.raises(ParameterError, match="plant 1's parameters must be TwoLinkParams"):
        TwoLinkBatch([p, {"arm.mass1": 1.0}])  # type: ignore[list-item]
    batch = TwoLinkBatch([p, p])
    with pytest.raises(CommandError, match=r"shape \(2, 2\)"):
        batch.step(np.zeros((2, 1)), p.period)
    with pytest.raises(CommandError, match=r"plants \[0\]"):
        batch.step(np.array([[np.nan, 0.0], [0.0, 0.0]]), p.period)
    with pytest.raises(CommandError, match="step h"):
        batch.step(np.zeros((2, 2)), 0.0)
    with pytest.raises(ValueError, match="must be 2 finite joint angles"):
        batch.reset_plant(0, [0.1, 0.2, 0.3])
