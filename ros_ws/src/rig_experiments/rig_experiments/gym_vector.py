"""A Gymnasium vector environment on a rig's batch form: N sub-environments, one compiled plant call per step.

:class:`RigVectorEnv` is N copies of :class:`~rig_experiments.gym_env.RigEnv` stepped together: the
plants are one batch of the rig (:class:`~plant_nodes.models.hust_batch.HustBatch`,
:class:`~plant_nodes.models.zju_batch.ZjuBatch`, :class:`~plant_nodes.models.two_link_batch.TwoLinkBatch`,
:class:`~plant_nodes.models.sandia_batch.SandiaBatch`, :class:`~plant_nodes.models.press_batch.PressBatch`,
:class:`~plant_nodes.models.autarep_batch.AutarepBatch`) and their sensors one batch of its sensors,
the command path (range check, clamp, DAC) and the reward are array code over the sub-environments.
Sub-environment i gives what ``RigEnv`` gives with the same seeds and actions, bit for bit
(tests/rig_experiments/test_gym_vector.py): seeds as ``gymnasium.vector.SyncVectorEnv`` hands them
out (an int s: s, s + 1, ...; a list: one per sub-environment), each sub-environment's own generator
for the seeds of its automatic resets, the scenario drawn and the sensors seeded per plant as
``RigEnv`` draws and seeds them.

Autoreset is Gymnasium's default, ``AutoresetMode.NEXT_STEP``: the step after a sub-environment's
episode ended resets it (its action is ignored, reward 0, neither terminated nor truncated). One
difference from ``RigEnv``, where a diverged plant raises PlantDivergedError: here the diverged
sub-environment's episode terminates (``info["diverged"]`` marks it) and the others go on.

Every rig has a batch form and so a vector environment (:data:`BATCH_RIGS`: hust, zju, two_link, sandia,
press and autarep), with the ideal I/O timing (the command of sample k applies at t_k for one whole period,
as the paper's simulation); ``gymnasium.make_vec("servo_rigs/hust-v0", num_envs=N)`` builds it.
``info["truth"]`` holds the batch's truth signals (:data:`~plant_nodes.models.zju_batch.TRUTH_NAMES` for
zju: not the chamber temperatures and the spool, which RigEnv's info also has; for sandia all of RigEnv's,
named by the batch, as they depend on the number of modes; for autarep the joint signals, and the tool's
only with the tool accelerometer on, as they need Pinocchio's kinematics per plant).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from functools import cache, lru_cache
from typing import Any

import gymnasium
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from msgs_bridge.errors import ParameterError
from msgs_bridge.interfaces import rig_interface
from msgs_bridge.simtime import step_time_ns
from plant_nodes.io_timing import IoTimingParams, load_io_timing
from plant_nodes.models import autarep_batch, hust_batch, sandia_batch, two_link_batch, zju_batch
from plant_nodes.models.autarep import load_autarep_params
from plant_nodes.models.batch import check_batch_size
from plant_nodes.models.hust import load_hust_params
from plant_nodes.models.press import load_press_params
from plant_nodes.models.press_batch import TRUTH_NAMES as PRESS_TRUTH_NAMES
from plant_nodes.models.press_batch import PressBatch, PressBatchSensors
from plant_nodes.models.sandia import load_sandia_params
from plant_nodes.models.two_link import load_two_link_params
from plant_nodes.models.zju import load_zju_params
from plant_nodes.scenarios import ScenarioChoice, draw_choice
from rig_experiments.gym_env import (
    NOISE_OVERRIDES,
    SEED_LIMIT,
    SENSOR_SEED,
    EnvParams,
    RigEnv,
    action_array,
    check_seed,
)

PARAMS_CACHE_SIZE = 1024  # parameter sets kept for automatic resets


@dataclass(frozen=True)
class BatchForm:
    """What a rig's vector environment is built of: its parameter loader, its batch, its sensor batch (made
    from the plants' parameters, one plant's rebuilt at a reset) and the batch's truth names."""

    load: Callable[..., Any]
    batch: type
    sensors: Callable[[list[Any]], Any]
    reset_sensors: Callable[[Any, int, Any], None]
    truth_names: tuple[str, ...] | None  # None: the batch's own ``truth_names`` (sandia's: its mode count's)
    timed_sensors: bool  # the sensors take each plant's sample time (a scripted fault), as Rig.sample gives it


def _analog_form(load: Callable[..., Any], batch: type, sensors: type, truth_names: tuple[str, ...],
                 timed: bool) -> BatchForm:
    """A pneumatic rig's form: analog sensors made from each plant's ``sensors`` group and its patm."""
    return BatchForm(load, batch,
                     lambda ps: sensors([p.sensors for p in ps], [p.pneumatics.atmospheric_pressure for p in ps]),
                     lambda bank, i, p: bank.reset_plant(i, p.sensors, p.pneumatics.atmospheric_pressure),
                     truth_names, timed)


BATCH_FORMS = {
    "hust": _analog_form(load_hust_params, hust_batch.HustBatch, hust_batch.HustBatchSensors,
                         hust_batch.TRUTH_NAMES, False),
    "zju": _analog_form(load_zju_params, zju_batch.ZjuBatch, zju_batch.ZjuBatchSensors, zju_batch.TRUTH_NAMES,
                        True),
    "two_link": BatchForm(load_two_link_params, two_link_batch.TwoLinkBatch,
                          lambda ps: two_link_batch.TwoLinkBatchEncoders([p.encoders for p in ps]),
                          lambda bank, i, p: bank.reset_plant(i, p.encoders), two_link_batch.TRUTH_NAMES, False),
    "sandia": BatchForm(load_sandia_params, sandia_batch.SandiaBatch,
                        lambda ps: sandia_batch.SandiaBatchSensors([p.sensors for p in ps],
                                                                   [p.motor.gear_ratio for p in ps]),
                        lambda bank, i, p: bank.reset_plant(i, p.sensors, p.motor.gear_ratio), None, False),
    # the press's sensors (two accelerometers and the force reference, no gauge); its truth: all of PressModel's
    "press": BatchForm(load_press_params, PressBatch, lambda ps: PressBatchSensors([p.sensors for p in ps]),
                       lambda bank, i, p: bank.reset_plant(i, p.sensors), PRESS_TRUTH_NAMES, False),
    # autarep: the encoders (and the tool accelerometer, if on); truth: the batch's (the tool's with the accelerometer)
    "autarep": BatchForm(load_autarep_params, autarep_batch.AutarepBatch,
                         lambda ps: autarep_batch.AutarepBatchSensors([p.sensors for p in ps], ps[0].robot.joints),
                         lambda bank, i, p: bank.reset_plant(i, p.sensors), None, False),
}
BATCH_RIGS = tuple(BATCH_FORMS)


@lru_cache(maxsize=PARAMS_CACHE_SIZE)
def _plant_params(rig: str, overrides: tuple[tuple[str, Any], ...]) -> Any:
    """The plant parameters of dotted ``overrides`` (cached: an automatic reset of the nominal plant costs a
    lookup, not a 10 ms YAML read; bounded, as a drawn scenario gives every seed its own parameters)."""
    return BATCH_FORMS[rig].load(overrides=dict(overrides))


@cache
def _timing_is_ideal(rig: str, profile: str, io_timing: tuple[tuple[str, Any], ...]) -> bool:
    """Whether ``rig``'s I/O timing of ``profile`` with ``io_timing`` overrides is the ideal one (cached)."""
    return is_ideal_timing(load_io_timing(rig, None, dict(io_timing), profile))


def is_ideal_timing(timing: IoTimingParams) -> bool:
    """The papers' ideal sampled system, the only timing a batch reproduces: exact ticks, the sample at the
    tick, the command applied at once, no jitter (a batch steps every plant by whole periods together)."""
    return (timing.clock == "hardware" and timing.sample_offset == 0.0 and timing.command_delay == 0.0
            and timing.jitter == "none")


class RigVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` sub-environments of ``rig`` on its batch form (see the module docstring).

    ``params``, ``overrides`` and ``plant_overrides`` are :class:`RigEnv`'s and apply to every
    sub-environment. ParameterError for a rig without a batch form, a batch of zero, a bad seed,
    action or timing.
    """

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}  # noqa: RUF012

    def __init__(self, rig: str, num_envs: int, *, params: EnvParams | None = None,
                 overrides: Mapping[str, Any] | None = None, plant_overrides: Mapping[str, Any] | None = None) -> None:
        if rig not in BATCH_RIGS:
            rig_interface(rig)  # an unknown rig: ParameterError listing the known ones
            raise ParameterError(f"rig '{rig}' has no batch form, so no vector environment (rigs with one: "
                                 f"{', '.join(BATCH_RIGS)}); use gymnasium.vector.SyncVectorEnv over RigEnv")
        self.num_envs = check_batch_size(num_envs, "RigVectorEnv num_envs")
        self.template = RigEnv(rig, params=params, overrides=overrides, plant_overrides=plant_overrides)
        self.rig_name, self.params = rig, self.template.params
        self._plant_overrides = dict(plant_overrides or {})
        self.single_observation_space = self.template.observation_space
        self.single_action_space = self.template.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.period, self.max_steps = self.template.period, self.template.max_steps
        command = self.template.rig.interface.command
        self._low, self._high = float(command.low), float(command.high)
        levels = (1 << command.dac_bits) - 1 if command.dac_bits else 0
        self._dac_step = (self._high - self._low) / levels if levels else 0.0  # CommandGuard's step
        self._safe = np.asarray(command.safe, dtype=float)
        self._reference = self._reference_table()
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._k = np.zeros(self.num_envs, dtype=np.int64)
        self._started = False
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._clamped = np.zeros(self.num_envs, dtype=np.bool_)
        self._command = np.tile(self._safe, (self.num_envs, 1))
        self._form = BATCH_FORMS[rig]
        base = [self._plant(0)] * self.num_envs
        self.batch = self._form.batch(base)
        self.sensors = self._form.sensors(base)
        names = self._form.truth_names
        self._truth_names: tuple[str, ...] = names if names is not None else self.batch.truth_names

    # -- the plants -------------------------------------------------------------------------------
    def _plant(self, seed: int) -> Any:
        """The parameters RigEnv._build gives its rig for ``seed``; ParameterError unless the timing is ideal."""
        p = self.params
        draw = draw_choice(self.rig_name, ScenarioChoice(p.scenario, seed, p.scenario_scale))
        profile = "rig" if draw.io_timing_profile == "rig" else p.io_timing_profile
        if not _timing_is_ideal(self.rig_name, profile, tuple(sorted(draw.io_timing.items()))):
            raise ParameterError(f"RigVectorEnv: the batch form runs the ideal I/O timing only, got profile "
                                 f"'{profile}' (scenario '{p.scenario}'); use SyncVectorEnv over RigEnv for it")
        sensors = self.template._sensor_parameters or frozenset()
        overrides: dict[str, Any] = {}
        if p.sensor_noise:
            overrides.update({name: True for name in NOISE_OVERRIDES if name in sensors})
        overrides = {**draw.overrides, **overrides, **self._plant_overrides}
        overrides.pop(SENSOR_SEED, None)
        params = _plant_params(self.rig_name, tuple(sorted(overrides.items())))
        if SENSOR_SEED not in sensors:
            return params  # noise-free sensors (two_link's encoders): nothing to seed
        seed_override = self._plant_overrides.get(SENSOR_SEED, seed)  # RigEnv: the plant overrides win
        return replace(params, sensors=replace(params.sensors, seed=int(seed_override)))

    def _reference_table(self) -> np.ndarray:
        """The reference at every sample of an episode (k = 0 ... max_steps), as RigEnv computes it per step."""
        reference = self.template.reference
        return np.array([np.ravel(reference.derivatives(step_time_ns(k, self.period) / 1e9)).tolist()
                         for k in range(self.max_steps + 1)])

    def _reset_env(self, i: int, seed: int | None) -> int:
        """Sub-environment i back to rest, its plant drawn under ``seed`` (None: the next of its generator)."""
        if seed is not None:
            self._rngs[i], _ = seeding.np_random(seed)
        elif self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random()
        draw_seed = seed if seed is not None else int(self._rngs[i].integers(SEED_LIMIT))  # type: ignore[union-attr]
        params = self._plant(draw_seed)
        self.batch.reset_plant(i, None, params)  # at rest where the model's reset puts it, as RigEnv's rig
        self._form.reset_sensors(self.sensors, i, params)
        self._k[i] = 0
        self._command[i] = self._safe
        return draw_seed

    # -- Gymnasium --------------------------------------------------------------------------------
    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Every sub-environment back to rest; ``seed`` as SyncVectorEnv takes it (None, an int, or one per env)."""
        if options:
            raise ParameterError(f"reset(options=...): this environment takes no options, got {sorted(options)}")
        seeds = self._seeds(seed)
        drawn = np.array([self._reset_env(i, s) for i, s in enumerate(seeds)], dtype=np.int64)
        self._started = True
        self._autoreset[:] = False
        self._clamped[:] = False
        observation, truth = self._observe()
        return observation, self._info(truth, drawn, np.ones(self.num_envs, dtype=np.bool_),
                                       np.zeros(self.num_envs, dtype=np.bool_))

    def _seeds(self, seed: Any) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            first = check_seed(seed)
            return [first + i for i in range(self.num_envs)]  # type: ignore[operator]
        if not isinstance(seed, Sequence) or isinstance(seed, str):
            raise ParameterError(f"reset(seed=...): the seed must be None, a non-negative integer or a list of "
                                 f"{self.num_envs} of them, got {seed!r}")
        if len(seed) != self.num_envs:
            raise ParameterError(f"reset(seed=...): {len(seed)} seeds for {self.num_envs} sub-environments")
        return [check_seed(s) for s in seed]

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Every sub-environment one period on (or reset, if its episode ended on the previous step)."""
        if not self._started:
            raise ParameterError("step() before reset(): call reset() first")
        resetting = self._autoreset.copy()
        stepping = ~resetting
        command = self._checked_actions(actions, stepping)
        clamped = np.minimum(np.maximum(command, self._low), self._high)
        self._clamped = (clamped != command).any(axis=1) & stepping  # where RigEnv's info has a command_message
        if self._dac_step:
            clamped = self._low + np.rint((clamped - self._low) / self._dac_step) * self._dac_step
        drawn = np.zeros(self.num_envs, dtype=np.int64)
        if resetting.any():
            self._command[stepping] = clamped[stepping]
            for i in np.flatnonzero(resetting):
                drawn[i] = self._reset_env(int(i), None)
            self.batch.step(self._command, self.period, stepping)
        else:
            self._command = clamped
            self.batch.step(clamped, self.period)
        diverged = self.batch.failed.copy()  # the batch may rewrite its array next period: a kept info stays
        self._k += ~resetting & ~diverged
        observation, truth = self._observe()
        outside = self._outside_travel(observation) | diverged
        reward = self._reward(observation)
        reward[outside] -= self.params.reward.leave_travel_penalty
        truncated = (self._k >= self.max_steps) & ~outside
        if resetting.any():
            reward[resetting], outside[resetting], truncated[resetting] = 0.0, False, False
        self._autoreset = outside | truncated
        return observation, reward, outside, truncated, self._info(truth, drawn, resetting, diverged)

    # -- helpers ----------------------------------------------------------------------------------
    def _checked_actions(self, actions: Any, stepping: np.ndarray) -> np.ndarray:
        command = action_array(actions, self.action_space.shape, f"actions of rig '{self.rig_name}'",
                               f"{', '.join(self.template.action_names)} per sub-environment")
        bad = np.flatnonzero(stepping & ~np.isfinite(command).all(axis=1)) if not np.isfinite(command).all() else ()
        if len(bad):
            raise ParameterError(f"actions of rig '{self.rig_name}' not finite for sub-environments {bad.tolist()}")
        return command

    def _observe(self) -> tuple[np.ndarray, np.ndarray]:
        truth = self.batch.truth_array()
        if self._form.timed_sensors:
            readings = self.sensors.sample(truth, self._time_s())
        else:
            readings = self.sensors.sample(truth)
        return np.concatenate([readings, self._reference[self._k]], axis=1), truth.copy()

    def _reward(self, observation: np.ndarray) -> np.ndarray:
        """RigEnv's reward, the same operations in the same order, over the sub-environments.

        Squares by ``np.float_power(x, 2.0)``: C's pow, as Python's ``x ** 2`` on a float computes it
        (it differs from ``x * x``, numpy's ``x ** 2``, in the last bit of about 1 in 1000 values).
        """
        weights, axes = self.params.reward, self.template._axes
        n_sensors = len(self.template.sensor_channels)
        error = sum(np.float_power((observation[:, i] - observation[:, n_sensors + j]) / axes.spans[j], 2.0)
                    for j, i in enumerate(axes.readings)) / len(axes.readings)
        span = self._high - self._low
        effort = sum(np.float_power((self._command[:, c] - s) / span, 2.0) for c, s in enumerate(self._safe.tolist()))
        return -(weights.tracking_weight * error + weights.effort_weight * effort / self._command.shape[1])

    def _outside_travel(self, observation: np.ndarray) -> np.ndarray:
        axes = self.template._axes
        outside = np.zeros(self.num_envs, dtype=np.bool_)
        for j, i in enumerate(axes.readings):
            outside |= ~((axes.lows[j] <= observation[:, i]) & (observation[:, i] <= axes.highs[j]))
        return outside

    def _info(self, truth: np.ndarray, drawn: np.ndarray, reset: np.ndarray, diverged: np.ndarray) -> dict[str, Any]:
        """RigEnv's info as arrays over the sub-environments; ``seed`` (with its ``_seed`` mask) where one reset."""
        info: dict[str, Any] = {"t": self._time_s(),
                                "k": self._k.copy(), "command": self._command.copy(),
                                "truth": {name: truth[:, j] for j, name in enumerate(self._truth_names)},
                                "diverged": diverged, "clamped": self._clamped.copy()}
        if reset.any():
            info["seed"], info["_seed"] = drawn, reset.copy()
        return info


    def _time_s(self) -> np.ndarray:
        """Each sub-environment's sample time: step_time_ns(k, period) / 1e9, as RigEnv's and Rig.sample's."""
        return np.rint(self._k * self.period * 1e9) / 1e9


def make_vector_env(num_envs: int, rig: str = "hust", **kwargs: Any) -> RigVectorEnv:
    """``gymnasium.make_vec``'s vector entry point (``servo_rigs/<rig>-v0`` for the rigs with a batch form)."""
    return RigVectorEnv(rig, num_envs, **kwargs)


__all__ = ["BATCH_FORMS", "BATCH_RIGS", "BatchForm", "RigVectorEnv", "is_ideal_timing", "make_vector_env"]
