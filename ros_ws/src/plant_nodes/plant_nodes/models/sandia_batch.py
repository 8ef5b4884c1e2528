"""A batch of sandia beams: N plants with their own parameters and seeds, stepped by one compiled call per period.

Each plant is a :class:`~plant_nodes.models.sandia.SandiaModel` whose mechanical state
[th, q_1..q_n, th', q_1'..q_n'] is a row of the batch's (N, 2 (n + 1)) array, whose held voltage is an
entry of its (N,) array, and whose constants (the scalars, the n x n matrices M^-1, k, C, D, Kg and
the vectors M^-1 M_t, M_t, b) are rows of (N, ...) arrays. A period is one call of :func:`_step_batch`,
which clamps each plant's voltage to its amplifier's range (counted as :meth:`SandiaModel.step` counts
it) and runs the single plant's own compiled RK4 (``sandia._advance``, the plant's own number of
sub-steps) plant by plant, so every plant computes exactly what :meth:`SandiaModel.step` computes, bit
for bit (tests/plant_nodes/test_sandia_batch.py). A plant that diverges is put back to its state before
the period, frozen and named by index in :attr:`SandiaBatch.diverged`; the others go on.

All plants of a batch have the same number of modes (the rows have one width); the truth's names
depend on it (:func:`truth_names`, :attr:`SandiaBatch.truth_names`).

:class:`SandiaBatchSensors` is the batch of :class:`~plant_nodes.sensors.sandia.SandiaSensors`: each
plant's encoder grid and its analog bank (tachometer, the two accelerometer axes) built as the single
sensors build them from ``numpy.random.default_rng(seed)``, on
:class:`~plant_nodes.sensors.analog_batch.AnalogBatch`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit

from msgs_bridge.errors import ParameterError
from plant_nodes.models import sandia
from plant_nodes.models.batch import PlantBatch, check_batch_size
from plant_nodes.models.sandia import SandiaModel, SandiaParams
from plant_nodes.sensors.analog_batch import AnalogBatch, check_seed
from plant_nodes.sensors.sandia import SandiaSensorParams, analog_bank, encoder_step

# the truth's signals, in the order of SandiaModel.truth: these, the modes' (q_i, q_i_rate), then the motor's
TRUTH_HEAD = ("hub_angle", "hub_velocity", "hub_acceleration", "tip_deflection", "tip_deflection_rate", "tip_slope",
              "tip_accel_tangential", "tip_accel_radial", "accel_tangential", "accel_radial")
TRUTH_TAIL = ("motor_current", "hub_torque", "voltage")
# SandiaModel's n x n matrices and n-vectors, in the order of the batch's (N, 5, n, n) and (N, 3, n) arrays
_MATRICES = ("_minv", "_k", "_c", "_d", "_kg")
_VECTORS = ("_w", "_mt", "_bl")
# per-plant constants of the batch's (N, _PLANT) table: amplifier range, RK4 sub-step, beam length, gravity,
# and the motor's Kb, Ng, Ra, Kt and open circuit (1.0) for the current and hub torque of the truth
_LO, _HI, _SUBSTEP, _LENGTH, _GRAVITY, _KB, _NG, _RA, _KT, _OPEN, _PLANT = range(11)
_TIP_SIZE = 8  # [w, w', w'', slope, a_t, a_r, f_t, f_r] of sandia._tip
_TIP_ACCEL = 4  # where the tip's accelerations (a_t, a_r, f_t, f_r) begin in sandia._tip's output
_FIRST_ACCEL = TRUTH_HEAD.index("tip_accel_tangential")  # the truth's columns of the same four, in that order
_FIRST_MODE = len(TRUTH_HEAD)


def truth_names(modes: int) -> tuple[str, ...]:
    """The names of a truth row of plants with ``modes`` modes (the keys of SandiaModel.truth, in its order)."""
    modal = tuple(name for i in range(1, modes + 1) for name in (f"q{i}", f"q{i}_rate"))
    return TRUTH_HEAD + modal + TRUTH_TAIL


@njit(cache=True)
def _step_batch(y: np.ndarray, before: np.ndarray, held: np.ndarray, t: np.ndarray, u: np.ndarray, h: float,
                n: np.ndarray, sc: np.ndarray, mats: np.ndarray, vecs: np.ndarray, table: np.ndarray,
                work: np.ndarray, run: np.ndarray, clamped: np.ndarray, active: np.ndarray,
                failed: np.ndarray) -> None:
    """One period of the plants with ``run`` set: the voltage clamped and counted as SandiaModel.step does,
    then the single plant's compiled RK4 (then ``t`` += h). A plant that fails gets its state back and is
    marked ``failed`` and no longer ``active``; its held voltage stays the last good period's."""
    for i in range(y.shape[0]):
        if not run[i]:
            continue
        c = table[i]
        applied = min(max(u[i], c[_LO]), c[_HI])
        if applied != u[i]:
            clamped[i] += 1
        before[i] = y[i]
        m, v = mats[i], vecs[i]
        if sandia._advance(y[i], applied, h / n[i], n[i], sc[i], v[0], m[0], v[1], m[1], m[2], m[3], m[4], v[2],
                           work[i]):
            held[i] = applied
            t[i] += h
        else:
            y[i] = before[i]
            failed[i], active[i] = True, False


@njit(cache=True)
def _truth_batch(y: np.ndarray, held: np.ndarray, sc: np.ndarray, mats: np.ndarray, vecs: np.ndarray,
                 tip_shapes: np.ndarray, table: np.ndarray, dy: np.ndarray, tip: np.ndarray, out: np.ndarray) -> None:
    """Truth rows of every plant, as SandiaModel.truth computes them (its right-hand side and tip signals at
    the held voltage, then the motor's current and torque)."""
    n = vecs.shape[2]
    for i in range(y.shape[0]):
        m, v, c, row = mats[i], vecs[i], table[i], out[i]
        sandia._rhs(y[i], held[i], sc[i], v[0], m[0], v[1], m[1], m[2], m[3], m[4], v[2], dy[i])
        sandia._tip(y[i], dy[i], tip_shapes[i, 0], tip_shapes[i, 1], c[_LENGTH], c[_GRAVITY], tip[i])
        thd = y[i, n + 1]
        row[0], row[1], row[2] = y[i, 0], thd, dy[i, n + 1]
        row[3], row[4], row[5] = tip[i, 0], tip[i, 1], tip[i, 3]
        for j in range(_TIP_SIZE - _TIP_ACCEL):
            row[_FIRST_ACCEL + j] = tip[i, _TIP_ACCEL + j]
        for j in range(n):
            row[_FIRST_MODE + 2 * j] = y[i, 1 + j]
            row[_FIRST_MODE + 2 * j + 1] = y[i, n + 2 + j]
        current = 0.0 if c[_OPEN] != 0.0 else (held[i] - c[_KB] * c[_NG] * thd) / c[_RA]
        motor = _FIRST_MODE + 2 * n  # TRUTH_TAIL's columns
        row[motor], row[motor + 1], row[motor + 2] = current, c[_NG] * c[_KT] * current, held[i]


class SandiaBatch(PlantBatch):
    """N sandia beams stepped together: ``step(u, h)`` with u of shape (N, 1) voltages [V], ``state``,
    ``truth_array()``. ``params`` holds one :class:`SandiaParams` per plant; all share the period and the
    number of modes."""

    rig, params_type, model_type, command_doc = "sandia", SandiaParams, SandiaModel, "V"

    def __init__(self, params: Sequence[SandiaParams]) -> None:
        params = list(params)
        first = params[0] if params else None
        self._modes = first.beam.modes if isinstance(first, SandiaParams) else None
        super().__init__(params)
        count, modes = len(self), self._modes
        size = 2 * (modes + 1)
        self._y, self._before = np.zeros((count, size)), np.zeros((count, size))
        self._held = np.zeros(count)
        self._sc = np.zeros((count, sandia._NS))
        self._mats = np.zeros((count, len(_MATRICES), modes, modes))
        self._vecs = np.zeros((count, len(_VECTORS), modes))
        self._tip_shapes = np.zeros((count, 2, modes))
        self._table = np.zeros((count, _PLANT))
        self._work = np.zeros((count, 5, size))
        self._dy = np.zeros((count, size))
        self._tip = np.zeros((count, _TIP_SIZE))
        self._clamped = np.zeros(count, dtype=np.int64)
        self.truth_names = truth_names(modes)
        self._truth = np.empty((count, len(self.truth_names)))
        self._adopt_all()
        self._substeps = self.substeps(self.period)  # the period's, computed once

    def _checked_model(self, i: int, p: SandiaParams) -> SandiaModel:
        model = super()._checked_model(i, p)
        if p.beam.modes != self._modes:
            raise ParameterError(f"SandiaBatch: plant {i} has {p.beam.modes} modes, plant 0 {self._modes} (a batch's "
                                 "plants have one number of modes)")
        return model

    def _adopt(self, i: int, model: SandiaModel) -> None:
        """Make ``model``'s state, held voltage and constants rows of the batch (its reset, state and truth then
        read and write the batch's; its clamp counter and time stay its own, the batch counts them)."""
        self._y[i], self._held[i], self._sc[i] = model._y, model._held[0], model._sc
        model._y, model._held, model._sc = self._y[i], self._held[i:i + 1], self._sc[i]
        for j, name in enumerate(_MATRICES):
            self._mats[i, j] = getattr(model, name)
            setattr(model, name, self._mats[i, j])
        for j, name in enumerate(_VECTORS):
            self._vecs[i, j] = getattr(model, name)
            setattr(model, name, self._vecs[i, j])
        model._work, model._dy, model._tip_out = self._work[i], self._dy[i], self._tip[i]
        self._tip_shapes[i] = model.matrices.tip_shape, model.matrices.tip_slope
        self._table[i] = self._plant_row(model)
        self._models[i] = model

    @staticmethod
    def _plant_row(model: SandiaModel) -> np.ndarray:
        """The per-plant constants of ``model`` as the batch's table holds them (see ``_LO`` ... ``_OPEN``)."""
        p, row = model.params, np.zeros(_PLANT)
        row[_LO], row[_HI], row[_SUBSTEP] = model._u_lo, model._u_hi, model._substep
        row[_LENGTH], row[_GRAVITY] = p.beam.length, model._g
        row[_KB], row[_NG], row[_RA], row[_KT] = (p.motor.back_emf_constant, p.motor.gear_ratio, p.motor.resistance,
                                                  p.motor.torque_constant)
        row[_OPEN] = float(p.motor.open_circuit)
        return row

    def substeps(self, h: float) -> np.ndarray:
        """Each plant's RK4 sub-steps for a step of ``h`` [s], as SandiaModel.step counts them."""
        return np.maximum(1, np.ceil(h / self._table[:, _SUBSTEP] - 1e-9)).astype(np.int64)

    def reset(self, x0: float | Sequence[float] = 0.0) -> None:
        """Every plant at rest with its hub at ``x0`` [rad] (one angle, or one per plant), the beam straight."""
        self._reset_positions(x0)

    def reset_plant(self, i: int, x0: float | None = None, params: SandiaParams | None = None) -> None:
        """Plant ``i`` at rest at hub angle ``x0`` [rad] (None: SandiaModel.reset's default; with new ``params``
        if given), its held voltage and clamp counter 0, active again."""
        if params is not None:
            self._adopt(i, self._checked_model(i, params))
            self._substeps = self.substeps(self.period)
        self._reset_model(i, x0)
        self._clamped[i] = 0

    def step(self, u: np.ndarray, h: float, mask: np.ndarray | None = None) -> np.ndarray:
        """Advance every active plant (of ``mask``, if given) by ``h`` [s] with the motor voltages ``u`` [V] held.

        ``u`` has shape (N, 1); the rows of plants not stepped are not read. Returns the applied (clamped)
        voltages (N, 1) (a plant not stepped keeps its last). A plant that fails is frozen and listed in
        :attr:`diverged` (:meth:`check` raises for it); CommandError for a command of the wrong shape or a
        non-finite one (naming the plants), or a bad ``h``.
        """
        u, run = self._checked_step(u, h, mask, 1)
        n = self._substeps if h == self._period else self.substeps(h)
        self.failed = np.zeros(len(self), dtype=np.bool_)  # a new array: an earlier period's stays as it was
        _step_batch(self._y, self._before, self._held, self._t, u[:, 0], h, n, self._sc, self._mats, self._vecs,
                    self._table, self._work, run, self._clamped, self._active, self.failed)
        return self._held[:, None].copy()

    @property
    def clamped_steps(self) -> np.ndarray:
        """Each plant's count of clamped commands since its reset (SandiaModel.clamped_steps)."""
        return self._clamped.copy()

    @property
    def state(self) -> np.ndarray:
        """States [th, q_1..q_n, th', q_1'..q_n', V_held] of the plants, shape (N, 2 n + 3) (a copy)."""
        return np.column_stack([self._y, self._held])

    def truth_array(self) -> np.ndarray:
        """Rows of the signals :attr:`truth_names` (SandiaModel.truth's, in its order); a view, rewritten per call."""
        _truth_batch(self._y, self._held, self._sc, self._mats, self._vecs, self._tip_shapes, self._table, self._dy,
                     self._tip, self._truth)
        return self._truth


# the truth columns the sensors read: the encoder's, then the analog channels' (tachometer, accelerometer)
_ANGLE = TRUTH_HEAD.index("hub_angle")
_ANALOG = [TRUTH_HEAD.index(name) for name in ("hub_velocity", "accel_tangential", "accel_radial")]


class SandiaBatchSensors:
    """The sensors of N beams: ``sample(truth)`` with truth rows of :class:`SandiaBatch` gives the (N, 4)
    readings [hub_angle, hub_velocity, accel_tangential, accel_radial].

    Plant i's encoder grid is :func:`~plant_nodes.sensors.sandia.encoder_step` of its gear ratio, its
    generator ``numpy.random.default_rng(params[i].seed)`` and its analog bank
    :func:`~plant_nodes.sensors.sandia.analog_bank` of it, so its readings are
    :class:`~plant_nodes.sensors.sandia.SandiaSensors`' with the same parameters, bit for bit.
    """

    NAMES = ("hub_angle", "hub_velocity", "accel_tangential", "accel_radial")

    def __init__(self, params: Sequence[SandiaSensorParams], gear_ratio: Sequence[float]) -> None:
        params = list(params)
        n = check_batch_size(len(params), "SandiaBatchSensors")
        ratios = np.asarray(gear_ratio, dtype=float)
        if ratios.shape != (n,):
            raise ParameterError(f"SandiaBatchSensors: gear_ratio must have one value per plant ({n}), got shape "
                                 f"{ratios.shape}")
        self._banks = AnalogBatch(n, len(_ANALOG))
        self._step = np.zeros(n)
        for i, p in enumerate(params):
            self.reset_plant(i, p, float(ratios[i]))

    def __len__(self) -> int:
        return len(self._banks)

    def reset_plant(self, i: int, params: SandiaSensorParams, gear_ratio: float) -> None:
        """Plant ``i``'s sensors rebuilt from ``params``: generator seeded anew, calibration drawn, noise refilled."""
        if not isinstance(params, SandiaSensorParams):
            raise ParameterError(f"SandiaBatchSensors: plant {i}'s sensors must be SandiaSensorParams, got "
                                 f"{type(params).__name__}")
        rng = np.random.default_rng(check_seed(params.seed, f"SandiaBatchSensors: plant {i}'s sensors.seed"))
        self._banks.adopt(i, analog_bank(params, rng), rng, params.noise)
        self._step[i] = encoder_step(params, gear_ratio)

    def sample(self, truth: np.ndarray, t: Any = None) -> np.ndarray:
        """Readings (N, 4) of truth rows (``t`` is accepted for the sensor protocol; no sensor depends on it).

        The encoder floors the hub angle to its grid, as a counter does (SandiaSensors.encoder)."""
        out = np.empty((len(self), len(self.NAMES)))
        out[:, 0] = np.floor(truth[:, _ANGLE] / self._step) * self._step
        out[:, 1:] = self._banks.sample(truth[:, _ANALOG])
        return out
