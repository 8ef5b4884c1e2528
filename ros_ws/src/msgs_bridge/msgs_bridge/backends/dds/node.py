"""``Node``, publishers, subscriptions and timers of the dds backend, shaped like rclpy's.

Names are resolved and remapped as rcl does; endpoints are DDS readers and writers on the process's
participant (:mod:`.context`) and are announced in ``ros_discovery_info``. Payloads are serialised
by rosbags (:mod:`msgs_bridge.messages`) and written as raw XCDR1 bytes. Callbacks run in
:func:`spin`; a high-rate loop should not use timers but its own thread with absolute deadlines
(``docs/ros2_wire.md`` §7).
"""

from __future__ import annotations

import inspect
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from cyclonedds.core import DDSException, GuardCondition, InstanceState, ReadCondition, SampleState, ViewState, WaitSet

from msgs_bridge.backends.dds.clock import Clock, ClockType, Duration, Time
from msgs_bridge.backends.dds.context import Context, NodeEntities, wait_for_acks
from msgs_bridge.backends.dds.logger import RosLogger
from msgs_bridge.backends.dds.parameters import (
    Parameter,
    ParameterDescriptor,
    ParameterStore,
    overrides_for_node,
)
from msgs_bridge.backends.dds.qos_map import profile_from_qos
from msgs_bridge.errors import MessageTypeError
from msgs_bridge.messages import decode_stamp, deserialize, serialize
from msgs_bridge.names import (
    apply_remappings,
    dds_topic_name,
    resolve_topic_name,
    validate_namespace,
    validate_node_name,
)
from msgs_bridge.qos import INFINITE_NS, QoSProfile, as_profile, qos_profile_clock
from msgs_bridge.ros_args import RosArgs, parse_ros_args

_ANY_STATE = SampleState.Any | ViewState.Any | InstanceState.Any
_TAKE_BATCH = 256
MATCH_RACE_RETRIES = 10  # get_matched_* calls that may race a new match before one is let raise


def matched_count(matches: Callable[[], list[int]]) -> int:
    """How many endpoints ``matches`` (a writer's or reader's ``get_matched_*``) lists, asked again on a race.

    cyclonedds' Python ``get_matched_*`` sizes its array with one C call and fills it with a second, which
    returns the number of matches *now*: an endpoint matched between the two makes it index past the array
    (IndexError, seen in a test during discovery). The count is then taken again; matching only grows while
    discovery runs, so a retry sees it settled.
    """
    for _ in range(MATCH_RACE_RETRIES):
        try:
            return len(matches())
        except IndexError:
            continue
    return len(matches())


def message_type_name(msg_type: Any) -> str:
    """``pkg/msg/Type`` of a message class (ours, rosbags' or rclpy's), or MessageTypeError."""
    name = getattr(msg_type, "__msgtype__", None)
    if isinstance(name, str):
        return name
    raise MessageTypeError(f"{msg_type!r} is not a ROS message type; get one with get_message('pkg/msg/Type')")


class Publisher:
    """A ROS publisher: ``publish(msg)`` or ``publish(serialized_bytes)``."""

    def __init__(self, node: Node, ros_type: str, topic: str, profile: QoSProfile) -> None:
        self.topic_name = topic
        self.msg_type_name = ros_type
        self.qos_profile = profile
        self._writer = node.context.create_writer(dds_topic_name(topic), ros_type, profile)
        self.gid = self._writer.get_guid().bytes

    def publish(self, msg: Any) -> None:
        if isinstance(msg, (bytes, bytearray, memoryview)):
            data = msg if type(msg) is bytes else bytes(msg)
            if len(data) % 4:
                data += b"\0" * (-len(data) % 4)
        else:
            kind = getattr(msg, "__msgtype__", None)
            if kind != self.msg_type_name:
                raise TypeError(f"publisher on '{self.topic_name}' takes {self.msg_type_name}, got {kind or type(msg)}")
            data = serialize(msg, self.msg_type_name)
        Context.write_raw(self._writer, data)

    def get_subscription_count(self) -> int:
        return matched_count(self._writer.get_matched_subscriptions)

    def wait_for_all_acked(self, timeout: Duration | None = None) -> bool:
        """Wait until every matched reliable reader acknowledged what was written (rclpy's name)."""
        timeout_ns = INFINITE_NS if timeout is None or timeout.nanoseconds < 0 else timeout.nanoseconds
        return wait_for_acks(self._writer, timeout_ns)


class Subscription:
    """A ROS subscription; its callback gets a message, or the serialized bytes when ``raw``.

    As in rclpy, a callback that takes two arguments also gets the message info, a dict with the
    sample's ``source_timestamp`` (its DDS publication time, ns) and ``received_timestamp`` (ns).
    """

    def __init__(self, node: Node, ros_type: str, topic: str, callback: Callable[..., None],
                 profile: QoSProfile, raw: bool) -> None:
        self.topic_name = topic
        self.msg_type_name = ros_type
        self.qos_profile = profile
        self.callback = callback
        self.with_message_info = _takes_message_info(callback)
        self.raw = raw
        self._reader = node.context.create_reader(dds_topic_name(topic), ros_type, profile)
        self.condition = ReadCondition(self._reader, _ANY_STATE)
        self.gid = self._reader.get_guid().bytes

    def take(self, limit: int = _TAKE_BATCH) -> list[tuple[bytes, Any]]:
        """Raw samples waiting in the reader: (XCDR1 bytes, DDS SampleInfo)."""
        return Context.take_raw(self._reader, limit)

    def deliver(self, data: bytes, source_timestamp_ns: int | None = None) -> None:
        """Run the callback on one sample published at ``source_timestamp_ns``."""
        message = data if self.raw else deserialize(data, self.msg_type_name)
        if self.with_message_info:
            self.callback(message, {"source_timestamp": source_timestamp_ns, "received_timestamp": time.time_ns()})
        else:
            self.callback(message)

    def get_publisher_count(self) -> int:
        return matched_count(self._reader.get_matched_publications)


def _takes_message_info(callback: Callable[..., None]) -> bool:
    """rclpy's rule: a callback that cannot be called with one argument but can with two gets the info."""
    signature = inspect.signature(callback)
    for arguments in ((object(),), (object(), object())):
        try:
            signature.bind(*arguments)
        except TypeError:
            continue
        return len(arguments) == 2
    raise TypeError(f"a subscription callback takes the message, or the message and its info; got {callback!r}")


class OwnThreadSubscription:
    """One subscription whose callbacks run in the thread that calls :meth:`spin_once`, not in the
    node's executor (see :meth:`Node.take_over`)."""

    def __init__(self, node: Node, subscription: Subscription) -> None:
        self.node = node
        self.subscription = subscription
        self._waitset = WaitSet(node.context.participant)
        self._waitset.attach(subscription.condition)

    def spin_once(self, timeout_sec: float) -> int:
        """Wait up to ``timeout_sec`` for samples, run the callback on each in publication order, return how many."""
        if self.node.context.closed:
            return 0
        try:
            self._waitset.wait(max(round(timeout_sec * 1e9), 0))
            taken = self.subscription.take()
        except (DDSException, OSError):
            if self.node.context.closed:
                return 0
            raise
        for data, info in taken:
            self.subscription.deliver(data, info.source_timestamp)
        return len(taken)

    def take(self) -> list[tuple[bytes, Any]]:
        """The samples waiting now, as (XCDR1 bytes, DDS SampleInfo), without waiting or running the callback.

        For a caller that polls several readers on its own schedule and merges their samples itself.
        """
        if self.node.context.closed:
            return []
        try:
            return self.subscription.take()
        except (DDSException, OSError):
            if self.node.context.closed:
                return []
            raise


class Timer:
    """A periodic callback on the node's clock (ROS time, so it follows ``/clock`` under sim time)."""

    def __init__(self, period_ns: int, callback: Callable[[], None], clock: Clock) -> None:
        if period_ns <= 0:
            raise ValueError(f"timer period must be positive, got {period_ns} ns")
        self.timer_period_ns = period_ns
        self.callback = callback
        self.clock = clock
        self.canceled = False
        self.next_call_ns = clock.now_ns() + period_ns

    def cancel(self) -> None:
        self.canceled = True

    def due_in_ns(self) -> int:
        return self.next_call_ns - self.clock.now_ns()

    def fire(self) -> None:
        """Call back and advance by whole periods (no drift, as rcl since rcl#291)."""
        now = self.clock.now_ns()
        missed = max((now - self.next_call_ns) // self.timer_period_ns, 0)
        self.next_call_ns += (missed + 1) * self.timer_period_ns
        self.callback()


@dataclass(frozen=True)
class TopicEndpointInfo:
    """rclpy's ``TopicEndpointInfo`` fields."""

    node_name: str
    node_namespace: str
    topic_type: str
    endpoint_gid: bytes
    qos_profile: QoSProfile


class Node:
    """A ROS 2 node on the dds backend (rclpy's ``Node`` API subset this project uses)."""

    def __init__(self, node_name: str, *, namespace: str | None = None, context: Context | None = None,
                 cli_args: list[str] | None = None, parameter_overrides: list[Parameter] | None = None,
                 use_global_arguments: bool = True) -> None:
        from msgs_bridge.backends.dds import runtime

        self.context = context or runtime.default_context()
        arg_sets = _argument_sets(runtime.global_args() if use_global_arguments else None, cli_args)
        validate_node_name(node_name)
        self._name = validate_node_name(_first(a.node_name_for(node_name) for a in arg_sets) or node_name)
        default_namespace = validate_namespace(namespace or "/")
        self._namespace = validate_namespace(
            _first(a.namespace_for(node_name, "") for a in arg_sets) or default_namespace)
        self._remappings = self._resolve_remappings(node_name, arg_sets)
        fq_name = self.get_fully_qualified_name()
        overrides: dict[str, Any] = {}
        for args in reversed(arg_sets):  # global first, then node-local arguments win
            overrides.update(overrides_for_node(fq_name, args.params_files, args.overrides_for(fq_name)))
        overrides.update({p.name: p.value for p in parameter_overrides or []})
        self._parameters = ParameterStore(fq_name, overrides)
        self._logger = RosLogger(self._logger_name())
        level = _first(a.log_level for a in arg_sets)
        if level:
            self._logger.set_level(level)
        self._clock = Clock(ClockType.ROS_TIME)
        self._entities = NodeEntities(self._namespace, self._name)
        self.subscriptions: list[Subscription] = []
        self.publishers: list[Publisher] = []
        self.timers: list[Timer] = []
        self.guard = GuardCondition(self.context.participant)
        self._waitset = WaitSet(self.context.participant)
        self._waitset.attach(self.guard)
        self.context.add_node(self._entities)
        runtime.register_node(self)
        if self.declare_parameter("use_sim_time", False).value:
            self._enable_sim_time()

    # -- names ------------------------------------------------------------------------------
    def get_name(self) -> str:
        return self._name

    def get_namespace(self) -> str:
        return self._namespace

    def get_fully_qualified_name(self) -> str:
        return self._namespace.rstrip("/") + "/" + self._name

    def _logger_name(self) -> str:
        return ".".join([*self._namespace.strip("/").split("/"), self._name]).strip(".")

    def _resolve_remappings(self, original_name: str, arg_sets: list[RosArgs]) -> dict[str, str]:
        """Fully qualified ``from -> to`` rules for this node; the first (leftmost, local) rule wins."""
        rules: dict[str, str] = {}
        for args in arg_sets:
            for rule in args.remappings_for(original_name):
                if rule.kind == "service":
                    continue
                source = resolve_topic_name(rule.from_name, self._name, self._namespace)
                rules.setdefault(source, resolve_topic_name(rule.to_name, self._name, self._namespace))
        return rules

    def resolve_topic_name(self, topic: str) -> str:
        """Fully qualified, remapped name of ``topic`` for this node."""
        return apply_remappings(resolve_topic_name(topic, self._name, self._namespace), self._remappings)

    # -- endpoints --------------------------------------------------------------------------
    def create_publisher(self, msg_type: Any, topic: str, qos_profile: QoSProfile | int) -> Publisher:
        publisher = Publisher(self, message_type_name(msg_type), self.resolve_topic_name(topic),
                              as_profile(qos_profile))
        self._check_remote_types(publisher.topic_name, publisher.msg_type_name)
        self.publishers.append(publisher)
        self._entities.writers.append(publisher.gid)
        self.context.publish_graph()
        return publisher

    def create_subscription(self, msg_type: Any, topic: str, callback: Callable[[Any], None],
                            qos_profile: QoSProfile | int, *, raw: bool = False) -> Subscription:
        subscription = Subscription(self, message_type_name(msg_type), self.resolve_topic_name(topic),
                                    callback, as_profile(qos_profile), raw)
        self._check_remote_types(subscription.topic_name, subscription.msg_type_name)
        self.subscriptions.append(subscription)
        self._waitset.attach(subscription.condition)
        self._entities.readers.append(subscription.gid)
        self.context.publish_graph()
        self.guard.set(True)
        return subscription

    def take_over(self, subscription: Subscription) -> OwnThreadSubscription:
        """Hand ``subscription`` from this node's executor to the calling thread.

        A fixed-step loop that waits for one topic (the lock-step plant waiting for its command) then
        wakes on the sample itself, instead of being woken by the executor's thread after it ran the
        callback: one thread wake-up and one GIL hand-off less per sample. The executor skips the
        subscription from then on; the callback is the same, now run by ``spin_once`` of the result.
        """
        if subscription not in self.subscriptions:
            raise ValueError(f"subscription on '{subscription.topic_name}' is not one of node '{self._name}'")
        self.subscriptions.remove(subscription)  # the executor no longer takes its samples
        self._waitset.detach(subscription.condition)
        self.guard.set(True)  # an executor waiting right now re-reads the list
        return OwnThreadSubscription(self, subscription)

    def create_timer(self, timer_period_sec: float, callback: Callable[[], None],
                     callback_group: Any = None, clock: Clock | None = None) -> Timer:
        """A timer on the node's ROS clock, or on ``clock`` (e.g. a steady clock for wall-time work)."""
        del callback_group  # one executor thread runs every callback
        timer = Timer(round(timer_period_sec * 1e9), callback, clock or self._clock)
        self.timers.append(timer)
        self.guard.set(True)
        return timer

    def destroy_timer(self, timer: Timer) -> None:
        timer.cancel()
        if timer in self.timers:
            self.timers.remove(timer)

    def _check_remote_types(self, topic: str, ros_type: str) -> None:
        others = {e.ros_type or e.dds_type for e in [*self.context.endpoints(writers=True),
                                                      *self.context.endpoints(writers=False)]
                  if e.topic == topic} - {ros_type}
        if others:
            self._logger.warning(
                f"topic '{topic}' is also used with type(s) {sorted(others)} on the network; endpoints "
                f"of type '{ros_type}' will not match them")

    # -- parameters -------------------------------------------------------------------------
    def declare_parameter(self, name: str, value: Any = None,
                          descriptor: ParameterDescriptor | None = None,
                          ignore_override: bool = False) -> Parameter:
        return self._parameters.declare(name, value, descriptor, ignore_override)

    def declare_parameters(self, namespace: str, parameters: list[tuple[Any, ...]]) -> list[Parameter]:
        prefix = f"{namespace}." if namespace else ""
        return [self.declare_parameter(prefix + entry[0], *entry[1:]) for entry in parameters]

    def get_parameter(self, name: str) -> Parameter:
        return self._parameters.get(name)

    def has_parameter(self, name: str) -> bool:
        return self._parameters.has(name)

    def get_parameters_by_prefix(self, prefix: str) -> dict[str, Parameter]:
        return self._parameters.by_prefix(prefix)

    def set_parameters(self, parameters: list[Parameter]) -> None:
        for parameter in parameters:
            self._parameters.set(parameter)

    def parameter_overrides(self) -> dict[str, Any]:
        """All overrides given to this node (params files and ``-p``), declared or not."""
        return self._parameters.overrides()

    # -- time, logging, graph ---------------------------------------------------------------
    def get_clock(self) -> Clock:
        return self._clock

    def get_logger(self) -> RosLogger:
        return self._logger

    def _enable_sim_time(self) -> None:
        from msgs_bridge.messages import message_class

        self._clock.enable_sim_time()
        self.create_subscription(message_class("rosgraph_msgs/msg/Clock"), "/clock",
                                 lambda data: self._clock.set_sim_time(decode_stamp(data)), qos_profile_clock,
                                 raw=True)  # a Clock's first field is its Time

    def get_topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        found: dict[str, set[str]] = {}
        for endpoint in [*self.context.endpoints(writers=True), *self.context.endpoints(writers=False)]:
            found.setdefault(endpoint.topic, set()).add(endpoint.ros_type or endpoint.dds_type)
        return sorted((topic, sorted(types)) for topic, types in found.items())

    def get_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        return sorted({(n.name, n.namespace) for n in self.context.graph_nodes()})

    def _endpoint_infos(self, topic: str, writers: bool) -> list[TopicEndpointInfo]:
        full = self.resolve_topic_name(topic)
        infos = []
        for endpoint in self.context.endpoints(writers=writers):
            if endpoint.topic == full:
                name, namespace = self.context.node_of(endpoint)
                infos.append(TopicEndpointInfo(name, namespace, endpoint.ros_type or endpoint.dds_type,
                                               endpoint.gid, profile_from_qos(endpoint.qos)))
        return infos

    def get_publishers_info_by_topic(self, topic_name: str) -> list[TopicEndpointInfo]:
        return self._endpoint_infos(topic_name, writers=True)

    def get_subscriptions_info_by_topic(self, topic_name: str) -> list[TopicEndpointInfo]:
        return self._endpoint_infos(topic_name, writers=False)

    def publisher_nodes_by_topic(self, topic_names: list[str]) -> dict[str, list[tuple[str, str]]]:
        """Not rclpy's: (node name, namespace) of every publisher of each topic, resolved name first,
        from one cheap read of the discovery data (:meth:`Context.writer_nodes`): the ownership checks'
        query. ``get_publishers_info_by_topic`` gives the same names with each endpoint's QoS."""
        resolved = {self.resolve_topic_name(t): t for t in topic_names}
        found = self.context.writer_nodes(resolved)
        return {resolved[full]: nodes for full, nodes in found.items()}

    def count_publishers(self, topic_name: str) -> int:
        return len(self.get_publishers_info_by_topic(topic_name))

    def count_subscribers(self, topic_name: str) -> int:
        return len(self.get_subscriptions_info_by_topic(topic_name))

    # -- executor support -------------------------------------------------------------------
    def spin_some(self, timeout_sec: float | None) -> int:
        """Wait up to ``timeout_sec`` for work, then run every ready callback; return how many ran."""
        if self.context.closed:
            return 0
        timeout_ns = self._wait_budget_ns(timeout_sec)
        try:
            if timeout_ns > 0:
                self._waitset.wait(timeout_ns)
            self.guard.set(False)
            ran = self._dispatch_in_publication_order()
        except (DDSException, OSError):
            if self.context.closed:  # shut down by another thread while we waited
                return 0
            raise
        for timer in list(self.timers):
            if not timer.canceled and timer.due_in_ns() <= 0:
                timer.fire()
                ran += 1
        return ran

    def _dispatch_in_publication_order(self) -> int:
        """Run the callbacks of every waiting sample, all topics merged in source-timestamp order.

        Taking topic by topic would hand a node all of one topic's samples before any of the next
        one's; a sim-time recorder would then stamp a whole batch of sensor samples with the last
        of the /clock ticks taken before them. Writers stamp samples with the host's clock when
        they publish, so on one host this order is the order in which they were published.
        """
        waiting = in_publication_order(list(self.subscriptions))
        for subscription, data, stamp in waiting:
            subscription.deliver(data, stamp)
        return len(waiting)

    def take_in_publication_order(self, held: Sequence[OwnThreadSubscription]) -> list[
            tuple[OwnThreadSubscription, bytes, int | None]]:
        """Every sample waiting on the subscriptions ``held`` (taken from the executor by :meth:`take_over`),
        as (subscription, XCDR1 bytes, source timestamp), merged as the executor merges its own: for a
        caller that polls several readers on its own schedule (the live view's batches)."""
        return in_publication_order(held)

    def _wait_budget_ns(self, timeout_sec: float | None) -> int:
        budget = 10**18 if timeout_sec is None else round(timeout_sec * 1e9)
        for timer in self.timers:
            if not timer.canceled:
                budget = min(budget, timer.due_in_ns())
        if any(t.clock.ros_time_is_active for t in self.timers):
            budget = min(budget, 1_000_000)  # sim time moves with /clock: re-check timers each ms
        return max(budget, 0)

    def wake(self) -> None:
        """Interrupt a wait in :meth:`spin_some` (used by shutdown)."""
        if not self.context.closed:
            self.guard.set(True)

    def destroy_node(self) -> None:
        from msgs_bridge.backends.dds import runtime

        self.context.remove_node(self._entities)
        runtime.unregister_node(self)
        self.subscriptions.clear()
        self.publishers.clear()
        self.timers.clear()


class _Takes(Protocol):
    def take(self) -> list[tuple[bytes, Any]]: ...


_R = TypeVar("_R", bound=_Takes)


def in_publication_order(readers: Sequence[_R]) -> list[tuple[_R, bytes, int | None]]:
    """Every sample waiting on ``readers`` as (reader, bytes, source timestamp), all readers merged in
    source-timestamp order (a stable sort: samples stamped alike keep the order they were taken in)."""
    waiting = [(info.source_timestamp, reader, data) for reader in readers for data, info in reader.take()]
    if len(waiting) > 1:
        waiting.sort(key=_source_timestamp)
    return [(reader, data, stamp) for stamp, reader, data in waiting]


def _source_timestamp(item: tuple[int | None, Any, bytes]) -> int:
    return item[0] or 0


def _argument_sets(global_args: RosArgs | None, cli_args: list[str] | None) -> list[RosArgs]:
    """The node's argument sets, node-local ``cli_args`` first: as in rcl, they win over global ones."""
    sets = [parse_ros_args(cli_args)] if cli_args else []
    return sets + ([global_args] if global_args is not None else [])


def _first(values: Any) -> Any:
    """The first truthy value of an iterable, else None."""
    return next((v for v in values if v), None)


__all__ = ["Duration", "Node", "OwnThreadSubscription", "Publisher", "Subscription", "Time", "Timer",
           "TopicEndpointInfo"]
