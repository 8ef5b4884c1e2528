"""``ros2 run msgs_bridge live_view`` under rclpy (both RMWs) next to a plant started by ``ros2 run``:
a plain WebSocket client speaking the Foxglove protocol receives and decodes the plant's samples."""

from __future__ import annotations

import asyncio
import time

from tests.msgs_bridge.test_live_view import _receive, decoder, free_port
from tests.ros2.conftest import Ros2, stop

PUBLISHED_WITHIN_NS = 120 * 10**9  # the first message received was published this recently, in wall time


def test_ros2_run_live_view_serves_a_ros2_run_plant(ros2: Ros2) -> None:
    port = free_port()
    plant = ros2.popen(["ros2", "run", "plant_nodes", "hust", "--ros-args", "-r", "__ns:=/hust",
                        "-p", "mode:=realtime", "-p", "duration:=0.0"])
    view = ros2.popen(["ros2", "run", "msgs_bridge", "live_view", "--ros-args", "-p", f"port:={port}",
                       "-p", "topics:=[/hust/position]"])
    try:
        channel, messages, times = asyncio.run(_receive(port, "/hust/position", 10, timeout=90))
        received_ns = time.time_ns()
    finally:
        _out, view_err = stop(view)
        _out, plant_err = stop(plant)
    log_times = [t for t, _ in messages]  # wall time: each message at its publication (the writer's stamp)
    assert log_times == sorted(log_times) and received_ns - PUBLISHED_WITHIN_NS < log_times[0] <= received_ns
    store = decoder(channel)
    decoded = [store.deserialize_cdr(payload, "sensor_msgs/msg/JointState") for _, payload in messages]
    assert all(list(m.name) == ["piston"] for m in decoded) and not times  # wall time: no time broadcasts
    assert "Traceback" not in view_err + plant_err, (view_err + plant_err)[-3000:]
    assert "subscribed to '/hust/position' for a client" in view_err
    assert "relaying each sample as it arrives" in view_err  # rclpy: no batches
