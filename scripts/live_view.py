"""Serve a running graph's topics to Foxglove over its WebSocket protocol, next to any running graph.

    .venv/bin/python scripts/live_view.py [--address [HOST:]PORT] [--domain N] [--topics T ...] [--sim-time]
        [--batch-period S] [--cpu-policy idle|normal]

Then in Foxglove: Open connection, Foxglove WebSocket, ws://127.0.0.1:8765 (the default; a bare port
listens on this machine only, 0.0.0.0:PORT on every interface). Join the graph's DDS domain with
``--domain`` (default: ROS_DOMAIN_ID). Ctrl-C stops it; exit 2 for a bad option or a port in use.
Layouts per rig: ros_ws/src/msgs_bridge/layouts (docs/live_view.md).
"""

from __future__ import annotations

import argparse
import os
import sys

from msgs_bridge.domains import validate_domain_id
from msgs_bridge.errors import DomainError, ParameterError
from msgs_bridge.live_view_node import main as live_view_main
from msgs_bridge.live_view_node import parse_address


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--address", default="8765", metavar="[HOST:]PORT", help="where to listen (default 8765)")
    parser.add_argument("--domain", help="ROS_DOMAIN_ID of the graph (default: the environment's)")
    parser.add_argument("--topics", nargs="+", default=[], help="topics to serve (default: every one)")
    parser.add_argument("--sim-time", action="store_true", help="stamp messages with the graph's /clock")
    parser.add_argument("--batch-period", type=float, metavar="S",
                        help="relay what queued every S seconds (default 0.01); 0: each sample as it arrives")
    parser.add_argument("--cpu-policy", choices=("idle", "normal"), default="idle",
                        help="idle (default): the view runs only on CPU the graph leaves (SCHED_IDLE)")
    args = parser.parse_args(argv)
    try:
        host, port = parse_address(args.address)
        if args.domain is not None:
            os.environ["ROS_DOMAIN_ID"] = str(validate_domain_id(args.domain))
    except (ParameterError, DomainError) as exc:
        parser.error(str(exc))
    ros_args = ["live_view", "--ros-args", "-p", f"host:={host}", "-p", f"port:={port}",
                "-p", f"follow_clock:={'true' if args.sim_time else 'false'}", "-p", f"cpu_policy:={args.cpu_policy}"]
    if args.batch_period is not None:
        ros_args += ["-p", f"batch_period:={args.batch_period!r}"]
    if args.topics:
        ros_args += ["-p", f"topics:=[{','.join(args.topics)}]"]
    return live_view_main(ros_args)


if __name__ == "__main__":
    sys.exit(main())
