"""Simulated time and the lock-step handshake between a plant and its controller.

Two modes (``docs/interfaces.md``): *realtime*, where the plant steps on absolute wall-clock
deadlines, and *lockstep*, where the plant publishes sample k (and ``/clock`` = t_k), waits up
to a timeout for the controller's k-th command, then integrates one period. Commands carry no
stamp (they are ``Float64MultiArray`` as ros2_control takes them), so the plant counts them: the
controller sends exactly one command per complete sample. Only one sample is ever in flight, so
with reliable QoS a lock-step run is deterministic.
"""

from __future__ import annotations

import os
import struct
import threading
import time
from collections.abc import Mapping
from typing import Any

from msgs_bridge.errors import ParameterError


class Mailbox:
    """The latest value received on a topic, with a count of how many came, for a waiting loop."""

    def __init__(self) -> None:
        self._changed = threading.Condition()
        self.count = 0
        self.value: Any = None
        self._last_put = time.monotonic()

    def put(self, value: Any) -> None:
        with self._changed:
            self.value = value
            self.count += 1
            self._last_put = time.monotonic()
            self._changed.notify_all()

    def silent_for(self) -> float:
        """Seconds (wall) since the last value arrived."""
        return time.monotonic() - self._last_put

    def wait_for_count(self, count: int, timeout_s: float) -> bool:
        """Wait until ``count`` values have arrived; False when ``timeout_s`` passes first."""
        with self._changed:
            return self._changed.wait_for(lambda: self.count >= count, timeout_s)


class Pacer:
    """Absolute-deadline pacing of a fixed-step loop on the monotonic clock (no drift, no timers).

    It sleeps to each deadline and never busy-waits: on a 2-core machine a spinning loop would take a
    core from the controller and recorder processes, and in Python it would hold the GIL that the
    node's subscription thread needs. Linux's high-resolution timers wake it within about 0.1 ms.
    Deadlines are ``start + t`` for a loop time ``t`` (k T, or a rig's true tick time).
    """

    def __init__(self, period_s: float, lateness_tolerance: float = 0.5) -> None:
        self.period_ns = round(period_s * 1e9)
        self._tolerance_ns = round(self.period_ns * lateness_tolerance)
        self.start_ns = time.monotonic_ns()
        self.missed = 0

    def restart(self) -> None:
        """Start the clock now (after set-up), so that the first deadline is not already past."""
        self.start_ns = time.monotonic_ns()

    def elapsed_s(self) -> float:
        """Wall time since the pacer started (s)."""
        return (time.monotonic_ns() - self.start_ns) / 1e9

    def deadline_ns(self, t_s: float) -> int:
        """Monotonic deadline (ns) of loop time ``t_s``."""
        return self.start_ns + round(t_s * 1e9)

    def loop_time_s(self, monotonic_ns: int) -> float:
        """Loop time (s) of a monotonic instant."""
        return (monotonic_ns - self.start_ns) / 1e9

    @staticmethod
    def sleep_until(deadline_ns: int, spin_ns: int = 0) -> int:
        """Sleep until ``deadline_ns``; return how late the wake-up was (ns).

        ``spin_ns`` > 0 sleeps only to that long before the deadline and busy-waits the rest (the
        replay player, which has a core to itself at SCHED_FIFO); the plant's loop never spins.
        """
        remaining = deadline_ns - spin_ns - time.monotonic_ns()
        if remaining > 0:
            time.sleep(remaining / 1e9)
        now = time.monotonic_ns()
        while now < deadline_ns and spin_ns:
            now = time.monotonic_ns()
        return now - deadline_ns

    def wait_for_step(self, k: int) -> int:
        """Sleep until step ``k``'s deadline; return its lateness in ns (counted as missed if too late)."""
        lateness = self.sleep_until(self.start_ns + k * self.period_ns)
        if lateness > self._tolerance_ns:
            self.missed += 1
        return lateness


def step_time_ns(k: int, period_s: float) -> int:
    """Simulated time of sample ``k`` in integer nanoseconds (no float accumulation)."""
    return round(k * period_s * 1e9)


def fifo_threads(priority: int, what: str = "cpu_priority", pid: int | None = None) -> dict[int, tuple[int, int]]:
    """Every thread of this process (or of process ``pid``; the DDS threads too) at SCHED_FIFO ``priority``;
    their old policies.

    ParameterError naming ``what`` when the process may not (no CAP_SYS_NICE); threads already
    changed are given back first. ``restore_threads`` undoes it.
    """
    previous: dict[int, tuple[int, int]] = {}
    try:
        for task in map(int, os.listdir(f"/proc/{'self' if pid is None else pid}/task")):
            previous[task] = (os.sched_getscheduler(task), os.sched_getparam(task).sched_priority)
            os.sched_setscheduler(task, os.SCHED_FIFO, os.sched_param(priority))
    except (OSError, AttributeError) as exc:
        restore_threads(previous)
        raise ParameterError(f"{what} = {priority}: cannot set SCHED_FIFO ({exc}); run with CAP_SYS_NICE "
                             f"or set {what} to 0") from None
    return previous


def idle_threads(what: str = "cpu_policy") -> int:
    """Every thread of this process at SCHED_IDLE (threads it starts later inherit it); how many.

    A SCHED_IDLE thread runs only on a core that nothing else wants (sched(7)), so an observer of a
    realtime graph (the live view) takes only the CPU the rig's processes leave. Any process may lower
    itself to it; ParameterError naming ``what`` if the kernel refuses.
    """
    tasks = list(map(int, os.listdir("/proc/self/task")))
    try:
        for task in tasks:
            os.sched_setscheduler(task, os.SCHED_IDLE, os.sched_param(0))
    except ProcessLookupError:
        pass  # a thread ended between the listing and the call
    except (OSError, AttributeError) as exc:
        raise ParameterError(f"{what} = idle: cannot set SCHED_IDLE ({exc}); set {what} to normal") from None
    return len(tasks)


# The kernel's PM QoS CPU wake-up latency request (Documentation/power/pm_qos_interface.rst).
CPU_DMA_LATENCY = "/dev/cpu_dma_latency"


def hold_cpu_wakeup_latency(microseconds: int, what: str = "cpu_wakeup_latency_us") -> int:
    """Ask the kernel to keep every CPU's wake-up latency at most ``microseconds``; returns the request's fd.

    The request lasts while the descriptor is open (close it, or end the process, to drop it). 0
    keeps idle CPUs in their polling idle state instead of halting, so that a thread woken by a
    message starts at once rather than after the CPU's exit from a halt (on a VM: a trip through
    the hypervisor). cyclictest makes the same request by default. It costs power, and on a VM host
    CPU time while the guest is idle. ParameterError naming ``what`` when the process may not
    (root, or write access to the device).
    """
    try:
        fd = os.open(CPU_DMA_LATENCY, os.O_WRONLY)
    except OSError as exc:
        raise ParameterError(f"{what} = {microseconds}: cannot open {CPU_DMA_LATENCY} ({exc.strerror}); "
                             f"run as root or set {what} to -1") from None
    try:
        os.write(fd, struct.pack("i", microseconds))
    except OSError as exc:
        os.close(fd)
        raise ParameterError(f"{what} = {microseconds}: {CPU_DMA_LATENCY} refused it ({exc.strerror})") from None
    return fd


def restore_threads(previous: Mapping[int, tuple[int, int]]) -> None:
    """Give threads back the scheduling policies :func:`fifo_threads` returned."""
    for task, (policy, priority) in previous.items():
        try:
            os.sched_setscheduler(task, policy, os.sched_param(priority))
        except OSError:
            pass  # the thread has ended
