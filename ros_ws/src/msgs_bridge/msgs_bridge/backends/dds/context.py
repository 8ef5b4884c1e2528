"""One DDS participant per process, as rmw_cyclonedds has it, with the ROS 2 graph on top.

The context owns the participant (USER_DATA ``enclave=/;``), the ``ros_discovery_info`` writer that
lists this process's nodes with their 16-byte reader and writer GIDs (``docs/ros2_wire.md`` §3),
a reader of the other participants' ``ros_discovery_info`` and the built-in
publication and subscription readers that graph queries use.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

from cyclonedds._clayer import ddspy_read_endpoint, ddspy_take, ddspy_write, ddspy_write_ts
from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription
from cyclonedds.core import InstanceState, Policy, Qos, SampleState, ViewState
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from msgs_bridge.backends.dds.config import cyclone_config
from msgs_bridge.backends.dds.qos_map import endpoint_qos
from msgs_bridge.backends.dds.typesupport import idl_struct
from msgs_bridge.backends.signals import held
from msgs_bridge.domains import domain_id_from_env, validate_domain_id
from msgs_bridge.errors import TopicTypeConflict
from msgs_bridge.messages import check_type, deserialize, message_class, serialize, type_hash
from msgs_bridge.names import dds_topic_name, ros_topic_name, ros_type_name
from msgs_bridge.qos import DurabilityPolicy, HistoryPolicy, QoSProfile

DISCOVERY_TOPIC = "ros_discovery_info"
DISCOVERY_TYPE = "rmw_dds_common/msg/ParticipantEntitiesInfo"
ENCLAVE_USER_DATA = b"enclave=/;"
_DISCOVERY_QOS = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
_DISCOVERY_READER_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=0,
                                   durability=DurabilityPolicy.TRANSIENT_LOCAL)
_ANY_STATE = SampleState.Any | ViewState.Any | InstanceState.Any
_MAX_BUILTIN_SAMPLES = 100_000
SHUTDOWN_ACK_TIMEOUT_NS = 200_000_000
UNKNOWN_NODE = ("_NODE_NAME_UNKNOWN_", "_NODE_NAMESPACE_UNKNOWN_")  # rmw's placeholders


def _gid_topic_state(key: bytes, _participant_key: bytes, _participant_handle: int, topic: str, _type: str,
                     _qos: None, info: Any, _type_id: bytes | None) -> tuple[bytes, str, Any]:
    """A discovered endpoint as (GID, DDS topic, sample info): nothing else is built."""
    return key, topic, info


def _no_qos(_pointer: Any) -> None:
    return None


@dataclass
class NodeEntities:
    """What ``ros_discovery_info`` says of one node: its name and its endpoints' GIDs."""

    namespace: str
    name: str
    readers: list[bytes] = field(default_factory=list)
    writers: list[bytes] = field(default_factory=list)


@dataclass(frozen=True)
class DiscoveredEndpoint:
    """A reader or writer seen through DDS discovery, in ROS terms."""

    topic: str
    ros_type: str | None
    dds_type: str
    gid: bytes
    participant_gid: bytes
    qos: Qos


class Context:
    """The process's DDS participant and ROS graph bookkeeping."""

    def __init__(self, domain_id: int | None = None) -> None:
        self.domain_id = validate_domain_id(domain_id) if domain_id is not None else domain_id_from_env()
        self._domain = Domain(self.domain_id, cyclone_config())
        self.participant = DomainParticipant(self.domain_id, qos=Qos(Policy.Userdata(ENCLAVE_USER_DATA)))
        self.gid = self.participant.get_guid().bytes
        self._lock = threading.RLock()
        self._topics: dict[str, tuple[Topic, str]] = {}
        self._nodes: list[NodeEntities] = []
        self._discovery_writer = self.create_writer(DISCOVERY_TOPIC, DISCOVERY_TYPE, _DISCOVERY_QOS)
        self._discovery_reader = self.create_reader(DISCOVERY_TOPIC, DISCOVERY_TYPE, _DISCOVERY_READER_QOS)
        self._publications = BuiltinDataReader(self.participant, BuiltinTopicDcpsPublication)
        self._subscriptions = BuiltinDataReader(self.participant, BuiltinTopicDcpsSubscription)
        self._remote_nodes: dict[bytes, list[NodeEntities]] = {}
        self.closed = False

    # -- topics and endpoints ---------------------------------------------------------------
    def topic(self, dds_topic: str, ros_type: str) -> Topic:
        """The DDS topic, created once per process; a second type on one topic is an error."""
        with self._lock:
            if dds_topic in self._topics:
                existing, existing_type = self._topics[dds_topic]
                if existing_type != ros_type:
                    raise TopicTypeConflict(
                        f"topic '{ros_topic_name(dds_topic) or dds_topic}' already has type '{existing_type}' "
                        f"in this process; cannot also use it with '{ros_type}'")
                return existing
            created = Topic(self.participant, dds_topic, idl_struct(check_type(ros_type)))
            self._topics[dds_topic] = (created, ros_type)
            return created

    def create_writer(self, dds_topic: str, ros_type: str, profile: QoSProfile) -> DataWriter:
        qos = endpoint_qos(profile, type_hash(ros_type), writer=True)
        return DataWriter(self.participant, self.topic(dds_topic, ros_type), qos)

    def create_reader(self, dds_topic: str, ros_type: str, profile: QoSProfile) -> DataReader:
        qos = endpoint_qos(profile, type_hash(ros_type), writer=False)
        if dds_topic == DISCOVERY_TOPIC:
            qos = Qos(*qos, Policy.IgnoreLocal.Participant)
        return DataReader(self.participant, self.topic(dds_topic, ros_type), qos)

    # -- ros_discovery_info -----------------------------------------------------------------
    def add_node(self, entities: NodeEntities) -> None:
        with self._lock:
            self._nodes.append(entities)
        self.publish_graph()

    def remove_node(self, entities: NodeEntities) -> None:
        with self._lock:
            if entities in self._nodes:
                self._nodes.remove(entities)
        self.publish_graph()

    def publish_graph(self) -> None:
        """Publish the full list of this participant's nodes, as rmw does after every change."""
        if self.closed:
            return
        gid_cls = message_class("rmw_dds_common/msg/Gid")
        node_cls = message_class("rmw_dds_common/msg/NodeEntitiesInfo")
        with self._lock:
            nodes = [node_cls(node_namespace=n.namespace, node_name=n.name,
                              reader_gid_seq=[gid_cls(data=list(g)) for g in n.readers],
                              writer_gid_seq=[gid_cls(data=list(g)) for g in n.writers])
                     for n in self._nodes]
        info = message_class(DISCOVERY_TYPE)(gid=gid_cls(data=list(self.gid)), node_entities_info_seq=nodes)
        self.write_raw(self._discovery_writer, serialize(info, DISCOVERY_TYPE))

    @staticmethod
    def write_raw(writer: DataWriter, data: bytes, timestamp_ns: int | None = None) -> None:
        """Write already serialised XCDR1 bytes (header included, padded to 4)."""
        ret = ddspy_write(writer._ref, data) if timestamp_ns is None else ddspy_write_ts(
            writer._ref, data, timestamp_ns)
        if ret < 0:
            raise OSError(f"DDS write on '{writer.topic.name}' failed with code {ret}")

    @staticmethod
    def take_raw(reader: DataReader, limit: int = 256) -> list[tuple[bytes, Any]]:
        """Take up to ``limit`` samples as (XCDR1 bytes, SampleInfo), skipping invalid (dispose) samples."""
        ret = held(ddspy_take, reader._ref, _ANY_STATE, limit)  # a signal waits until it returns (backends/signals.py)
        if isinstance(ret, int):
            raise OSError(f"DDS take on '{reader.topic.name}' failed with code {ret}")
        if not ret:
            return ret
        return [(data, info) for data, info in ret if info.valid_data]

    # -- graph queries ----------------------------------------------------------------------
    def _refresh_remote_nodes(self) -> None:
        for data, _info in self.take_raw(self._discovery_reader, _MAX_BUILTIN_SAMPLES):
            info = deserialize(data, DISCOVERY_TYPE)
            nodes = [NodeEntities(n.node_namespace, n.node_name,
                                  [bytes(g.data) for g in n.reader_gid_seq],
                                  [bytes(g.data) for g in n.writer_gid_seq])
                     for n in info.node_entities_info_seq]
            self._remote_nodes[bytes(info.gid.data)] = nodes

    def graph_nodes(self) -> list[NodeEntities]:
        """Every node known: ours and those other participants announce."""
        with self._lock:
            self._refresh_remote_nodes()
            return list(self._nodes) + [n for nodes in self._remote_nodes.values() for n in nodes]

    def endpoints(self, *, writers: bool) -> Iterator[DiscoveredEndpoint]:
        """Alive ROS endpoints (``rt/`` topics) discovered on the domain, ours included."""
        reader = self._publications if writers else self._subscriptions
        with self._lock:
            samples = held(reader.read, _MAX_BUILTIN_SAMPLES)
        for sample in samples:
            if sample.sample_info.instance_state != InstanceState.Alive:
                continue
            topic = ros_topic_name(sample.topic_name)
            if topic is None:
                continue
            yield DiscoveredEndpoint(topic, ros_type_name(sample.type_name), sample.type_name,
                                     sample.key.bytes, sample.participant_key.bytes, sample.qos)

    def writer_nodes(self, topics: Iterable[str]) -> dict[str, list[tuple[str, str]]]:
        """(name, namespace) of the node of every alive writer on each ROS topic (``/ns/x``).

        What the graph-ownership checks ask every half second, so it is cheap: one read of the
        discovery data that builds neither QoS nor UUID objects (cyclonedds' builtin reader converts
        every endpoint's QoS to Python, 0.2 ms each), and one look-up of the nodes' GIDs.
        """
        wanted = {dds_topic_name(t): t for t in topics}
        with self._lock:
            samples = held(ddspy_read_endpoint, self._publications._ref, _MAX_BUILTIN_SAMPLES, _gid_topic_state,
                           _no_qos)
            if isinstance(samples, int):
                raise OSError(f"DDS read of the discovered publications failed with code {samples}")
            owners = {gid: (n.name, n.namespace) for n in self.graph_nodes() for gid in n.writers}
        found: dict[str, list[tuple[str, str]]] = {topic: [] for topic in wanted.values()}
        for gid, dds_topic, info in samples:
            topic = wanted.get(dds_topic)
            if topic is not None and info.instance_state == InstanceState.Alive:
                found[topic].append(owners.get(gid, UNKNOWN_NODE))
        return found

    def node_of(self, endpoint: DiscoveredEndpoint) -> tuple[str, str]:
        """(name, namespace) of the node owning an endpoint, rmw's placeholders when unknown."""
        for node in self.graph_nodes():
            if endpoint.gid in node.readers or endpoint.gid in node.writers:
                return node.name, node.namespace
        return UNKNOWN_NODE

    def shutdown(self) -> None:
        """Announce no nodes, then delete the participant so peers drop it at once."""
        if self.closed:
            return
        with self._lock:
            self._nodes.clear()
        self.publish_graph()
        wait_for_acks(self._discovery_writer, SHUTDOWN_ACK_TIMEOUT_NS)  # peers hear the empty list first
        self.closed = True
        self._topics.clear()
        self.participant._delete(self.participant._ref)  # dds_delete: disposes DCPSParticipant
        # The domain with our configuration goes too, so that this process can open it again later
        # (a second init after shutdown would otherwise find it configured and be refused).
        self._domain._delete(self._domain._ref)



DDS_RETCODE_TIMEOUT = -10


def wait_for_acks(writer: DataWriter, timeout_ns: int) -> bool:
    """Wait until every matched reliable reader acknowledged ``writer``'s samples; False on timeout.

    Calls ``dds_wait_for_acks`` itself: cyclonedds 11.0.1's ``DataWriter.wait_for_acks`` raises an
    AttributeError instead of returning False when the wait times out.
    """
    ret = writer._wait_for_acks(writer._ref, timeout_ns)
    if ret == 0:
        return True
    if ret == DDS_RETCODE_TIMEOUT:
        return False
    raise OSError(f"DDS wait_for_acks on '{writer.topic.name}' failed with code {ret}")
