"""Recorder node: what ``ros2 bag record -s mcap`` does, on the project's node API.

It discovers topics (all non-hidden ones, or those of the ``topics`` parameter), subscribes to
each raw (serialized bytes) with a QoS adapted to its publishers' offers as rosbag2 does, and
writes every payload through :class:`msgs_bridge.bags.writer.BagWriter` into the bag directory
``output``. With ``follow_clock`` (or ``use_sim_time``) a message is stamped with the last ``/clock`` value and nothing
is recorded before the first ``/clock`` (rosbag2's ``--use-sim-time``); otherwise with the wall
time at which the callback runs. The bag is closed cleanly on SIGINT, SIGTERM or shutdown, and the
counts are logged.

:class:`RecordingSession` holds all of that logic except the middleware calls, so it runs and is
tested without a node; :class:`Recorder` is the adapter that feeds it.

Parameters (besides the node's own ``use_sim_time``): see :class:`RecorderParameters`.

A run's recorder checks that the run's graph is its own (:mod:`msgs_bridge.ownership`): each of the
``exclusive_topics`` must have one publisher, and where its messages carry a stamp, stamps must
increase. On a breach it marks the bag not evaluable (MCAP metadata record
:data:`~msgs_bridge.bags.metadata.INTEGRITY_METADATA`), closes it and exits with code 4; a breach
another node reports on ``/diagnostics`` marks the bag too.
"""

from __future__ import annotations

import datetime
import json
import struct
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from msgs_bridge import ownership
from msgs_bridge.bags.metadata import INTEGRITY_METADATA, POLICIES, RUN_METADATA, QosDict, qos_profile
from msgs_bridge.bags.writer import BagWriter
from msgs_bridge.errors import DomainError, GraphIntegrityError, ParameterError
from msgs_bridge.messages import decode_stamp
from msgs_bridge.node_params import refuse_undeclared_overrides
from msgs_bridge.params import flatten, from_mapping, param

CLOCK_TOPIC = "/clock"
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
MAX_HELD_BEFORE_CLOCK = 10_000  # messages kept, under sim time, until the first /clock says where they go
DRAIN_POLLS = 5  # spins per drain_quiet window while draining: a timer's callback is not mistaken for quiet


@dataclass(frozen=True)
class RecorderParameters:
    """ROS parameters of the recorder node."""

    topics: tuple[str, ...] = param((), doc="topics to record; empty records every discovered topic")
    output: str = param("", doc="bag directory to create; empty: rosbag2_YYYY_MM_DD-HH_MM_SS here")
    flush_period: float = param(0.5, unit="s", low=0.0, doc="longest time a message waits in memory")
    discovery_period: float = param(0.1, unit="s", low=0.0, low_exclusive=True,
                                    doc="how often the graph is searched for new topics (rosbag2's "
                                        "--polling-interval, 100 ms by default)")
    queue_depth: int = param(1000, low=1, doc="history depth of every subscription (messages)")
    follow_clock: bool = param(False, doc="stamp messages at the last /clock tick, as use_sim_time does, without "
                                          "the node's ROS clock reading /clock too (one delivery per tick less)")
    run_metadata: str = param("", doc="JSON object describing the run, stored in the bag as the MCAP "
                                      f"metadata record '{RUN_METADATA}'; empty: none")
    exclusive_topics: tuple[str, ...] = param(
        (), doc="recorded topics that must have one publisher and, where stamped, increasing stamps; a breach "
                "marks the bag not evaluable and stops the recorder (msgs_bridge.ownership); empty: no checks")
    drain_quiet: float = param(0.1, unit="s", low=0.0, low_exclusive=True,
                               doc="on a stop, messages the readers still hold are taken until none has come "
                                   "for this long")
    drain_limit: float = param(3.0, unit="s", low=0.0,
                               doc="on a stop, the longest the recorder takes what its readers still hold "
                                   "(0: close at once); below the launcher's grace before SIGKILL")


def subscription_qos(offers: Sequence[QosDict], depth: int) -> QosDict:
    """rosbag2's request for ``offers``: RELIABLE or TRANSIENT_LOCAL only if every publisher offers it."""
    reliable = bool(offers) and all(q["reliability"] == "reliable" for q in offers)
    latched = bool(offers) and all(q["durability"] == "transient_local" for q in offers)
    return qos_profile(depth=depth, reliability="reliable" if reliable else "best_effort",
                       durability="transient_local" if latched else "volatile")


def offered_qos(profile: Any) -> QosDict:
    """A publisher's QoS profile (ours, in ns, or rclpy's, with Durations) as rosbag2 stores it."""
    return qos_profile(
        history=_policy(profile.history, "history"), depth=int(profile.depth),
        reliability=_policy(profile.reliability, "reliability"),
        durability=_policy(profile.durability, "durability"),
        deadline_ns=_duration_ns(profile, "deadline"), lifespan_ns=_duration_ns(profile, "lifespan"),
        liveliness=_policy(profile.liveliness, "liveliness"),
        liveliness_lease_ns=_duration_ns(profile, "liveliness_lease_duration"))


def _policy(value: Any, kind: str) -> str:
    name = str(getattr(value, "name", value)).lower()
    return name if name in POLICIES[kind] else "unknown"


def _duration_ns(profile: Any, name: str) -> int:
    if hasattr(profile, name + "_ns"):
        return int(getattr(profile, name + "_ns"))
    return int(getattr(profile, name).nanoseconds)


def clock_ns(data: bytes) -> int:
    """The time (ns) held by a serialized ``rosgraph_msgs/Clock`` (CDR of either byte order)."""
    sec, nanosec = struct.unpack_from("<iI" if data[1] & 1 else ">iI", data, 4)
    return sec * 1_000_000_000 + nanosec


def _hidden(topic: str) -> bool:
    return any(token.startswith("_") for token in topic.split("/"))


class RecordingSession:
    """Topics to bag: which topics to record, how to stamp them, what was recorded.

    Args:
        writer: the open bag.
        topics: fully qualified topics to record; empty records every non-hidden topic.
        use_sim_time: stamp with the last ``/clock`` value (ns) instead of ``wall_clock()``.
        wall_clock: wall time in ns since the epoch.
    """

    def __init__(self, writer: BagWriter, *, topics: Iterable[str] = (), use_sim_time: bool = False,
                 wall_clock: Callable[[], int] = time.time_ns) -> None:
        self.writer = writer
        self.wanted = frozenset(t for t in topics if t)
        self.use_sim_time = use_sim_time
        self.wall_clock = wall_clock
        self.skipped: dict[str, str] = {}
        self.dropped_before_clock = 0
        self.bad_clock = 0
        self._clock_ns: int | None = None
        self._held: list[tuple[str, bytes, int]] = []  # (topic, data, published ns) before the first /clock
        self._recording: set[str] = set()

    def select(self, graph: Iterable[tuple[str, Sequence[str]]]) -> list[tuple[str, str]]:
        """The (topic, type) pairs of ``graph`` (``get_topic_names_and_types()``) to start recording.

        A wanted topic that cannot be recorded is put in :attr:`skipped` with the reason, once.
        """
        chosen = []
        for topic, types in graph:
            if topic in self._recording or topic in self.skipped or not self._wants(topic):
                continue
            reason = self._refusal(list(types))
            if reason:
                self.skipped[topic] = reason
            else:
                chosen.append((topic, types[0]))
        return chosen

    def _wants(self, topic: str) -> bool:
        return topic in self.wanted if self.wanted else not _hidden(topic)

    def _refusal(self, types: list[str]) -> str:
        if len(types) != 1:
            return f"it has {len(types)} types {types}; rosbag2 records one type per topic"
        if types[0] not in self.writer.typestore.fielddefs:
            return f"its type '{types[0]}' is not in the ROS 2 Jazzy type store"
        return ""

    def start(self, topic: str, msgtype: str, offers: Sequence[QosDict], depth: int) -> QosDict:
        """Add ``topic`` to the bag with its publishers' ``offers``; return the QoS to subscribe with."""
        self.writer.add_topic(topic, msgtype, list(offers))
        self._recording.add(topic)
        return subscription_qos(offers, depth)

    @property
    def complete(self) -> bool:
        """True when topics were listed and every one of them is recorded or refused."""
        return bool(self.wanted) and self.wanted <= self._recording | self.skipped.keys()

    @property
    def recording(self) -> frozenset[str]:
        """Topics being recorded."""
        return frozenset(self._recording)

    def on_message(self, topic: str, data: bytes, published_ns: int | None = None) -> None:
        """Take one serialized message (CDR with its 4-byte header) received on ``topic`` now.

        ``published_ns`` is its publication time (the DDS source timestamp) where the middleware
        gives it. Under sim time a message that comes before the first ``/clock`` is dropped, unless
        it was published after that first tick, which then reaches the recorder later (two writers'
        samples race between processes): it is recorded at that tick, as it would have been had both
        been taken together, which the executor does in publication order.
        """
        if self.use_sim_time and topic == CLOCK_TOPIC and self._clock_ns is None:
            self._update_clock(data)
            if self._clock_ns is not None:  # the first tick: itself, then what it overtook
                if topic in self._recording:
                    self.writer.write(topic, self._clock_ns, data)
                self._record_held(published_ns)
            return
        if self.use_sim_time and topic == CLOCK_TOPIC:
            self._update_clock(data)
        if topic not in self._recording:
            return
        stamp = self._clock_ns if self.use_sim_time else self.wall_clock()
        if stamp is None:
            if published_ns is None:
                self.dropped_before_clock += 1
            else:
                self._held.append((topic, data, published_ns))
                if len(self._held) > MAX_HELD_BEFORE_CLOCK:
                    self._held.pop(0)
                    self.dropped_before_clock += 1
            return
        self.writer.write(topic, stamp, data)

    def _record_held(self, clock_published_ns: int | None) -> None:
        """At the first tick: record what was published after it, drop what came before it."""
        held, self._held = self._held, []
        for topic, data, published_ns in held:
            if clock_published_ns is not None and published_ns >= clock_published_ns:
                self.writer.write(topic, self._clock_ns, data)  # type: ignore[arg-type]
            else:
                self.dropped_before_clock += 1

    def _update_clock(self, data: bytes) -> None:
        try:
            self._clock_ns = clock_ns(data)
        except (struct.error, IndexError):
            self.bad_clock += 1

    def flush(self) -> None:
        """Hand the chunk in progress to the file (from a timer, so a quiet topic's tail is not held)."""
        self.writer.flush()

    def close(self) -> str:
        """Close the bag and return a one-line report of what was recorded."""
        self.writer.close()
        counts = self.writer.counts
        self.dropped_before_clock += len(self._held)
        self._held = []
        report = (f"recorded {sum(counts.values())} messages on {len(counts)} topics into "
                  f"{self.writer.path}: " + ", ".join(f"{t} {n}" for t, n in counts.items()))
        if self.dropped_before_clock:
            report += f"; {self.dropped_before_clock} came before the first {CLOCK_TOPIC} and were dropped"
        return report


def default_output() -> str:
    """rosbag2's default bag name for now: ``rosbag2_YYYY_MM_DD-HH_MM_SS``."""
    return datetime.datetime.now().strftime("rosbag2_%Y_%m_%d-%H_%M_%S")


def _read_parameters(node: Any) -> RecorderParameters:
    """Declare the recorder's parameters on ``node`` and validate their values."""
    defaults = flatten(RecorderParameters())
    for name in ("topics", "exclusive_topics"):
        defaults[name] = [""]  # rclpy infers a parameter's type from its default: a string array
    values = {name: node.declare_parameter(name, value).value for name, value in defaults.items()}
    for name in ("topics", "exclusive_topics"):
        values[name] = [t for t in values[name] if t]
    return from_mapping(RecorderParameters, values)


def _run_metadata(text: str) -> dict[str, Any] | None:
    """The ``run_metadata`` parameter as a mapping (None when empty); ParameterError unless a JSON object."""
    if not text:
        return None
    try:
        value = json.loads(text)
    except ValueError as exc:
        raise ParameterError(f"run_metadata is not JSON: {exc}") from None
    if not isinstance(value, dict):
        raise ParameterError(f"run_metadata must be a JSON object, got {type(value).__name__}")
    return value


class Recorder:
    """The node adapter: parameters, a discovery timer, a flush timer, raw subscriptions."""

    def __init__(self, node: Any, ros: Any) -> None:
        self.node, self.ros = node, ros
        self.params = _read_parameters(node)
        self._exclusive = frozenset(node.resolve_topic_name(t) for t in self.params.exclusive_topics)
        self._marked: ownership.IntegrityFault | None = None
        self.integrity = ownership.IntegrityWatch(node, ros, watched=sorted(self._exclusive),
                                                  on_fault=self._mark_not_evaluable)
        refuse_undeclared_overrides(node)
        topics = [node.resolve_topic_name(t) for t in self.params.topics]
        output = self.params.output or default_output()
        run_metadata = _run_metadata(self.params.run_metadata)
        writer = BagWriter(output, flush_period_s=self.params.flush_period)
        if run_metadata is not None:
            writer.add_metadata(RUN_METADATA, run_metadata)
        # The session reads /clock itself; use_sim_time would give the node a second /clock reader for its ROS
        # clock, which nothing here uses (the timers are steady), so the launchers set follow_clock instead.
        sim_time = self.params.follow_clock or bool(node.get_parameter("use_sim_time").value)
        self.session = RecordingSession(writer, topics=topics, use_sim_time=sim_time)
        self._subscriptions: dict[str, Any] = {}
        self._warned: set[str] = set()
        if self.session.use_sim_time:
            clock_qos = qos_profile(reliability="best_effort", depth=self.params.queue_depth)
            self._subscribe(CLOCK_TOPIC, CLOCK_TYPE, clock_qos)
        node.get_logger().info(f"Recording to '{writer.path}'")
        # Discovery and flushing run on the steady clock, as rosbag2's do: under sim time the ROS
        # clock stands still until the first /clock, which may wait for this very recorder.
        steady = ros.Clock(clock_type=ros.ClockType.STEADY_TIME)
        node.create_timer(self.params.discovery_period, self.discover, clock=steady)
        if self.params.flush_period > 0:
            node.create_timer(self.params.flush_period, self.session.flush, clock=steady)

    def discover(self) -> None:
        """Start recording every new wanted topic that has publishers.

        Once every topic of an explicit list is recorded (or refused) there is nothing left to find,
        and the graph query, which reads every endpoint's discovery data, is skipped: it took a
        seventh of the recorder's CPU during a lock-step run.
        """
        if self.session.complete:
            return
        for topic, msgtype in self.session.select(self.node.get_topic_names_and_types()):
            offers = [offered_qos(i.qos_profile) for i in self.node.get_publishers_info_by_topic(topic)]
            if offers:
                qos = self.session.start(topic, msgtype, offers, self.params.queue_depth)
                self._subscribe(topic, msgtype, qos)
                self.node.get_logger().info(f"Subscribed to topic '{topic}'")
        for topic in self.session.skipped.keys() - self._warned:
            self.node.get_logger().warning(f"Not recording '{topic}': {self.session.skipped[topic]}")
            self._warned.add(topic)

    def _subscribe(self, topic: str, msgtype: str, qos: QosDict) -> None:
        if topic in self._subscriptions:
            return
        profile = self.ros.QoSProfile(
            history=self.ros.HistoryPolicy.KEEP_LAST, depth=qos["depth"],
            reliability=self.ros.ReliabilityPolicy[qos["reliability"].upper()],
            durability=self.ros.DurabilityPolicy[qos["durability"].upper()])
        stamped = topic in self._exclusive and ownership.has_stamp(msgtype)
        diagnostics = topic == ownership.DIAGNOSTICS_TOPIC
        check = self.integrity.check_stamp

        def on_message(data: bytes, info: Mapping[str, Any]) -> None:
            # The message info (rclpy's, which the dds backend gives too) says when it was published.
            self.session.on_message(topic, data, info.get("source_timestamp"))
            if stamped:
                check(topic, decode_stamp(data))
            elif diagnostics:
                heard = ownership.fault_in_diagnostics(data)
                if heard is not None:
                    self._mark_not_evaluable(heard)

        subscription = self.node.create_subscription(self.ros.get_message(msgtype), topic, on_message, profile,
                                                     raw=True)
        self._subscriptions[topic] = subscription

    def _mark_not_evaluable(self, fault: ownership.IntegrityFault) -> None:
        """Write the first breach into the bag (at once, so that a killed recorder keeps it)."""
        if self._marked is None and not self.session.writer.closed:
            self._marked = fault
            self.session.writer.add_metadata(INTEGRITY_METADATA, fault.as_record())
            self.node.get_logger().error(f"bag marked not evaluable: {fault.describe()}")

    def drain(self) -> None:
        """Take what the readers still hold, until none has come for ``drain_quiet`` (at most ``drain_limit``).

        A stop comes once the plant has ended and its samples are acknowledged, that is in this
        recorder's reader queues, but a recorder that fell behind (a loaded machine, rclpy's executor)
        has not taken them yet: closing at once would lose the run's last samples.
        """
        if not self.ros.ok() or self.params.drain_limit <= 0:
            return
        started = last_change = time.monotonic()
        written = sum(self.session.writer.counts.values())
        while (now := time.monotonic()) - last_change < self.params.drain_quiet \
                and now - started < self.params.drain_limit:
            self.ros.spin_once(self.node, timeout_sec=self.params.drain_quiet / DRAIN_POLLS)
            if (count := sum(self.session.writer.counts.values())) != written:
                written, last_change = count, time.monotonic()

    def close(self) -> None:
        """Close the bag and log what was recorded."""
        report = self.session.close()
        if self._marked is not None:
            report += f"; NOT EVALUABLE: {self._marked.describe()}"
        self.node.get_logger().info(report)


def main(args: list[str] | None = None) -> int:
    """Run the recorder until SIGINT, SIGTERM or shutdown; the bag is closed in every case.

    0 when stopped, 2 (with the reason on stderr) when its parameters are wrong.
    """
    from msgs_bridge import api as ros

    node = recorder = None
    code = 0
    try:
        ros.init(args=sys.argv if args is None else args)
        node = ros.Node("recorder")
        recorder = Recorder(node, ros)
        recorder.discover()  # the first search of the graph, once the bag can be closed on a signal
        ros.spin(node)
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        pass
    except (ParameterError, DomainError) as exc:
        print(f"[ERROR] [recorder]: {exc}", file=sys.stderr)
        code = 2
    except GraphIntegrityError:  # logged, on /diagnostics and in the bag already
        code = ownership.EXIT_CODE
    finally:
        ros.ignore_signals_while_closing()
        if recorder is not None:
            if code == 0:
                recorder.drain()
            recorder.close()
        if node is not None:
            node.destroy_node()
        ros.try_shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
