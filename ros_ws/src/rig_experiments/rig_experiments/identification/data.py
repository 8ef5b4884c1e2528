"""A bag's sensors and commands as arrays on the rig's sample grid, with the checks the fit needs first.

Only the rig's documented sensor topics and its command topic are read (never the ground truth):
what a bag of the real rig with the same topic layout also holds. The bag is read by the project's
reader (:func:`msgs_bridge.bags.reader.open_bag`, :func:`msgs_bridge.runs.load_run`), which keeps the
intact part of a file cut short by a crash; that is used, and said (:attr:`Recording.damage`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.signal import savgol_filter

from msgs_bridge.bags.reader import open_bag
from msgs_bridge.interfaces import RigInterface, rig_interface
from msgs_bridge.runs import Run, load_run
from rig_experiments.compare import bag_path_of, sensor_column
from rig_experiments.identification.config import IdentificationParams


class IdentificationInputError(ValueError):
    """A bag that cannot be identified from (missing topics, wrong rig or rates, too short, no excitation)."""


@dataclass(frozen=True)
class Recording:
    """Sensor samples ``y`` (one column per channel of ``channels``) at ``t`` [s from the first], the
    command ``u`` in force over each sample's period (one column per command channel), and what the
    reader said of the file."""

    path: Path
    rig: str
    period: float
    t: np.ndarray
    y: np.ndarray
    u: np.ndarray
    channels: tuple[str, ...]
    complete: bool
    damage: str

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) > 1 else 0.0

    def channel(self, name: str) -> np.ndarray:
        return self.y[:, self.channels.index(name)]


def read_recording(path: str | Path, rig: str, params: IdentificationParams) -> Recording:
    """The bag at ``path`` (a run directory or a bag) for ``rig``; IdentificationInputError or BagError
    naming what is wrong."""
    bag_dir = bag_path_of(Path(path))
    bag = open_bag(bag_dir)
    interface = rig_interface(rig)
    metadata = bag.run_metadata or {}
    recorded_rig = metadata.get("rig")
    if recorded_rig is not None and recorded_rig != rig:
        raise IdentificationInputError(f"bag {bag_dir} is a run of rig '{recorded_rig}', not of '{rig}'")
    namespace = str(metadata.get("namespace", f"/{rig}"))
    sensors = [s for s in interface.sensors if not s.option]
    wanted = sorted({f"{namespace}/{s.topic}" for s in sensors} | {f"{namespace}/{interface.command.topic}"})
    missing = [t for t in wanted if t not in bag.topics or not bag.topics[t].message_count]
    if missing:
        raise IdentificationInputError(f"bag {bag_dir} lacks the topics (or their messages) {', '.join(missing)} "
                                       f"that identifying rig '{rig}' needs (it has: {', '.join(sorted(bag.topics))})")
    run = load_run(bag_dir)
    refuse_if_short(f"bag {bag_dir}", _shortest_span(run, wanted), params.excitation.min_duration)
    columns = []
    stamps = None
    for sensor in sensors:
        series = run.topic(f"{namespace}/{sensor.topic}")
        _check_rate(series.stamp_ns, interface.period, params.rate_tolerance, series.name)
        stamps = series.stamp_ns if stamps is None else np.intersect1d(stamps, series.stamp_ns)
        columns.append((series.stamp_ns, series[sensor_column(interface, sensor)]))
    assert stamps is not None
    command = run.topic(f"{namespace}/{interface.command.topic}")
    _check_rate(command.stamp_ns, interface.period, params.rate_tolerance, command.name, gaps=False)
    y = np.column_stack([values[np.searchsorted(s, stamps)] for s, values in columns])
    u, keep = _commands_in_force(stamps, command.stamp_ns, command.stack(
        [f"data/{i}" for i in range(len(interface.command.channels))]), interface.period,
        params.command_delay_samples)
    stamps, y, u = stamps[keep], y[keep], u[keep]
    if len(stamps) < 2:
        raise IdentificationInputError(f"bag {bag_dir} has fewer than 2 samples with every sensor and a command")
    return Recording(bag_dir, rig, interface.period, (stamps - stamps[0]) * 1e-9, y, u,
                     tuple(s.channel for s in sensors), bag.complete, bag.damage)


def _shortest_span(run: Run, topics: list[str]) -> float:
    """The time [s] the shortest of ``topics`` spans: a bag cut short by a crash keeps whole chunks, so one
    topic may hold a single message while another holds a hundred."""
    spans = []
    for topic in topics:
        stamps_ns = run.topic(topic).stamp_ns
        spans.append(float(stamps_ns[-1] - stamps_ns[0]) * 1e-9 if len(stamps_ns) > 1 else 0.0)
    return min(spans)


def refuse_if_short(where: str, duration: float, min_duration: float) -> None:
    """IdentificationInputError when ``duration`` [s] of intact samples is under ``min_duration``."""
    if duration < min_duration:
        raise IdentificationInputError(f"{where} holds {duration:.3f} s of intact samples, at least "
                                       f"{min_duration:g} s are needed")


def _check_rate(stamps_ns: np.ndarray, period: float, tolerance: float, topic: str, gaps: bool = True) -> None:
    """The topic's median sample interval is the rig's period (within ``tolerance``) and (``gaps``) no sample
    is missing. A command has no stamp of its own: its time is when the recorder took it, which may lag
    by a period (so commands are matched to samples by order, :func:`_commands_in_force`)."""
    if len(stamps_ns) < 2:
        raise IdentificationInputError(f"topic {topic} has {len(stamps_ns)} message(s): too few to identify from")
    steps = np.diff(stamps_ns) * 1e-9
    median = float(np.median(steps))
    if abs(median - period) > tolerance * period:
        raise IdentificationInputError(f"topic {topic} is sampled every {median * 1e3:.4g} ms, the rig's period is "
                                       f"{period * 1e3:.4g} ms (tolerance {tolerance:.0%})")
    missing = np.flatnonzero(steps > 1.5 * period)
    if gaps and missing.size:
        raise IdentificationInputError(f"topic {topic} misses samples: {missing.size} gap(s), the first after "
                                       f"t = {(stamps_ns[missing[0]] - stamps_ns[0]) * 1e-9:.4f} s "
                                       f"({steps[missing[0]] * 1e3:.4g} ms)")


def _commands_in_force(stamps_ns: np.ndarray, command_ns: np.ndarray, commands: np.ndarray, period: float,
                       delay_samples: int) -> tuple[np.ndarray, np.ndarray]:
    """The command driving the period after each sample, and which samples have one.

    One command per sample, taken typically within a period of its sample (a lock-step run): the k-th
    command answers the k-th sample. Its recorded time is the recorder's, which under load strays from
    the sample's by up to several periods (seen: 9 ms on a 1 ms rig, in 55 of 2000 commands), so the
    median of those differences is what must lie within a period and a half, not every one.
    Otherwise the last one recorded before the next sample. ``delay_samples``: the rig applies the
    command that many samples late.
    """
    period_ns = period * 1e9
    if len(command_ns) == len(stamps_ns) and np.median(np.abs(command_ns - stamps_ns)) <= 1.5 * period_ns:
        index = np.arange(len(stamps_ns)) - delay_samples
        return commands[np.maximum(index, 0)], index >= 0
    due = stamps_ns + period_ns * (1.0 - delay_samples) - 0.25 * period_ns
    index = np.searchsorted(command_ns, due, side="right") - 1
    keep = index >= 0
    return commands[np.maximum(index, 0)], keep


def filtered_velocity(position: np.ndarray, period: float, params: IdentificationParams) -> np.ndarray:
    """Velocity [m/s] from the measured position: the Savitzky-Golay derivative of the tool's filter."""
    f = params.velocity_filter
    if len(position) < f.samples:
        return np.gradient(position, period)
    return savgol_filter(position, f.samples, f.order, deriv=1, delta=period)


def check_excitation(recording: Recording, interface: RigInterface, params: IdentificationParams) -> None:
    """IdentificationInputError when the bag is too short or does not excite what is fitted."""
    need = params.excitation
    where = f"bag {recording.path}"
    refuse_if_short(where, recording.duration, need.min_duration)
    x = recording.channel("position")
    travel = float(x.max() - x.min())
    if travel < need.min_travel:
        raise IdentificationInputError(f"{where}: no excitation, the piston moves over {travel * 1e3:.2f} mm, at "
                                       f"least {need.min_travel * 1e3:g} mm are needed")
    reversals = count_reversals(filtered_velocity(x, recording.period, params), need.reversal_velocity)
    if reversals < need.min_reversals:
        raise IdentificationInputError(f"{where}: no excitation of friction in both directions, the motion reverses "
                                       f"{reversals} time(s), at least {need.min_reversals} are needed")
    null = np.asarray(interface.command.safe, dtype=float)
    for i, name in enumerate(interface.command.channels):
        span = float(recording.u[:, i].max() - recording.u[:, i].min())
        if span < need.min_valve_span or not (recording.u[:, i].min() < null[i] < recording.u[:, i].max()):
            raise IdentificationInputError(f"{where}: no excitation of valve {name}: its command spans "
                                           f"[{recording.u[:, i].min():.3f}, {recording.u[:, i].max():.3f}] V, it must "
                                           f"cross its null {null[i]:g} V and span {need.min_valve_span:g} V")


def count_reversals(velocity: np.ndarray, threshold: float) -> int:
    """Changes of the direction of motion, a direction counted once |v| exceeds ``threshold``."""
    signs = np.sign(velocity[np.abs(velocity) > threshold])
    return int(np.count_nonzero(np.diff(signs) != 0)) if signs.size else 0


__all__ = ["IdentificationInputError", "Recording", "check_excitation", "count_reversals",
           "filtered_velocity", "read_recording"]
