"""rosbag2 bags with MCAP storage, laid out as Jazzy's ``ros2 bag record -s mcap`` writes them.

A bag is a directory ``NAME/`` holding ``NAME_0.mcap`` and, once closed, ``metadata.yaml``
(version 9, ``rosbag2_bagfile_information``, ``offered_qos_profiles`` as the v9 list and a RIHS01
``type_description_hash`` per topic). The MCAP file has profile ``ros2``; one schema per message type
(encoding ``ros2msg``: the root ``.msg`` text then ``MSG: pkg/Type`` dependency blocks, from the Jazzy
type store); one channel per topic (``message_encoding: cdr``, metadata ``offered_qos_profiles`` and
``topic_type_hash`` as rosbag2_storage_mcap writes them); messages are the raw XCDR1 payloads,
4-byte encapsulation header included, with ``log_time`` = receive time and ``publish_time`` = send time.
At close the file gets the ``rosbag2`` metadata record, the summary and the footer, like rosbag2.
Other MCAP metadata records (:meth:`BagWriter.add_metadata`, e.g. the run's description
:data:`RUN_METADATA`) are written when added, so a killed recording keeps them; ``metadata.yaml``
stays exactly as Jazzy writes it.

Crash safety. Messages are gathered in MCAP chunks in memory and a chunk reaches the file when it is
flushed: every ``flush_period_s`` of wall time (checked on each write, and by :meth:`BagWriter.flush`)
or when it grows past ``chunk_size``. A writer killed with SIGKILL therefore leaves an MCAP file
without summary and footer, perhaps ending in a partial record, and no ``metadata.yaml``, as rosbag2
does. Neither rosbags (its Reader needs ``metadata.yaml``, its MCAP reader needs the footer magic) nor
the mcap library's seeking reader (it reads the footer first) opens such a file. :func:`open_bag`
streams the file record by record instead, keeps every chunk whose CRC checks, and stops at the first
damaged record, so a killed recording loses at most the last unflushed ``flush_period_s``.
:func:`reindex` (like ``ros2 bag reindex``) rewrites a damaged file into a complete one from what was
recovered, keeps the original as ``NAME_0.mcap.truncated``, and writes ``metadata.yaml`` anew.

The MCAP records are written and read by the ``mcap`` library (never by hand); rosbags supplies the
Jazzy type store (message definitions, RIHS01 hashes) and the QoS YAML parser.
"""

from __future__ import annotations

import json
import os
import shutil
import struct
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import TracebackType
from typing import Any, Literal, TypedDict

import yaml
import zstandard
from mcap.exceptions import InvalidMagic, McapError
from mcap.reader import SeekingReader
from mcap.records import Channel, Chunk, Footer, Header, McapRecord, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.summary import Summary
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from rosbags.rosbag2.errors import ReaderError
from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos
from rosbags.typesys import Stores, TypesysError, get_typestore
from rosbags.typesys.store import Typestore

from msgs_bridge.errors import BagError, MessageTypeError

VERSION = 9
ROS_DISTRO = "jazzy"
NO_TIME = 2**63 - 1
DEFAULT_CHUNK_SIZE = 768 * 1024  # bytes at which a chunk is flushed early, as rosbag2's mcap writer
"""Starting time rosbag2 writes for a bag without messages (ns)."""
INFINITE = {"sec": 9223372036, "nsec": 854775807}
"""An infinite QoS duration as rosbag2 writes it (``RMW_DURATION_INFINITE``)."""

_IDL_MARK = "=" * 80 + "\nIDL: "
_COMPRESSION = {"": CompressionType.NONE, "zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}
POLICIES: dict[str, tuple[str, ...]] = {
    "history": ("keep_last", "keep_all", "system_default", "unknown"),
    "reliability": ("reliable", "best_effort", "system_default", "unknown", "best_available"),
    "durability": ("volatile", "transient_local", "system_default", "unknown", "best_available"),
    "liveliness": ("automatic", "manual_by_topic", "system_default", "unknown", "best_available"),
}
"""The policy strings rosbag2 (v9) writes, per QoS policy."""
_DAMAGE = (McapError, EOFError, struct.error, ValueError, RuntimeError, zstandard.ZstdError)
"""What parsing a damaged or cut-off record raises (CRC errors are ValueErrors, lz4's RuntimeErrors)."""
_RECORD_LIMIT = 2**30
ROSBAG2_METADATA = "rosbag2"
"""Name of rosbag2's own MCAP metadata record (``serialized_metadata``), written at close."""
RUN_METADATA = "servo_rigs_run"
"""Name of the MCAP metadata record that describes the run (rig, controller, parameters, ...)."""


class QosDuration(TypedDict):
    """A QoS duration as rosbag2 stores it: whole seconds and nanoseconds."""

    sec: int
    nsec: int


class QosDict(TypedDict):
    """One offered QoS profile in the rosbag2 v9 layout (string policies, ``{sec, nsec}`` durations)."""

    history: str
    depth: int
    reliability: str
    durability: str
    deadline: QosDuration
    lifespan: QosDuration
    liveliness: str
    liveliness_lease_duration: QosDuration
    avoid_ros_namespace_conventions: bool


def qos_duration(ns: int | None) -> QosDuration:
    """A QoS duration from ns; ``None``, 0 (unspecified) and ``2**63 - 1`` are infinite, as in rmw."""
    if not ns or ns >= NO_TIME:
        return QosDuration(sec=INFINITE["sec"], nsec=INFINITE["nsec"])
    return QosDuration(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def qos_profile(
    *,
    history: str = "keep_last",
    depth: int = 10,
    reliability: str = "reliable",
    durability: str = "volatile",
    deadline_ns: int | None = None,
    lifespan_ns: int | None = None,
    liveliness: str = "automatic",
    liveliness_lease_ns: int | None = None,
) -> QosDict:
    """A v9 QoS profile; the defaults are ROS 2's default profile (KEEP_LAST 10, RELIABLE, VOLATILE)."""
    return QosDict(
        history=history, depth=depth, reliability=reliability, durability=durability,
        deadline=qos_duration(deadline_ns), lifespan=qos_duration(lifespan_ns), liveliness=liveliness,
        liveliness_lease_duration=qos_duration(liveliness_lease_ns), avoid_ros_namespace_conventions=False,
    )


@dataclass(frozen=True)
class TopicInfo:
    """One recorded topic: name, type, offered QoS, RIHS01 hash, message count and schema text."""

    name: str
    msgtype: str
    offered_qos: tuple[QosDict, ...] = ()
    type_hash: str = ""
    message_count: int = 0
    msgdef: str = field(default="", repr=False)


@dataclass(frozen=True)
class BagMessage:
    """One stored message: topic, receive (log) and send (publish) time in ns, raw CDR bytes."""

    topic: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


def _check_qos(topic: str, profiles: Sequence[QosDict]) -> None:
    """Raise :class:`BagError` naming the topic if a profile has an unknown policy string."""
    for profile in profiles:
        for key, allowed in POLICIES.items():
            if profile.get(key) not in allowed:
                raise BagError(
                    f"offered QoS of topic '{topic}': {key} {profile.get(key)!r} is not one of {allowed}"
                )


class BagWriter:
    """Write a rosbag2 MCAP bag directory; chunks reach the file every ``flush_period_s`` (s).

    Args:
        path: bag directory to create; it must not exist.
        typestore: type store for message definitions and hashes (default: ROS 2 Jazzy).
        flush_period_s: longest wall time (s) a written message stays in memory before its chunk is flushed.
        chunk_size: chunk size (bytes) at which a chunk is flushed early (768 KiB, as rosbag2's mcap writer).
        compression: chunk compression ``"zstd"`` (the mcap C++ writer's default, hence probably
            rosbag2's without a storage preset; unconfirmed), ``"lz4"`` or ``""`` (none).
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        typestore: Typestore | None = None,
        flush_period_s: float = 0.5,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        compression: Literal["zstd", "lz4", ""] = "zstd",
    ) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f"bag directory {self.path} exists already; not overwriting it")
        if compression not in _COMPRESSION:
            raise BagError(f"compression {compression!r} of bag {self.path}: use one of {list(_COMPRESSION)}")
        self.typestore = typestore if typestore is not None else get_typestore(Stores.ROS2_JAZZY)
        self.flush_period_s = flush_period_s
        self.path.mkdir(parents=True)
        self.mcap_path = self.path / f"{self.path.name}_0.mcap"
        self._file = self.mcap_path.open("xb")
        self._mcap = McapWriter(self._file, chunk_size=chunk_size, compression=_COMPRESSION[compression])
        self._mcap.start(profile="ros2", library="msgs_bridge.bags (mcap-python)")
        self._file.flush()
        self._topics: dict[str, TopicInfo] = {}
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._counts: dict[str, int] = {}
        self._start_ns, self._end_ns = NO_TIME, 0
        self._written = self._flushed = 0
        self._last_flush = time.monotonic()
        self._closed = False

    def add_topic(self, name: str, msgtype: str, offered_qos: Sequence[QosDict] | None = None) -> None:
        """Register ``name`` of type ``msgtype`` (``pkg/msg/Type``) and its publishers' offered QoS."""
        try:
            msgdef, _ = self.typestore.generate_msgdef(msgtype, ros_version=2)
            rihs01 = self.typestore.hash_rihs01(msgtype)
        except (KeyError, TypesysError) as exc:
            raise MessageTypeError(f"topic '{name}': type '{msgtype}' is not in the type store") from exc
        self.add_topic_info(TopicInfo(name, msgtype, tuple(offered_qos or ()), rihs01, 0, msgdef))

    def add_topic_info(self, info: TopicInfo) -> None:
        """Register a topic whose definition (``msgdef``) and hash are given, e.g. copied from another bag."""
        self._check_open()
        if info.name in self._topics:
            raise BagError(f"topic '{info.name}' was added twice to bag {self.path}")
        _check_qos(info.name, info.offered_qos)
        qos = _dump_yaml(list(info.offered_qos))
        metadata = {"offered_qos_profiles": qos, "topic_type_hash": info.type_hash}
        schema = self._schema(info)
        self._channels[info.name] = self._mcap.register_channel(info.name, "cdr", schema, metadata)
        self._topics[info.name] = replace(info, message_count=0)
        self._counts[info.name] = 0

    def _schema(self, info: TopicInfo) -> int:
        """The schema id of ``info.msgtype``, registering its definition the first time."""
        if info.msgtype not in self._schemas:
            encoding = "ros2idl" if info.msgdef.startswith(_IDL_MARK) else "ros2msg"
            data = info.msgdef.encode()
            self._schemas[info.msgtype] = self._mcap.register_schema(info.msgtype, encoding, data)
        return self._schemas[info.msgtype]

    def write(
        self, topic: str, timestamp_ns: int, data: bytes, *, publish_time_ns: int | None = None
    ) -> None:
        """Store ``data`` (CDR with its 4-byte header) on ``topic`` with receive time ``timestamp_ns`` (ns).

        ``publish_time_ns`` (ns) is the sender's time; it defaults to ``timestamp_ns``.
        """
        channel = self._channels.get(topic)
        if channel is None:
            self._check_open()
            raise BagError(f"topic '{topic}' was not added to bag {self.path}")
        sent = timestamp_ns if publish_time_ns is None else publish_time_ns
        self._mcap.add_message(channel, timestamp_ns, data, sent)
        self._counts[topic] += 1
        self._written += 1
        self._start_ns = min(self._start_ns, timestamp_ns)
        self._end_ns = max(self._end_ns, timestamp_ns)
        if time.monotonic() - self._last_flush >= self.flush_period_s:
            self.flush()

    def add_metadata(self, name: str, values: Mapping[str, Any]) -> None:
        """Store an MCAP metadata record ``name`` now (so a killed recording keeps it).

        MCAP metadata maps strings to strings: each value is stored as its JSON text, and
        :attr:`Bag.mcap_metadata` decodes it back.
        """
        self._check_open()
        if name == ROSBAG2_METADATA:
            raise BagError(f"metadata record name '{name}' is rosbag2's own; choose another")
        self._mcap.add_metadata(name, {str(k): json.dumps(v) for k, v in values.items()})
        self._file.flush()

    def flush(self) -> None:
        """Close the chunk in progress and hand everything written so far to the OS (no fsync)."""
        self._check_open()
        self._mcap.flush()
        self._flushed = self._written
        self._last_flush = time.monotonic()

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic."""
        return dict(self._counts)

    @property
    def flushed_count(self) -> int:
        """Messages that have reached the file: what survives if the process is killed now."""
        return self._flushed

    @property
    def topics(self) -> dict[str, TopicInfo]:
        """The registered topics with their current message counts."""
        return {name: replace(info, message_count=self._counts[name]) for name, info in self._topics.items()}

    def close(self) -> None:
        """Finish the MCAP file (metadata record, summary, footer) and write ``metadata.yaml``. Idempotent."""
        if self._closed:
            return
        self._closed = True
        self._channels = {}
        info = bag_information(self.mcap_path.name, list(self.topics.values()), self._start_ns, self._end_ns)
        self._mcap.add_metadata(ROSBAG2_METADATA, {"serialized_metadata": _dump_yaml(info)})
        self._mcap.finish()
        self._file.close()
        write_metadata_yaml(self.path, info)

    def _check_open(self) -> None:
        if self._closed:
            raise BagError(f"bag {self.path} is closed")

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


class _JazzyDumper(yaml.SafeDumper):
    """YAML laid out as rosbag2's yaml-cpp emitter writes it: indented lists, ``~`` and ``""``."""

    def increase_indent(self, flow: bool = False, indentless: bool = False) -> None:
        super().increase_indent(flow, False)


def _represent_str(dumper: yaml.SafeDumper, value: str) -> yaml.ScalarNode:
    return dumper.represent_scalar("tag:yaml.org,2002:str", value, style='"' if value == "" else None)


_JazzyDumper.add_representer(str, _represent_str)
_JazzyDumper.add_representer(type(None), lambda d, _: d.represent_scalar("tag:yaml.org,2002:null", "~"))


def _dump_yaml(data: Any) -> str:
    return yaml.dump(data, Dumper=_JazzyDumper, default_flow_style=False, sort_keys=False, width=1000).strip()


def bag_information(
    file_name: str, topics: Sequence[TopicInfo], start_ns: int, end_ns: int
) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping (v9) for one storage file; times in ns."""
    count = sum(t.message_count for t in topics)
    start = start_ns if count else NO_TIME
    duration = {"nanoseconds": end_ns - start_ns if count else 0}
    return {
        "version": VERSION,
        "storage_identifier": "mcap",
        "duration": duration,
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": count,
        "topics_with_message_count": [_topic_entry(t) for t in topics],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [file_name],
        "files": [{"path": file_name, "starting_time": {"nanoseconds_since_epoch": start},
                   "duration": dict(duration), "message_count": count}],
        "custom_data": None,
        "ros_distro": ROS_DISTRO,
    }


def _topic_entry(topic: TopicInfo) -> dict[str, Any]:
    return {
        "topic_metadata": {
            "name": topic.name, "type": topic.msgtype, "serialization_format": "cdr",
            "offered_qos_profiles": [dict(q) for q in topic.offered_qos],
            "type_description_hash": topic.type_hash,
        },
        "message_count": topic.message_count,
    }


def write_metadata_yaml(bag_dir: Path, information: Mapping[str, Any]) -> Path:
    """Write ``bag_dir/metadata.yaml`` atomically (temporary file, then rename) and return its path."""
    path = bag_dir / "metadata.yaml"
    tmp = path.with_suffix(".yaml.tmp")
    tmp.write_text(_dump_yaml({"rosbag2_bagfile_information": dict(information)}) + "\n", encoding="utf-8")
    tmp.replace(path)
    return path


@dataclass(frozen=True)
class Bag:
    """A bag opened for reading: its topics, time span (ns) and whether the MCAP file was complete.

    ``damage`` says why reading stopped before the footer ("" for a complete file); a damaged bag
    holds every message of its intact chunks.
    """

    path: Path
    mcap_path: Path
    topics: Mapping[str, TopicInfo]
    start_ns: int
    end_ns: int
    complete: bool
    damage: str = ""
    metadata: Mapping[str, Any] | None = field(default=None, repr=False)
    mcap_metadata: Mapping[str, Mapping[str, Any]] = field(default_factory=dict, repr=False)
    """The file's MCAP metadata records but rosbag2's own, by name, values decoded from JSON."""

    @property
    def run_metadata(self) -> dict[str, Any] | None:
        """The run's description (record :data:`RUN_METADATA`), or None if the bag has none."""
        record = self.mcap_metadata.get(RUN_METADATA)
        return None if record is None else dict(record)

    @property
    def message_count(self) -> int:
        """Messages in the bag (in intact chunks, for a damaged one)."""
        return sum(t.message_count for t in self.topics.values())

    @property
    def duration_ns(self) -> int:
        """Last minus first log time (ns), 0 without messages."""
        return self.end_ns - self.start_ns if self.message_count else 0

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        """The messages in file order (the recording order), optionally only those of ``topics``."""
        wanted = None if topics is None else set(topics)
        names: dict[int, str] = {}
        for record in _RecordStream(self.mcap_path):
            if isinstance(record, Channel):
                names[record.id] = record.topic
            elif isinstance(record, Message):
                topic = names.get(record.channel_id, "")
                if wanted is None or topic in wanted:
                    yield BagMessage(topic, record.log_time, record.publish_time, record.data)


class _RecordStream:
    """The records of an MCAP file in file order with chunks opened, stopping quietly at damage.

    After iteration ``footer`` tells whether the footer was reached and ``damage`` why not.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self.footer = False
        self.damage = ""

    def __iter__(self) -> Iterator[McapRecord]:
        with self.path.open("rb") as stream:
            reader = StreamReader(stream, emit_chunks=True, validate_crcs=True,
                                  record_size_limit=_RECORD_LIMIT)
            records, size = reader.records, os.fstat(stream.fileno()).st_size
            while (batch := self._next(records, stream.tell(), size)) is not None:
                yield from batch

    def _next(self, records: Iterator[McapRecord], offset: int, size: int) -> list[McapRecord] | None:
        """The next record, or the records of the next chunk; None at the end or at damage."""
        try:
            record = next(records)
            batch = breakup_chunk(record, validate_crc=True) if isinstance(record, Chunk) else [record]
        except StopIteration:
            return None
        except _DAMAGE as exc:
            cause = f"is damaged or cut off ({type(exc).__name__}: {exc})"
            self.damage = (f"the file ends at byte {offset} without summary and footer" if offset == size
                           else f"the record at byte {offset} {cause}")
            return None
        self.footer = self.footer or isinstance(record, Footer)
        return batch


def _check_header(mcap_path: Path) -> None:
    """Raise :class:`BagError` unless the file starts with the MCAP magic and a ``ros2`` header."""
    try:
        with mcap_path.open("rb") as stream:
            header = next(StreamReader(stream, record_size_limit=_RECORD_LIMIT).records)
    except InvalidMagic as exc:
        raise BagError(f"{mcap_path} is not an MCAP file (bad magic bytes)") from exc
    except (*_DAMAGE, StopIteration) as exc:
        raise BagError(f"{mcap_path} is empty or cut off inside its MCAP header") from exc
    except OSError as exc:
        raise BagError(f"cannot read {mcap_path}: {exc.strerror}") from exc
    if not isinstance(header, Header) or header.profile != "ros2":
        profile = getattr(header, "profile", type(header).__name__)
        raise BagError(f"{mcap_path} is an MCAP file with profile {profile!r}, not a rosbag2 ('ros2') bag")


def open_bag(path: str | os.PathLike[str]) -> Bag:
    """Open a bag directory (or its ``.mcap`` file), complete or cut off by a crash.

    Raises:
        BagError: naming the path, if the directory or its MCAP file is missing, or the file is not a
            rosbag2 MCAP file, or ``metadata.yaml`` is unreadable.
    """
    bag_dir, mcap_path, metadata = _locate(Path(path), use_metadata=True)
    return _read_bag(bag_dir, mcap_path, metadata)


def reindex(path: str | os.PathLike[str]) -> Bag:
    """Rebuild ``metadata.yaml`` from the MCAP file, as ``ros2 bag reindex`` does, and return the bag.

    A damaged MCAP file is first rewritten into a complete one holding everything recovered (the
    original is kept next to it as ``*.mcap.truncated``), so rosbags, the mcap library and
    ``ros2 bag`` read the result.
    """
    bag_dir, mcap_path, _ = _locate(Path(path), use_metadata=False)
    bag = _read_bag(bag_dir, mcap_path, None)
    if not bag.complete:
        _rewrite(bag)
        bag = _read_bag(bag_dir, mcap_path, None)
    info = bag_information(mcap_path.name, list(bag.topics.values()), bag.start_ns, bag.end_ns)
    write_metadata_yaml(bag_dir, info)
    return open_bag(bag_dir)


def _locate(path: Path, *, use_metadata: bool) -> tuple[Path, Path, dict[str, Any] | None]:
    """Bag directory, MCAP file and parsed ``metadata.yaml`` (or None) for a directory or ``.mcap`` path."""
    if path.is_file():
        return path.parent, path, None
    if not path.exists():
        raise BagError(f"no bag at {path}: the directory does not exist")
    if not path.is_dir():
        raise BagError(f"{path} is neither a bag directory nor an MCAP file")
    metadata = _read_metadata_yaml(path) if use_metadata and (path / "metadata.yaml").is_file() else None
    if metadata is not None:
        files = metadata.get("relative_file_paths") or []
        if len(files) != 1:
            raise BagError(f"bag {path} has {len(files)} storage files; only single-file bags are supported")
        if not (path / files[0]).is_file():
            raise BagError(f"bag {path}: metadata.yaml lists '{files[0]}' but that file is missing")
        return path, path / files[0], metadata
    found = sorted(path.glob("*.mcap"))
    if len(found) != 1:
        what = "no .mcap file" if not found else f"{len(found)} .mcap files and no metadata.yaml"
        raise BagError(f"bag directory {path} has {what}")
    return path, found[0], None


def _read_metadata_yaml(bag_dir: Path) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping of ``bag_dir/metadata.yaml``."""
    path = bag_dir / "metadata.yaml"
    try:
        info = (yaml.safe_load(path.read_text(encoding="utf-8")) or {}).get("rosbag2_bagfile_information")
    except (yaml.YAMLError, UnicodeDecodeError, AttributeError) as exc:
        raise BagError(f"{path} is not a rosbag2 metadata file: {exc}") from exc
    if not isinstance(info, dict):
        raise BagError(f"{path} has no 'rosbag2_bagfile_information' mapping")
    if info.get("storage_identifier") != "mcap" or info.get("compression_mode"):
        raise BagError(f"bag {bag_dir}: storage {info.get('storage_identifier')!r}, compression mode "
                       f"{info.get('compression_mode')!r}; only MCAP bags without file compression are read")
    return info


def _read_bag(bag_dir: Path, mcap_path: Path, metadata: dict[str, Any] | None) -> Bag:
    """Read the topics and time span from the summary of a complete file, else by streaming it."""
    _check_header(mcap_path)
    summary = _summary(mcap_path)
    if summary is None or summary.statistics is None:
        return _bag_from_scan(bag_dir, mcap_path, metadata)
    stats = summary.statistics
    counts = dict(stats.channel_message_counts)
    topics = _topics(summary.schemas, summary.channels, counts, metadata)
    start = stats.message_start_time if stats.message_count else NO_TIME
    records = _metadata_records(mcap_path, summary)
    return Bag(bag_dir, mcap_path, topics, start, stats.message_end_time, True, "", metadata, records)


def _metadata_records(mcap_path: Path, summary: Summary) -> dict[str, dict[str, Any]]:
    """The metadata records listed in a complete file's summary (rosbag2's own left out)."""
    if not any(i.name != ROSBAG2_METADATA for i in summary.metadata_indexes):
        return {}
    with mcap_path.open("rb") as stream:
        found = SeekingReader(stream, record_size_limit=_RECORD_LIMIT).iter_metadata()
        return _decoded_metadata(list(found))


def _decoded_metadata(records: Iterable[Metadata]) -> dict[str, dict[str, Any]]:
    """Metadata records by name (the last of a name wins), each value parsed as JSON where it is JSON."""
    decoded: dict[str, dict[str, Any]] = {}
    for record in records:
        if record.name != ROSBAG2_METADATA:
            decoded[record.name] = {key: _json_or_text(value) for key, value in record.metadata.items()}
    return decoded


def _json_or_text(value: str) -> Any:
    try:
        return json.loads(value)
    except ValueError:
        return value


def _summary(mcap_path: Path) -> Summary | None:
    """The summary section of a complete file, or None if it is absent or damaged."""
    try:
        with mcap_path.open("rb") as stream:
            return SeekingReader(stream, record_size_limit=_RECORD_LIMIT).get_summary()
    except (*_DAMAGE, OSError):
        return None


def _bag_from_scan(bag_dir: Path, mcap_path: Path, metadata: dict[str, Any] | None) -> Bag:
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    counts: dict[int, int] = {}
    start, end = NO_TIME, 0
    found: list[Metadata] = []
    stream = _RecordStream(mcap_path)
    for record in stream:
        if isinstance(record, Metadata):
            found.append(record)
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Message):
            counts[record.channel_id] = counts.get(record.channel_id, 0) + 1
            start, end = min(start, record.log_time), max(end, record.log_time)
    complete = stream.footer and not stream.damage
    topics = _topics(schemas, channels, counts, metadata)
    return Bag(bag_dir, mcap_path, topics, start, end, complete, stream.damage, metadata,
               _decoded_metadata(found))


def _topics(
    schemas: Mapping[int, Schema], channels: Mapping[int, Channel], counts: Mapping[int, int],
    metadata: Mapping[str, Any] | None,
) -> dict[str, TopicInfo]:
    """One :class:`TopicInfo` per topic; hashes fall back to ``metadata.yaml`` when the channel has none."""
    hashes = {t["topic_metadata"]["name"]: t["topic_metadata"].get("type_description_hash", "")
              for t in (metadata or {}).get("topics_with_message_count") or []}
    topics: dict[str, TopicInfo] = {}
    for cid, channel in channels.items():
        schema = schemas.get(channel.schema_id)
        previous = topics.get(channel.topic)
        count = counts.get(cid, 0) + (previous.message_count if previous else 0)
        topics[channel.topic] = TopicInfo(
            channel.topic, schema.name if schema else "", _parse_qos(channel),
            channel.metadata.get("topic_type_hash") or hashes.get(channel.topic, ""), count,
            schema.data.decode() if schema else "",
        )
    return topics


def _parse_qos(channel: Channel) -> tuple[QosDict, ...]:
    """The channel's offered QoS as v9 dicts, whether stored in the v8 or v9 style."""
    try:
        parsed = parse_qos(channel.metadata.get("offered_qos_profiles", ""))
    except (ReaderError, KeyError, TypeError) as exc:
        raise BagError(f"topic '{channel.topic}': unreadable offered_qos_profiles: {exc}") from exc
    return tuple(QosDict(**q) for q in dump_qos_v9(parsed))  # type: ignore[typeddict-item]


def copy_bag(bag: Bag, target: str | os.PathLike[str], *, chunk_size: int = DEFAULT_CHUNK_SIZE) -> Path:
    """Write ``bag``'s metadata records, topics and (intact) messages into the new bag directory
    ``target``, in chunks of ``chunk_size`` bytes; the new MCAP file's path."""
    with BagWriter(target, flush_period_s=float("inf"), chunk_size=chunk_size) as writer:
        for name, values in bag.mcap_metadata.items():
            writer.add_metadata(name, values)
        for info in bag.topics.values():
            writer.add_topic_info(info)
        for message in bag.messages():
            writer.write(message.topic, message.log_time_ns, message.data,
                         publish_time_ns=message.publish_time_ns)
    return writer.mcap_path


def _rewrite(bag: Bag) -> None:
    """Replace a damaged MCAP file with a complete one holding its intact messages; keep the original."""
    scratch = bag.path / ".reindex"
    shutil.rmtree(scratch, ignore_errors=True)
    rewritten = copy_bag(bag, scratch)
    os.replace(bag.mcap_path, bag.mcap_path.with_name(bag.mcap_path.name + ".truncated"))
    os.replace(rewritten, bag.mcap_path)
    shutil.rmtree(scratch)
