"""A batch of zju plants: N plants with their own parameters and seeds, stepped by one compiled call per period.

Each plant is a :class:`~plant_nodes.models.zju.ZjuModel` whose internal state (x, v, EA, EB, z, the
balance accumulators and the spool state) is a row of the batch's (N, 15) array, with its packed
constants and LuGre parameters rows of (N, P) and (N, L) arrays. A period is one call of
:func:`_step_batch`, which clamps each plant's command to its valve's range and runs the single
plant's own compiled RK4 (``zju._advance``, ceil(h / max_substep) sub-steps) plant by plant, so
every plant computes exactly what :meth:`ZjuModel.step` computes, bit for bit
(tests/plant_nodes/test_zju_batch.py). A plant that diverges is put back to its last good state,
frozen (later periods skip it) and reported by index in :attr:`ZjuBatch.diverged`; the others go on.

:class:`ZjuBatchSensors` is the batch of :class:`~plant_nodes.sensors.zju.ZjuSensors` (position,
velocity and the three pressures, each plant's scripted position fault included), on
:class:`~plant_nodes.sensors.analog_batch.AnalogBatch`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

from msgs_bridge.errors import ParameterError
from plant_nodes.models import lugre, zju
from plant_nodes.models.batch import PlantBatch, check_batch_size
from plant_nodes.models.zju import ZjuModel, ZjuParams
from plant_nodes.sensors.analog import AnalogSensors
from plant_nodes.sensors.analog_batch import AnalogBatch, check_seed
from plant_nodes.sensors.zju import ZjuSensorParams

TRUTH_NAMES = ("position", "velocity", "pa", "pb", "ps", "friction", "bristle")


@njit(cache=True)
def _step_batch(y: np.ndarray, good: np.ndarray, u: np.ndarray, lo: np.ndarray, hi: np.ndarray, h: float,
                n: np.ndarray, prm: np.ndarray, lg: np.ndarray, work: np.ndarray, run: np.ndarray,
                applied: np.ndarray, status: np.ndarray) -> None:
    """One period of the plants with ``run`` set: the command clamped as ZjuModel.step clamps it, then the
    single plant's compiled RK4. A plant whose step fails gets its status and its last good state back."""
    for i in range(y.shape[0]):
        if not run[i]:
            continue
        command = min(max(u[i], lo[i]), hi[i])
        good[i] = y[i]
        s = zju._advance(y[i], command, h / n[i], n[i], prm[i], lg[i], work[i])
        status[i] = s
        if s != 0:
            y[i] = good[i]
        else:
            applied[i] = command


@njit(cache=True)
def _truth_batch(y: np.ndarray, prm: np.ndarray, lg: np.ndarray, out: np.ndarray) -> None:
    """Rows [x, v, pa, pb, ps, friction, z] of every plant, as :meth:`ZjuModel.truth` computes them."""
    for i in range(y.shape[0]):
        c = prm[i]
        x, v, z = y[i, 0], y[i, 1], y[i, 4]
        half = 0.5 * c[zju._L]
        xc = min(max(x, -half), half)
        va = c[zju._V0A] + c[zju._A] * (half + xc)  # Eq. 4, as ZjuModel.volumes
        vb = c[zju._V0B] + c[zju._A] * (half - xc)
        zdot = lugre.bristle_rate(v, z, lg[i])
        out[i, 0], out[i, 1], out[i, 2], out[i, 3], out[i, 4] = x, v, y[i, 2] / va, y[i, 3] / vb, c[zju._PS]
        out[i, 5], out[i, 6] = lugre.friction_force(v, z, zdot, lg[i]), z


class ZjuBatch(PlantBatch):
    """N zju plants stepped together: ``step(u, h)`` with u of shape (N, 1), ``state``, ``truth_array()``.

    ``params`` holds one :class:`ZjuParams` per plant; all share the period.
    """

    rig, params_type, model_type, command_doc = "zju", ZjuParams, ZjuModel, "u"

    def __init__(self, params: Sequence[ZjuParams]) -> None:
        super().__init__(params)
        n = len(self)
        self._y = np.zeros((n, zju._NY))
        self._good = np.zeros((n, zju._NY))
        self._prm = np.zeros((n, zju._SIZE))
        self._lg = np.zeros((n, self._first_models[0]._lg.size))
        self._work = np.zeros((n, 5, zju._NY))
        self._lo, self._hi = np.zeros(n), np.zeros(n)
        self._max_substep = np.zeros(n)
        self._adopt_all()
        self._substeps = self.substeps(self.period)  # the period's, computed once
        self.status = np.zeros(n, dtype=np.int64)  # the last period's status per plant (0: ok)
        self._applied = np.array([m.params.valve.null_voltage for m in self._models])
        self._truth = np.empty((n, len(TRUTH_NAMES)))

    def _adopt(self, i: int, model: ZjuModel) -> None:
        """Make ``model``'s arrays rows of the batch (its reset, state and truth then read and write the batch)."""
        self._y[i], self._good[i] = model._y, model._last_good
        self._prm[i], self._lg[i] = model._prm, model._lg
        model._y, model._last_good, model._work = self._y[i], self._good[i], self._work[i]
        model._prm, model._lg = self._prm[i], self._lg[i]
        self._lo[i], self._hi[i] = model._u_lo, model._u_hi
        self._max_substep[i] = model.params.integrator.max_substep
        self._models[i] = model

    def reset(self, x0: float | Sequence[float] = 0.0) -> None:
        """Every plant to rest at ``x0`` [m] (one value, or one per plant; 0 is mid-stroke) at pbal, active again."""
        self._reset_positions(x0)

    def reset_plant(self, i: int, x0: float | None = None, params: ZjuParams | None = None) -> None:
        """Plant ``i`` to rest at ``x0`` [m] (None: ZjuModel.reset's default; with new ``params`` if given),
        active again."""
        if params is not None:
            self._adopt(i, self._checked_model(i, params))
            self._substeps = self.substeps(self.period)
        self._reset_model(i, x0)
        self._applied[i] = self._models[i].params.valve.null_voltage
        self.status[i] = 0

    def step(self, u: np.ndarray, h: float, mask: np.ndarray | None = None) -> np.ndarray:
        """Advance every active plant (of ``mask``, if given) by ``h`` [s] with valve voltages ``u`` [V] held.

        ``u`` has shape (N, 1); the rows of plants not stepped are not read. Returns the clamped
        commands (N, 1) (a plant not stepped keeps its last). A plant that fails is frozen and listed
        in :attr:`diverged` (:meth:`check` raises for it); CommandError for a command of the wrong
        shape or a non-finite one (naming the plants), or a bad ``h``.
        """
        u, run = self._checked_step(u, h, mask, 1)
        n = self._substeps if h == self._period else self.substeps(h)
        _step_batch(self._y, self._good, u[:, 0], self._lo, self._hi, h, n, self._prm, self._lg, self._work, run,
                    self._applied, self.status)
        self._freeze(run, run & (self.status != 0), h)
        return self._applied[:, None].copy()

    def substeps(self, h: float) -> np.ndarray:
        """Each plant's RK4 sub-steps for a step of ``h`` [s], as ZjuModel.step counts them."""
        return np.maximum(1, np.ceil(h / self._max_substep - 1e-9)).astype(np.int64)

    def _failure_detail(self, bad: np.ndarray) -> str:
        return f" (status {self.status[bad].tolist()})"

    @property
    def state(self) -> np.ndarray:
        """States [x [m], v [m/s], pa [Pa], pb [Pa], z [m]] of the plants, shape (N, 5) (a copy)."""
        return self.truth_array()[:, [0, 1, 2, 3, 6]].copy()

    def truth_array(self) -> np.ndarray:
        """Rows [position, velocity, pa, pb, ps, friction, bristle] (:data:`TRUTH_NAMES`); a view, rewritten
        per call."""
        _truth_batch(self._y, self._prm, self._lg, self._truth)
        return self._truth


class ZjuBatchSensors:
    """The sensors of N zju plants: ``sample(truth, t)`` with truth rows [x, v, pa, pb, ps, ...] gives (N, 5).

    Plant i's generator is ``numpy.random.default_rng(params[i].seed)``, its bank built as
    :class:`~plant_nodes.sensors.zju.ZjuSensors` builds it, so its readings are that class's with the
    same parameters, bit for bit; ``t`` (one sample time per plant) drives each plant's scripted
    position fault as ``ZjuSensors.sample(truth, t)`` does.
    """

    NAMES = ("position", "velocity", "pa", "pb", "ps")

    def __init__(self, params: Sequence[ZjuSensorParams], atmospheric_pressure: Sequence[float]) -> None:
        params = list(params)
        n = check_batch_size(len(params), "ZjuBatchSensors")
        patm = np.asarray(atmospheric_pressure, dtype=float)
        if patm.shape != (n,):
            raise ParameterError(f"ZjuBatchSensors: atmospheric_pressure must have one value per plant ({n}), got "
                                 f"shape {patm.shape}")
        self._banks = AnalogBatch(n, len(self.NAMES))
        self._fault = np.zeros((n, 3))  # start, end [s], step [m] of each plant's scripted position fault
        for i, p in enumerate(params):
            self.reset_plant(i, p, float(patm[i]))

    def __len__(self) -> int:
        return len(self._banks)

    def reset_plant(self, i: int, params: ZjuSensorParams, atmospheric_pressure: float) -> None:
        """Plant ``i``'s sensors rebuilt from ``params``: generator seeded anew, calibration drawn, noise refilled."""
        rng = np.random.default_rng(check_seed(params.seed, f"ZjuBatchSensors: plant {i}'s sensors.seed"))
        bank = AnalogSensors((params.position, params.velocity, params.pressure, params.pressure, params.pressure),
                             calibration_error=params.calibration_error, noise=params.noise, rng=rng,
                             gauge=(0.0, 0.0, atmospheric_pressure, atmospheric_pressure, atmospheric_pressure))
        self._banks.adopt(i, bank, rng, params.noise)
        self._fault[i] = params.position_fault_start, params.position_fault_end, params.position_fault_step

    def sample(self, truth: np.ndarray, t: np.ndarray | None = None) -> np.ndarray:
        """Readings [position [m], velocity [m/s], pa, pb, ps [Pa abs]] (N, 5) of truth rows; ``t`` [s] per
        plant for the scripted position faults (None: no fault)."""
        values = np.array(truth[:, :5], dtype=float)
        if t is not None:
            start, end, step = self._fault.T
            faulted = (step != 0.0) & (start <= t) & (t < end)
            values[faulted, 0] += step[faulted]
        return self._banks.sample(values)
