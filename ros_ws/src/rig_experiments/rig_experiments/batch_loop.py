"""Closed loops of N plants of one rig on its batch form: one compiled plant call per period, the laws in a loop.

:func:`run_closed_loops` runs N (plant, controller) pairs at once: the plants are one batch of the rig
(:data:`rig_experiments.gym_vector.BATCH_FORMS`) with its sensor batch, each with its own dotted parameter
overrides (and so its own sensor seed), and the controllers are a loop over the law instances (the paper
laws are plain Python classes, one call per plant per period). Per period k::

    truth, readings = batch.truth_array(), sensors.sample(truth)   # every plant's sample k
    u_i = controllers[i].step(t_k, y_i, r_i(t_k))                  # each law, plant by plant
    command = guard(u)                                             # range check, clamp, DAC: array code
    batch.step(command, period)                                    # every plant one period on, one call

Plant i's :class:`~rig_experiments.closed_loop.ClosedLoopResult` equals what
:func:`~rig_experiments.closed_loop.run_closed_loop` returns for ``Rig.build(rig, overrides=overrides[i])``
with the same controller and reference, bit for bit (tests/rig_experiments/test_batch_loop.py): the batch
computes each plant's period with the single model's compiled step, the sensor batch draws each plant's
noise from its own generator as the single bank does, and the command path is
:class:`~plant_nodes.command_guard.CommandGuard`'s (a non-finite command rejected and the last held, the
clamp, round-half-even DAC) as array code, as :class:`~rig_experiments.gym_vector.RigVectorEnv` has it.
The truth recorded is the batch's truth signals (zju: not the chamber temperatures nor the spool;
two_link: not the energy; autarep: the tool's only with the accelerometer on).

Only what the batch reproduces runs: the rigs of :data:`LOOP_RIGS` (hust, zju, two_link with its
time-dependent disturbance, each plant's from its own time, and autarep with or without the tool
accelerometer; the arms' torque limits are the models' own, in the batch as in the single plant) with the
ideal I/O timing (the command of sample k applies at t_k for one whole period), no faults, and plants the
batch takes (hust: no valve dead time). Anything else is refused with a ParameterError naming it; run
:func:`run_closed_loop` per plant.

A plant that diverges is frozen by the batch. ``on_diverged="raise"`` (the default, as the single loop
raises) raises PlantDivergedError naming the plants and the period; ``"truncate"`` lets the others finish
and gives the diverged plant's result the periods before the failed one (what a single run of that many
periods returns), its ``stats["diverged"]`` holding the period and the batch's message.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from controller_nodes.base import ControlLaw
from controller_nodes.references import Reference
from msgs_bridge.errors import ParameterError
from msgs_bridge.interfaces import CommandTopic, rig_interface
from msgs_bridge.simtime import step_time_ns
from plant_nodes.errors import PlantDivergedError
from plant_nodes.io_timing import load_io_timing
from plant_nodes.models.batch import check_batch_size
from plant_nodes.rig import ACTUATORS, Actuator
from plant_nodes.scenarios import ScenarioChoice, draw_choice
from rig_experiments.closed_loop import PERIOD_TOLERANCE_S, ClosedLoopResult
from rig_experiments.gym_vector import BATCH_FORMS, is_ideal_timing

# the rigs whose batch loop is checked against run_closed_loop, bit for bit (tests/rig_experiments/test_batch_loop.py)
LOOP_RIGS = ("hust", "zju", "two_link", "autarep")
OnDiverged = Literal["raise", "truncate"]
ON_DIVERGED = ("raise", "truncate")


@dataclass(frozen=True)
class CommandPath:
    """The rig's command path between a law's output and the plant, as array code over the plants.

    ``actuator="rig"``: :class:`~plant_nodes.command_guard.CommandGuard` (non-finite rows rejected, the last
    command held; clamp to [low, high]; the DAC's round-half-even levels). ``"ideal"``: the command as given.
    """

    low: float
    high: float
    dac_step: float
    safe: np.ndarray
    ideal: bool

    @classmethod
    def of(cls, command: CommandTopic, actuator: Actuator) -> CommandPath:
        levels = (1 << command.dac_bits) - 1 if command.dac_bits else 0
        low, high = float(command.low), float(command.high)
        return cls(low, high, (high - low) / levels if levels else 0.0, np.asarray(command.safe, dtype=float),
                   actuator == "ideal")

    def accept(self, raw: np.ndarray, current: np.ndarray, rows: np.ndarray) -> None:
        """Write the accepted commands of ``rows`` (a mask) from ``raw`` into ``current`` (both (N, channels))."""
        if self.ideal:
            current[rows] = raw[rows]
            return
        clamped = np.minimum(np.maximum(raw, self.low), self.high)
        if self.dac_step:
            clamped = self.low + np.rint((clamped - self.low) / self.dac_step) * self.dac_step
        take = rows & np.isfinite(raw).all(axis=1)  # a rejected command leaves the last one in force
        current[take] = clamped[take]


@dataclass
class _Plant:
    """One plant's loop: its law, where its inputs come from, the reference it tracks, its recorded rows."""

    law: ControlLaw
    columns: list[int]  # of the readings-then-truth row, in the law's input order
    tracked: list[int]
    reference: int  # index into the distinct references
    u: list[Any]
    m: list[list[float]]
    sig: list[dict[str, float]]
    signals: bool
    r: list[Any] = field(default_factory=list)  # the reference rows of its periods
    rows: int = 0  # periods run (the plant took them)
    diverged: str | None = None


def run_closed_loops(rig: str, controllers: Sequence[ControlLaw], reference: Reference | Sequence[Reference], *,
                     n_periods: int, plant_overrides: Sequence[Mapping[str, Any]] | None = None, x0: Any = 0.0,
                     record_truth: bool = True, record_signals: bool = True, io_timing_profile: str = "ideal",
                     io_timing: Mapping[str, Any] | None = None, actuator: Actuator = "rig",
                     on_diverged: OnDiverged = "raise") -> list[ClosedLoopResult]:
    """``n_periods`` control periods of every plant from rest at ``x0``: one result per controller.

    ``controllers`` holds one law instance per plant (never shared: each keeps its own state), all of one
    period, the rig's; ``plant_overrides`` one mapping of dotted plant parameters per plant (None: the
    YAML's plant for all); ``reference`` one for all or one per plant; ``x0`` one start for all (a number,
    or a tuple of one value per axis, as run_closed_loop takes it), a list of one start per plant, or None
    (the model's default start). ``record_truth``, ``record_signals`` and ``actuator`` as
    for :func:`~rig_experiments.closed_loop.run_closed_loop` and :meth:`plant_nodes.rig.Rig.build`.
    ParameterError for an unsupported rig, timing or plant, no controllers, lists of different lengths, mixed
    periods or a law reading a channel the rig lacks.
    """
    _check_arguments(rig, controllers, n_periods, actuator, on_diverged)
    n = len(controllers)
    overrides = _per_plant(plant_overrides, n, "plant_overrides")
    references = list(reference) if isinstance(reference, Sequence) else [reference] * n
    if len(references) != n:
        raise ParameterError(f"run_closed_loops: {len(references)} references for {n} controllers: give one "
                             "reference, or one per controller")
    _check_timing(rig, io_timing_profile, io_timing)
    form = BATCH_FORMS[rig]
    params = [form.load(overrides=dict(o) or None) for o in overrides]
    period = _checked_period(controllers, float(params[0].period))
    try:
        batch, sensors = form.batch(params), form.sensors(params)
    except ParameterError as exc:
        raise ParameterError(f"run_closed_loops: the {rig} batch cannot take these plants ({exc}); run "
                             "run_closed_loop per plant") from None
    truth_names = form.truth_names if form.truth_names is not None else batch.truth_names
    distinct, plants = _plants(controllers, references, _sensor_names(sensors), tuple(truth_names),
                               record_signals)
    path = CommandPath.of(rig_interface(rig).command, actuator)
    _check_outputs(controllers, path.safe.size)
    _reset(batch, x0)
    truth_rows = _run(batch, sensors, form.timed_sensors, path, plants, distinct, n_periods, period,
                      record_truth, on_diverged)
    h = controllers[0].spec.period_s
    return [_result(p, truth_rows, truth_names, i, distinct, h) for i, p in enumerate(plants)]


# -- checks ----------------------------------------------------------------------------------------------
def _check_arguments(rig: str, controllers: Sequence[ControlLaw], n_periods: int, actuator: str,
                     on_diverged: str) -> None:
    if rig not in LOOP_RIGS:
        raise ParameterError(f"run_closed_loops: rig '{rig}' has no batch closed loop (rigs with one: "
                             f"{', '.join(LOOP_RIGS)}); run run_closed_loop per plant")
    if not isinstance(controllers, Sequence):
        raise ParameterError(f"run_closed_loops: controllers must be a list of law instances, one per plant, "
                             f"got {type(controllers).__name__}")
    check_batch_size(len(controllers), "run_closed_loops controllers")
    if len({id(c) for c in controllers}) != len(controllers):
        raise ParameterError("run_closed_loops: a controller instance appears twice; give each plant its own "
                             "(a law keeps its state)")
    if isinstance(n_periods, bool) or not isinstance(n_periods, (int, np.integer)) or n_periods < 1:
        raise ParameterError(f"run_closed_loops: n_periods must be an integer of at least 1, got {n_periods!r}")
    if actuator not in ACTUATORS:
        raise ParameterError(f"run_closed_loops: actuator must be one of {list(ACTUATORS)}, got {actuator!r}")
    if on_diverged not in ON_DIVERGED:
        raise ParameterError(f"run_closed_loops: on_diverged must be one of {list(ON_DIVERGED)}, "
                             f"got {on_diverged!r}")


def _per_plant(overrides: Sequence[Mapping[str, Any]] | None, n: int, what: str) -> list[Mapping[str, Any]]:
    if overrides is None:
        return [{}] * n
    if isinstance(overrides, Mapping) or len(overrides) != n:
        given = "one mapping" if isinstance(overrides, Mapping) else f"{len(overrides)} mappings"
        raise ParameterError(f"run_closed_loops: {what} must be one mapping per controller ({n}), got {given}")
    return list(overrides)


def _check_timing(rig: str, profile: str, io_timing: Mapping[str, Any] | None) -> None:
    """ParameterError unless the timing is the ideal one (the batch steps every plant a whole period)."""
    timing = load_io_timing(rig, None, dict(io_timing or {}), profile)
    if not is_ideal_timing(timing):
        raise ParameterError(f"run_closed_loops: the batch runs the ideal I/O timing only, got profile '{profile}' "
                             f"(clock {timing.clock}, sample_offset {timing.sample_offset}, command_delay "
                             f"{timing.command_delay}, jitter {timing.jitter}); run run_closed_loop per plant")
    if draw_choice(rig, ScenarioChoice()).overrides:  # the nominal draw Rig.build applies (none today)
        raise ParameterError(f"run_closed_loops: rig '{rig}''s nominal scenario moves the plant; not supported")


def _checked_period(controllers: Sequence[ControlLaw], rig_period: float) -> float:
    """The rig's period, once every controller runs at one period, the rig's; ParameterError otherwise."""
    first = controllers[0].spec.period_s
    for i, c in enumerate(controllers):
        if c.spec.period_s != first:  # exactly: each law's sample times are computed from its own period
            raise ParameterError(f"run_closed_loops: the controllers' periods differ: controller {i} runs at "
                                 f"{c.spec.period_s} s, controller 0 at {first} s (a batch steps one period)")
    if abs(first - rig_period) > PERIOD_TOLERANCE_S:
        raise ParameterError(f"run_closed_loops: the controllers' period {first} s is not the rig's {rig_period} s: "
                             "give the plants the controllers' period (the 'period' override)")
    return rig_period


def _check_outputs(controllers: Sequence[ControlLaw], channels: int) -> None:
    for i, c in enumerate(controllers):
        if len(c.spec.outputs) != channels:
            raise ParameterError(f"run_closed_loops: controller {i} has {len(c.spec.outputs)} outputs, the rig's "
                                 f"command {channels} channels")


def _sensor_names(sensors: Any) -> tuple[str, ...]:
    """The channels of a sensor batch's readings: its own ``names`` where they depend on its plants (autarep's,
    with the tool accelerometer or without), else its class's ``NAMES``."""
    names = getattr(sensors, "names", None)
    return tuple(names if names is not None else type(sensors).NAMES)


def _plants(controllers: Sequence[ControlLaw], references: Sequence[Reference], sensor_names: tuple[str, ...],
            truth_names: tuple[str, ...], record_signals: bool) -> tuple[list[Reference], list[_Plant]]:
    """The distinct references and each plant's loop. A law's input comes from the sensors if they read it,
    else from the truth (run_closed_loop's rule); ParameterError for an input neither has."""
    distinct: list[Reference] = []
    plants = []
    for i, (law, ref) in enumerate(zip(controllers, references, strict=True)):
        if not any(ref is d for d in distinct):
            distinct.append(ref)
        names = [c.name for c in law.spec.inputs]
        missing = [m for m in names if m not in sensor_names and m not in truth_names]
        if missing:
            raise ParameterError(f"run_closed_loops: controller {i} reads {', '.join(missing)}, which neither the "
                                 f"sensors ({', '.join(sensor_names)}) nor the batch's truth "
                                 f"({', '.join(truth_names)}) give")
        columns = [sensor_names.index(m) if m in sensor_names else len(sensor_names) + truth_names.index(m)
                   for m in names]
        tracked = [names.index(m) for m in law.spec.tracked if m in names] or [0]
        plants.append(_Plant(law, columns, tracked, next(j for j, d in enumerate(distinct) if d is ref),
                             [], [], [], record_signals and hasattr(law, "signals")))
    return distinct, plants


# -- the loop --------------------------------------------------------------------------------------------
def _reset(batch: Any, x0: Any) -> None:
    """Every plant to rest at ``x0`` as Rig.reset puts its model: a list, one start per plant; anything else
    (a number, a tuple of one value per axis, None for the model's default start) the start of every plant.
    Each plant's model gets its start as the single rig's model gets it, by ``reset_plant``: the batches' own
    ``reset`` reads an (N,) array as one value per plant, which a 2- or 5-joint start would be taken for in
    a batch of 2 or 5 plants."""
    n = len(batch)
    if isinstance(x0, list):
        if len(x0) != n:
            raise ParameterError(f"run_closed_loops: x0 is a list of {len(x0)} starts for {n} plants: give one "
                                 "start per plant in a list, or one start for all (a number or a tuple)")
        for i, start in enumerate(x0):
            batch.reset_plant(i, start)
    else:
        for i in range(n):
            batch.reset_plant(i, x0)


def _run(batch: Any, sensors: Any, timed: bool, path: CommandPath, plants: list[_Plant],
         distinct: list[Reference], n_periods: int, period: float, record_truth: bool,
         on_diverged: OnDiverged) -> np.ndarray | None:
    """The periods; returns the truth of every sample (periods, plants, signals) if recorded."""
    n = len(plants)
    h = plants[0].law.spec.period_s
    active = np.ones(n, dtype=np.bool_)
    raw = np.tile(path.safe, (n, 1))
    current = raw.copy()
    truth_rows = [] if record_truth else None
    r_rows: list[list[Any]] = [[] for _ in distinct]
    for k in range(n_periods):
        t = step_time_ns(k, h) / 1e9  # the law's sample time (run_closed_loop's)
        truth = batch.truth_array()
        if timed:  # Rig.sample's sample time: the stamp in whole ns, times 1e-9
            readings = sensors.sample(truth, np.full(n, step_time_ns(k, period) * 1e-9))
        else:
            readings = sensors.sample(truth)
        inputs = np.concatenate([readings, truth], axis=1).tolist()
        refs = [ref.derivatives(t) for ref in distinct]
        for i in np.flatnonzero(active).tolist():
            raw[i] = _law_step(plants[i], k, t, inputs[i], refs[plants[i].reference])
        path.accept(raw, current, active)
        batch.step(current, period, active)
        if batch.failed.any():
            _diverged(batch, plants, active, k, t, on_diverged)
        for p in plants:
            if p.diverged is None:
                p.rows = k + 1
        for j, r in enumerate(refs):
            r_rows[j].append(r)
        if truth_rows is not None:
            truth_rows.append(truth.copy())
    for p in plants:
        p.r = r_rows[p.reference][:p.rows]
    return np.array(truth_rows) if truth_rows is not None else None


def _law_step(p: _Plant, k: int, t: float, row: list[float], r: Any) -> Any:
    """Plant ``p``'s law at sample k on its inputs of ``row`` (reset from the first); records and returns u."""
    y = [row[c] for c in p.columns]
    if k == 0:
        p.law.reset(t, y)
    u = p.law.step(t, y, r)
    p.u.append(u)
    p.m.append(y)
    if p.signals:
        p.sig.append(dict(p.law.signals))  # type: ignore[attr-defined]  # a law may reuse its dict
    return u


def _diverged(batch: Any, plants: list[_Plant], active: np.ndarray, k: int, t: float,
              on_diverged: OnDiverged) -> None:
    """The plants that failed in period k: raised, or frozen and their results ended before k."""
    failed = np.flatnonzero(batch.failed)
    try:
        batch.check()
        message = f"{batch.rig} batch: plants {failed.tolist()} diverged"
    except PlantDivergedError as exc:
        message = str(exc)
    message = f"run_closed_loops: in period {k} (t = {t:.6f} s): {message}"
    if on_diverged == "raise":
        raise PlantDivergedError(message)
    for i in failed.tolist():
        active[i] = False
        plants[i].diverged = message
        plants[i].rows = k
        del plants[i].u[k:], plants[i].m[k:], plants[i].sig[k:]


def _result(p: _Plant, truth_rows: np.ndarray | None, truth_names: Sequence[str], i: int,
            distinct: list[Reference], h: float) -> ClosedLoopResult:
    """Plant ``p``'s arrays, built as run_closed_loop builds them from its rows."""
    stats = p.law.stats.as_dict() if hasattr(p.law, "stats") else {}
    if p.diverged is not None:
        stats = {**stats, "diverged": {"period": p.rows, "message": p.diverged}}
    measurement = np.array(p.m) if p.rows else np.empty((0, len(p.columns)))
    n_axes = len(p.tracked)
    y = measurement[:, p.tracked]
    r = np.array([ref[:n_axes] for ref in p.r], dtype=float).reshape(measurement.shape[0], -1)
    if n_axes == 1:
        y, r = y[:, 0], r[:, 0]
    truth = {} if truth_rows is None else {name: truth_rows[:p.rows, i, j].copy()
                                           for j, name in enumerate(truth_names)}
    return ClosedLoopResult(t=np.arange(measurement.shape[0]) * h, y=y, r=r, u=np.array(p.u),
                            measurement=measurement, truth=truth, signals=_columns(p.sig), stats=stats)


def _columns(dicts: list[dict[str, float]]) -> dict[str, np.ndarray]:
    if not dicts:
        return {}
    return {key: np.array([d.get(key, np.nan) for d in dicts]) for key in dicts[0]}


__all__ = ["LOOP_RIGS", "CommandPath", "run_closed_loops"]
