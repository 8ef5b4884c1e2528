"""Aggregate real-time factor of the rigs' batch forms beside the single-plant loop, in one process, on one core.

Loops, each over ``--seconds`` of rig time, alternated for ``--rounds`` rounds, best round kept:

- ``single``: one HustModel + HustSensors, stepped period by period (what the in-process loop pays per plant);
- ``batch`` N: one HustBatch + HustBatchSensors of N plants (N in ``--sizes``), one compiled call per period;
- ``vector`` N: RigVectorEnv.step over N sub-environments (the batch plus command path, reward, info);
- ``sync`` N (N = ``--sync-size``): gymnasium's SyncVectorEnv over N RigEnv, for comparison.

Every plant has its own parameters (the ``mismatch`` scenario drawn under its index) and its own sensor
seed, with sensor noise on. Each period a proportional law written as array code (the batch's form of
a law) turns the position reading into the two valve voltages, u = 2.5 -+ kp (r - y), for the sine of
config/gym_env.yaml. Figures per integrator (``--methods``; rk4 is the default): wall time per period,
per plant-step, and the aggregate real-time factor N * rig time / wall time (one process: one core).

With ``--rigs`` including zju: ``single``, ``batch`` N and ``vector`` N for the zju plant (ZjuModel +
ZjuSensors against ZjuBatch + ZjuBatchSensors; RK4, its only integrator), the law u = 5 + kp (r - y) on
its mismatch draws, tracking the same sine about mid-stroke.

With ``--rigs`` including two_link: TwoLinkModel + JointEncoders against TwoLinkBatch +
TwoLinkBatchEncoders and its ``vector`` N (mismatch draws, RK4 with one sub-step a 1 ms period), the law
tau = g0 + kp (r - q) per joint about the starting point (a stiff spring; the benchmark's law).

With ``--rigs`` including press: PressModel + PressSensors against PressBatch + PressBatchSensors and its
``vector`` N (mismatch draws, sensor seed i, the YAML's accelerometer and reference noise on, blanking
strokes included), the law f = -g m8 a_upper on the upper-beam accelerometer (an acceleration feedback
adding a fraction g of the frame's mass; the benchmark's law, not the paper's FxLMS).

With ``--rigs`` including sandia: SandiaModel + SandiaSensors against SandiaBatch + SandiaBatchSensors and
its ``vector`` N (mismatch draws, sensor seed i, noise on; RK4 with 4 sub-steps a 1 ms period, three
modes), a PD law on the hub's encoder and tachometer readings, u = kp (r - th) - kd th', slewing the hub
to config/gym_env.yaml's sandia step (2.356 rad; clamped at the amplifier's +/-10 V at first).

With ``--rigs`` including autarep: AutarepModel + AutarepSensors against AutarepBatch + AutarepBatchSensors
and its ``vector`` N (mismatch draws, sensor seed i; torque drive, LuGre friction on every joint, RK4 with
its sub-steps chosen per step), a joint PD law with a gravity bias on the encoder readings, the velocity
their backward difference, tau = g(r) + kp (r - q) - kd (q_k - q_k-1) / h, holding config/gym_env.yaml's
autarep step (the elbow at 0.1 rad, the other joints at 0) from rest at q = 0.

    python benchmarks/batch.py [--seconds 1] [--rounds 2] [--sizes 1,10,100,300] [--methods rk4,dopri5]
        [--rigs hust,zju,two_link,press,sandia,autarep]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import gymnasium
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_description, write_figures

from plant_nodes.models.autarep import AutarepModel, AutarepParams, load_autarep_params
from plant_nodes.models.autarep_batch import AutarepBatch, AutarepBatchSensors
from plant_nodes.models.hust import HustModel, HustParams, load_hust_params
from plant_nodes.models.hust_batch import HustBatch, HustBatchSensors
from plant_nodes.models.press import PressModel, PressParams, load_press_params
from plant_nodes.models.press_batch import PressBatch, PressBatchSensors
from plant_nodes.models.sandia import SandiaModel, SandiaParams, load_sandia_params
from plant_nodes.models.sandia_batch import SandiaBatch, SandiaBatchSensors
from plant_nodes.models.two_link import TwoLinkModel, TwoLinkParams, load_two_link_params
from plant_nodes.models.two_link_batch import TwoLinkBatch, TwoLinkBatchEncoders
from plant_nodes.models.zju import ZjuModel, ZjuParams, load_zju_params
from plant_nodes.models.zju_batch import ZjuBatch, ZjuBatchSensors
from plant_nodes.scenarios import ScenarioChoice, draw_choice
from plant_nodes.sensors.autarep import make_sensors as make_autarep_sensors
from plant_nodes.sensors.encoders import JointEncoders
from plant_nodes.sensors.hust import HustSensors
from plant_nodes.sensors.press import make_sensors as make_press_sensors
from plant_nodes.sensors.sandia import make_sensors as make_sandia_sensors
from plant_nodes.sensors.zju import make_sensors as make_zju_sensors
from rig_experiments.gym_env import RigEnv
from rig_experiments.gym_vector import RigVectorEnv

RESULTS = Path(__file__).resolve().parent / "results" / "batch.json"
TARGET_AGGREGATE = 10_000.0  # issue 20 item 2: x real time in aggregate per core, a few hundred plants
KP = 20.0  # V/m: 0.1 m of error opens each valve by 2 V (the benchmark's law; not a paper controller)
NULL = 2.5
WARM_UP_PERIODS = 20
SINE = (0.15, 0.1, 0.5)  # offset (m), amplitude (m), frequency (Hz): config/gym_env.yaml's hust reference
ZJU_KP, ZJU_NULL = 50.0, 5.0  # V/m, V: 0.1 m of error moves the zju valve 5 V off its null (the benchmark's law)
ZJU_SINE = (0.0, 0.1, 0.5)  # the same sine about the zju cylinder's mid-stroke (x = 0)
ARM_KP, ARM_HOLD = 500.0, (60.0, 15.0)  # N m/rad and N m: the arm's spring law about its start, and a bias
HUB_KP, HUB_KD = 10.0, 2.0  # V/rad, V s/rad: sandia's PD on the hub (the benchmark's law; not a paper controller)
HUB_TARGET = 2.356  # rad: config/gym_env.yaml's sandia step (the paper's slew)
RIGS = ("hust", "zju", "two_link", "press", "sandia", "autarep")


def plant_params(n: int, method: str) -> list[HustParams]:
    """n plants: plant i drawn by the mismatch scenario under seed i, sensor seed i, noise on."""
    plants = []
    for i in range(n):
        draw = draw_choice("hust", ScenarioChoice("mismatch", i, 1.0))
        plants.append(load_hust_params(overrides={**draw.overrides, "integrator.method": method,
                                                  "sensors.noise": True, "sensors.seed": i}))
    return plants


def reference(period: float, n: int, sine: tuple[float, float, float] = SINE) -> np.ndarray:
    t = np.arange(n + 1) * period
    offset, amplitude, frequency = sine
    return offset + amplitude * np.sin(2.0 * np.pi * frequency * t)


def single_loop(params: HustParams, r: np.ndarray) -> float:
    """Seconds for len(r) - 1 periods of one plant and its sensors with the law."""
    model, sensors = HustModel(params), HustSensors(params.sensors, params.pneumatics.atmospheric_pressure)
    h = params.period
    u = np.empty(2)
    start = time.perf_counter()
    for k in range(len(r) - 1):
        y = sensors.sample(model.truth())["position"]
        e = KP * (r[k] - y)
        u[0], u[1] = NULL + e, NULL - e
        model.step(u, h)
    return time.perf_counter() - start


def batch_loop(params: list[HustParams], r: np.ndarray) -> float:
    """Seconds for len(r) - 1 periods of the batch and its sensors with the law as array code."""
    batch = HustBatch(params)
    sensors = HustBatchSensors([p.sensors for p in params], [p.pneumatics.atmospheric_pressure for p in params])
    h = params[0].period
    u = np.empty((len(params), 2))
    start = time.perf_counter()
    for k in range(len(r) - 1):
        y = sensors.sample(batch.truth_array())[:, 0]
        e = KP * (r[k] - y)
        u[:, 0], u[:, 1] = NULL + e, NULL - e
        batch.step(u, h)
    if batch.diverged.size:
        raise RuntimeError(f"plants {batch.diverged.tolist()} diverged")
    return time.perf_counter() - start


def zju_plant_params(n: int) -> list[ZjuParams]:
    """n zju plants: plant i drawn by the mismatch scenario under seed i, sensor seed i, noise on."""
    return [load_zju_params(overrides={**draw_choice("zju", ScenarioChoice("mismatch", i, 1.0)).overrides,
                                       "sensors.noise": True, "sensors.seed": i}) for i in range(n)]


def zju_single_loop(params: ZjuParams, r: np.ndarray) -> float:
    """Seconds for len(r) - 1 periods of one zju plant and its sensors with the law."""
    model, sensors = ZjuModel(params), make_zju_sensors(params)
    h = params.period
    u = np.empty(1)
    start = time.perf_counter()
    for k in range(len(r) - 1):
        y = sensors.sample(model.truth())["position"]
        u[0] = ZJU_NULL + ZJU_KP * (r[k] - y)
        model.step(u, h)
    return time.perf_counter() - start


def zju_batch_loop(params: list[ZjuParams], r: np.ndarray) -> float:
    """Seconds for len(r) - 1 periods of the zju batch and its sensors with the law as array code."""
    batch = ZjuBatch(params)
    sensors = ZjuBatchSensors([p.sensors for p in params], [p.pneumatics.atmospheric_pressure for p in params])
    h = params[0].period
    u = np.empty((len(params), 1))
    start = time.perf_counter()
    for k in range(len(r) - 1):
        y = sensors.sample(batch.truth_array())[:, 0]
        u[:, 0] = ZJU_NULL + ZJU_KP * (r[k] - y)
        batch.step(u, h)
    if batch.diverged.size:
        raise RuntimeError(f"zju plants {batch.diverged.tolist()} diverged")
    return time.perf_counter() - start


def arm_plant_params(n: int) -> list[TwoLinkParams]:
    """n arms: arm i drawn by the two_link mismatch scenario under seed i."""
    return [load_two_link_params(overrides=draw_choice("two_link", ScenarioChoice("mismatch", i, 1.0)).overrides)
            for i in range(n)]


def arm_single_loop(params: TwoLinkParams, n: int) -> float:
    """Seconds for n periods of one arm and its encoders with the spring law."""
    model, encoders = TwoLinkModel(params), JointEncoders(("q1", "q2"), params.encoders)
    r1, r2 = params.initial.q
    h = params.period
    u = np.empty(2)
    start = time.perf_counter()
    for _ in range(n):
        q = encoders.sample(model.state)
        u[0], u[1] = ARM_HOLD[0] + ARM_KP * (r1 - q["q1"]), ARM_HOLD[1] + ARM_KP * (r2 - q["q2"])
        model.step(u, h)
    return time.perf_counter() - start


def arm_batch_loop(params: list[TwoLinkParams], n: int) -> float:
    """Seconds for n periods of the arm batch and its encoders with the spring law as array code."""
    batch, encoders = TwoLinkBatch(params), TwoLinkBatchEncoders([p.encoders for p in params])
    batch.reset()
    r = np.array([p.initial.q for p in params])
    h = params[0].period
    start = time.perf_counter()
    for _ in range(n):
        q = encoders.sample(batch.state)
        batch.step(ARM_HOLD + ARM_KP * (r - q), h)
    if batch.diverged.size:
        raise RuntimeError(f"arms {batch.diverged.tolist()} diverged")
    return time.perf_counter() - start


def measure_arm(seconds: float, rounds: int, sizes: list[int]) -> dict[str, object]:
    """The two_link single loop and batches, alternated round by round, best round kept."""
    plants = arm_plant_params(max(sizes))
    period = plants[0].period
    n = round(seconds / period)
    cases = loop_cases(lambda m: arm_single_loop(plants[0], m), lambda s, m: arm_batch_loop(plants[:s], m), sizes)
    add_vector_cases(cases, "two_link", sizes, arm_law)
    return rig_figures("two_link", "rk4", cases, rounds, n, period)


def hub_plant_params(n: int) -> list[SandiaParams]:
    """n beams: beam i drawn by the sandia mismatch scenario under seed i, sensor seed i, noise on."""
    return [load_sandia_params(overrides={**draw_choice("sandia", ScenarioChoice("mismatch", i, 1.0)).overrides,
                                          "sensors.noise": True, "sensors.seed": i}) for i in range(n)]


def hub_single_loop(params: SandiaParams, n: int) -> float:
    """Seconds for n periods of one beam and its sensors with the PD law."""
    model = SandiaModel(params)
    sensors = make_sandia_sensors(params, model)
    h = params.period
    u = np.empty(1)
    start = time.perf_counter()
    for _ in range(n):
        y = sensors.sample(model.truth())
        u[0] = HUB_KP * (HUB_TARGET - y["hub_angle"]) - HUB_KD * y["hub_velocity"]
        model.step(u, h)
    return time.perf_counter() - start


def hub_batch_loop(params: list[SandiaParams], n: int) -> float:
    """Seconds for n periods of the beam batch and its sensors with the PD law as array code."""
    batch = SandiaBatch(params)
    sensors = SandiaBatchSensors([p.sensors for p in params], [p.motor.gear_ratio for p in params])
    h = params[0].period
    u = np.empty((len(params), 1))
    start = time.perf_counter()
    for _ in range(n):
        y = sensors.sample(batch.truth_array())
        u[:, 0] = HUB_KP * (HUB_TARGET - y[:, 0]) - HUB_KD * y[:, 1]
        batch.step(u, h)
    if batch.diverged.size:
        raise RuntimeError(f"beams {batch.diverged.tolist()} diverged")
    return time.perf_counter() - start


def measure_hub(seconds: float, rounds: int, sizes: list[int]) -> dict[str, object]:
    """The sandia single loop and batches, alternated round by round, best round kept."""
    plants = hub_plant_params(max(sizes))
    period = plants[0].period
    n = round(seconds / period)
    cases = loop_cases(lambda m: hub_single_loop(plants[0], m), lambda s, m: hub_batch_loop(plants[:s], m), sizes)
    add_vector_cases(cases, "sandia", sizes, hub_law)
    return rig_figures("sandia", "rk4", cases, rounds, n, period)


def hub_law(observation: np.ndarray) -> np.ndarray:
    """u = kp (r - th) - kd th' on a sandia observation [hub_angle, hub_velocity, accel x2, r, r', ...]."""
    return (HUB_KP * (observation[:, 4] - observation[:, 0]) - HUB_KD * observation[:, 1])[:, None]


def hust_law(observation: np.ndarray) -> np.ndarray:
    """u = 2.5 -+ kp (r - y) on a hust observation [position, p1, p2, reference...]."""
    e = KP * (observation[:, 3] - observation[:, 0])
    return np.column_stack([NULL + e, NULL - e])


def zju_law(observation: np.ndarray) -> np.ndarray:
    """u = 5 + kp (r - y) on a zju observation [position, velocity, pa, pb, ps, reference...]."""
    return (ZJU_NULL + ZJU_KP * (observation[:, 5] - observation[:, 0]))[:, None]


def arm_law(observation: np.ndarray) -> np.ndarray:
    """tau = g0 + kp (r - q) on a two_link observation [q1, q2, r1, r2, ...]."""
    return ARM_HOLD + ARM_KP * (observation[:, 2:4] - observation[:, 0:2])


def env_loop(env: gymnasium.vector.VectorEnv, n: int, law: Callable[[np.ndarray], np.ndarray] = hust_law) -> float:
    """Seconds for n steps of a vector environment with ``law`` on its observations (sensors, then reference)."""
    observation, _info = env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(n):
        observation, *_ = env.step(law(observation))
    return time.perf_counter() - start


def figures(wall: float, n_plants: int, n_periods: int, period: float) -> dict[str, float]:
    return {"plants": n_plants, "us_per_period": round(wall / n_periods * 1e6, 2),
            "us_per_plant_step": round(wall / n_periods / n_plants * 1e6, 3),
            "aggregate_real_time_factor": round(n_plants * n_periods * period / wall, 1)}


def measure(method: str, seconds: float, rounds: int, sizes: list[int], sync_size: int) -> dict[str, object]:
    plants = plant_params(max(sizes), method)
    period = plants[0].period
    n = round(seconds / period)
    r = reference(period, n)
    episode = {"episode": 2 * seconds, "scenario": "mismatch", "sensor_noise": True}
    plant = {"integrator.method": method}
    cases: dict[str, tuple[int, Callable[[int], float]]] = {
        "single": (1, lambda m: single_loop(plants[0], r[:m + 1]))}
    for size in sizes:
        cases[f"batch_{size}"] = (size, lambda m, s=size: batch_loop(plants[:s], r[:m + 1]))
    for size in sizes:
        vector = RigVectorEnv("hust", size, overrides=episode, plant_overrides=plant)
        cases[f"vector_{size}"] = (size, lambda m, v=vector: env_loop(v, m))
    if sync_size:
        sync = gymnasium.vector.SyncVectorEnv([lambda: RigEnv("hust", overrides=episode, plant_overrides=plant)
                                               for _ in range(sync_size)])
        cases[f"sync_{sync_size}"] = (sync_size, lambda m: env_loop(sync, m))
    best = best_rounds(cases, rounds, n)
    out: dict[str, object] = {"method": method, "periods": n, "period_s": period}
    for name, (size, _run) in cases.items():
        out[name] = figures(best[name], size, n, period)
    return out


def add_vector_cases(cases: dict[str, tuple[int, Callable[[int], float]]], rig: str, sizes: list[int],
                     law: Callable[[np.ndarray], np.ndarray]) -> None:
    """``vector_N``: RigVectorEnv of ``rig`` (mismatch draws, noise on, long episodes) driven by ``law``."""
    episode = {"episode": 1000.0, "scenario": "mismatch", "sensor_noise": True}
    for size in sizes:
        vector = RigVectorEnv(rig, size, overrides=episode)
        cases[f"vector_{size}"] = (size, lambda m, v=vector: env_loop(v, m, law))


def loop_cases(single: Callable[[int], float], batch: Callable[[int, int], float],
               sizes: list[int]) -> dict[str, tuple[int, Callable[[int], float]]]:
    """``single`` (periods -> seconds) and ``batch_N`` (plants, periods -> seconds) for every size."""
    cases: dict[str, tuple[int, Callable[[int], float]]] = {"single": (1, single)}
    for size in sizes:
        cases[f"batch_{size}"] = (size, lambda m, s=size: batch(s, m))
    return cases


def rig_figures(rig: str, method: str, cases: dict[str, tuple[int, Callable[[int], float]]], rounds: int, n: int,
                period: float) -> dict[str, object]:
    """The cases alternated round by round, the best round of each as figures."""
    best = best_rounds(cases, rounds, n)
    out: dict[str, object] = {"rig": rig, "method": method, "periods": n, "period_s": period}
    for name, (size, _run) in cases.items():
        out[name] = figures(best[name], size, n, period)
    return out


def best_rounds(cases: dict[str, tuple[int, Callable[[int], float]]], rounds: int, n: int) -> dict[str, float]:
    """Each case warmed up, then run for ``n`` periods in ``rounds`` alternated rounds; its best seconds."""
    for _size, run in cases.values():
        run(WARM_UP_PERIODS)  # numba's compiled code loaded, caches and branch predictors warm
    best: dict[str, float] = {}
    for _ in range(rounds):
        for name, (_size, run) in cases.items():
            best[name] = min(best.get(name, np.inf), run(n))
    return best


def measure_zju(seconds: float, rounds: int, sizes: list[int]) -> dict[str, object]:
    """The zju single loop and batches, alternated round by round, best round kept."""
    plants = zju_plant_params(max(sizes))
    period = plants[0].period
    n = round(seconds / period)
    r = reference(period, n, ZJU_SINE)
    cases = loop_cases(lambda m: zju_single_loop(plants[0], r[:m + 1]),
                       lambda s, m: zju_batch_loop(plants[:s], r[:m + 1]), sizes)
    add_vector_cases(cases, "zju", sizes, zju_law)
    return rig_figures("zju", "rk4", cases, rounds, n, period)


# ---- press (issue 20 item 2) ----------------------------------------------------------------------
PRESS_MASS_RATIO = 0.5  # g of f = -g m8 a_upper: the actuator adds half the frame's mass (the benchmark's law)


def press_plant_params(n: int) -> list[PressParams]:
    """n presses: press i drawn by the press mismatch scenario under seed i, sensor seed i (noise as the YAML)."""
    return [load_press_params(overrides={**draw_choice("press", ScenarioChoice("mismatch", i, 1.0)).overrides,
                                         "sensors.seed": i}) for i in range(n)]


def press_gain(params: PressParams) -> float:
    """The law's gain [N per m/s^2]: PRESS_MASS_RATIO of the press's frame mass."""
    return PRESS_MASS_RATIO * params.mass.frame


def press_single_loop(params: PressParams, n: int) -> float:
    """Seconds for n periods of one press and its sensors with the acceleration feedback."""
    model, sensors = PressModel(params), make_press_sensors(params)
    gain, h = press_gain(params), params.period
    u = np.empty(1)
    start = time.perf_counter()
    for _ in range(n):
        u[0] = -gain * sensors.sample(model.truth())["acc_upper"]
        model.step(u, h)
    return time.perf_counter() - start


def press_batch_loop(params: list[PressParams], n: int) -> float:
    """Seconds for n periods of the press batch and its sensors with the acceleration feedback as array code."""
    batch, sensors = PressBatch(params), PressBatchSensors([p.sensors for p in params])
    gain = np.array([[press_gain(p)] for p in params])
    h = params[0].period
    start = time.perf_counter()
    for _ in range(n):
        batch.step(-gain * sensors.sample(batch.truth_array())[:, 0:1], h)
    if batch.diverged.size:
        raise RuntimeError(f"presses {batch.diverged.tolist()} diverged")
    return time.perf_counter() - start


def measure_press(seconds: float, rounds: int, sizes: list[int]) -> dict[str, object]:
    """The press single loop, batches and vector environments, alternated round by round, best round kept."""
    plants = press_plant_params(max(sizes))
    period = plants[0].period
    n = round(seconds / period)
    cases = loop_cases(lambda m: press_single_loop(plants[0], m), lambda s, m: press_batch_loop(plants[:s], m), sizes)
    gain = press_gain(load_press_params())  # the nominal frame mass: the mismatch scenario does not draw it
    # observation [acc_upper, acc_lower, excitation_force, reference...]
    add_vector_cases(cases, "press", sizes, lambda observation: -gain * observation[:, 0:1])
    return rig_figures("press", "exact", cases, rounds, n, period)
# ---- end of press ---------------------------------------------------------------------------------


# ---- autarep (issue 20 item 2) --------------------------------------------------------------------
JOINT_KP, JOINT_KD = 200.0, 10.0  # N m/rad, N m s/rad: autarep's joint PD (the benchmark's law, not the paper's)
JOINT_STEP = ("elbow", 0.1)  # joint, rad: config/gym_env.yaml's autarep reference (joint_step)


def autarep_plant_params(n: int) -> list[AutarepParams]:
    """n arms: arm i drawn by the autarep mismatch scenario under seed i, sensor seed i."""
    return [load_autarep_params(overrides={**draw_choice("autarep", ScenarioChoice("mismatch", i, 1.0)).overrides,
                                           "sensors.seed": i}) for i in range(n)]


def joint_target(params: AutarepParams) -> tuple[np.ndarray, np.ndarray]:
    """(r, g(r)): the held pose [rad] and the nominal arm's gravity torques there [N m] (the law's bias)."""
    import pinocchio as pin

    r = np.zeros(len(params.robot.joints))
    joint, angle = JOINT_STEP
    r[params.robot.joints.index(joint)] = angle
    model = AutarepModel(params)
    return r, np.array(pin.computeGeneralizedGravity(model.model, model.data, r))


class JointPd:
    """tau = g(r) + kp (r - q) - kd (q - q_previous) / h on rows of encoder readings (array code)."""

    def __init__(self, target: tuple[np.ndarray, np.ndarray], period: float) -> None:
        self.r, self.bias = target
        self.period = period
        self.previous: np.ndarray | None = None

    def __call__(self, q: np.ndarray) -> np.ndarray:
        rate = 0.0 if self.previous is None else (q - self.previous) / self.period
        self.previous = q
        return self.bias + JOINT_KP * (self.r - q) - JOINT_KD * rate

    def on_observation(self, observation: np.ndarray) -> np.ndarray:
        """The law on a vector env's observation [the five joints, reference...]."""
        return self(observation[:, :len(self.r)].copy())


def autarep_single_loop(params: AutarepParams, target: tuple[np.ndarray, np.ndarray], n: int) -> float:
    """Seconds for n periods of one arm and its encoders with the PD law."""
    model = AutarepModel(params)
    sensors = make_autarep_sensors(params, model)
    law, joints, h = JointPd(target, params.period), params.robot.joints, params.period
    start = time.perf_counter()
    for _ in range(n):
        readings = sensors.sample(model.state)
        model.step(law(np.array([readings[j] for j in joints])), h)
    return time.perf_counter() - start


def autarep_batch_loop(params: list[AutarepParams], target: tuple[np.ndarray, np.ndarray], n: int) -> float:
    """Seconds for n periods of the arm batch and its encoders with the PD law as array code."""
    batch = AutarepBatch(params)
    sensors = AutarepBatchSensors([p.sensors for p in params], params[0].robot.joints)
    law, h = JointPd(target, params[0].period), params[0].period
    start = time.perf_counter()
    for _ in range(n):
        batch.step(law(sensors.sample(batch.state)), h)  # the encoders read the angles, the state's first columns
    if batch.diverged.size:
        raise RuntimeError(f"arms {batch.diverged.tolist()} diverged")
    return time.perf_counter() - start


def measure_autarep(seconds: float, rounds: int, sizes: list[int]) -> dict[str, object]:
    """The autarep single loop, batches and vector environments, alternated round by round, best round kept."""
    plants = autarep_plant_params(max(sizes))
    period = plants[0].period
    n = round(seconds / period)
    target = joint_target(load_autarep_params())
    cases = loop_cases(lambda m: autarep_single_loop(plants[0], target, m),
                       lambda s, m: autarep_batch_loop(plants[:s], target, m), sizes)
    for size in sizes:  # a law per vector env: the derivative keeps its previous readings
        add_vector_cases(cases, "autarep", [size], JointPd(target, period).on_observation)
    return rig_figures("autarep", "rk4", cases, rounds, n, period)
# ---- end of autarep -------------------------------------------------------------------------------


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="rig time per loop (s)")
    parser.add_argument("--rounds", type=int, default=2, help="rounds of all loops, alternated; best kept")
    parser.add_argument("--sizes", default="1,10,100,300", help="comma-separated batch sizes")
    parser.add_argument("--sync-size", type=int, default=10, help="SyncVectorEnv size for comparison (0: none)")
    parser.add_argument("--methods", default="rk4,dopri5", help="comma-separated integrator methods")
    parser.add_argument("--rigs", default=",".join(RIGS), help=f"comma-separated rigs, of {', '.join(RIGS)}")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    try:
        sizes = [int(s) for s in args.sizes.split(",")]
    except ValueError:
        parser.error(f"--sizes must be comma-separated integers, got {args.sizes!r}")
    if any(s < 1 for s in sizes) or args.seconds <= 0.0 or args.rounds < 1 or args.sync_size < 0:
        parser.error("--sizes must be >= 1, --seconds > 0, --rounds >= 1, --sync-size >= 0")
    rigs = args.rigs.split(",")
    if not set(rigs) <= set(RIGS):
        parser.error(f"--rigs must name {', '.join(RIGS)}, got {args.rigs!r}")
    machine = machine_description()
    results = []
    runs = [(lambda m=method: measure(m, args.seconds, args.rounds, sizes, args.sync_size))
            for method in args.methods.split(",")] if "hust" in rigs else []
    if "zju" in rigs:
        runs.append(lambda: measure_zju(args.seconds, args.rounds, sizes))
    if "two_link" in rigs:
        runs.append(lambda: measure_arm(args.seconds, args.rounds, sizes))
    if "press" in rigs:
        runs.append(lambda: measure_press(args.seconds, args.rounds, sizes))
    if "sandia" in rigs:
        runs.append(lambda: measure_hub(args.seconds, args.rounds, sizes))
    if "autarep" in rigs:
        runs.append(lambda: measure_autarep(args.seconds, args.rounds, sizes))
    for run in runs:
        result = run()
        results.append(result)
        label = f"{result.get('rig', 'hust')} {result['method']}"
        for name, row in result.items():
            if isinstance(row, dict):
                print(f"{label:15s} {name:11s} {row['us_per_period']:9.1f} us/period  "
                      f"{row['us_per_plant_step']:7.2f} us/plant-step  {row['aggregate_real_time_factor']:8.1f}x")
    write_figures({"benchmark": "batch", "machine": machine, "seconds": args.seconds, "rounds": args.rounds,
                   "target_aggregate_real_time_factor": TARGET_AGGREGATE, "load_average_end": list(os.getloadavg()),
                   "methods": results}, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
