"""A node that is sent SIGINT from inside one of its callbacks, for the tests of the signal gate.

Run as ``python signal_in_callback_child.py COUNT SIGNALLED_AT`` under either backend. The node
publishes COUNT messages to itself (reliable, a history that holds them all), then spins. The
callback of message SIGNALLED_AT sends the process SIGINT before it counts the message, as a Ctrl-C
that lands in a callback would. Once ``spin`` has raised ``KeyboardInterrupt``, the node ignores
further signals and takes what its reader still holds, as the recorder's drain does. It prints one
JSON line: the messages counted when the interrupt came out of ``spin``, and in all.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time

from msgs_bridge import api as ros
from msgs_bridge.matching import wait_for_matches

DRAIN_S = 5.0  # at most, after the interrupt: until every message is counted
MATCH_TIMEOUT_S = 30.0


def run(count: int, signalled_at: int) -> dict[str, int]:
    node = ros.Node("signalled")
    message_type = ros.get_message("std_msgs/msg/Int32")
    profile = ros.QoSProfile(depth=count)
    counted: list[int] = []

    def on_message(message: object) -> None:
        if message.data == signalled_at:  # type: ignore[attr-defined]
            os.kill(os.getpid(), signal.SIGINT)
        counted.append(message.data)  # type: ignore[attr-defined]

    node.create_subscription(message_type, "/signalled", on_message, profile)
    publisher = node.create_publisher(message_type, "/signalled", profile)
    wait_for_matches(publisher, 1, MATCH_TIMEOUT_S)
    for k in range(count):
        publisher.publish(message_type(data=k))
    try:
        ros.spin(node)
    except KeyboardInterrupt:
        pass
    at_interrupt = len(counted)
    ros.ignore_signals_while_closing()
    deadline = time.monotonic() + DRAIN_S
    while len(counted) < count and time.monotonic() < deadline:
        ros.spin_once(node, timeout_sec=0.05)
    node.destroy_node()
    return {"at_interrupt": at_interrupt, "counted": len(counted), "distinct": len(set(counted))}


if __name__ == "__main__":
    ros.init(args=sys.argv[:1])
    try:
        print(json.dumps(run(int(sys.argv[1]), int(sys.argv[2]))), flush=True)
    finally:
        ros.try_shutdown()
