"""Replay a recorded run into a controller: a regression test for control laws over ROS 2 topics.

:func:`replay_into_controller` starts a controller node (``controller_nodes``/``controller``) and a
recorder through :mod:`msgs_bridge.launching`, feeds them the recorded sensor and reference messages one
sample at a time (lock-step: ``/clock``, the references due, the sensors, then wait for the
controller's command; neither the recorded commands nor the ground truth are sent), records what the
controller publishes and compares its commands with the recorded ones (:class:`CommandComparison`).
The same deterministic controller with the same parameters reproduces the recorded commands exactly.
It lives here rather than in msgs_bridge because it needs the controllers (their registry validates
the law before anything starts); plain replay is :mod:`msgs_bridge.replay`. The replay's graph is
private unless ``domain_id`` (or ``ROS_DOMAIN_ID``) names a domain (:func:`msgs_bridge.domains.run_domain`),
and a bag its recorder marked not evaluable is refused. With ``progress`` and stderr a terminal, a
progress line shows the start-up phase, then the replayed time against the recording's span and the
real-time factor (the feed loop reports itself, :mod:`msgs_bridge.progress`).
"""

from __future__ import annotations

import functools
import json
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from controller_nodes.registry import make_controller
from msgs_bridge import api as ros
from msgs_bridge.bags.reader import open_bag
from msgs_bridge.conversions import clock_message, command_values, stamp_ns
from msgs_bridge.domains import run_domain
from msgs_bridge.errors import BagError, ParameterError
from msgs_bridge.interfaces import rig_interface
from msgs_bridge.launching.description import LaunchDescription, NodeSpec
from msgs_bridge.launching.supervision import Graph
from msgs_bridge.messages import deserialize, serialize
from msgs_bridge.ownership import check_evaluable
from msgs_bridge.params import parse_yaml
from msgs_bridge.progress import ProgressLine, Reporter, wanted
from msgs_bridge.replay import (
    CLOCK_QOS_DEPTH,
    CLOCK_TOPIC,
    CLOCK_TYPE,
    DRAIN_S,
    GRAPH_TIMEOUT_S,
    SETTLE_S,
    qos_from_bag,
)
from msgs_bridge.runs import load_run
from msgs_bridge.simtime import Mailbox

PROGRESS_SOURCE = "replay"  # the feed loop, the progress line's one source


@dataclass(frozen=True)
class Sample:
    """One recorded sample: its stamp (ns) and the raw sensor messages, by topic."""

    stamp_ns: int
    sensors: dict[str, bytes]


@dataclass(frozen=True)
class RecordedRun:
    """What a controller replay needs from a bag: rig, namespace, samples, references, commands."""

    rig: str
    namespace: str
    controller: str | None
    controller_overrides: str
    samples: list[Sample]
    references: dict[int, bytes]
    commands: np.ndarray
    qos: dict[str, Any]
    metadata: dict[str, Any] | None


def _header_stamp_ns(data: bytes, msgtype: str) -> int:

    return stamp_ns(deserialize(data, msgtype))


def read_recorded_run(bag_path: str | os.PathLike[str], rig: str | None = None) -> RecordedRun:
    """Samples (sensor messages grouped by stamp), references by stamp and the commands of a run's bag."""

    bag = open_bag(bag_path)
    check_evaluable(bag)  # a run whose graph was not its own is no reference for a controller
    metadata = bag.run_metadata
    rig = rig or (metadata or {}).get("rig")
    if not rig:
        raise ParameterError(f"bag {bag.path} carries no run metadata naming its rig: give --rig")
    interface = rig_interface(rig)
    namespace = (metadata or {}).get("namespace") or f"/{rig}"
    sensors = {f"{namespace}/{g.topic}": g for g in interface.sensor_groups}
    reference = f"{namespace}/{interface.reference.topic}"
    command = f"{namespace}/{interface.command.topic}"
    missing = [t for t in [*sensors, reference, command] if t not in bag.topics]
    if missing:
        raise BagError(f"bag {bag.path} lacks the topics {missing} that a replay into a '{rig}' controller needs")
    by_stamp: dict[int, dict[str, bytes]] = {}
    references: dict[int, bytes] = {}
    commands: list[np.ndarray] = []
    for message in bag.messages(topics=[*sensors, reference, command]):
        if message.topic == command:
            commands.append(command_values(interface.command, deserialize(message.data, interface.command.type)))
        elif message.topic == reference:
            references[_header_stamp_ns(message.data, interface.reference.type)] = message.data
        else:
            stamp = _header_stamp_ns(message.data, sensors[message.topic].type)
            by_stamp.setdefault(stamp, {})[message.topic] = message.data
    samples = [Sample(stamp, data) for stamp, data in sorted(by_stamp.items()) if len(data) == len(sensors)]
    qos = {name: bag.topics[name].offered_qos for name in [*sensors, reference, command]}
    array = np.array(commands, dtype=np.float64).reshape(len(commands), len(interface.command.channels))
    return RecordedRun(rig, namespace, (metadata or {}).get("controller"),
                       (metadata or {}).get("controller_overrides") or "", samples, references, array, qos,
                       metadata)


@dataclass(frozen=True)
class CommandComparison:
    """How a replayed controller's commands differ from the recorded ones, per channel."""

    channels: tuple[str, ...]
    recorded: int
    replayed: int
    compared: int
    max_abs: tuple[float, ...]
    rms: tuple[float, ...]
    first_difference: int | None
    """Index of the first sample whose command differs in any channel (None: all equal)."""

    @property
    def identical(self) -> bool:
        return self.first_difference is None and self.recorded == self.replayed

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "identical": self.identical}

    def render(self) -> str:
        lines = [f"commands: {self.recorded} recorded, {self.replayed} replayed, {self.compared} compared; "
                 + ("identical" if self.identical else
                    f"first difference at sample {self.first_difference}" if self.first_difference is not None
                    else "the compared samples are identical but the counts differ")]
        lines += [f"  {c}: max |diff| {m:.6g}, rms {r:.6g}"
                  for c, m, r in zip(self.channels, self.max_abs, self.rms, strict=True)]
        return "\n".join(lines)


def compare_commands(channels: Sequence[str], recorded: np.ndarray, replayed: np.ndarray) -> CommandComparison:
    """Per-channel max and RMS of ``replayed - recorded`` on their common samples; NaN equals NaN."""
    n = min(len(recorded), len(replayed))
    a, b = recorded[:n], replayed[:n]
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    diff = np.where(same, 0.0, b - a)
    differing = np.flatnonzero(~same.all(axis=1)) if n else np.array([], dtype=int)
    max_abs = tuple(float(np.abs(diff[:, i]).max()) if n else 0.0 for i in range(len(channels)))
    rms = tuple(float(np.sqrt(np.mean(diff[:, i] ** 2))) if n else 0.0 for i in range(len(channels)))
    return CommandComparison(tuple(channels), len(recorded), len(replayed), n, max_abs, rms,
                             int(differing[0]) if differing.size else None)


def replay_into_controller(bag_path: str | os.PathLike[str], controller: str, out: str | os.PathLike[str], *,
                           controller_overrides: str | None = None, rig: str | None = None,
                           domain_id: int | str | None = None, lockstep_timeout_s: float = 5.0,
                           log: Any = print, progress: bool = False) -> CommandComparison:
    """Feed a run's recorded sensors and references to a controller node, sample by sample; compare.

    Starts the controller (``controller_nodes``/``controller``) and a recorder (into ``out/bag``) as
    processes, publishes for each recorded sample ``/clock``, the references due (one sample ahead,
    as the reference node does) and the sensor messages exactly as recorded, waits for the
    controller's command, and finally compares the recorded commands with those in ``out/bag``.
    ``controller_overrides`` defaults to the run's own when ``controller`` is the recorded one.
    Writes ``out/replay_report.json``. ``progress``: a progress line on stderr if it is a terminal.
    """
    run = read_recorded_run(bag_path, rig)
    if controller_overrides is None:
        controller_overrides = run.controller_overrides if controller == run.controller else ""
    overrides = parse_yaml(controller_overrides, "--controller-overrides") if controller_overrides else None
    if overrides is not None and not isinstance(overrides, dict):
        raise ParameterError(f"controller overrides must be a YAML mapping, got {controller_overrides!r}")
    make_controller(run.rig, controller, overrides)  # a bad name or gain fails before anything starts
    if not run.samples:
        raise BagError(f"bag {bag_path} has no complete sensor sample to replay")
    interface = rig_interface(run.rig)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if (out / "bag").exists():
        raise ParameterError(f"output '{out / 'bag'}' already exists: choose another --out or remove it")
    ns = run.namespace
    command_topic = f"{ns}/{interface.command.topic}"
    metadata = {**(run.metadata or {"rig": run.rig, "namespace": ns}), "controller": controller,
                "controller_overrides": controller_overrides, "replayed_from": str(Path(bag_path).resolve()),
                "mode": "replay"}
    metadata.pop("controller_parameters", None)  # the recorded law's, not necessarily this one's
    inbox = Mailbox()
    with run_domain(domain_id) as domain:
        log(f"DDS domain {domain.describe()}")
        _replay(run, controller, controller_overrides, out, {**metadata, **domain.metadata()}, domain.domain_id,
                lockstep_timeout_s, inbox, progress)
    replayed = load_run(out / "bag").topic(command_topic)
    channels = interface.command.channels
    new = replayed.stack([f"data/{i}" for i in range(len(channels))])
    comparison = compare_commands(channels, run.commands, new)
    (out / "replay_report.json").write_text(json.dumps(
        {"bag": str(bag_path), "controller": controller, "controller_overrides": controller_overrides,
         "samples": len(run.samples), "commands_received": inbox.count, **comparison.as_dict()}, indent=2))
    log(comparison.render())
    return comparison


def _replay(run: RecordedRun, controller: str, controller_overrides: str, out: Path, metadata: dict[str, Any],
            domain_id: int, lockstep_timeout_s: float, inbox: Mailbox, progress: bool = False) -> None:
    """The replay graph (recorder and controller) and the sample-by-sample feed, on ``domain_id``."""
    interface = rig_interface(run.rig)
    ns = run.namespace
    sensor_topics = list(run.samples[0].sensors)
    reference_topic = f"{ns}/{interface.reference.topic}"
    command_topic = f"{ns}/{interface.command.topic}"
    topics = [*sensor_topics, reference_topic, command_topic, CLOCK_TOPIC]
    recorder = {"topics": topics, "exclusive_topics": topics, "output": str(out / "bag"), "follow_clock": True,
                "run_metadata": json.dumps(metadata)}
    graph = Graph(LaunchDescription([
        NodeSpec("msgs_bridge", "recorder", "recorder", ns, parameters=[recorder]),
        NodeSpec("controller_nodes", "controller", "controller", ns,
                 parameters=[{"rig": run.rig, "controller": controller,
                              "controller_overrides": controller_overrides}]),
    ]), domain_id=domain_id)
    first_ns = run.samples[0].stamp_ns
    span_s = (run.samples[-1].stamp_ns - first_ns) / 1e9
    line = ProgressLine(span_s, [PROGRESS_SOURCE]) if wanted(not progress) else None
    reporter = Reporter(span_s, None if line is None else functools.partial(line.update, PROGRESS_SOURCE))
    ros.init(args=["replay"], domain_id=domain_id)
    node = ros.Node("replay", namespace=ns)
    try:
        publishers = {t: node.create_publisher(ros.get_message(_sensor_type(interface, ns, t)), t,
                                               qos_from_bag(ros, run.qos[t])) for t in sensor_topics}
        reference_pub = node.create_publisher(ros.get_message(interface.reference.type), reference_topic,
                                              qos_from_bag(ros, run.qos[reference_topic]))
        clock_pub = node.create_publisher(ros.get_message(CLOCK_TYPE), CLOCK_TOPIC, CLOCK_QOS_DEPTH)
        node.create_subscription(ros.get_message(interface.command.type), command_topic, inbox.put,
                                 ros.QoSProfile(depth=100), raw=True)
        ros.spin_in_background(node)
        with graph:
            if line is not None:
                line.attach(graph.status)  # erased when the graph stops
            _wait_for_graph(node, graph, {**dict.fromkeys(sensor_topics, 2), reference_topic: 2, CLOCK_TOPIC: 1,
                                          command_topic: 2}, command_topic, reporter,
                            None if line is None else line.refresh)
            references = sorted(run.references)
            sent = 0  # references published so far (in stamp order)
            started = time.monotonic()
            reporter.running(0.0, 0.0)
            for k, sample in enumerate(run.samples):
                clock_pub.publish(serialize(clock_message(sample.stamp_ns), CLOCK_TYPE))
                ahead = run.samples[k + 1].stamp_ns if k + 1 < len(run.samples) else None
                while sent < len(references) and (ahead is None or references[sent] <= ahead):
                    reference_pub.publish(run.references[references[sent]])
                    sent += 1
                for topic, data in sample.sensors.items():
                    publishers[topic].publish(data)
                if not inbox.wait_for_count(k + 1, lockstep_timeout_s):
                    raise TimeoutError(f"controller '{controller}' sent no command for sample {k} "
                                       f"(t = {sample.stamp_ns / 1e9:.6f} s) within {lockstep_timeout_s} s")
                if reporter.due():
                    reporter.running((sample.stamp_ns - first_ns) / 1e9, time.monotonic() - started)
                if graph.poll() is not None:
                    break
            else:
                reporter.running(span_s, time.monotonic() - started, final=True)
            time.sleep(DRAIN_S)  # the recorder takes the last command
    finally:
        node.destroy_node()
        ros.try_shutdown()


def _sensor_type(interface: Any, namespace: str, topic: str) -> str:
    return next(g.type for g in interface.sensor_groups if f"{namespace}/{g.topic}" == topic)


def _wait_for_graph(node: Any, graph: Any, readers: Mapping[str, int], command_topic: str,
                    reporter: Reporter | None = None, tick: Callable[[], None] | None = None) -> None:
    """Wait until every topic has its readers and the controller publishes commands, then settle.

    ``reporter`` hears of the discovery phase once a first node of the graph shows up (until then its
    nodes are starting); ``tick`` is called on every look.
    """
    deadline = time.monotonic() + GRAPH_TIMEOUT_S
    discovering = False
    while time.monotonic() < deadline:
        if graph.poll() is not None:
            raise RuntimeError("a node of the replay graph exited before the replay started")
        counts = {t: node.count_subscribers(t) for t in readers}
        started = any(n for t, n in counts.items() if t != command_topic)  # the feed reads the commands itself
        if reporter is not None and not discovering and (started or node.count_publishers(command_topic)):
            discovering = True
            reporter.phase("discovery")
        if tick is not None:
            tick()
        if node.count_publishers(command_topic) and all(counts[t] >= n for t, n in readers.items()):
            time.sleep(SETTLE_S)
            return
        time.sleep(0.05)
    raise TimeoutError(f"replay graph incomplete after {GRAPH_TIMEOUT_S:.0f} s: subscribers {counts}, "
                       f"expected {dict(readers)}; '{command_topic}' publishers {node.count_publishers(command_topic)}")
