"""A batch of two-link arms: N plants with their own parameters, stepped by one compiled call per period.

Each plant is a :class:`~plant_nodes.models.two_link.TwoLinkModel` whose state [q1, q2, dq1, dq2] is a
row of the batch's (N, 4) array and whose packed constants are a row of an (N, 17) array. A period is
one call of :func:`_step_batch`, which clamps each plant's torques to its drives' limits and runs the
single plant's own compiled RK4 (``two_link._advance``, from the plant's own time, which the
disturbance of Table 5 depends on) plant by plant, so every plant computes exactly what
:meth:`TwoLinkModel.step` computes, bit for bit (tests/plant_nodes/test_two_link_batch.py). A plant
that diverges is put back to its state before the period, frozen and named by index in
:attr:`TwoLinkBatch.diverged`; the others go on.

:class:`TwoLinkBatchEncoders` is the batch of :class:`~plant_nodes.sensors.encoders.JointEncoders`
(each plant's counts per revolution; noise-free, as the single encoders are).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit

from msgs_bridge.errors import ParameterError
from plant_nodes.models import two_link
from plant_nodes.models.batch import PlantBatch, check_batch_size
from plant_nodes.models.two_link import TwoLinkModel, TwoLinkParams
from plant_nodes.sensors.encoders import JointEncoderParams

TRUTH_NAMES = ("q1", "q2", "dq1", "dq2", "disturbance1", "disturbance2")


@njit(cache=True)
def _step_batch(y: np.ndarray, before: np.ndarray, t: np.ndarray, u: np.ndarray, limits: np.ndarray, h: float,
                n: np.ndarray, prm: np.ndarray, work: np.ndarray, run: np.ndarray, applied: np.ndarray,
                active: np.ndarray, failed: np.ndarray) -> None:
    """One period of the plants with ``run`` set: the torques clamped as TwoLinkModel.clamp clamps them,
    then the single plant's compiled RK4 from its own time (then ``t`` += h). A plant that fails gets its
    state back and is marked ``failed`` and no longer ``active``. The bookkeeping is here, not in numpy
    calls around the call: for an arm, whose period is a few hundred ns of arithmetic, they cost more."""
    for i in range(y.shape[0]):
        failed[i] = False
        if not run[i]:
            continue
        tau1 = min(max(u[i, 0], -limits[i, 0]), limits[i, 0])
        tau2 = min(max(u[i, 1], -limits[i, 1]), limits[i, 1])
        before[i] = y[i]
        if two_link._advance(y[i], t[i], tau1, tau2, h / n[i], n[i], prm[i], work[i]):
            applied[i, 0], applied[i, 1] = tau1, tau2
            t[i] += h
        else:
            y[i] = before[i]
            failed[i], active[i] = True, False


@njit(cache=True)
def _quantise_batch(values: np.ndarray, step: np.ndarray, out: np.ndarray) -> None:
    """The first two columns of ``values`` to each plant's encoder ``step`` (0: ideal), as JointEncoders:
    half-even rounding to the nearest count (C's rint, as Python's round)."""
    for i in range(values.shape[0]):
        for j in range(2):
            out[i, j] = values[i, j] if step[i] == 0.0 else np.rint(values[i, j] / step[i]) * step[i]


@njit(cache=True)
def _truth_batch(y: np.ndarray, t: np.ndarray, prm: np.ndarray, out: np.ndarray) -> None:
    """Rows [q1, q2, dq1, dq2, disturbance1, disturbance2] at each plant's time, as TwoLinkModel.truth."""
    for i in range(y.shape[0]):
        out[i, :4] = y[i]
        out[i, 4] = two_link._disturbance(t[i], prm[i], 0)
        out[i, 5] = two_link._disturbance(t[i], prm[i], 1)


class TwoLinkBatch(PlantBatch):
    """N two-link arms stepped together: ``step(u, h)`` with u of shape (N, 2) torques [N m], ``state``,
    ``truth_array()``. ``params`` holds one :class:`TwoLinkParams` per plant; all share the period."""

    rig, params_type, model_type, command_doc = "two_link", TwoLinkParams, TwoLinkModel, "tau1, tau2"

    def __init__(self, params: Sequence[TwoLinkParams]) -> None:
        super().__init__(params)
        n = len(self)
        self._y, self._before = np.zeros((n, 4)), np.zeros((n, 4))
        self._prm = np.zeros((n, two_link._SIZE))
        self._work = np.zeros((n, 5, 4))
        self._limits = np.zeros((n, 2))
        self._max_substep = np.zeros(n)
        self._adopt_all()
        self._substeps = self.substeps(self.period)  # the period's, computed once
        self._applied = np.zeros((n, 2))
        self._truth = np.empty((n, len(TRUTH_NAMES)))

    def _adopt(self, i: int, model: TwoLinkModel) -> None:
        """Make ``model``'s state and constants rows of the batch (its reset and state then use the batch's)."""
        self._y[i], self._prm[i] = model._y, model._prm
        model._y, model._prm, model._work = self._y[i], self._prm[i], self._work[i]
        self._limits[i] = model._tau_max
        self._max_substep[i] = model.params.integrator.max_substep
        self._models[i] = model

    def substeps(self, h: float) -> np.ndarray:
        """Each plant's RK4 sub-steps for a step of ``h`` [s], as TwoLinkModel.step counts them."""
        return np.maximum(1, np.ceil(h / self._max_substep - 1e-9)).astype(np.int64)

    def reset(self, x0: Any = None) -> None:
        """Every plant at rest at its ``initial.q`` (``x0`` None) or at ``x0``: one (q1, q2) or 4-state for all."""
        for i in range(len(self)):
            self.reset_plant(i, x0)

    def reset_plant(self, i: int, x0: Any = None, params: TwoLinkParams | None = None) -> None:
        """Plant ``i`` at rest at ``x0`` (None: its ``initial.q``; with new ``params`` if given), active again."""
        if params is not None:
            self._adopt(i, self._checked_model(i, params))
            self._substeps = self.substeps(self.period)
        self._reset_model(i, x0)
        self._applied[i] = 0.0

    def step(self, u: np.ndarray, h: float, mask: np.ndarray | None = None) -> np.ndarray:
        """Advance every active plant (of ``mask``, if given) by ``h`` [s] with the torques ``u`` [N m] held.

        ``u`` has shape (N, 2); the rows of plants not stepped are not read. Returns the applied
        (clamped) torques (N, 2). A plant that fails is frozen and listed in :attr:`diverged`
        (:meth:`check` raises for it); CommandError for a command of the wrong shape or a non-finite
        one (naming the plants), or a bad ``h``.
        """
        u, run = self._checked_step(u, h, mask, 2)
        n = self._substeps if h == self._period else self.substeps(h)
        # the plants that fail in this period (frozen from now on) are marked in self.failed
        _step_batch(self._y, self._before, self._t, u, self._limits, h, n, self._prm, self._work, run.copy(),
                    self._applied, self._active, self.failed)
        return self._applied.copy()

    @property
    def state(self) -> np.ndarray:
        """States [q1, q2 (rad), dq1, dq2 (rad/s)] of the plants, shape (N, 4) (a copy)."""
        return self._y.copy()

    def truth_array(self) -> np.ndarray:
        """Rows [q1, q2, dq1, dq2, disturbance1, disturbance2] (:data:`TRUTH_NAMES`; not the energy, which
        :meth:`TwoLinkModel.truth` also gives); a view, rewritten per call."""
        _truth_batch(self._y, self._t, self._prm, self._truth)
        return self._truth


class TwoLinkBatchEncoders:
    """The joint encoders of N arms: ``sample(truth)`` with rows [q1, q2, ...] gives the (N, 2) readings,
    each plant's as :class:`~plant_nodes.sensors.encoders.JointEncoders` quantises them (half-even rounding
    to the nearest count; an ideal encoder returns the angle)."""

    NAMES = ("q1", "q2")

    def __init__(self, params: Sequence[JointEncoderParams]) -> None:
        params = list(params)
        n = check_batch_size(len(params), "TwoLinkBatchEncoders")
        self._step = np.zeros(n)
        for i, p in enumerate(params):
            self.reset_plant(i, p)

    def __len__(self) -> int:
        return len(self._step)

    def reset_plant(self, i: int, params: JointEncoderParams) -> None:
        """Plant ``i``'s encoders from ``params``."""
        if not isinstance(params, JointEncoderParams):
            raise ParameterError(f"TwoLinkBatchEncoders: plant {i}'s encoders must be JointEncoderParams, got "
                                 f"{type(params).__name__}")
        self._step[i] = params.step

    def sample(self, truth: np.ndarray, t: np.ndarray | None = None) -> np.ndarray:
        """Readings [q1, q2] (rad) of truth rows; ``t`` is accepted for the sensor protocol."""
        out = np.empty((len(self._step), 2))
        _quantise_batch(np.asarray(truth, dtype=float), self._step, out)
        return out
