"""A batch of autarep arms: N plants with their own parameters and seeds, stepped by one compiled call per period.

Each plant is an :class:`~plant_nodes.models.autarep.AutarepModel` whose step buffers (RK4 slopes, the
state [q1..q5, v1..v5, z1..z5], stage and start states), joint work rows (held and applied command,
torques, acceleration), clip counters and constants (LuGre set, per-joint table, scalars, the packed
rigid chain of its URDF with its payload and armature, the chain's scratch) are rows of the batch's
arrays. A period is one call of :func:`_step_batch`, which runs the single plant's own compiled step
(``autarep._advance``: the command applied as the drive applies it, torques saturated at the motor
limits at the step's start velocity and counted, the plant's own number of sub-steps, RK4 with the
compiled dynamics of :mod:`~plant_nodes.models.rigid_chain` and the hard stops) plant by plant, so
every plant computes exactly what :meth:`AutarepModel.step` computes, bit for bit
(tests/plant_nodes/test_autarep_batch.py). A plant that diverges is put back to its state, held
command and clip counts before the period, frozen and named by index in :attr:`AutarepBatch.diverged`;
the others go on.

The truth (:attr:`AutarepBatch.truth_names`) is AutarepModel.truth's joint signals, computed by one
compiled call with the model's own compiled kernels; the tool's position and specific force only when
the plants have the tool accelerometer (``sensors.accelerometer.enabled``, the same for all plants of a
batch), as they need Pinocchio's forward kinematics, called per plant from Python (each model's own
:meth:`~plant_nodes.models.autarep.AutarepModel.tool_signals`, so bit for bit, but some microseconds a
plant).

:class:`AutarepBatchSensors` is the batch of :class:`~plant_nodes.sensors.autarep.AutarepSensors`: each
plant's encoder steps and, when enabled, its accelerometer with its noise drawn from
``numpy.random.default_rng(seed)`` in blocks (the same stream, see :mod:`~plant_nodes.sensors.analog_batch`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit

from msgs_bridge.errors import ParameterError
from plant_nodes.models import autarep, rigid_chain
from plant_nodes.models.autarep import N_JOINTS, AutarepModel, AutarepParams
from plant_nodes.models.batch import PlantBatch, check_batch_size
from plant_nodes.sensors.analog_batch import NOISE_BLOCK, check_seed
from plant_nodes.sensors.autarep import ACCEL_CHANNELS, AutarepSensorParams

JOINT_SIGNALS = ("", "_velocity", "_acceleration", "_torque", "_current", "_friction", "_bristle")  # truth's order
TOOL_SIGNALS = ("tool_x", "tool_y", "tool_z", "tool_fx", "tool_fy", "tool_fz")
_JOINT_COLUMNS = len(JOINT_SIGNALS) * N_JOINTS
_FORCE = slice(_JOINT_COLUMNS + 3, _JOINT_COLUMNS + 6)  # the truth's tool_fx/fy/fz columns
_Q, _VELOCITY, _ACC, _TORQUE, _CURRENT, _FRICTION, _BRISTLE = (N_JOINTS * k for k in range(len(JOINT_SIGNALS)))


def truth_names(joints: Sequence[str], tool: bool) -> tuple[str, ...]:
    """The names of a truth row: AutarepModel.truth's keys in its order, the tool's only with ``tool``."""
    names = tuple(j + suffix for suffix in JOINT_SIGNALS for j in joints)
    return names + (TOOL_SIGNALS if tool else ())


@njit(cache=True)
def _step_batch(u: np.ndarray, h: float, buf: np.ndarray, jw: np.ndarray, clamped: np.ndarray, lg: np.ndarray,
                pj: np.ndarray, sc: np.ndarray, chain: np.ndarray, work: np.ndarray, jw_before: np.ndarray,
                clamped_before: np.ndarray, t: np.ndarray, run: np.ndarray, active: np.ndarray,
                failed: np.ndarray) -> None:
    """One period of the plants with ``run`` set: the single plant's compiled step (then ``t`` += h). A plant
    that fails (its state restored by the step) gets its held command and clip counts back and is marked
    ``failed`` and no longer ``active``. The commands of ``run`` are finite (checked by the caller)."""
    for i in range(buf.shape[0]):
        if not run[i]:
            continue
        jw_before[i] = jw[i]
        clamped_before[i] = clamped[i]
        code = autarep._advance(u[i], h, buf[i], jw[i], clamped[i], lg[i], pj[i], sc[i], chain[i], work[i])
        if code == autarep._OK:
            t[i] += h
        else:
            jw[i] = jw_before[i]
            clamped[i] = clamped_before[i]
            failed[i], active[i] = True, False


@njit(cache=True)
def _truth_batch(buf: np.ndarray, jw: np.ndarray, lg: np.ndarray, pj: np.ndarray, sc: np.ndarray,
                 chain: np.ndarray, work: np.ndarray, w: np.ndarray, acc: np.ndarray, out: np.ndarray) -> None:
    """The joint signals of every plant's truth row, as AutarepModel.truth computes them: the stage torques at
    the state with the held command, the compiled dynamics' acceleration, the motor currents (motors B and C
    in the pitch and roll slots with the wrist differential)."""
    n = N_JOINTS
    for i in range(buf.shape[0]):
        y, row, wi, s = buf[i, autarep._Y], out[i], w[i], sc[i]
        autarep._net_torque(y, jw[i, autarep._HELD], lg[i], pj[i], s, wi)
        rigid_chain.forward_dynamics(chain[i], s[autarep._GRAVITY:autarep._GRAVITY + 3], y[:n], y[n:2 * n],
                                     wi[0], work[i], acc[i])
        for j in range(n):
            tau = wi[2, j]
            row[_Q + j], row[_VELOCITY + j], row[_ACC + j] = y[j], y[n + j], acc[i, j]
            row[_TORQUE + j], row[_CURRENT + j], row[_FRICTION + j] = tau, tau, tau - wi[0, j]
            row[_BRISTLE + j] = y[2 * n + j]
        if s[autarep._DIFF] > 0.0:  # the motor torques B = (pitch - roll) / 2, C = (pitch + roll) / 2
            pitch, roll = wi[2, autarep._PITCH], wi[2, autarep._ROLL]
            row[_CURRENT + autarep._PITCH] = 0.5 * (pitch - roll)
            row[_CURRENT + autarep._ROLL] = 0.5 * (pitch + roll)
        for j in range(n):
            row[_CURRENT + j] = row[_CURRENT + j] / pj[i, autarep._KT_EFF, j]


class AutarepBatch(PlantBatch):
    """N autarep arms stepped together: ``step(u, h)`` with u of shape (N, 5) torques [N m] (or duties, in
    ``pwm`` mode), ``state``, ``truth_array()``. ``params`` holds one :class:`AutarepParams` per plant; all
    share the period, the joint names, the actuation mode and whether the tool accelerometer is on."""

    rig, params_type, model_type, command_doc = "autarep", AutarepParams, AutarepModel, "five joint commands"

    def __init__(self, params: Sequence[AutarepParams]) -> None:
        params = list(params)
        first = params[0] if params and isinstance(params[0], AutarepParams) else None
        self._shared = self._shared_of(first) if first is not None else None
        super().__init__(params)
        count, n = len(self), N_JOINTS
        model = self._first_models[0]
        self._buf = np.zeros((count, *model._buf.shape))
        self._jw, self._jw_before = np.zeros((count, *model._jw.shape)), np.zeros((count, *model._jw.shape))
        self._clamped = np.zeros((count, n), dtype=np.int64)
        self._clamped_before = np.zeros((count, n), dtype=np.int64)
        self._lg = np.zeros((count, *model._lg.shape))
        self._pj = np.zeros((count, *model._pj.shape))
        self._sc = np.zeros((count, *model._sc.shape))
        self._chain = np.zeros((count, *model._chain.shape))
        self._work = np.zeros((count, *model._work.shape))
        self._truth_work = np.zeros((count, 3, n)), np.zeros((count, n))
        joints, tool = self._shared[0], self._shared[2]  # type: ignore[index]
        self.truth_names = truth_names(joints, tool)
        self._tool = tool
        self._truth = np.empty((count, len(self.truth_names)))
        self._adopt_all()

    @staticmethod
    def _shared_of(p: AutarepParams) -> tuple[tuple[str, ...], str, bool]:
        """What every plant of a batch shares: joint names, actuation mode, tool accelerometer on."""
        return tuple(p.robot.joints), p.actuators.mode, bool(p.sensors.accelerometer.enabled)

    def _checked_model(self, i: int, p: AutarepParams) -> AutarepModel:
        model = super()._checked_model(i, p)
        shared = self._shared_of(p)
        for what, got, want in zip(("joints", "actuators.mode", "sensors.accelerometer.enabled"), shared,
                                   self._shared, strict=True):  # type: ignore[arg-type]
            if got != want:
                raise ParameterError(f"AutarepBatch: plant {i}'s {what} {got!r} is not plant 0's {want!r} (a batch's "
                                     "plants share their joints, command and truth signals)")
        return model

    def _adopt(self, i: int, model: AutarepModel) -> None:
        """Make ``model``'s buffers, counters and constants rows of the batch (its reset, state and truth then
        read and write the batch's; its time and step count stay its own, the batch counts the time)."""
        for name, rows in (("_buf", self._buf), ("_jw", self._jw), ("_lg", self._lg), ("_pj", self._pj),
                           ("_sc", self._sc), ("_chain", self._chain), ("_work", self._work)):
            rows[i] = getattr(model, name)
            setattr(model, name, rows[i])
        self._clamped[i] = model.clamped
        model.clamped = self._clamped[i]
        model._y = self._buf[i, autarep._Y]
        model._u, model._applied = self._jw[i, autarep._HELD], self._jw[i, autarep._APPLIED]
        self._models[i] = model

    def reset(self, x0: Any = 0.0) -> None:
        """Every plant at rest, z = 0, commands off, at ``x0`` [rad]: one angle for every joint of every plant,
        one per plant (N,) for its five joints, or five per plant (N, 5)."""
        starts = np.asarray(x0, dtype=float)
        if starts.shape not in ((), (len(self),), (len(self), N_JOINTS)):
            raise ParameterError(f"AutarepBatch.reset: x0 must be one angle, one per plant ({len(self)},) or five "
                                 f"per plant ({len(self)}, {N_JOINTS}), got shape {starts.shape}")
        starts = np.broadcast_to(starts.reshape(starts.shape + (1,) * (2 - starts.ndim)), (len(self), N_JOINTS))
        for i in range(len(self)):
            self.reset_plant(i, starts[i].copy())

    def reset_plant(self, i: int, x0: Any = None, params: AutarepParams | None = None) -> None:
        """Plant ``i`` at rest at ``x0`` (None: AutarepModel.reset's q = 0; with new ``params`` if given), its
        commands and clip counts 0, active again. ValueError for a start outside the joint limits."""
        if params is not None:
            self._adopt(i, self._checked_model(i, params))
        self._reset_model(i, x0)

    def step(self, u: np.ndarray, h: float, mask: np.ndarray | None = None) -> np.ndarray:
        """Advance every active plant (of ``mask``, if given) by ``h`` [s] with the commands ``u`` held.

        ``u`` has shape (N, 5); the rows of plants not stepped are not read. Returns the commands as applied
        (N, 5) (saturated, as AutarepModel.step returns them; a plant not stepped keeps its last). A plant that
        fails is frozen and listed in :attr:`diverged` (:meth:`check` raises for it); CommandError for a
        command of the wrong shape or a non-finite one (naming the plants), or a bad ``h``.
        """
        u, run = self._checked_step(u, h, mask, N_JOINTS)
        self.failed = np.zeros(len(self), dtype=np.bool_)  # a new array: an earlier period's stays as it was
        _step_batch(u, h, self._buf, self._jw, self._clamped, self._lg, self._pj, self._sc, self._chain, self._work,
                    self._jw_before, self._clamped_before, self._t, run, self._active, self.failed)
        return self._jw[:, autarep._APPLIED].copy()

    @property
    def clamped(self) -> np.ndarray:
        """Each plant's clipped steps per joint since its reset (AutarepModel.clamped), shape (N, 5)."""
        return self._clamped.copy()

    @property
    def state(self) -> np.ndarray:
        """States [q1..q5 (rad), v1..v5 (rad/s), z1..z5 (rad)] of the plants, shape (N, 15) (a copy)."""
        return self._buf[:, autarep._Y].copy()

    def truth_array(self) -> np.ndarray:
        """Rows of the signals :attr:`truth_names` (AutarepModel.truth's, in its order; the tool's only with the
        accelerometer on); a view, rewritten per call."""
        w, acc = self._truth_work
        _truth_batch(self._buf, self._jw, self._lg, self._pj, self._sc, self._chain, self._work, w, acc, self._truth)
        if self._tool:
            for i, model in enumerate(self._models):
                position, force = model.tool_signals(self._buf[i, autarep._Y], acc[i])
                self._truth[i, _JOINT_COLUMNS:_JOINT_COLUMNS + 3] = position
                self._truth[i, _FORCE] = force
        return self._truth


@njit(cache=True)
def _encoders_batch(truth: np.ndarray, step: np.ndarray, out: np.ndarray) -> None:
    """Each plant's joint angles (the truth's first columns) to its encoder steps: half-even rounding to the
    nearest count, as AutarepSensors.sample (Python's round; C's rint)."""
    for i in range(out.shape[0]):
        for j in range(step.shape[1]):
            out[i, j] = np.rint(truth[i, j] / step[i, j]) * step[i, j]


@njit(cache=True)
def _accelerometers_batch(force: np.ndarray, noise: np.ndarray, nxt: np.ndarray, scale: np.ndarray,
                          out: np.ndarray) -> None:
    """Each plant's specific force plus its next noise row, quantised and saturated as
    AutarepSensors.accelerometer: code = clip(rint(f / step), -top, top - 1); ``scale`` rows (step, top)."""
    for i in range(force.shape[0]):
        step, top = scale[i, 0], scale[i, 1]
        for j in range(force.shape[1]):
            f = force[i, j] + noise[i, nxt[i], j]
            out[i, j] = min(max(np.rint(f / step), -top), top - 1.0) * step
        nxt[i] += 1


class AutarepBatchSensors:
    """The sensors of N arms: ``sample(truth)`` with truth rows of :class:`AutarepBatch` gives the (N, 5) encoder
    readings [rad] of the joints, plus accel_x/y/z [m/s^2] (N, 8) when the accelerometer is on (:attr:`names`).

    Plant i's encoders have its ``counts_per_rev``; its accelerometer its range, bits and noise, the noise
    drawn from ``numpy.random.default_rng(params[i].seed)``, so its readings are
    :class:`~plant_nodes.sensors.autarep.AutarepSensors`' with the same parameters, bit for bit.
    """

    def __init__(self, params: Sequence[AutarepSensorParams], joints: Sequence[str]) -> None:
        params = list(params)
        n = check_batch_size(len(params), "AutarepBatchSensors")
        self.joints = tuple(joints)
        first = params[0].accelerometer.enabled if isinstance(params[0], AutarepSensorParams) else False
        self._accelerometer = bool(first)
        self.names = self.joints + (ACCEL_CHANNELS if self._accelerometer else ())
        self._steps = np.zeros((n, len(self.joints)))
        self._scale = np.zeros((n, 2))  # accelerometer code step [m/s^2] and half range [codes]
        self._std = np.zeros(n)
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._noise = np.zeros((n, NOISE_BLOCK, len(ACCEL_CHANNELS)))
        self._next = np.zeros(n, dtype=np.int64)
        for i, p in enumerate(params):
            self.reset_plant(i, p)

    def __len__(self) -> int:
        return self._steps.shape[0]

    def reset_plant(self, i: int, params: AutarepSensorParams) -> None:
        """Plant ``i``'s sensors rebuilt from ``params``: encoder steps, accelerometer, generator seeded anew."""
        what = f"AutarepBatchSensors: plant {i}'s sensors"
        if not isinstance(params, AutarepSensorParams):
            raise ParameterError(f"{what} must be AutarepSensorParams, got {type(params).__name__}")
        if len(params.counts_per_rev) != len(self.joints):
            raise ParameterError(f"{what}: counts_per_rev needs {len(self.joints)} values "
                                 f"({', '.join(self.joints)}), got {params.counts_per_rev!r}")
        acc = params.accelerometer
        if acc.enabled != self._accelerometer:
            raise ParameterError(f"{what}: accelerometer.enabled {acc.enabled!r} is not plant 0's "
                                 f"{self._accelerometer!r} (a batch's plants have one set of channels)")
        rng = np.random.default_rng(check_seed(params.seed, f"{what}.seed"))
        self._steps[i] = params.steps
        self._scale[i] = acc.step, float(2 ** (acc.bits - 1))
        self._rngs[i] = rng if acc.noise else None
        self._std[i] = acc.noise_std if acc.noise else 0.0
        self._refill(i)

    def _refill(self, i: int) -> None:
        """Plant ``i``'s next block of noise: the single sensor's ``noise_std * standard_normal(3)`` per sample."""
        rng = self._rngs[i]
        if rng is None:
            self._noise[i] = 0.0
        else:
            self._noise[i] = self._std[i] * rng.standard_normal(self._noise.shape[1:])
        self._next[i] = 0

    def sample(self, truth: np.ndarray, t: Any = None) -> np.ndarray:
        """Readings (N, len(names)) of truth rows (``t`` is accepted for the sensor protocol; no sensor uses it)."""
        truth = np.asarray(truth, dtype=float)
        out = np.empty((len(self), len(self.names)))
        _encoders_batch(truth, self._steps, out[:, :len(self.joints)])
        if self._accelerometer:
            if truth.shape[1] < _FORCE.stop:
                raise ParameterError("AutarepBatchSensors: the accelerometer needs the tool's specific force, "
                                     "truth rows of an AutarepBatch with the accelerometer on")
            for i in np.flatnonzero(self._next >= NOISE_BLOCK):
                self._refill(int(i))
            accel = np.empty((len(self), len(ACCEL_CHANNELS)))
            _accelerometers_batch(truth[:, _FORCE], self._noise, self._next, self._scale, accel)
            out[:, len(self.joints):] = accel
        return out
