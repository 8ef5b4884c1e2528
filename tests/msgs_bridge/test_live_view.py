"""The live view (msgs_bridge.live_view_node) against a plain WebSocket client speaking the Foxglove protocol.

The client here is the ``websockets`` package and the protocol's JSON and binary frames written out
by hand (Foxglove WebSocket protocol: serverInfo, advertise, subscribe, message data = opcode 1,
uint32 subscription id, uint64 log time, payload; time = opcode 2, uint64). It decodes the payloads
with rosbags from the schema the server advertised, never from the project's own types. Graphs are
real runs over DDS.
"""

from __future__ import annotations

import asyncio
import json
import os
import re
import socket
import struct
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import websockets
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from msgs_bridge.bags.reader import open_bag
from tests.helpers import free_domain

pytestmark = pytest.mark.timeout(300)

ROOT = Path(__file__).resolve().parents[2]
SUBPROTOCOL = "foxglove.sdk.v1"
SIM_TIME_SLACK_NS = 1_000_000_000  # a log time in sim time is within this of its stamp
GRAPH_CLOCK_READERS = 2  # run_experiment's recorder and reference node (neither a use_sim_time node)
EXACT_LOG_TIME_SHARE = 0.9  # of batched messages logged at exactly their own sample's /clock time
MESSAGE_DATA, TIME = 1, 2
RUN = ["--rig", "hust", "--controller", "mss_lugre", "--reference", "sine", "--offset", "0.15", "--amplitude", "0.1",
       "--frequency", "0.5", "--steady-window", "1", "--no-progress"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def decoder(channel: dict[str, Any]) -> Any:
    """A rosbags type store built from the channel's advertised ros2msg schema (root, then MSG: blocks)."""
    store = get_typestore(Stores.EMPTY)
    blocks = [b.strip() for b in channel["schema"].split("\n" + "=" * 80 + "\n")]
    types = dict(get_types_from_msg(blocks[0], channel["schemaName"]))
    for block in blocks[1:]:
        header, _, body = block.partition("\n")
        package, name = header.removeprefix("MSG: ").split("/")
        types.update(get_types_from_msg(body, f"{package}/msg/{name}"))
    store.register(types)
    return store


async def _advertised(ws: Any, topic: str, timeout: float) -> dict[str, dict[str, Any]]:
    channels: dict[str, dict[str, Any]] = {}
    deadline = time.monotonic() + timeout
    while topic not in channels:
        frame = await asyncio.wait_for(ws.recv(), max(0.1, deadline - time.monotonic()))
        if isinstance(frame, str) and json.loads(frame)["op"] == "advertise":
            channels.update({c["topic"]: c for c in json.loads(frame)["channels"]})
    return channels


def _refused_as_unknown(frame: Any) -> bool:
    """A status saying the channel is unknown: foxglove-sdk 0.30 advertises a channel a moment before it accepts
    subscriptions to it, so a client that subscribes at once is refused and subscribes again."""
    return isinstance(frame, str) and "unknown channel" in json.loads(frame).get("message", "").lower()


async def _receive(port: int, topic: str, count: int, timeout: float = 60.0) -> tuple[dict, list[tuple[int, bytes]],
                                                                                     list[int]]:
    """Connect, wait for ``topic``'s channel, subscribe and collect ``count`` messages and the time frames."""
    ws = await _connect(port, timeout)
    async with ws:
        channels = await _advertised(ws, topic, timeout)
        subscribe = json.dumps({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": channels[topic]["id"]}]})
        await ws.send(subscribe)
        messages, times = [], []
        while len(messages) < count:
            frame = await asyncio.wait_for(ws.recv(), timeout)
            if _refused_as_unknown(frame):
                await asyncio.sleep(0.1)
                await ws.send(subscribe)
            elif isinstance(frame, bytes) and frame[0] == MESSAGE_DATA:
                subscription, log_time = struct.unpack_from("<IQ", frame, 1)
                assert subscription == 7
                messages.append((log_time, frame[13:]))
            elif isinstance(frame, bytes) and frame[0] == TIME:
                times.append(struct.unpack_from("<Q", frame, 1)[0])
        return channels[topic], messages, times


@pytest.fixture
def env() -> Iterator[dict[str, str]]:
    with free_domain() as environment:
        yield environment


def start_run(out: Path, env: dict[str, str], *options: str, duration: str = "30") -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, str(ROOT / "scripts" / "run_experiment.py"), *RUN, "--duration", duration,
                             "--out", str(out), *options], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def finish(process: subprocess.Popen[str]) -> str:
    _out, err = process.communicate(timeout=600)
    assert process.returncode == 0, err[-4000:]
    return err


def stop(process: subprocess.Popen[str]) -> str:
    """SIGTERM, as Ctrl-C's sibling: the launcher stops every node; its stderr."""
    process.terminate()
    _out, err = process.communicate(timeout=120)
    assert "Traceback" not in err, err[-4000:]
    return err


async def _connect(port: int, timeout: float = 60.0) -> Any:
    deadline = time.monotonic() + timeout
    while True:
        try:
            return await websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL])
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.2)


def test_a_client_decodes_a_running_rigs_sensors_with_the_advertised_schema(tmp_path: Path,
                                                                            env: dict[str, str]) -> None:
    port = free_port()
    run = start_run(tmp_path / "run", env, "--live-view", str(port), duration="600")  # stopped once served
    try:
        channel, messages, times = asyncio.run(_receive(port, "/hust/position", 20))
    except Exception as exc:
        raise AssertionError(stop(run)[-5000:]) from exc
    err = stop(run)
    assert (channel["encoding"], channel["schemaEncoding"], channel["schemaName"]) == \
        ("cdr", "ros2msg", "sensor_msgs/msg/JointState")
    store = decoder(channel)
    decoded = [store.deserialize_cdr(payload, "sensor_msgs/msg/JointState") for _, payload in messages]
    assert all(list(m.name) == ["piston"] for m in decoded)
    positions = np.array([m.position[0] for m in decoded])
    assert np.all((positions >= 0.0) & (positions <= 0.3))
    # Sim time: each message is logged at the last /clock tick the view took, and the server broadcasts
    # the ticks as its time. /clock and the sensor arrive on two readers, which a loaded view may take
    # some samples apart, so a log time is near its stamp in sim time (seconds), where a wall-clock log
    # time would be 1.7e9 s away.
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in decoded]
    log_times = [t for t, _ in messages]
    assert all(abs(log - stamp) <= SIM_TIME_SLACK_NS for log, stamp in zip(log_times, stamps, strict=True))
    assert log_times == sorted(log_times)
    assert stamps == sorted(set(stamps))  # batches keep the order
    # The view relays in batches merged in publication order, and the plant publishes /clock before the
    # sensors of its sample, so a message is logged at its own sample's time unless its tick was lost
    # (best effort) or came in a later batch than the message.
    own_time = sum(log == stamp for log, stamp in zip(log_times, stamps, strict=True))
    assert own_time >= EXACT_LOG_TIME_SHARE * len(stamps), list(zip(log_times, stamps, strict=True))
    assert times and times == sorted(times)
    assert "serving '/hust/position'" in err
    assert "relaying in batches every 10 ms" in err


def test_bad_clients_leave_the_view_and_the_graph_going(env: dict[str, str]) -> None:
    """A client that vanishes without closing, a subscription to an unknown channel, malformed text and
    binary frames: each is answered with a status (or dropped), and a new client is still served."""
    graph = ROOT / "ros_ws" / "src" / "rig_experiments" / "graphs" / "hust_live.yaml"
    port = free_port()
    launch = subprocess.Popen([sys.executable, str(ROOT / "scripts" / "launch.py"), str(graph), "--timeout", "120",
                               "--live-view", str(port)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True)

    async def abuse() -> list[str]:
        ws = await _connect(port)
        await _advertised(ws, "/hust/position", 60)
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 99999}]}))
        await ws.send("{this is not json")
        await ws.send(json.dumps({"op": "no_such_op"}))
        await ws.send(b"\xff\x00garbage")
        statuses: list[str] = []
        while len(statuses) < 4:
            frame = await asyncio.wait_for(ws.recv(), 30)
            if isinstance(frame, str) and json.loads(frame)["op"] == "status":
                statuses.append(json.loads(frame)["message"])
        ws.transport.abort()  # vanish: no close handshake
        return statuses

    try:
        statuses = asyncio.run(abuse())
        _channel, messages, _times = asyncio.run(_receive(port, "/hust/position", 5))
        assert launch.poll() is None  # the graph is still running
    finally:
        err = stop(launch)
    assert len(messages) == 5
    assert any("99999" in s for s in statuses) and any("opcode 255" in s for s in statuses), statuses
    assert "exited with code" not in err.replace("exited with code 0", ""), err[-3000:]


def test_a_lock_step_run_watched_live_records_the_same_bag_as_without(tmp_path: Path, env: dict[str, str]) -> None:
    """The view takes no part in lock-step: with a client watching, the run is message for message the same."""
    port = free_port()
    viewed = start_run(tmp_path / "viewed", env, "--live-view", str(port), duration="10")

    async def watch() -> int:
        ws = await _connect(port)
        channels = await _advertised(ws, "/hust/position", 60)
        subscribe = json.dumps({"op": "subscribe", "subscriptions": [{"id": 3, "channelId":
                                                                      channels["/hust/position"]["id"]}]})
        await ws.send(subscribe)
        received = 0
        try:
            while True:
                frame = await asyncio.wait_for(ws.recv(), 120)
                if _refused_as_unknown(frame):
                    await asyncio.sleep(0.1)
                    await ws.send(subscribe)
                received += isinstance(frame, bytes) and frame[0] == MESSAGE_DATA
        except websockets.ConnectionClosed:  # the run ended and its view with it
            return received

    try:
        received = asyncio.run(watch())
    finally:
        finish(viewed)
    finish(start_run(tmp_path / "plain", env, duration="10"))
    assert received > 0
    a, b = open_bag(tmp_path / "viewed" / "bag"), open_bag(tmp_path / "plain" / "bag")
    for topic in ("/hust/position", "/hust/command", "/hust/ground_truth", "/hust/reference"):
        assert [bytes(m.data) for m in a.messages(topics=[topic])] == \
            [bytes(m.data) for m in b.messages(topics=[topic])], topic
    assert json.loads((tmp_path / "viewed" / "metrics.json").read_text())["e_rms_ss"] == \
        json.loads((tmp_path / "plain" / "metrics.json").read_text())["e_rms_ss"]


def _readers(node: Any, topic: str) -> int:
    return len(node.get_subscriptions_info_by_topic(topic))


def _steady_readers(node: Any, topic: str, expected: int) -> None:
    """``topic`` has ``expected`` readers, and still has after a while (discovery settles on a loaded host)."""
    deadline = time.monotonic() + 30
    while _readers(node, topic) != expected:
        assert time.monotonic() < deadline, (topic, _readers(node, topic), expected)
        time.sleep(0.1)
    time.sleep(1.0)
    assert _readers(node, topic) == expected, topic


def test_the_standalone_view_serves_a_launch_graph_with_its_own_option_and_reads_only_what_is_watched(
        tmp_path: Path, env: dict[str, str]) -> None:
    """Neither view adds a reader to the graph until a client subscribes (then one, on that topic only)."""
    from msgs_bridge import api as ros

    graph = ROOT / "ros_ws" / "src" / "rig_experiments" / "graphs" / "hust_live.yaml"
    port, other = free_port(), free_port()
    launch = subprocess.Popen([sys.executable, str(ROOT / "scripts" / "launch.py"), str(graph), "--timeout", "60",
                               "--live-view", str(port)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True)
    alone = subprocess.Popen([sys.executable, str(ROOT / "scripts" / "live_view.py"), "--address", str(other),
                              "--topics", "/hust/position", "/hust/reference", "--batch-period", "0",
                              "--cpu-policy", "normal"], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ros.init(["observer"], domain_id=int(env["ROS_DOMAIN_ID"]))
    try:
        node = ros.Node("observer")
        _steady_readers(node, "/hust/position", 1)  # the controller alone, though both views advertise it
        _c, from_launch, _t = asyncio.run(_receive(port, "/hust/position", 5))
        _steady_readers(node, "/hust/position", 2)  # the watched topic gets the one reader
        _steady_readers(node, "/hust/ground_truth", 0)  # an unwatched one none
        channel, from_script, times = asyncio.run(_receive(other, "/hust/reference", 3))
        # serving, the launched view runs at SCHED_IDLE (its default) in every thread, the script's at normal
        assert thread_policies(_view_pids(launch.pid)) == {os.SCHED_IDLE}
        assert thread_policies([alone.pid]) == {os.SCHED_OTHER}
    finally:
        ros.try_shutdown()
        for process in (alone, launch):
            process.terminate()
        _out, alone_err = alone.communicate(timeout=60)
        launch.communicate(timeout=60)
    assert len(from_launch) == 5 and len(from_script) == 3 and not times  # wall time: no time broadcasts
    assert channel["schemaName"] == "trajectory_msgs/msg/JointTrajectory"
    assert "serving '/hust/command'" not in alone_err  # only the topics asked for
    assert "relaying each sample as it arrives" in alone_err
    assert re.search(r"\d+ messages relayed$", alone_err, re.MULTILINE)  # per sample: no batch count
    assert "Traceback" not in alone_err


def _view_pids(launcher: int) -> list[int]:
    """The pids of the live views the launcher ``launcher`` started (its children named live_view)."""
    children = (Path("/proc") / str(launcher) / "task" / str(launcher) / "children").read_text().split()
    return [int(pid) for pid in children
            if b"live_view" in (Path("/proc") / pid / "cmdline").read_bytes()]


def thread_policies(pids: list[int]) -> set[int]:
    """The scheduling policies of every thread of the processes ``pids``."""
    assert pids
    policies = set()
    for pid in pids:
        for task in os.listdir(f"/proc/{pid}/task"):
            try:
                policies.add(os.sched_getscheduler(int(task)))
            except ProcessLookupError:
                pass  # the thread ended between the listing and the call
    return policies


async def _channels_of(port: int, topic: str) -> dict[str, dict[str, Any]]:
    """Connect, and return the advertised channels once ``topic``'s is among them (the view is up)."""
    ws = await _connect(port)
    async with ws:
        return await _advertised(ws, topic, 60.0)


def test_an_idle_view_in_rig_time_reads_no_clock_until_a_client_watches(tmp_path: Path, env: dict[str, str]) -> None:
    """A sim-time view follows /clock with its own reader, made when a client first subscribes: the
    node is not a use_sim_time node, whose ROS clock would read every tick of the graph idle too."""
    from msgs_bridge import api as ros

    port = free_port()
    run = start_run(tmp_path / "run", env, "--live-view", str(port), duration="600")  # stopped once checked
    ros.init(["observer"], domain_id=int(env["ROS_DOMAIN_ID"]))
    try:
        node = ros.Node("observer")
        assert "/hust/position" in asyncio.run(_channels_of(port, "/hust/position"))
        _steady_readers(node, "/clock", GRAPH_CLOCK_READERS)
        asyncio.run(_receive(port, "/hust/position", 5))
        _steady_readers(node, "/clock", GRAPH_CLOCK_READERS + 1)  # the view's, to log in rig time
    except BaseException:
        ros.try_shutdown()
        print(stop(run)[-5000:])
        raise
    ros.try_shutdown()
    assert "Traceback" not in stop(run)


@pytest.mark.parametrize("address", ["eighty", "70000", "host:", ":-1"])
def test_a_bad_address_is_refused_before_any_node_starts(tmp_path: Path, env: dict[str, str], address: str) -> None:
    result = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_experiment.py"), *RUN, "--duration", "1",
                             "--out", str(tmp_path / "run"), "--live-view", address], env=env, capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 2 and "live view address must be PORT or HOST:PORT" in result.stderr
    assert "Traceback" not in result.stderr and not (tmp_path / "run").exists()


def test_a_port_in_use_is_refused_before_any_node_starts(tmp_path: Path, env: dict[str, str]) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_experiment.py"), *RUN, "--duration",
                                 "1", "--out", str(tmp_path / "run"), "--live-view", str(port)], env=env,
                                capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and f"live view: cannot listen on 127.0.0.1:{port}" in result.stderr
    assert "Traceback" not in result.stderr and not (tmp_path / "run").exists()
