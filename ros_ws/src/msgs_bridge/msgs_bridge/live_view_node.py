"""Live view: every topic of a running graph served over the Foxglove WebSocket protocol.

A node like the recorder: it discovers the graph's topics (every non-hidden one, or those of the
``topics`` parameter), subscribes to each raw (the serialized CDR bytes) and hands the bytes to a
Foxglove WebSocket server (the ``foxglove-sdk`` package). Each channel is advertised with its ROS 2
type name and its ``ros2msg`` definition (the root ``.msg`` text, then ``MSG: pkg/Type`` blocks, as
rosbag2 writes MCAP schemas) and ``cdr`` message encoding, so Foxglove and its forks decode the live
channels exactly as they decode a ROS 2 bag. With ``follow_clock`` (or ``use_sim_time``) each ``/clock``
tick is broadcast as the server's time (the protocol's ``time`` capability) and messages are logged at
the last tick. ``follow_clock`` is what the launchers set: under ``use_sim_time`` the node's own ROS
clock would read every ``/clock`` tick whether or not a client watches (one delivery per sample, about
5 % of a core for a hust graph, measured), where ``follow_clock`` subscribes to ``/clock`` only once a
client watches something.

It does not disturb the rig: channels are advertised from the graph's discovery data alone, and a
topic's DDS subscription is made only when a client first subscribes to its channel (and kept after
that), so with no client watching, the graph carries not one delivery more. It subscribes best effort
(no acknowledgements back to the writers, no history kept for it), takes no part in lock-step (no
node waits for it) and publishes nothing, so the graph's ownership checks never see it. Its threads
run at SCHED_IDLE (``cpu_policy``), on CPU the rig's processes leave. A message is
only copied to the server while a client is subscribed to its channel. Clients that vanish, subscribe
to unknown channels or send malformed messages are the server's to refuse; the graph goes on.

On the dds backend the view takes its samples in batches (``batch_period``, 10 ms): its readers are
taken from the executor, so a sample arriving does not wake the view's thread, and a timer takes
what queued on every reader, merged in publication order, and relays it. Under rclpy each sample is
relayed as it arrives. A message is logged at its publication time (the writer's source timestamp),
or under sim time at the last ``/clock`` tick published before it, so batching moves no log time.

:class:`LiveView` holds the logic on any node API; :func:`main` is the executable (``ros2 run
msgs_bridge live_view``, ``scripts/live_view.py``).
"""

from __future__ import annotations

import socket
import struct
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from msgs_bridge.errors import DomainError, ParameterError
from msgs_bridge.node_params import refuse_undeclared_overrides
from msgs_bridge.params import flatten, from_mapping, param
from msgs_bridge.simtime import idle_threads

CLOCK_TOPIC = "/clock"
CDR_HEADER_BYTES = 4  # the encapsulation header before a serialized message's fields
SERVER_NAME = "servo-rigs live view"
LOCALHOST = "127.0.0.1"


@dataclass(frozen=True)
class LiveViewParameters:
    """ROS parameters of the live-view node."""

    host: str = param(LOCALHOST, doc="address to listen on; 127.0.0.1 (default) serves this machine only, "
                                     "0.0.0.0 every interface")
    port: int = param(8765, low=0, high=65535, doc="TCP port of the WebSocket server (Foxglove's default 8765; "
                                                   "0: any free port, logged)")
    topics: tuple[str, ...] = param((), doc="topics to serve; empty serves every non-hidden topic of the graph")
    follow_clock: bool = param(False, doc="log messages at the graph's /clock time and broadcast it as the "
                                          "server's time, reading /clock only while a client watches "
                                          "(use_sim_time does the same but reads it always)")
    graph_period: float = param(1.0, unit="s", low=0.0, low_exclusive=True,
                                doc="how often the graph is searched for new topics (a search takes about 3 ms "
                                    "of CPU on a rig's graph; a given topics list is no longer searched once "
                                    "each is served)")
    subscription_period: float = param(0.1, unit="s", low=0.0, low_exclusive=True,
                                       doc="how often clients' subscriptions are looked at and served")
    batch_period: float = param(0.01, unit="s", low=0.0,
                                doc="how often the samples queued since the last batch are taken and relayed "
                                    "together (dds backend; one wake-up per batch instead of per sample); 0 "
                                    "relays each sample as it arrives, as under rclpy always")
    cpu_policy: str = param("idle", choices=("idle", "normal"),
                            doc="scheduling of the view's threads: idle (SCHED_IDLE, the default) runs them only "
                                "on CPU the rig's processes leave, so watching cannot delay a sample or a "
                                "command; normal shares the CPU with them (on a loaded 2-core machine that "
                                "costs a watched realtime rig about half its commands on time)")
    queue_depth: int = param(100, low=1, doc="history depth of every subscription (messages); must hold what "
                                             "arrives in a batch_period and the timer's lateness")


def parse_address(text: str) -> tuple[str, int]:
    """``PORT`` or ``HOST:PORT`` (the ``--live-view`` option) as (host, port); ParameterError otherwise.

    A bare port listens on 127.0.0.1, this machine only.
    """
    host, sep, port_text = str(text).rpartition(":")
    host = host if sep else LOCALHOST
    try:
        port = int(port_text)
    except ValueError:
        port = -1
    if not host or not 0 <= port <= 65535:
        raise ParameterError(f"live view address must be PORT or HOST:PORT with a port 0-65535, got {text!r}")
    return host, port


def check_address(address: str) -> tuple[str, int]:
    """``address`` parsed, and free to listen on now (a launcher checks before any node starts).

    ParameterError names a malformed address, a host that is not this machine's, or a port in use.
    """
    host, port = parse_address(address)
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds: TIME_WAIT is no use
        try:
            probe.bind((host, port))
        except OSError as exc:
            raise ParameterError(f"live view: cannot listen on {host}:{port}: {exc.strerror}") from None
    return host, port


def live_view_node(address: str, namespace: str = "/", topics: tuple[str, ...] | list[str] = (), *,
                   follow_clock: bool = False, env: dict[str, str] | None = None) -> Any:
    """The live view as a node of a launch description, listening on ``address`` (``[HOST:]PORT``),
    in the graph's /clock time with ``follow_clock``.

    Not required: a live view that cannot start (its port taken) leaves the graph running.
    """
    from msgs_bridge.launching.description import NodeSpec

    host, port = parse_address(address)
    parameters: dict[str, Any] = {"host": host, "port": port, "follow_clock": follow_clock}
    if topics:
        parameters["topics"] = list(topics)
    return NodeSpec("msgs_bridge", "live_view", "live_view", namespace, parameters=[parameters], env=dict(env or {}),
                    required=False)


class TypeDefinitions:
    """ROS 2 message definitions in the ``ros2msg`` form (rosbags' Jazzy type store, as the bags use)."""

    def __init__(self) -> None:
        from rosbags.typesys import Stores, get_typestore

        self._store = get_typestore(Stores.ROS2_JAZZY)

    def ros2msg(self, msgtype: str) -> bytes | None:
        """The definition of ``msgtype`` (``pkg/msg/Type``), or None if the store does not know it."""
        try:
            text, _ = self._store.generate_msgdef(msgtype, ros_version=2)
        except Exception:  # rosbags raises TypesysError or KeyError for an unknown type
            return None
        return text.encode()


def sim_time_ns(data: bytes) -> int:
    """The time of a serialized ``rosgraph_msgs/msg/Clock`` (little-endian CDR: int32 sec, uint32 nanosec)."""
    sec, nanosec = struct.unpack_from("<iI", data, CDR_HEADER_BYTES)
    return sec * 1_000_000_000 + nanosec


class LiveView:
    """Discovers the graph's topics and relays their raw messages to a Foxglove WebSocket server."""

    def __init__(self, node: Any, ros: Any) -> None:
        import foxglove

        self.node, self.ros, self._foxglove = node, ros, foxglove
        self.params = _read_parameters(node)
        refuse_undeclared_overrides(node)
        if self.params.cpu_policy == "idle":  # before the server's threads start: they inherit it
            idle_threads()
        self.follow_clock = self.params.follow_clock or bool(node.get_parameter("use_sim_time").value)
        self._wanted = frozenset(node.resolve_topic_name(t) for t in self.params.topics)
        self._definitions = TypeDefinitions()
        self._context = foxglove.Context()
        capabilities = [foxglove.Capability.Time] if self.follow_clock else []
        try:
            # No server listener: the SDK would call it from its own thread, and a Python callback there
            # can deadlock against this thread creating a channel; the timer polls the channels instead.
            self.server = foxglove.start_server(name=SERVER_NAME, host=self.params.host, port=self.params.port,
                                                capabilities=capabilities, context=self._context)
        except Exception as exc:  # the SDK raises its own error for an address in use or not available
            raise ParameterError(f"live view: cannot listen on {self.params.host}:{self.params.port}: {exc}") from None
        self._channels: dict[str, Any] = {}
        self._types: dict[str, str] = {}
        self._subscriptions: dict[str, Any] = {}
        self._refused: set[str] = set()
        self._now_ns = 0
        self._clock_moved = False
        self._batched: dict[Any, str] = {}  # subscription taken from the executor -> its topic, when batching
        self.batching = self.params.batch_period > 0 and hasattr(node, "take_over")
        self.relayed = 0
        self.batches = 0  # batches that relayed at least one message
        node.get_logger().info(f"live view on ws://{self.params.host}:{self.server.port} "
                               "(Foxglove: Open connection, Foxglove WebSocket), "
                               + (f"relaying in batches every {self.params.batch_period * 1e3:g} ms"
                                  if self.batching else "relaying each sample as it arrives"))
        self._steady = ros.Clock(clock_type=ros.ClockType.STEADY_TIME)
        node.create_timer(self.params.graph_period, self.search_graph, clock=self._steady)
        node.create_timer(self.params.subscription_period, self.serve_subscriptions, clock=self._steady)
        self._batch_timer: Any = None  # made with the first subscription: an idle view does not wake for it

    @property
    def port(self) -> int:
        return int(self.server.port)

    def discover(self) -> None:
        """Search the graph, then serve the clients' subscriptions (at start; then each on its own timer)."""
        self.search_graph()
        self.serve_subscriptions()

    def search_graph(self) -> None:
        """Advertise every new wanted topic that has publishers.

        Every ``graph_period``, not at the subscriptions' pace: a search reads every endpoint's discovery
        data (3 ms of CPU on a hust graph), which a realtime rig on the same cores feels.
        """
        if self._wanted and self._wanted <= self._channels.keys() | self._refused:
            return
        for topic, types in self.node.get_topic_names_and_types():
            if topic in self._channels or topic in self._refused or not self._wanted_topic(topic):
                continue
            if not self.node.get_publishers_info_by_topic(topic):
                continue
            self._advertise(topic, types[0])

    def serve_subscriptions(self) -> None:
        """Subscribe to the topics a client asked for (and ``/clock`` under sim time once anyone watches)."""
        asked = {topic for topic, channel in self._channels.items() if channel.has_sinks()}
        if asked and self.follow_clock and CLOCK_TOPIC in self._channels:
            asked.add(CLOCK_TOPIC)  # the server's time follows /clock once anyone watches
        for topic in sorted(asked - self._subscriptions.keys()):
            if topic in self._channels:
                self._subscribe(topic)

    def _wanted_topic(self, topic: str) -> bool:
        if self._wanted:
            return topic in self._wanted
        return not any(part.startswith("_") for part in topic.split("/"))

    def _advertise(self, topic: str, msgtype: str) -> None:
        definition = self._definitions.ros2msg(msgtype)
        if definition is None:
            self._refused.add(topic)
            self.node.get_logger().warning(f"not serving '{topic}': type '{msgtype}' has no known definition")
            return
        foxglove = self._foxglove
        schema = foxglove.Schema(name=msgtype, encoding="ros2msg", data=definition)
        self._channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding="cdr", context=self._context)
        self._types[topic] = msgtype
        self.node.get_logger().info(f"serving '{topic}' ({msgtype})")

    def _subscribe(self, topic: str) -> None:
        channel, msgtype = self._channels[topic], self._types[topic]
        profile = self.ros.QoSProfile(history=self.ros.HistoryPolicy.KEEP_LAST, depth=self.params.queue_depth,
                                      reliability=self.ros.ReliabilityPolicy.BEST_EFFORT,
                                      durability=self.ros.DurabilityPolicy.VOLATILE)
        def on_message(data: bytes, info: Mapping[str, Any]) -> None:
            self._relay(topic, channel, data, info.get("source_timestamp"))
            self._broadcast_time()

        subscription = self.node.create_subscription(self.ros.get_message(msgtype), topic, on_message, profile,
                                                     raw=True)
        self._subscriptions[topic] = subscription
        if self.batching:  # from now on its samples wait for relay_batch (one it already had was relayed)
            self._batched[self.node.take_over(subscription)] = topic
            if self._batch_timer is None:
                self._batch_timer = self.node.create_timer(self.params.batch_period, self.relay_batch,
                                                           clock=self._steady)
        self.node.get_logger().info(f"subscribed to '{topic}' for a client")

    def relay_batch(self) -> None:
        """Relay every sample queued since the last batch, all topics merged in publication order.

        A sample that arrives alone costs its reader a thread wake-up and the transport's hand-over
        (most of the 72 us per message measured per sample, docs/live_view.md); taken in batches, that
        cost is shared by the batch. Merging by source timestamp keeps each message after the ``/clock``
        tick published before it, so sim-time log times are those of per-sample relaying.
        """
        relayed = self.relayed
        for held, data, stamp in self.node.take_in_publication_order(list(self._batched)):
            topic = self._batched[held]
            self._relay(topic, self._channels[topic], data, stamp)
        self._broadcast_time()
        self.batches += self.relayed > relayed

    def _relay(self, topic: str, channel: Any, data: bytes, source_ns: int | None) -> None:
        """Log one sample on its channel: at the last ``/clock`` tick under sim time, else when it was published."""
        if topic == CLOCK_TOPIC and self.follow_clock:
            self._now_ns = sim_time_ns(data)
            self._clock_moved = True
        if channel.has_sinks():
            log_time = self._now_ns if self.follow_clock else source_ns or time.time_ns()
            channel.log(bytes(data), log_time=log_time)
            self.relayed += 1

    def _broadcast_time(self) -> None:
        """Tell the clients the graph's time once it moved (the protocol's ``time`` capability)."""
        if self._clock_moved:
            self.server.broadcast_time(self._now_ns)
            self._clock_moved = False

    def close(self) -> None:
        """Stop the server (its clients see the connection close) and say what was relayed."""
        self.server.stop()
        batches = f" in {self.batches} batches" if self.batching else ""
        self.node.get_logger().info(f"live view stopped: {len(self._channels)} channels, "
                                    f"{len(self._subscriptions)} subscribed, {self.relayed} messages relayed{batches}")


def _read_parameters(node: Any) -> LiveViewParameters:
    """Declare the live view's parameters on ``node`` and validate their values."""
    defaults = flatten(LiveViewParameters())
    defaults["topics"] = [""]  # rclpy infers a parameter's type from its default: a string array
    values = {name: node.declare_parameter(name, value).value for name, value in defaults.items()}
    values["topics"] = [t for t in values["topics"] if t]
    return from_mapping(LiveViewParameters, values)


def main(args: list[str] | None = None) -> int:
    """Serve the graph until SIGINT, SIGTERM or shutdown; 2 (with the reason on stderr) for bad parameters."""
    from msgs_bridge import api as ros

    node = view = None
    code = 0
    try:
        ros.init(args=sys.argv if args is None else args)
        node = ros.Node("live_view")
        view = LiveView(node, ros)
        view.discover()
        ros.spin(node)
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        pass
    except (ParameterError, DomainError) as exc:
        print(f"[ERROR] [live_view]: {exc}", file=sys.stderr)
        code = 2
    finally:
        ros.ignore_signals_while_closing()
        if view is not None:
            view.close()
        if node is not None:
            node.destroy_node()
        ros.try_shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
