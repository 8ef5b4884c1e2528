"""The floor of the realtime benchmark on this machine: a 1 kHz ping to an echo process, nothing else.

``realtime.py`` measures a command's latency from the plant's publication of a sample to the
controller's command arriving back at the plant. This script measures the same path with nothing in
it: at each absolute 1 ms deadline this process (the "plant", every thread at SCHED_FIFO 80) publishes
one ``rosgraph_msgs/Clock`` on the dds backend, an echo process (the "controller", SCHED_FIFO 75; the
echo of ``lockstep.py``) publishes it straight back, and this process takes the reply on its own
thread, as the plant's loop takes its command. Per sample it records the timer's wake-up lateness
(deadline -> publish) and the round trip (publish -> reply taken); a reply is on time when it is taken
before the next deadline, the realtime benchmark's criterion (a late reply is timed too). With and
without the PM QoS CPU wake-up request (``--cpu-wakeup-us``, as in ``realtime.py``). If this floor
misses the issue's targets (99.9 % on time, p99 below 0.5 ms), no plant or controller code can meet
them on this machine.

    python benchmarks/realtime_floor.py [--duration 60] [--cpu-wakeup-us -1 0] [--out FILE.json]

Needs root (or CAP_SYS_NICE and write access to /dev/cpu_dma_latency) for SCHED_FIFO and the request.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from lockstep import CLOCK_TYPE, PING_TOPIC, PONG_TOPIC
from machine import machine_description, write_figures

from msgs_bridge.conversions import clock_cdr
from msgs_bridge.simtime import fifo_threads, hold_cpu_wakeup_latency, restore_threads

PERIOD_NS = 1_000_000
PLANT_PRIORITY, ECHO_PRIORITY = 80, 75  # realtime.py's plant and controller (fifo_all_ctl)
TARGET_ON_TIME, TARGET_P99_MS = 0.999, 0.5
DISCOVERY_TIMEOUT_S = 30.0
REPLY_WAIT_PERIODS = 100  # a reply not taken within this many periods is given up (realtime.py: the watchdog)
DEFAULT_OUT = Path(__file__).resolve().parent / "results" / "realtime_floor.json"
LOCKSTEP = Path(__file__).resolve().parent / "lockstep.py"


def steal_seconds() -> float:
    """CPU time the hypervisor took from this guest's vCPUs since boot (s; /proc/stat, all CPUs)."""
    with open("/proc/stat") as stat:
        fields = stat.readline().split()
    return int(fields[8]) / os.sysconf("SC_CLK_TCK")


def percentiles_ms(values_ns: np.ndarray) -> dict[str, float]:
    """p50, p99 and max of ``values_ns`` in ms."""
    return {"p50_ms": float(np.percentile(values_ns, 50)) / 1e6, "p99_ms": float(np.percentile(values_ns, 99)) / 1e6,
            "max_ms": float(values_ns.max()) / 1e6}


def measure_floor(duration_s: float, period_ns: int = PERIOD_NS) -> dict[str, Any]:
    """One floor run of ``duration_s`` at ``period_ns`` on a free DDS domain of its own; the figures.

    The middleware is initialised and shut down here, so a benchmark can run the floor next to its
    own graph (``realtime.py`` does, under the same wake-up request).
    """
    from msgs_bridge import api as ros
    from msgs_bridge.domains import pick_free_domain

    saved = dict(os.environ)
    try:
        with pick_free_domain() as lease:
            os.environ.update({"MSGS_BRIDGE_BACKEND": "dds", **lease.env()})
            os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
            ros.init(["realtime_floor"])
            try:
                return paced_pings(duration_s, dict(os.environ), period_ns)
            finally:
                ros.shutdown()
    finally:
        os.environ.clear()
        os.environ.update(saved)


def paced_pings(duration_s: float, env: dict[str, str], period_ns: int = PERIOD_NS) -> dict[str, Any]:
    """One run: ``duration_s`` of pings every ``period_ns`` to a SCHED_FIFO echo process; the figures."""
    from msgs_bridge import api as ros

    child = subprocess.Popen([sys.executable, str(LOCKSTEP), "--role", "echo"], env=env, stdout=subprocess.PIPE,
                             text=True)
    try:
        if child.stdout is None or child.stdout.readline().strip() != "ready":
            raise RuntimeError("realtime floor: the echo process did not start")
        node = ros.Node(f"realtime_floor_{os.getpid()}_{time.monotonic_ns()}")
        qos = ros.QoSProfile(depth=100)
        ping = node.create_publisher(ros.get_message(CLOCK_TYPE), PING_TOPIC, qos)
        replies = [0]
        pong = node.create_subscription(ros.get_message(CLOCK_TYPE), PONG_TOPIC,
                                        lambda _data: replies.__setitem__(0, replies[0] + 1), qos, raw=True)
        _wait_for_echo(node, ping)
        taker = node.take_over(pong)  # this thread takes the replies, as the plant's loop takes commands
        echo_threads = len(fifo_threads(ECHO_PRIORITY, "realtime floor echo", pid=child.pid))
        previous = fifo_threads(PLANT_PRIORITY, "realtime floor")
        try:
            figures = _ping_loop(ping, taker, replies, round(duration_s * 1e9 / period_ns), period_ns)
        finally:
            restore_threads(previous)
        node.destroy_node()
    finally:
        child.terminate()
        child.wait(timeout=10)
    return {**figures, "echo_fifo_threads": echo_threads}


def _wait_for_echo(node: Any, ping: Any) -> None:
    deadline = time.monotonic() + DISCOVERY_TIMEOUT_S
    while ping.get_subscription_count() < 1 or node.count_publishers(PONG_TOPIC) < 1:
        if time.monotonic() > deadline:
            raise RuntimeError(f"realtime floor: the echo process was not discovered within {DISCOVERY_TIMEOUT_S} s")
        time.sleep(0.01)
    time.sleep(0.3)  # let the reliable writers' first heartbeats pass


def _ping_loop(ping: Any, taker: Any, replies: list[int], n: int, period_ns: int) -> dict[str, Any]:
    """``n`` samples at absolute deadlines ``period_ns`` apart: wake lateness and round trip per sample (ns).

    A reply is waited for up to ``REPLY_WAIT_PERIODS`` periods, so a late one is timed (and not
    matched to the next sample); it is on time if taken before the next deadline.
    """
    wake = np.zeros(n, dtype=np.int64)
    trip = np.full(n, -1, dtype=np.int64)  # -1: no reply within REPLY_WAIT_PERIODS
    on_time = np.zeros(n, dtype=bool)
    start = time.monotonic_ns() + 10 * period_ns
    for k in range(n):
        deadline = start + k * period_ns
        remaining = deadline - time.monotonic_ns()
        if remaining > 0:
            time.sleep(remaining / 1e9)
        sent = time.monotonic_ns()
        wake[k] = sent - deadline
        ping.publish(clock_cdr(k))
        next_deadline, give_up = deadline + period_ns, sent + REPLY_WAIT_PERIODS * period_ns
        now = sent
        while replies[0] <= k and now < give_up:
            taker.spin_once(max(min(next_deadline, give_up) - now, period_ns // 10) / 1e9)
            now = time.monotonic_ns()
        if replies[0] > k:
            trip[k], on_time[k] = now - sent, now <= next_deadline
    answered = trip[trip >= 0]
    missed = ~on_time
    return {"samples": n, "on_time_share": float(on_time.mean()), "missed": int(missed.sum()),
            "unanswered": int(n - answered.size), "round_trip": percentiles_ms(answered),
            "wake_lateness": percentiles_ms(wake),
            "wake_late_over_a_quarter_period": int((wake > period_ns // 4).sum()),
            "missed_after_a_late_wake_up": int((missed & (wake > period_ns // 2)).sum())}


def main() -> int:
    """Run each wake-up setting, print and write the JSON result."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="seconds per setting")
    parser.add_argument("--cpu-wakeup-us", type=int, nargs="+", default=[-1, 0], metavar="US",
                        help="PM QoS CPU wake-up latency requests to run (-1 = none)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args()
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    runs = []
    for request in args.cpu_wakeup_us:
        fd = hold_cpu_wakeup_latency(request, "--cpu-wakeup-us") if request >= 0 else None
        load, steal = os.getloadavg(), steal_seconds()
        try:
            run = {"cpu_wakeup_latency_us": request, "load_average_before": load, **measure_floor(args.duration)}
        finally:
            if fd is not None:
                os.close(fd)
        run["steal_s"] = steal_seconds() - steal
        run["meets_on_time"] = run["on_time_share"] >= TARGET_ON_TIME
        run["meets_p99"] = run["round_trip"]["p99_ms"] < TARGET_P99_MS
        runs.append(run)
        trip, wake = run["round_trip"], run["wake_lateness"]
        print(f"wake-up request {request:>3} us, {args.duration:.0f} s: on time {100 * run['on_time_share']:.2f} %, "
              f"round trip p50 {trip['p50_ms']:.3f} p99 {trip['p99_ms']:.3f} max {trip['max_ms']:.1f} ms; "
              f"timer wake-up p50 {wake['p50_ms']:.3f} p99 {wake['p99_ms']:.3f} max {wake['max_ms']:.1f} ms; "
              f"missed after a late wake-up {run['missed_after_a_late_wake_up']}; steal {run['steal_s']:.2f} s; "
              f"load {load[0]:.1f}", flush=True)
    result = {"benchmark": "realtime floor: 1 kHz ping to a SCHED_FIFO echo process, dds backend, LOCALHOST",
              "targets": {"on_time_share": TARGET_ON_TIME, "p99_latency_ms": TARGET_P99_MS},
              "machine": machine_description(), "duration_s": args.duration, "runs": runs}
    write_figures(result, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
