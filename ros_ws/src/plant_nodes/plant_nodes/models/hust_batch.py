"""A batch of hust plants: N plants with their own parameters and seeds, stepped by one compiled call per period.

Each plant is a :class:`~plant_nodes.models.hust.HustModel` whose state array is a row of the batch's
(N, S) state array and whose constants are a row of the batch's (N, C) constant array. A period is one
call of :func:`_step_batch`, which loops over the plants and calls the single plant's own compiled
period (``_step_held``: RK4 with n sub-steps or the adaptive pair), so every plant of a batch computes
exactly what the single plant computes, bit for bit (tests/plant_nodes/test_hust_batch.py). The
per-plant Python work of a period (argument checks, unboxing, the dispatch: about half of a single
plant's 5-12 us) is paid once for the batch.

A plant that diverges is put back to its last good state, frozen (later periods skip it) and reported
by index in :attr:`HustBatch.diverged`; the others go on. :meth:`HustBatch.reset_plant` revives it.

The batch covers the plant without valve dead time (the default and the paper's simulation): a dead
time needs each plant's command history, the single plant's :class:`HustModel` runs it.

:class:`HustBatchSensors` is the batch of :class:`~plant_nodes.sensors.hust.HustSensors`: per plant
its own generator, seeded as the single plant's, the calibration errors drawn from it in the same
order, and its noise drawn ahead in blocks of periods from that generator. A block of
``standard_normal((B, 3))`` is the same stream as B calls of ``standard_normal(3)`` (NumPy's
Generator draws its normals one after the other), so every plant's readings equal the single plant's
bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

from msgs_bridge.errors import ParameterError
from plant_nodes.models import hust, lugre
from plant_nodes.models.batch import PlantBatch, check_batch_size
from plant_nodes.models.hust import HustModel, HustParams
from plant_nodes.sensors.analog import AnalogSensors
from plant_nodes.sensors.analog_batch import AnalogBatch, check_seed
from plant_nodes.sensors.hust import HustSensorParams

TRUTH_NAMES = ("position", "velocity", "p1", "p2", "friction", "bristle")


@njit(cache=True)
def _step_batch(st: np.ndarray, u: np.ndarray, h: float, n: np.ndarray, const: np.ndarray,
                run: np.ndarray, status: np.ndarray) -> None:
    """One period of the plants with ``run`` set: the single plant's compiled period, plant by plant.

    A plant whose step fails gets its status and its last good state back.
    """
    for i in range(st.shape[0]):
        if not run[i]:
            continue
        row = st[i]
        s = hust._step_held(row, u[i], h, n[i], const[i])
        status[i] = s
        if s != 0:
            row[hust._ST_Y:hust._ST_GOOD] = row[hust._ST_GOOD:hust._ST_UEFF]


@njit(cache=True)
def _truth_batch(st: np.ndarray, const: np.ndarray, out: np.ndarray) -> None:
    """Rows [x, v, p1, p2, friction, w] of every plant, as :meth:`HustModel.truth` computes them."""
    for i in range(st.shape[0]):
        c = const[i]
        x, v, w = st[i, 0], st[i, 1], st[i, 4]
        v1 = c[hust._V10] + c[hust._A1] * x
        v2 = c[hust._V20] + c[hust._A2] * (c[hust._L] - x)
        lg = c[hust._C_LG:hust._C_CTL]
        wdot = lugre.bristle_rate(v, w, lg)
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = x, v, st[i, 2] / v1, st[i, 3] / v2
        out[i, 4], out[i, 5] = lugre.friction_force(v, w, wdot, lg), w


_PLANT_GROUPS = ("period", "cylinder", "pneumatics", "valves", "lugre", "integrator")  # all but the sensors


def _same_plant(a: HustParams, b: HustParams) -> bool:
    return all(getattr(a, name) == getattr(b, name) for name in _PLANT_GROUPS)


class HustBatch(PlantBatch):
    """N hust plants stepped together: ``step(u, h)`` with u of shape (N, 2), ``state``, ``truth()``.

    ``params`` holds one :class:`HustParams` per plant; all share the period and have no valve dead time.
    """

    rig, params_type, model_type, command_doc = "hust", HustParams, HustModel, "u1, u2"

    def __init__(self, params: Sequence[HustParams]) -> None:
        super().__init__(params)
        n = len(self)
        width = max(m._const.size for m in self._first_models)
        self._const = np.zeros((n, width))
        self._st = np.zeros((n, hust._ST_SIZE))
        self._n_rk4 = np.zeros(n, dtype=np.int64)
        self._adopt_all()
        self.status = np.zeros(n, dtype=np.int64)  # the last period's status per plant (0: ok)
        self._n_buffer = np.empty(n, dtype=np.int64)
        self._truth = np.empty((n, len(TRUTH_NAMES)))

    def _checked_model(self, i: int, p: HustParams) -> HustModel:
        model = super()._checked_model(i, p)
        if p.valves.dead_time > 0.0:
            raise ParameterError(f"HustBatch: plant {i} has a valve dead time ({p.valves.dead_time!r} s); the "
                                 "batch runs plants without one (use HustModel)")
        return model

    def _adopt(self, i: int, model: HustModel) -> None:
        """Make ``model``'s state and constants rows of the batch (its views then read and write the batch)."""
        if model._const.size > self._const.shape[1]:
            raise ParameterError(f"HustBatch: plant {i}'s integrator ({model.params.integrator.method}) needs more "
                                 "constants than the batch was built for; build the batch with it")
        self._const[i] = 0.0
        self._const[i, :model._const.size] = model._const
        self._st[i] = model._st
        model._st = self._st[i]
        model._const = self._const[i, :model._const.size]
        self._n_rk4[i] = model._n_rk4
        self._models[i] = model

    def reset(self, x0: float | Sequence[float] = 0.0) -> None:
        """Every plant to rest at ``x0`` [m] (one value, or one per plant) at patm, and active again."""
        self._reset_positions(x0)

    def reset_plant(self, i: int, x0: float | None = None, params: HustParams | None = None) -> None:
        """Plant ``i`` to rest at ``x0`` [m] (None: HustModel.reset's default; with new ``params`` if given),
        active again."""
        if params is not None:
            if _same_plant(params, self._models[i].params):
                self._models[i].params = params  # only the sensors differ: the plant's constants stand
            else:
                self._adopt(i, self._checked_model(i, params))
        self._reset_model(i, x0)
        self.status[i] = 0

    def step(self, u: np.ndarray, h: float, mask: np.ndarray | None = None) -> np.ndarray:
        """Advance every active plant (of ``mask``, if given) by ``h`` [s] with valve voltages ``u`` [V] held.

        ``u`` has shape (N, 2); the rows of plants not stepped are not read. Returns the clamped
        commands (N, 2) (a plant not stepped keeps its last). A plant that fails is frozen and listed in
        :attr:`diverged` (:meth:`check` raises for it); CommandError for a command of the wrong
        shape or a non-finite one (naming the plants), or a bad ``h``.
        """
        u, run = self._checked_step(u, h, mask, 2)
        n = self._n_rk4
        if h != self._period:
            n = self._n_buffer
            for i, m in enumerate(self._models):
                n[i] = 0 if m._adaptive else m._substeps(h)
        _step_batch(self._st, u, h, n, self._const, run, self.status)
        self._freeze(run, run & (self.status != 0), h)
        return self._st[:, hust._ST_APPLIED:hust._ST_WORK].copy()

    def _failure_detail(self, bad: np.ndarray) -> str:
        return f" (status {self.status[bad].tolist()})"

    @property
    def state(self) -> np.ndarray:
        """States [x [m], v [m/s], p1 [Pa], p2 [Pa], w [m]] of the plants, shape (N, 5) (a copy)."""
        return self.truth_array()[:, [0, 1, 2, 3, 5]].copy()

    def truth_array(self) -> np.ndarray:
        """Rows [position, velocity, p1, p2, friction, bristle] (:data:`TRUTH_NAMES`); a view, rewritten per call."""
        _truth_batch(self._st, self._const, self._truth)
        return self._truth


class HustBatchSensors:
    """The sensors of N hust plants: ``sample(truth)`` with rows [x, ., p1, p2, ...] gives (N, 3) readings.

    Plant i's generator is ``numpy.random.default_rng(params[i].seed)`` and its calibration errors are
    drawn by the single plant's :class:`~plant_nodes.sensors.analog.AnalogSensors`, so its readings are
    :class:`~plant_nodes.sensors.hust.HustSensors`' with the same parameters, bit for bit
    (:class:`~plant_nodes.sensors.analog_batch.AnalogBatch`).
    """

    NAMES = ("position", "p1", "p2")

    def __init__(self, params: Sequence[HustSensorParams], atmospheric_pressure: Sequence[float]) -> None:
        params = list(params)
        n = check_batch_size(len(params), "HustBatchSensors")
        patm = np.asarray(atmospheric_pressure, dtype=float)
        if patm.shape != (n,):
            raise ParameterError(f"HustBatchSensors: atmospheric_pressure must have one value per plant ({n}), got "
                                 f"shape {patm.shape}")
        self._banks = AnalogBatch(n, len(self.NAMES))
        for i, p in enumerate(params):
            self.reset_plant(i, p, float(patm[i]))

    def __len__(self) -> int:
        return len(self._banks)

    def reset_plant(self, i: int, params: HustSensorParams, atmospheric_pressure: float) -> None:
        """Plant ``i``'s sensors rebuilt from ``params``: generator seeded anew, calibration drawn, noise refilled."""
        rng = np.random.default_rng(check_seed(params.seed, f"HustBatchSensors: plant {i}'s sensors.seed"))
        bank = AnalogSensors((params.position, params.pressure, params.pressure),
                             calibration_error=params.calibration_error, noise=params.noise, rng=rng,
                             gauge=(0.0, atmospheric_pressure, atmospheric_pressure))
        self._banks.adopt(i, bank, rng, params.noise)

    def sample(self, truth: np.ndarray) -> np.ndarray:
        """Readings [position [m], p1, p2 [Pa abs]] (N, 3) of rows [x, v, p1, p2, ...] (state or truth rows)."""
        return self._banks.sample(truth[:, [0, 2, 3]])
