"""What the Foxglove live view costs a realtime rig: the realtime figures without it, with it idle, and watched.

One realtime hust graph (MSS + LuGre at 1.16 ms, as ``benchmarks/realtime.py``) per case, alternated
case by case for ``--rounds`` rounds in the same process, so that every case sees the same machine:

- ``off``: run_experiment's graph;
- ``idle``: the same with ``--live-view`` and no client (the view advertises, reads nothing); its
  CPU share is the slope of its CPU time over the run's second half (sampled every second), start-up
  left out;
- ``watched``: the graph without ``--live-view``, and ``scripts/live_view.py --sim-time`` started
  beside it on its domain (the same node), with a WebSocket client (the ``websockets`` package, the
  Foxglove protocol by hand) subscribed to every channel for the whole run; the view relays in
  batches (its default ``batch_period``, 10 ms) at its default ``cpu_policy``, idle (SCHED_IDLE);
- ``watched_normal``: the same with ``--cpu-policy normal``, the view's threads sharing the CPU with
  the rig's;
- ``watched_per_sample``: the same as ``watched`` with ``--batch-period 0``, each sample relayed as it
  arrives.

The client's thread runs at SCHED_IDLE in every case, as Foxglove started with ``chrt --idle 0`` on the
rig's machine would (the rig's best case is Foxglove on another machine; its worst, a Foxglove at
normal priority on the rig's cores, is not measured).

Figures are the plant's own (commands on time, latency p50/p99/max, late samples) plus, when
watched, the messages the client received and the live view's CPU time (from ``/proc``, from its
first message on: start-up excluded) per message.

    python benchmarks/live_view.py [--duration 30] [--rounds 2] [--cases off,idle,watched,watched_normal,...]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_description, write_figures
from realtime import FIGURES, RIGS, realtime_run

from msgs_bridge.domains import pick_free_domain
from rig_experiments.experiment import ExperimentSpec

RESULTS = Path(__file__).resolve().parent / "results" / "live_view.json"
CASES = ("off", "idle", "watched", "watched_normal", "watched_per_sample")
# case -> the standalone view's (--batch-period, --cpu-policy); None: its default
WATCHED = {"watched": (None, "idle"), "watched_normal": (None, "normal"), "watched_per_sample": (0.0, "idle")}
ROOT = Path(__file__).resolve().parents[1]
RIG = "hust"
CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _cpu_s(pid: int) -> float | None:
    """User + system CPU seconds of process ``pid``, or None once it has gone."""
    try:
        fields = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def start_view(port: int, domain_id: int, batch_period: float | None, cpu_policy: str) -> subprocess.Popen[bytes]:
    """``scripts/live_view.py`` on ``domain_id`` under sim time, listening on ``port``."""
    command = [sys.executable, str(ROOT / "scripts" / "live_view.py"), "--address", str(port), "--domain",
               str(domain_id), "--sim-time", "--cpu-policy", cpu_policy]
    if batch_period is not None:
        command += ["--batch-period", str(batch_period)]
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def stop_view(view: subprocess.Popen[bytes]) -> None:
    view.send_signal(signal.SIGINT)
    try:
        view.wait(timeout=30)
    except subprocess.TimeoutExpired:
        view.kill()
        view.wait()


def _launched_view_pid() -> int | None:
    """The pid of the live view that run_experiment's launcher started, or None."""
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and b"sys.argv[0] = 'live_view'" in (entry / "cmdline").read_bytes():
                return int(entry.name)
        except OSError:
            continue
    return None


class CpuSampler(threading.Thread):
    """The CPU seconds of the launched live view, sampled every second while the run lasts."""

    def __init__(self) -> None:
        super().__init__(daemon=True)
        self.samples: list[tuple[float, float]] = []  # (monotonic s, CPU s)
        self.stop = threading.Event()

    def run(self) -> None:
        pid = None
        while not self.stop.wait(1.0):
            pid = pid or _launched_view_pid()
            cpu = _cpu_s(pid) if pid else None
            if cpu is not None:
                self.samples.append((time.monotonic(), cpu))

    def share(self) -> float | None:
        """CPU share of a core over the second half of the samples (None with fewer than 4)."""
        if len(self.samples) < 4:
            return None
        (t0, c0), (t1, c1) = self.samples[len(self.samples) // 2], self.samples[-1]
        return (c1 - c0) / (t1 - t0)


class Watcher(threading.Thread):
    """A Foxglove client subscribed to every channel the view advertises, counting what it receives."""

    def __init__(self, port: int, pid: int) -> None:
        super().__init__(daemon=True)
        self.port, self.pid, self.messages, self.bytes = port, pid, 0, 0
        self.cpu_first: float | None = None  # the view's CPU seconds at the first message (start-up excluded)
        self.cpu_s = 0.0
        self.stop = threading.Event()

    def run(self) -> None:
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))  # this thread only (Linux: 0 is the caller)
        asyncio.run(self._watch())

    async def _watch(self) -> None:
        import websockets

        while not self.stop.is_set():
            try:
                ws = await websockets.connect(f"ws://127.0.0.1:{self.port}", subprotocols=["foxglove.sdk.v1"])
                break
            except OSError:
                await asyncio.sleep(0.2)
        else:
            return
        subscribed: set[int] = set()
        async with ws:
            while not self.stop.is_set():
                try:
                    frame = await asyncio.wait_for(ws.recv(), 1.0)
                except TimeoutError:
                    self.cpu_s = _cpu_s(self.pid) or self.cpu_s
                    continue
                except websockets.ConnectionClosed:
                    return
                if isinstance(frame, str) and json.loads(frame)["op"] == "advertise":
                    new = [c["id"] for c in json.loads(frame)["channels"] if c["id"] not in subscribed]
                    subscribed.update(new)
                    await ws.send(json.dumps({"op": "subscribe",
                                              "subscriptions": [{"id": c, "channelId": c} for c in new]}))
                elif isinstance(frame, bytes) and frame[0] == 1:
                    self.messages += 1
                    self.bytes += len(frame)
                    if self.cpu_first is None:
                        self.cpu_first = _cpu_s(self.pid)
                    if self.messages % 5000 == 0:
                        self.cpu_s = _cpu_s(self.pid) or self.cpu_s


def one_run(case: str, duration: float) -> dict[str, Any]:
    controller, reference = RIGS[RIG]
    port = _free_port()
    view = watcher = None
    with tempfile.TemporaryDirectory() as out, pick_free_domain() as lease:
        spec = ExperimentSpec(rig=RIG, controller=controller, reference=reference, duration=duration,
                              out=Path(out) / "run", realtime=True, domain_id=lease.domain_id,
                              live_view=str(port) if case == "idle" else "")
        if case in WATCHED:
            view = start_view(port, lease.domain_id, *WATCHED[case])
            watcher = Watcher(port, view.pid)
            watcher.start()
        sampler = CpuSampler() if case == "idle" else None
        if sampler is not None:
            sampler.start()
        started = time.perf_counter()
        try:
            metrics = realtime_run(spec, None)
        finally:
            wall = time.perf_counter() - started
            if sampler is not None:
                sampler.stop.set()
                sampler.join(timeout=10)
            if watcher is not None and view is not None:
                watcher.cpu_s = _cpu_s(view.pid) or watcher.cpu_s  # at the graph's end
                watcher.stop.set()
                watcher.join(timeout=10)
                stop_view(view)
    figures = {k: metrics.get(k) for k in FIGURES}
    figures.update({"case": case, "completed": metrics["completed"], "wall_s": round(wall, 1),
                    "load_average": list(os.getloadavg())})
    if sampler is not None:
        share = sampler.share()
        figures["live_view_idle_cpu_share"] = None if share is None else round(share, 4)
    if watcher is not None:
        serving = watcher.cpu_s - (watcher.cpu_first or 0.0)  # CPU while serving, start-up excluded
        figures.update({"messages_received": watcher.messages, "bytes_received": watcher.bytes,
                        "live_view_cpu_s": round(serving, 2),
                        "live_view_cpu_us_per_message": round(1e6 * serving / max(1, watcher.messages - 1), 1)})
    return figures


def describe(run: dict[str, Any]) -> str:
    """One line of a run's figures."""
    line = (f"on time {100 * (run['commands_on_time_share'] or 0):.2f} %, latency p50 {run['command_latency_p50_ms']} "
            f"p99 {run['command_latency_p99_ms']} max {run['command_latency_max_ms']} ms, late samples "
            f"{run['samples_late']}, load {run['load_average'][0]:.1f}")
    if run["case"] in WATCHED:
        line += (f"; client got {run['messages_received']} messages, view CPU {run['live_view_cpu_s']} s "
                 f"({run['live_view_cpu_us_per_message']} us/message)")
    elif run["case"] == "idle":
        line += f"; idle view CPU {100 * (run['live_view_idle_cpu_share'] or 0):.2f} % of a core"
    return line


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=30.0, help="seconds per run")
    parser.add_argument("--rounds", type=int, default=2, help="rounds of the cases, alternated")
    parser.add_argument("--cases", default=",".join(CASES), help=f"cases to alternate, of {', '.join(CASES)}")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    cases = [c.strip() for c in args.cases.split(",") if c.strip()]
    if not cases or not set(cases) <= set(CASES):
        parser.error(f"--cases must name some of {', '.join(CASES)}, got {args.cases!r}")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    runs = []
    for round_index in range(args.rounds):
        for case in cases:
            run = one_run(case, args.duration)
            run["round"] = round_index
            runs.append(run)
            print(f"round {round_index} {case:18s}: {describe(run)}", flush=True)
    write_figures({"benchmark": "live_view", "rig": RIG, "duration_s": args.duration,
                   "machine": machine_description(), "runs": runs}, args.out)


if __name__ == "__main__":
    main()
