"""A Gymnasium environment per rig: the plant node's :class:`~plant_nodes.rig.Rig`, stepped by a policy.

The environment drives the rig through the plant node's own operations (:mod:`plant_nodes.rig`), in the
order of its lock-step loop and of :func:`rig_experiments.closed_loop.run_closed_loop`::

    reset():  rig.reset(); rig.advance(0); y_0 = rig.sample(0)            -> observation 0
    step(u):  rig.accept(u); rig.apply(k); rig.advance(k + 1); y_k+1 = rig.sample(k + 1)

so a policy sees what a controller node sees over topics: the sensor readings as the plant publishes
them (range, resolution, noise and calibration errors when on, the rig's I/O timing), at the rig's
period, and its action goes through the rig's command path (range check, clamp, DAC). Observations are
the sensor channels in the interface's order, then the reference the reference node would publish at
that sample (its value and derivatives, as the controllers get them). Actions are the command's
channels within its bounds. ``reset(seed=...)`` draws the plant scenario (:mod:`plant_nodes.scenarios`)
and the sensors' noise under that seed. The reward and the episode's end come from
``config/gym_env.yaml``: squared tracking error and effort, each normalised, and leaving the travel.

:class:`ControllerPolicy` wraps a paper controller (:mod:`controller_nodes.registry`) as a policy, so
the papers' laws are the baselines; run through the environment, it gives the readings of the same
controller over topics (tests/rig_experiments/test_gym_env.py). ``gymnasium.make("servo_rigs/<rig>-v0")``
builds an environment once this module is imported.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, SupportsFloat

import gymnasium
import numpy as np

from controller_nodes.reference_params import ReferenceParams, build_reference
from controller_nodes.references import Reference
from controller_nodes.registry import make_controller
from msgs_bridge.errors import ParameterError
from msgs_bridge.interfaces import RigInterface, rig_interfaces
from msgs_bridge.params import flatten, from_mapping, param, read_yaml, unflatten
from msgs_bridge.share import config_file
from msgs_bridge.simtime import step_time_ns
from plant_nodes.rig import Rig
from plant_nodes.scenarios import SCENARIOS, ScenarioChoice
from rig_experiments.closed_loop import PERIOD_TOLERANCE_S

ENV_ID = "servo_rigs/{rig}-v0"
SEED_LIMIT = 2**31  # a seed drawn by the environment's own generator (reset without a seed) is below this
NOISE_OVERRIDES = ("sensors.noise", "sensors.acceleration_noise", "sensors.reference_noise",  # the press names its two
                   "sensors.calibration_error")  # sensor_noise turns on those the rig has
SENSOR_SEED = "sensors.seed"
VECTOR_ENTRY_POINTS = {rig: "rig_experiments.gym_vector:make_vector_env"
                       for rig in ("hust", "zju", "two_link", "press", "sandia", "autarep")}  # with a batch form


@dataclass(frozen=True)
class RewardParams:
    """The default reward: r = -(w_e mean(e_i / span_i)^2 + w_u mean((u_j - safe_j) / span_u)^2)."""

    tracking_weight: float = param(1.0, low=0.0, doc="weight of the normalised squared tracking error")
    effort_weight: float = param(0.01, low=0.0, doc="weight of the normalised squared command minus the safe one")
    leave_travel_penalty: float = param(10.0, low=0.0, doc="subtracted once when a tracked axis leaves its travel")


@dataclass(frozen=True)
class EnvParams:
    """An episode: its length, reference, plant scenario and reward (``config/gym_env.yaml``)."""

    reference: ReferenceParams = param(doc="the reference of every episode (controller_nodes.reference_params)")
    episode: float = param(5.0, unit="s", low=0.0, low_exclusive=True, doc="rig time per episode; then truncated")
    scenario: str = param("nominal", doc="plant scenario drawn at reset(seed): " + ", ".join(SCENARIOS))
    scenario_scale: float = param(1.0, low=0.0, doc="how far the drawn plant moves from nominal (0: nominal)")
    sensor_noise: bool = param(False, doc="turn the sensors' noise and calibration errors on (false: as the rig's "
                                          "YAML has them); their generator is seeded by reset(seed) either way")
    io_timing_profile: str = param("ideal", doc="the rig's I/O timing profile (plant_nodes/config/<rig>.yaml)")
    reward: RewardParams = param(RewardParams(), doc="reward weights")

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise ParameterError(f"scenario: unknown scenario {self.scenario!r} (known: {', '.join(SCENARIOS)})")


def load_env_params(rig: str, overrides: Mapping[str, Any] | None = None, path: str | Path | None = None) -> EnvParams:
    """``rig``'s episode parameters: the YAML's defaults, its section, then ``overrides`` (nested or dotted)."""
    document = read_yaml(path or config_file("rig_experiments", "gym_env.yaml"))
    if rig not in document:
        raise ParameterError(f"gym_env.yaml has no section for rig '{rig}' (rigs: "
                             f"{', '.join(k for k in document if k != 'defaults')})")
    merged = _merge(_merge(dict(document.get("defaults", {})), document[rig]), unflatten(dict(overrides or {})))
    return from_mapping(EnvParams, merged, f"{rig}.")


def _merge(base: dict[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    merged = dict(base)
    for key, value in top.items():
        merged[key] = _merge(merged.get(key, {}), value) if isinstance(value, Mapping) and key != "reference" \
            else value
    return merged


def check_seed(seed: Any) -> int | None:
    """``seed`` as reset() takes it: None or an integer >= 0; ParameterError otherwise."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"reset(seed=...): the seed must be a non-negative integer or None, got {seed!r}")
    return int(seed)


@dataclass(frozen=True)
class _Axes:
    """The tracked axes: their channels' indices in the observation, and their travels [low, high]."""

    readings: tuple[int, ...]
    lows: tuple[float, ...]
    highs: tuple[float, ...]
    spans: tuple[float, ...]


def _tracked_axes(interface: RigInterface, channels: tuple[str, ...]) -> _Axes:
    """The tracked joints' position channels (or the regulated channels), in the reference's order."""
    if interface.regulated:
        names = interface.regulated
        travel = [(float(interface.travel[0]), float(interface.travel[1]))] * len(names)
    else:
        names = tuple(_position_channel(interface, joint) for joint in interface.tracked_joints)
        travel = [interface.joint_travel(joint) for joint in interface.tracked_joints]
    return _Axes(tuple(channels.index(n) for n in names), tuple(t[0] for t in travel), tuple(t[1] for t in travel),
                 tuple(t[1] - t[0] for t in travel))


def _position_channel(interface: RigInterface, joint: str) -> str:
    for sensor in interface.sensors:
        if sensor.field == "position" and (sensor.joint or interface.joint) == joint:
            return sensor.channel
    raise ParameterError(f"rig interface: no position sensor for the tracked joint '{joint}'")


def action_array(action: Any, shape: tuple[int, ...], what: str, channels: str) -> np.ndarray:
    """``action`` as float64 of ``shape``; ParameterError naming ``what`` and its ``channels`` otherwise."""
    try:
        command = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{what} must be {math.prod(shape)} numbers ({channels}) of shape {shape}, "
                             f"got {action!r}") from None
    if command.shape != shape:
        raise ParameterError(f"{what} must have shape {shape} ({channels}), got shape {command.shape}")
    return command


class RigEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """One rig as a Gymnasium environment (see the module docstring).

    ``params`` (default: :func:`load_env_params` with ``overrides``) sets the episode;
    ``plant_overrides`` (dotted plant parameters) apply on top of the scenario's draw, as
    ``--plant-overrides`` does. ParameterError names a bad rig, parameter or override.
    """

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012  (Gymnasium's class attribute)

    def __init__(self, rig: str, *, params: EnvParams | None = None, overrides: Mapping[str, Any] | None = None,
                 plant_overrides: Mapping[str, Any] | None = None) -> None:
        if rig not in rig_interfaces():
            raise ParameterError(f"unknown rig '{rig}' (known rigs: {', '.join(sorted(rig_interfaces()))})")
        self.rig_name = rig
        self.params = params if params is not None else load_env_params(rig, overrides)
        self._plant_overrides = dict(plant_overrides or {})
        self._sensor_parameters: frozenset[str] | None = None
        self.rig = self._build(0)
        interface = self.rig.interface
        self.reference: Reference = build_reference(self.params.reference, interface)
        self.sensor_channels = tuple(s.channel for s in interface.sensors)
        n_reference = len(np.ravel(self.reference.derivatives(0.0)))
        self.observation_names = self.sensor_channels + tuple(f"reference[{i}]" for i in range(n_reference))
        self.action_names = tuple(interface.command.channels)
        sensors_low = np.array([s.low for s in interface.sensors], dtype=np.float64)
        sensors_high = np.array([s.high for s in interface.sensors], dtype=np.float64)
        self.observation_space = gymnasium.spaces.Box(
            low=np.concatenate([sensors_low, np.full(n_reference, -np.inf)]),
            high=np.concatenate([sensors_high, np.full(n_reference, np.inf)]), dtype=np.float64)
        command = interface.command
        n_actions = len(command.channels)
        self.action_space = gymnasium.spaces.Box(low=np.full(n_actions, command.low),
                                                 high=np.full(n_actions, command.high), dtype=np.float64)
        self._safe_list = [float(v) for v in command.safe]
        self._command_span = float(command.high - command.low)
        self._axes = _tracked_axes(interface, self.sensor_channels)
        self.period = self.rig.period
        self.max_steps = round(self.params.episode / self.period)
        self._k = 0
        self._started = False

    # -- the plant ----------------------------------------------------------------------------
    def _build(self, seed: int) -> Rig:
        """A fresh rig for ``seed``: the scenario drawn under it, the sensors' generator seeded with it.

        Rebuilt at every reset (15-45 ms), so that an episode never inherits a generator's state.
        """
        p = self.params
        overrides: dict[str, Any] = {}
        if self._sensor_parameters is None:  # the first build: learn which sensor parameters the rig has
            self._sensor_parameters = frozenset(flatten(Rig.build(self.rig_name).params))
        if p.sensor_noise:
            overrides.update({name: True for name in NOISE_OVERRIDES if name in self._sensor_parameters})
        if SENSOR_SEED in self._sensor_parameters:
            overrides[SENSOR_SEED] = seed
        return Rig.build(self.rig_name, overrides={**overrides, **self._plant_overrides},
                         io_timing_profile=p.io_timing_profile,
                         scenario=ScenarioChoice(p.scenario, seed, p.scenario_scale))

    # -- Gymnasium ------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Back to rest, the plant drawn under ``seed`` (None: the next seed of the environment's generator)."""
        seed = check_seed(seed)
        super().reset(seed=seed)
        if options:
            raise ParameterError(f"reset(options=...): this environment takes no options, got {sorted(options)}")
        draw_seed = seed if seed is not None else int(self.np_random.integers(SEED_LIMIT))
        self.rig = self._build(draw_seed)
        self.rig.advance(0)
        self._k, self._started = 0, True
        values, truth = self._observe()
        return np.array(values), self._info(truth, None, draw_seed)

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply ``action`` to the present sample, advance one period, observe the next sample."""
        if not self._started:
            raise ParameterError("step() before reset(): call reset() first")
        message = self.rig.accept(self._checked_action(action))
        self.rig.apply(self._k)
        self.rig.advance(self._k + 1)
        self._k += 1
        values, truth = self._observe()
        outside = self._outside_travel(values)
        reward = self._reward(values) - (self.params.reward.leave_travel_penalty if outside else 0.0)
        truncated = self._k >= self.max_steps and not outside
        if outside or truncated:
            self._started = False
        return np.array(values), reward, outside, truncated, self._info(truth, message, None)

    # -- helpers ----------------------------------------------------------------------------------
    @property
    def time_s(self) -> float:
        """The present sample's time t_k (whole nanoseconds, as the graph stamps it)."""
        return step_time_ns(self._k, self.period) / 1e9

    def _observe(self) -> tuple[list[float], Mapping[str, float]]:
        """The observation's values (sensor channels, then the reference) and the truth of the present sample.

        Plain floats: at a handful of values a numpy operation costs more than the arithmetic."""
        truth, readings = self.rig.sample(self._k)
        reference = np.ravel(self.reference.derivatives(self.time_s)).tolist()
        return [float(readings[c]) for c in self.sensor_channels] + reference, truth

    def _checked_action(self, action: Any) -> np.ndarray:
        command = action_array(action, self.action_space.shape, f"action of rig '{self.rig_name}'",
                               ", ".join(self.action_names))
        if not np.isfinite(command).all():
            bad = [name for name, value in zip(self.action_names, command, strict=True) if not np.isfinite(value)]
            raise ParameterError(f"action of rig '{self.rig_name}': {', '.join(bad)} not finite ({command.tolist()})")
        return command

    def _reward(self, values: list[float]) -> float:
        weights, axes = self.params.reward, self._axes
        n_sensors = len(self.sensor_channels)
        error = sum(((values[i] - values[n_sensors + j]) / axes.spans[j]) ** 2
                    for j, i in enumerate(axes.readings)) / len(axes.readings)
        command = self.rig.command.tolist()
        effort = sum(((u - s) / self._command_span) ** 2 for u, s in zip(command, self._safe_list, strict=True))
        return -(weights.tracking_weight * error + weights.effort_weight * effort / len(command))

    def _outside_travel(self, values: list[float]) -> bool:
        axes = self._axes
        return any(not axes.lows[j] <= values[i] <= axes.highs[j] for j, i in enumerate(axes.readings))

    def _info(self, truth: Mapping[str, float], message: str | None, seed: int | None) -> dict[str, Any]:
        """Time, sample index and the command in force; the truth is for evaluation, never a policy's input."""
        info: dict[str, Any] = {"t": self.time_s, "k": self._k, "command": self.rig.command.copy(),
                                "truth": dict(truth)}
        if message:
            info["command_message"] = message
        if seed is not None:
            info["seed"] = seed
            info["scenario"] = {"name": self.params.scenario, "seed": seed, "values": dict(self.rig.scenario.values)}
        return info


class ControllerPolicy:
    """A paper controller as a policy: from an observation of :class:`RigEnv` to the command its node sends.

    The law gets its input channels from the observation's sensor part, the reference from its reference
    part and t_k from the step's info, and is reset from the first observation of an episode, as the
    controller node and :func:`~rig_experiments.closed_loop.run_closed_loop` do.
    """

    def __init__(self, env: RigEnv, controller: str, overrides: Mapping[str, Any] | None = None) -> None:
        self.law = make_controller(env.rig_name, controller, overrides)
        if abs(self.law.spec.period_s - env.period) > PERIOD_TOLERANCE_S:
            raise ParameterError(f"controller '{controller}' runs at {self.law.spec.period_s} s, the rig at "
                                 f"{env.period} s: give the rig's period")
        names = [c.name for c in self.law.spec.inputs]
        missing = [n for n in names if n not in env.sensor_channels]
        if missing:
            raise ParameterError(f"controller '{controller}' reads {', '.join(missing)}, which the rig's sensors "
                                 f"do not give (sensors: {', '.join(env.sensor_channels)})")
        self._inputs = [env.sensor_channels.index(n) for n in names]
        self._n_sensors = len(env.sensor_channels)

    def __call__(self, observation: np.ndarray, info: Mapping[str, Any]) -> np.ndarray:
        y = [float(observation[i]) for i in self._inputs]
        reference = tuple(float(v) for v in observation[self._n_sensors:])
        t = float(info["t"])
        if info["k"] == 0:
            self.law.reset(t, y)
        return np.asarray(self.law.step(t, y, reference), dtype=np.float64)


def register_environments() -> None:
    """``servo_rigs/<rig>-v0`` for every rig of the interface table (idempotent).

    A rig with a batch form also gets a vector entry point (:mod:`rig_experiments.gym_vector`), which
    ``gymnasium.make_vec`` then uses unless given another ``vectorization_mode``.
    """
    for rig in rig_interfaces():
        env_id = ENV_ID.format(rig=rig)
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point="rig_experiments.gym_env:RigEnv", kwargs={"rig": rig},
                               vector_entry_point=VECTOR_ENTRY_POINTS.get(rig))


register_environments()

__all__ = ["ControllerPolicy", "EnvParams", "RewardParams", "RigEnv", "load_env_params", "register_environments"]
