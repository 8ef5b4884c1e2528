"""Tests of msgs_bridge.recorder_node: the recording session without middleware, then the node itself."""

from __future__ import annotations

import importlib.util
import os
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from msgs_bridge.bags.metadata import qos_profile
from msgs_bridge.bags.reader import open_bag
from msgs_bridge.bags.writer import BagWriter
from msgs_bridge.errors import ParameterError
from msgs_bridge.params import from_mapping
from msgs_bridge.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from msgs_bridge.recorder_node import (
    RecorderParameters,
    RecordingSession,
    clock_ns,
    offered_qos,
    subscription_qos,
)
from msgs_bridge.runs import load_run

STORE = get_typestore(Stores.ROS2_JAZZY)
HERE = Path(__file__).parent


def clock_cdr(ns: int) -> bytes:
    msg = STORE.types["rosgraph_msgs/msg/Clock"](clock=STORE.types["builtin_interfaces/msg/Time"](
        sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000))
    return bytes(STORE.serialize_cdr(msg, "rosgraph_msgs/msg/Clock"))


def float_cdr(value: float) -> bytes:
    return bytes(STORE.serialize_cdr(STORE.types["std_msgs/msg/Float64"](data=value), "std_msgs/msg/Float64"))


def test_subscription_qos_asks_only_what_every_publisher_offers() -> None:
    reliable, best_effort = qos_profile(), qos_profile(reliability="best_effort")
    latched = qos_profile(durability="transient_local")
    assert subscription_qos([reliable, reliable], 100)["reliability"] == "reliable"
    assert subscription_qos([reliable, best_effort], 100)["reliability"] == "best_effort"
    assert subscription_qos([latched], 100)["durability"] == "transient_local"
    assert subscription_qos([latched, reliable], 100)["durability"] == "volatile"
    assert subscription_qos([], 7) == qos_profile(depth=7, reliability="best_effort")


def test_offered_qos_from_our_profiles_and_from_rclpy_like_ones() -> None:
    ours = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT, deadline_ns=2_500_000_000)
    got = offered_qos(ours)
    assert got["reliability"] == "best_effort" and got["depth"] == 5 and got["history"] == "keep_last"
    assert got["deadline"] == {"sec": 2, "nsec": 500_000_000}
    assert got["lifespan"] == {"sec": 9223372036, "nsec": 854775807}
    assert got["liveliness"] == "system_default"
    duration = SimpleNamespace
    rclpy_like = SimpleNamespace(
        history=SimpleNamespace(name="KEEP_ALL"), depth=0, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL, deadline=duration(nanoseconds=0),
        lifespan=duration(nanoseconds=2**63 - 1), liveliness=SimpleNamespace(name="MANUAL_BY_NODE"),
        liveliness_lease_duration=duration(nanoseconds=1))
    got = offered_qos(rclpy_like)
    assert got["history"] == "keep_all" and got["durability"] == "transient_local"
    assert got["liveliness"] == "unknown" and got["liveliness_lease_duration"] == {"sec": 0, "nsec": 1}
    assert got["lifespan"] == {"sec": 9223372036, "nsec": 854775807}


def test_clock_ns_reads_both_byte_orders() -> None:
    assert clock_ns(clock_cdr(12_345_678_901)) == 12_345_678_901
    big_endian = b"\x00\x00\x00\x00" + struct.pack(">iI", 3, 7)
    assert clock_ns(big_endian) == 3_000_000_007


def _session(tmp_path: Path, **options: object) -> RecordingSession:
    return RecordingSession(BagWriter(tmp_path / "bag", typestore=STORE), **options)  # type: ignore[arg-type]


GRAPH = [("/clock", ["rosgraph_msgs/msg/Clock"]), ("/hust/position", ["sensor_msgs/msg/JointState"]),
         ("/_hidden/x", ["std_msgs/msg/Float64"]), ("/twice", ["std_msgs/msg/Float64", "std_msgs/msg/Int32"]),
         ("/odd", ["my_pkg/msg/Odd"])]


def test_select_records_every_visible_topic_it_can_and_says_why_not(tmp_path: Path) -> None:
    session = _session(tmp_path)
    assert session.select(GRAPH) == [("/clock", "rosgraph_msgs/msg/Clock"),
                                     ("/hust/position", "sensor_msgs/msg/JointState")]
    assert set(session.skipped) == {"/twice", "/odd"}
    assert "2 types" in session.skipped["/twice"] and "my_pkg/msg/Odd" in session.skipped["/odd"]
    session.start("/clock", "rosgraph_msgs/msg/Clock", [qos_profile()], 10)
    assert session.select(GRAPH) == [("/hust/position", "sensor_msgs/msg/JointState")]
    session.close()


def test_select_with_a_topic_list_takes_only_those(tmp_path: Path) -> None:
    session = _session(tmp_path, topics=["/_hidden/x", "/absent"])
    assert session.select(GRAPH) == [("/_hidden/x", "std_msgs/msg/Float64")]
    assert session.skipped == {}
    session.close()


def test_a_topic_list_is_complete_once_each_is_recorded_or_refused(tmp_path: Path) -> None:
    """Only then may the recorder stop searching the graph; without a list it never is."""
    session = _session(tmp_path, topics=["/clock", "/twice", "/hust/position"])
    session.select(GRAPH)
    assert "/twice" in session.skipped and not session.complete
    session.start("/clock", "rosgraph_msgs/msg/Clock", [qos_profile()], 10)
    assert not session.complete
    session.start("/hust/position", "sensor_msgs/msg/JointState", [qos_profile()], 10)
    assert session.complete
    session.close()
    everything = _session(tmp_path / "all")
    for topic, types in everything.select(GRAPH):
        everything.start(topic, types, [qos_profile()], 10)
    assert everything.recording and not everything.complete
    everything.close()


def test_sim_time_stamps_with_the_last_clock_and_drops_what_came_before(tmp_path: Path) -> None:
    session = _session(tmp_path, use_sim_time=True)
    session.start("/x", "std_msgs/msg/Float64", [qos_profile()], 10)
    session.on_message("/x", float_cdr(0.0))
    session.on_message("/clock", clock_cdr(5_000_000))  # /clock itself is not recorded here
    session.on_message("/x", float_cdr(1.0))
    session.on_message("/x", float_cdr(2.0))
    session.on_message("/clock", clock_cdr(6_000_000))
    session.on_message("/x", float_cdr(3.0))
    session.on_message("/clock", b"\x00\x01")
    report = session.close()
    assert session.dropped_before_clock == 1 and session.bad_clock == 1
    assert "recorded 3 messages on 1 topics" in report and "1 came before the first /clock" in report
    got = [(m.log_time_ns, m.data) for m in open_bag(tmp_path / "bag").messages()]
    assert got == [(5_000_000, float_cdr(1.0)), (5_000_000, float_cdr(2.0)), (6_000_000, float_cdr(3.0))]


def test_a_message_that_overtook_the_first_clock_is_recorded_at_that_tick(tmp_path: Path) -> None:
    """Under sim time, what was published after the first /clock but reached the recorder before it
    (two writers racing between processes) is recorded at that tick; what was published before it
    and what carries no publication time is dropped, as rosbag2 drops what precedes the first tick."""
    session = _session(tmp_path, use_sim_time=True)
    session.start("/x", "std_msgs/msg/Float64", [qos_profile()], 10)
    session.start("/clock", "rosgraph_msgs/msg/Clock", [qos_profile()], 10)
    session.on_message("/x", float_cdr(-1.0), published_ns=100)  # before the tick: dropped
    session.on_message("/x", float_cdr(-2.0))  # no publication time: dropped
    session.on_message("/x", float_cdr(1.0), published_ns=300)  # after the tick, arrived first
    session.on_message("/clock", clock_cdr(7_000_000), published_ns=200)
    session.on_message("/x", float_cdr(2.0), published_ns=400)
    report = session.close()
    messages = [(m.topic, m.log_time_ns, m.data) for m in open_bag(tmp_path / "bag").messages()]
    assert messages == [("/clock", 7_000_000, clock_cdr(7_000_000)), ("/x", 7_000_000, float_cdr(1.0)),
                        ("/x", 7_000_000, float_cdr(2.0))]
    assert session.dropped_before_clock == 2 and "2 came before the first /clock" in report


def test_recorded_clock_is_stamped_with_its_own_value(tmp_path: Path) -> None:
    session = _session(tmp_path, use_sim_time=True)
    session.start("/clock", "rosgraph_msgs/msg/Clock", [qos_profile(reliability="best_effort", depth=1)], 10)
    for k in range(3):
        session.on_message("/clock", clock_cdr(k * 1_000_000))
    session.close()
    assert [m.log_time_ns for m in open_bag(tmp_path / "bag").messages()] == [0, 1_000_000, 2_000_000]


def test_wall_time_stamps_with_the_receive_time(tmp_path: Path) -> None:
    times = iter([100, 200])
    session = _session(tmp_path, wall_clock=lambda: next(times))
    session.start("/x", "std_msgs/msg/Float64", [qos_profile()], 10)
    session.on_message("/clock", clock_cdr(1))  # not recorded, not a time source here
    session.on_message("/x", float_cdr(1.0))
    session.on_message("/x", float_cdr(2.0))
    session.flush()
    session.close()
    assert [m.log_time_ns for m in open_bag(tmp_path / "bag").messages()] == [100, 200]


def test_parameters_are_a_schema() -> None:
    assert from_mapping(RecorderParameters, {"topics": ["/a"]}).topics == ("/a",)
    with pytest.raises(ParameterError, match="discovery_period"):
        from_mapping(RecorderParameters, {"discovery_period": 0.0})
    with pytest.raises(ParameterError, match="queue_dept"):
        from_mapping(RecorderParameters, {"queue_dept": 5})


def _dds_available() -> bool:
    return importlib.util.find_spec("cyclonedds") is not None and importlib.util.find_spec("rclpy") is None


def _wait_for(stream: object, words: list[str], timeout_s: float) -> list[str]:
    """Lines read from ``stream`` until every one of ``words`` has appeared."""
    seen, deadline = [], time.monotonic() + timeout_s
    while any(not any(w in line for line in seen) for w in words):
        assert time.monotonic() < deadline, f"waited {timeout_s} s for {words}; got {seen}"
        line = stream.readline()  # type: ignore[attr-defined]
        assert line, f"the recorder ended early: {seen}"
        seen.append(line)
    return seen


@pytest.mark.skipif(not _dds_available(), reason="needs the dds backend (cyclonedds, no rclpy)")
@pytest.mark.parametrize(("stop", "clock"), [(signal.SIGINT, "use_sim_time"), (signal.SIGTERM, "use_sim_time"),
                                             (signal.SIGINT, "follow_clock")])
def test_the_node_records_a_publisher_with_sim_time_and_closes_on_a_signal(
    tmp_path: Path, stop: signal.Signals, clock: str
) -> None:
    env = {**os.environ, "MSGS_BRIDGE_BACKEND": "dds", "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "ROS_DOMAIN_ID": str(40 + os.getpid() % 50)}
    bag_dir = tmp_path / "recorded"
    recorder = subprocess.Popen(
        [sys.executable, "-m", "msgs_bridge.recorder_node", "--ros-args", "-p", f"output:={bag_dir}",
         "-p", f"{clock}:=true", "-p", "topics:=['/hust/position', '/clock']"],
        env=env, stderr=subprocess.STDOUT, stdout=subprocess.PIPE, text=True)
    publisher = subprocess.Popen([sys.executable, str(HERE / "rig_publisher_child.py"), "4"], env=env,
                                 stdout=subprocess.PIPE, text=True)
    try:
        subscribed = [f"Subscribed to topic '{t}'" for t in ("/hust/position", "/clock")]
        _wait_for(recorder.stdout, subscribed, 20)
        time.sleep(1.5)
        recorder.send_signal(stop)
        log = recorder.communicate(timeout=20)[0]
    finally:
        recorder.kill()
        publisher.kill()
        publisher.wait()
    assert "recorded" in log
    run = load_run(bag_dir)
    assert run.complete and set(run.topics) == {"/hust/position", "/clock"}
    position = run.topic("/hust/position")
    steps = np.diff(position.stamp_ns) // 1_000_000
    assert len(position) > 500 and steps.min() >= 1 and (steps == 1).mean() > 0.99
    assert np.all(np.diff(position.log_time_ns) >= 0)
    clock = run.topic("/clock")
    np.testing.assert_allclose(clock["clock"] * 1e9, clock.log_time_ns, rtol=0, atol=1.0)
    assert recorder.returncode == 0, log
    assert "Traceback" not in log, log


SIGNALLED_RECORDERS = 12


@pytest.mark.skipif(not _dds_available(), reason="needs the dds backend (cyclonedds, no rclpy)")
@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_the_recorder_searches_the_graph_stops_it_cleanly(tmp_path: Path,
                                                                          stop: signal.Signals) -> None:
    """The recorder searches the graph every millisecond and takes 2 kHz of samples here, so that signals land
    in cyclonedds calls that run Python from C (msgs_bridge/backends/signals.py). Before the gate, 10 of
    30 such recorders ended with a traceback and exit 1, and with the discovery reads alone held, 5 of 40
    died of SIGSEGV inside a take."""
    env = {**os.environ, "MSGS_BRIDGE_BACKEND": "dds", "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "ROS_DOMAIN_ID": str(40 + os.getpid() % 50)}
    publisher = subprocess.Popen([sys.executable, str(HERE / "rig_publisher_child.py"), "600"], env=env,
                                 stdout=subprocess.DEVNULL)
    failures = []
    try:
        for index in range(SIGNALLED_RECORDERS):
            recorder = subprocess.Popen(
                [sys.executable, "-m", "msgs_bridge.recorder_node", "--ros-args", "-p",
                 f"output:={tmp_path / str(index)}", "-p", "discovery_period:=0.001"],
                env=env, stderr=subprocess.STDOUT, stdout=subprocess.PIPE, text=True)
            try:
                _wait_for(recorder.stdout, ["Subscribed to topic '/hust/position'"], 30)
                recorder.send_signal(stop)
                log = recorder.communicate(timeout=30)[0]
            finally:
                recorder.kill()
            if recorder.returncode != 0 or "Traceback" in log or "recorded" not in log:
                failures.append(f"exit {recorder.returncode}:\n{log[-2000:]}")
    finally:
        publisher.kill()
        publisher.wait()
    assert not failures, f"{len(failures)} of {SIGNALLED_RECORDERS}:\n" + "\n".join(failures)
