"""The vector environments on the batch forms: each sub-environment equals RigEnv with its seeds and actions."""

from __future__ import annotations

from dataclasses import replace

import gymnasium
import numpy as np
import pytest
from numpy.testing import assert_array_equal

from msgs_bridge.errors import ParameterError
from plant_nodes.rigs import RIGS
from rig_experiments.gym_env import VECTOR_ENTRY_POINTS, RigEnv
from rig_experiments.gym_vector import BATCH_RIGS, RigVectorEnv

N_ENVS = 4
# short episodes, so that the 130 steps cross two automatic resets; noisy sensors seeded per env and, with the
# mismatch scenario, a plant drawn per env and reset (nominal: the plants stay, only the sensors are reseeded)
MISMATCH = {"episode": 0.05, "scenario": "mismatch", "sensor_noise": True}
NOMINAL = {"episode": 0.05, "sensor_noise": True}
# zju: the scripted position fault of its sensors (Meng 2014 Fig. 20) inside each episode, so that the sensor
# batch is given each sub-environment's sample time
ZJU_FAULT = {"sensors.position_fault_step": 0.002, "sensors.position_fault_start": 0.01,
             "sensors.position_fault_end": 0.03}


ARM_TORQUES = (np.array([60.0, 15.0]), 50.0)  # two_link: about the torques holding the arm up, +/- 50 N m
# press: blanking from the start of each stroke, so that the short episodes see its pulse (it starts at 0.3 s)
PRESS_BLANKING = {"excitation.blanking.start_phase": 0.0}
# autarep: the tool accelerometer on, noisy (seeded per env), so that the batch's tool signals and its noise are used
AUTAREP_ACCELEROMETER = {"sensors.accelerometer.enabled": True, "sensors.accelerometer.noise": True}


def _actions(env: RigVectorEnv, n_steps: int) -> np.ndarray:
    """Valve voltages (steps, envs, channels) moving the piston both ways, some beyond the command's range
    (clamped by the guard; sandia: motor voltages, the same); for the arm, torques swinging it within its
    joints' travel."""
    rng = np.random.default_rng(11)
    shape = (n_steps, *env.action_space.shape)
    if env.rig_name == "two_link":
        hold, swing = ARM_TORQUES
        return hold + rng.uniform(-swing, swing, shape)
    low, high = env.single_action_space.low, env.single_action_space.high
    return rng.uniform(low - 0.5, high + 0.5, shape)


@pytest.mark.parametrize(("rig", "seed", "overrides", "plant"), [
    ("hust", 7, MISMATCH, {}), ("hust", [3, 1, 4, 1], NOMINAL, {}), ("zju", 7, MISMATCH, ZJU_FAULT),
    ("zju", [3, 1, 4, 1], NOMINAL, {}), ("two_link", 7, MISMATCH, {}), ("two_link", [3, 1, 4, 1], NOMINAL, {}),
    ("press", 7, MISMATCH, PRESS_BLANKING), ("press", [3, 1, 4, 1], NOMINAL, {}),
    ("sandia", 7, MISMATCH, {}), ("sandia", [3, 1, 4, 1], NOMINAL, {}),
    ("autarep", 7, MISMATCH, {}), ("autarep", [3, 1, 4, 1], NOMINAL, AUTAREP_ACCELEROMETER)])
def test_every_sub_environment_equals_rig_env(rig: str, seed: int | list[int], overrides: dict[str, object],
                                              plant: dict[str, object]) -> None:
    vector = RigVectorEnv(rig, N_ENVS, overrides=overrides, plant_overrides=plant)
    reference = gymnasium.vector.SyncVectorEnv([lambda: RigEnv(rig, overrides=overrides, plant_overrides=plant)
                                                for _ in range(N_ENVS)])
    observations, info = vector.reset(seed=seed)
    expected, expected_info = reference.reset(seed=seed)
    assert_array_equal(observations, expected)
    assert_array_equal(info["seed"], expected_info["seed"])
    ends = 0
    for k, action in enumerate(_actions(vector, 130)):
        got = vector.step(action)
        want = reference.step(action)
        for name, a, b in zip(("observation", "reward", "terminated", "truncated"), got[:4], want[:4], strict=True):
            assert_array_equal(a, b, err_msg=f"{name} at step {k}")
        for key in ("t", "k", "command"):
            assert_array_equal(got[4][key], want[4][key], err_msg=f"info[{key!r}] at step {k}")
        for name in got[4]["truth"]:
            assert_array_equal(got[4]["truth"][name], want[4]["truth"][name], err_msg=f"truth {name} at step {k}")
        assert_array_equal(got[4]["clamped"], want[4].get("_command_message", np.zeros(N_ENVS, dtype=bool)))
        if "seed" in want[4]:  # an automatic reset drew the plant under the sub-environment's next seed
            assert_array_equal(got[4]["_seed"], want[4]["_seed"])
            assert_array_equal(got[4]["seed"][got[4]["_seed"]], want[4]["seed"][want[4]["_seed"]])
        ends += int(got[3].sum())
        assert vector.observation_space.contains(got[0])
    assert ends == 2 * N_ENVS  # every sub-environment truncated twice and reset after each
    single = RigEnv(rig, overrides=overrides, plant_overrides=plant)  # its channels: autarep's accelerometer's too
    assert observations.shape == vector.observation_space.shape == (N_ENVS, *single.observation_space.shape)


def test_make_vec_builds_it_and_a_diverged_plant_ends_only_its_episode() -> None:
    vector = gymnasium.make_vec("servo_rigs/hust-v0", num_envs=3)
    assert isinstance(vector.unwrapped, RigVectorEnv)
    zju = gymnasium.make_vec("servo_rigs/zju-v0", num_envs=2).unwrapped
    assert isinstance(zju, RigVectorEnv) and zju.rig_name == "zju" and zju.action_space.shape == (2, 1)
    sandia = gymnasium.make_vec("servo_rigs/sandia-v0", num_envs=2).unwrapped
    assert isinstance(sandia, RigVectorEnv) and sandia.action_space.shape == (2, 1)
    _obs, info = sandia.reset(seed=0)
    assert list(info["truth"]) == list(RigEnv("sandia").reset(seed=0)[1]["truth"])  # all of RigEnv's truth
    env = vector.unwrapped
    env.reset(seed=0)
    bad = env._plant(1)  # a far too long RK4 sub-step on a tiny chamber: plant 1 diverges

    bad = replace(bad, integrator=replace(bad.integrator, max_substep=0.01),
                  cylinder=replace(bad.cylinder, dead_volume_rod=1e-10))
    env.batch.reset_plant(1, 0.3, bad)
    env.batch.models[1].reset(0.3, 5e5, 1e5)
    diverged = False
    for _ in range(200):
        _obs, _reward, terminated, _truncated, info = env.step(np.full((3, 2), 5.0))
        if info["diverged"].any():
            diverged = True
            assert info["diverged"].tolist() == [False, True, False]
            assert terminated.tolist() == [False, True, False]
            break
    assert diverged
    _obs, reward, terminated, _truncated, info = env.step(np.full((3, 2), 2.5))
    assert reward[1] == 0.0 and info["_seed"].tolist() == [False, True, False]  # reset on the next step
    assert env.batch.diverged.size == 0


def test_make_vec_builds_the_press_vector_env() -> None:
    env = gymnasium.make_vec("servo_rigs/press-v0", num_envs=2).unwrapped
    assert isinstance(env, RigVectorEnv) and env.rig_name == "press"
    single = RigEnv("press", plant_overrides=PRESS_BLANKING)
    assert env.action_space.shape == (2, 1) and env.observation_space.shape == (2, *single.observation_space.shape)
    env = RigVectorEnv("press", 2, plant_overrides=PRESS_BLANKING)
    env.reset(seed=0)
    _obs, _reward, _terminated, _truncated, info = env.step(np.zeros((2, 1)))
    assert list(info["truth"]) == list(single.rig.truth())  # all of PressModel.truth's signals
    assert (info["truth"]["blanking_force"] > 0.0).all()  # PRESS_BLANKING: the pulse from the first period


@pytest.mark.parametrize("rig", BATCH_RIGS)
def test_a_kept_info_is_not_rewritten_by_the_next_step(rig: str) -> None:
    """``info["diverged"]`` is the step's own array: a batch that marks its failures in place (two_link, press)
    must not change what an earlier step returned."""
    env = RigVectorEnv(rig, 2)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    first = env.step(action)[4]["diverged"]
    second = env.step(action)[4]["diverged"]
    assert first is not second and not np.shares_memory(first, second)


def test_every_rig_has_a_batch_form_and_a_vector_entry_point() -> None:
    assert set(BATCH_RIGS) == set(RIGS) == set(VECTOR_ENTRY_POINTS)
    env = gymnasium.make_vec("servo_rigs/autarep-v0", num_envs=2).unwrapped
    assert isinstance(env, RigVectorEnv) and env.rig_name == "autarep" and env.action_space.shape == (2, 5)


@pytest.mark.parametrize(("build", "match"), [
    (lambda: RigVectorEnv("hust", 0), "batch size must be an integer of at least 1"),
    (lambda: RigVectorEnv("hust", 2.5), "batch size must be an integer"),
    (lambda: RigVectorEnv("crane", 2), r"unknown rig 'crane' \(known rigs: autarep, hust"),
    (lambda: RigVectorEnv("hust", 2, overrides={"io_timing_profile": "rig"}), "ideal I/O timing only"),
])
def test_bad_vector_environments_are_named(build: object, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        build()  # type: ignore[operator]


@pytest.mark.parametrize(("call", "match"), [
    (lambda env: env.step(np.full((3, 2), 2.5)), r"shape \(2, 2\)"),
    (lambda env: env.step(np.array([[2.5, 2.5], [2.5, np.nan]])), r"not finite for sub-environments \[1\]"),
    (lambda env: env.step("fast"), "must be"),
    (lambda env: env.reset(seed=1.5), "seed must be"),
    (lambda env: env.reset(seed=[1, 2, 3]), "3 seeds for 2 sub-environments"),
    (lambda env: env.reset(seed=[1, -2]), "non-negative integer"),
    (lambda env: env.reset(seed=0, options={"x0": 1}), "takes no options"),
])
def test_bad_actions_and_seeds_are_named(call: object, match: str) -> None:
    env = RigVectorEnv("hust", 2)
    env.reset(seed=0)
    with pytest.raises(ParameterError, match=match):
        call(env)  # type: ignore[operator]


def test_step_before_reset_is_named() -> None:
    with pytest.raises(ParameterError, match="before reset"):
        RigVectorEnv("hust", 2).step(np.full((2, 2), 2.5))
