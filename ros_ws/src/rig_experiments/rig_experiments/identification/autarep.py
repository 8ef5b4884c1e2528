"""The autarep arm in prediction-error form (:mod:`.shooting`): :class:`plant_nodes.models.autarep.AutarepModel`
(Ali 2021 Eq. 1-5: Pinocchio rigid-body dynamics, LuGre joint friction of Table 1) driven by the recorded
joint torques, its state re-initialised every window.

The arm's only sensors are the five joint encoders (positions; no velocity, no torque), so each window
starts from node variables per joint, fitted with the parameters: the angle q0 (pinned by its reading at
the window start, over the encoder's quantisation, :mod:`.shooting`), the velocity v0 (no sensor: guessed
by the Savitzky-Golay derivative of the encoder reading) and the bristle deflection z0 as z0 / (Fs / sigma0)
in [-1, 1] (|z| <= g(v) / sigma0 <= Fs / sigma0 on every LuGre trajectory from rest), guessed at its steady
state for v0. A joint at rest holds the load the friction takes (the shoulder under gravity: 2e-3 rad of
bristle, six encoder counts), which no steady-state guess at v = 0 gives.

Each channel's scale is its encoder's quantisation, step / sqrt(12) (``sensors.counts_per_rev`` of
``plant_nodes/config/autarep.yaml``: 0.10 mrad on joints 1-3, 0.25 on the pitch, 0.63 on the roll), not
``scales.position``. A joint the run does not move reads one count throughout, which its prediction from
that reading meets almost exactly: its residual's RMS is floored at one quantisation level
(:attr:`.fit.Problem.scale_floor`), or its rows would weigh without limit.

Measured on the validation (docs/identification.md "autarep"): the estimates are biased beyond their
intervals (sigma1 44-72 % high), and the fit's optimum costs less than the true parameters with the true
window starts, the gain in the still joints' rows: a still joint's reading stays on one count while the
joint creeps within it on its bristles, an offset the fit matches with friction values that hold it at
the count's centre. Predicting only the moving joints removed the bias on one seed but left sigma2 and vs
not identifiable; not adopted (left open). Ruled out as causes (seed 3): the evaluation limit (converged at
the same point), a local minimum (the same point from the truth), the model and the command timing (windows
from the true states meet the truth to 1e-14 mrad), the still joints alone (a dead zone on them kept sigma1
at 66). Every fit carries this as a caveat (:attr:`CAVEATS`).

The model holds one LuGre set for all five joints (``friction`` in autarep.yaml, Table 1): that set is what
is fitted, from every joint at once. The excitation checks are the arm's (:meth:`AutarepPredictor.check_excitation`):
``excitation.min_travel`` [rad] of some joint, ``min_reversals`` of each joint that moves, and its torque
command crossing zero over at least ``min_valve_span`` [N m].
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from msgs_bridge.interfaces import RigInterface
from plant_nodes.models import lugre
from plant_nodes.models.autarep import N_JOINTS, AutarepModel, AutarepParams, load_autarep_params
from plant_nodes.models.autarep_batch import AutarepBatch
from rig_experiments.identification import fit as fitting
from rig_experiments.identification.config import IdentificationParams
from rig_experiments.identification.data import (
    IdentificationInputError,
    Recording,
    count_reversals,
    filtered_velocity,
    refuse_if_short,
)
from rig_experiments.identification.shooting import ShootingPredictor

JOINTS = ("waist", "shoulder", "elbow", "wrist_pitch", "wrist_roll")  # the encoder channels, in state order
QUANTISATION_STD = 1.0 / math.sqrt(12.0)  # a uniform rounding error's standard deviation, in steps
RESIDUAL_FLOOR = 1.0  # a channel's weighted residual RMS is at least one quantisation level (module docstring)


def starting_params(overrides: Mapping[str, Any]) -> AutarepParams:
    """The rig's YAML with the user's overrides: where the fit starts and what it keeps fixed."""
    return load_autarep_params(overrides=dict(overrides) or None)


def moving_joints(recording: Recording, min_travel: float) -> tuple[str, ...]:
    """The joints whose encoder reading spans at least ``min_travel`` [rad]."""
    return tuple(j for j in JOINTS if float(np.ptp(recording.channel(j))) >= min_travel)


class AutarepPredictor(ShootingPredictor):
    """Window-wise predictions of an autarep recording's five encoder angles."""

    RIG = "autarep"
    CHANNELS = JOINTS
    # unused: scale_of gives each joint its encoder's quantisation
    SCALE_OF: ClassVar[Mapping[str, str]] = {j: "position" for j in JOINTS}
    NODES = (*JOINTS, *(f"{j}_velocity" for j in JOINTS), *(f"{j}_bristle" for j in JOINTS))
    ORDERED = (("static_torque", "coulomb_torque"),)  # Fs >= Fc (Eq. 5)
    # the encoders' only error is their quantisation; the accelerometer (off by default) has the noise
    NOISE: ClassVar[Mapping[str, Any]] = {"sensors.accelerometer.noise": True}
    CAVEATS = ("the autarep intervals are too narrow: on the validation's three drawn arms most true values lay "
               "outside them, sigma1 biased high and the Stribeck velocity low (docs/identification.md 'autarep'); "
               "take them as lower bounds on the uncertainty",)

    def __init__(self, recording: Recording, base: Mapping[str, Any], params: IdentificationParams) -> None:
        self._steps = starting_params(base).sensors.steps
        super().__init__(recording, base, params)

    @classmethod
    def starting_params(cls, overrides: Mapping[str, Any]) -> AutarepParams:
        return starting_params(overrides)

    @classmethod
    def check_excitation(cls, recording: Recording, interface: RigInterface, params: IdentificationParams) -> None:
        """IdentificationInputError unless some joint moves over ``min_travel`` rad and each that moves
        reverses ``min_reversals`` times with a torque command crossing zero over ``min_valve_span`` N m."""
        need = params.excitation
        where = f"bag {recording.path}"
        refuse_if_short(where, recording.duration, need.min_duration)
        moving = moving_joints(recording, need.min_travel)
        if not moving:
            spans = ", ".join(f"{j} {np.ptp(recording.channel(j)) * 1e3:.2f}" for j in JOINTS)
            raise IdentificationInputError(f"{where}: no excitation, no joint moves over {need.min_travel * 1e3:g} "
                                           f"mrad (spans: {spans} mrad)")
        null = np.asarray(interface.command.safe, dtype=float)
        for joint in moving:
            v = filtered_velocity(recording.channel(joint), recording.period, params)
            reversals = count_reversals(v, need.reversal_velocity)
            if reversals < need.min_reversals:
                raise IdentificationInputError(f"{where}: no excitation of joint {joint}'s friction in both "
                                               f"directions, it reverses {reversals} time(s), at least "
                                               f"{need.min_reversals} are needed")
            i = JOINTS.index(joint)
            u = recording.u[:, i]
            if np.ptp(u) < need.min_valve_span or not u.min() < null[i] < u.max():
                raise IdentificationInputError(f"{where}: no excitation of joint {joint}: its torque command "
                                               f"{interface.command.channels[i]} spans [{u.min():.3f}, "
                                               f"{u.max():.3f}] N m, it must cross {null[i]:g} N m and span "
                                               f"{need.min_valve_span:g} N m")

    def scale_of(self, channel: str) -> float:
        """An encoder channel's quantisation, step / sqrt(12) [rad]."""
        return float(self._steps[JOINTS.index(channel)] * QUANTISATION_STD)

    def plant_params(self, values: Mapping[str, float]) -> AutarepParams:
        return load_autarep_params(overrides={**self.base, **values, "period": self.recording.period,
                                              "integrator.substeps": self.params.substeps})

    def new_model(self, plant: AutarepParams) -> AutarepModel:
        return AutarepModel(plant)

    def unmeasured_node(self, name: str, values: Mapping[str, float] | None = None) -> tuple[np.ndarray, float,
                                                                                              float]:
        """A joint's velocity (the Savitzky-Golay derivative of its reading, within +-window_velocity_bound)
        or its bristle deflection as z / (Fs / sigma0), within [-1, 1], guessed at its steady state for that
        velocity with the parameter ``values`` (None: the starting ones)."""
        joint, _, kind = name.rpartition("_")
        if joint not in JOINTS or kind not in ("velocity", "bristle"):
            return super().unmeasured_node(name, values)
        v = filtered_velocity(self.recording.channel(joint), self.recording.period, self.params)
        if kind == "velocity":
            bound = self.params.window_velocity_bound
            return v, -bound, bound
        plant = self.starting_params(self.base) if values is None else self.plant_params(self.split(values)[0])
        friction = plant.friction  # of the plant values alone, not the sensors' calibration terms
        lg = friction.as_lugre().as_array()
        reach = friction.static_torque / friction.sigma0
        return np.array([lugre.steady_state_deflection(float(vi), lg) / reach for vi in v]), -1.0, 1.0

    def problem(self, values: Mapping[str, float] | None = None) -> fitting.Problem:
        return dataclasses.replace(super().problem(values), scale_floor=RESIDUAL_FLOOR)

    def start_state(self, model: AutarepModel, measured: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        n = N_JOINTS
        q = np.clip(nodes[:n], model.lower, model.upper)
        friction = model.params.friction
        return np.concatenate([q, nodes[n:2 * n], nodes[2 * n:] * friction.static_torque / friction.sigma0])

    def outputs(self, state: np.ndarray) -> tuple[float, ...]:
        return tuple(float(x) for x in state[:N_JOINTS])

    def new_batch(self, plant: AutarepParams, size: int) -> AutarepBatch:
        return AutarepBatch([plant] * size)

    def batch_outputs(self, batch: AutarepBatch) -> np.ndarray:
        return batch.state[:, :N_JOINTS]  # the state [q, v, z] begins with the joint angles
