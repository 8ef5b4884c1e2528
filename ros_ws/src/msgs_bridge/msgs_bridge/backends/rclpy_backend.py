"""The rclpy backend: the real rclpy of a ROS 2 Jazzy install, with the dds backend's shutdown semantics.

Every name is rclpy's own except ``get_message`` (rosidl's lookup by ``pkg/msg/Type``) and
``spin_in_background``, which the dds backend also offers. Two differences from plain rclpy, both
so that a node under rclpy ends as it does under the dds backend (tested in ``tests/ros2``):

- ``init`` installs no rclpy signal handlers. rclpy's own shut the context down inside the signal,
  so a node's last words (the recorder's count of messages, the plant's safe state) and the closing
  of its bag would go to an invalid context ("Failed to publish log message to rosout"). Here SIGINT
  raises ``KeyboardInterrupt`` (Python's default) and SIGTERM ``ExternalShutdownException`` in the
  main thread; the node's ``finally`` runs with a valid context and then shuts it down.
- ``spin`` and ``spin_once`` raise those between two executor steps, never inside one (the gate of
  :mod:`msgs_bridge.backends.signals`, as under the dds backend): a step takes a message and then
  runs its callback, and a signal raised in between lost the message.
- ``spin`` wakes every :data:`SPIN_WAKE_S` so that those Python handlers run even when no message
  arrives (a wait in rcl holds the main thread otherwise, and the signal would only be seen at the
  next message).

And one so that ``destroy_node`` is safe with a node spinning in the background, as it is under the
dds backend: :class:`Node` stops and joins the thread :func:`spin_in_background` started for it
before rclpy destroys its entities. rclpy's executor would otherwise build its next wait set from
entities being destroyed and die with ``InvalidHandle: cannot use Destroyable because destruction
was requested`` in the spin thread (seen in CI on every node that ends while spinning in the
background: plant, replay, probes).
"""

from __future__ import annotations

import signal
import sys
import threading
from typing import Any

import rclpy  # type: ignore[import-not-found]
from rcl_interfaces.msg import ParameterDescriptor  # type: ignore[import-not-found]
from rclpy.clock import Clock, ClockType  # type: ignore[import-not-found]
from rclpy.duration import Duration  # type: ignore[import-not-found]
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor  # type: ignore[import-not-found]
from rclpy.node import Node as RclpyNode  # type: ignore[import-not-found]
from rclpy.parameter import Parameter  # type: ignore[import-not-found]
from rclpy.qos import (  # type: ignore[import-not-found]
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_parameter_events,
    qos_profile_sensor_data,
    qos_profile_system_default,
)
from rclpy.signals import SignalHandlerOptions  # type: ignore[import-not-found]
from rclpy.time import Time  # type: ignore[import-not-found]
from rosidl_runtime_py.utilities import get_message  # type: ignore[import-not-found]

from msgs_bridge.backends import signals

# A process that spins in the background while its main thread runs a fixed-step loop hands the GIL
# between the two threads at most this long after one asks (Python's default, 5 ms, is four
# control periods of a 1 kHz rig).
GIL_SWITCH_INTERVAL_S = 1e-4

# The longest a spinning main thread waits in rcl before Python's signal handlers get to run.
SPIN_WAKE_S = 0.1

BACKEND = "rclpy"
SPIN_JOIN_S = 2.0  # at shutdown, how long to wait for a background spin thread to leave rcl
ok = rclpy.ok
_background: list[_BackgroundSpin] = []
qos_profile_default = QoSProfile(depth=10)
qos_profile_clock = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)


def init(args: list[str] | None = None, *, context: Any = None, domain_id: int | None = None,
         signal_handler_options: Any = None) -> None:
    """``rclpy.init`` without rclpy's signal handlers (see the module docstring); ours in the main thread.

    (An RMW that is not installed is refused before rclpy is imported: :mod:`msgs_bridge.rmw`.)
    """
    rclpy.init(args=args, context=context, domain_id=domain_id,
               signal_handler_options=SignalHandlerOptions.NO if signal_handler_options is None
               else signal_handler_options)
    if threading.current_thread() is threading.main_thread() and signal_handler_options is None:
        signal.signal(signal.SIGTERM, _raise_external_shutdown)
        signals.install()


def _raise_external_shutdown(_signum: int, _frame: Any) -> None:
    raise ExternalShutdownException("SIGTERM")


def spin(node: RclpyNode, executor: Any = None) -> None:
    """``rclpy.spin``, waking every :data:`SPIN_WAKE_S` so that a signal is handled without traffic."""
    executor = rclpy.get_global_executor() if executor is None else executor
    executor.add_node(node)
    try:
        while executor.context.ok():
            signals.delivering(executor.spin_once, timeout_sec=SPIN_WAKE_S)
    finally:
        executor.remove_node(node)


def spin_once(node: RclpyNode, *, executor: Any = None, timeout_sec: float | None = None) -> None:
    """``rclpy.spin_once``; a signal that comes meanwhile is raised once its callback has run."""
    signals.delivering(rclpy.spin_once, node, executor=executor, timeout_sec=timeout_sec)


class _BackgroundSpin:
    """One node spun by its own executor in a daemon thread until :meth:`stop` or shutdown."""

    def __init__(self, node: RclpyNode) -> None:
        self.node = node
        self._stopping = threading.Event()
        self._executor = SingleThreadedExecutor(context=node.context)
        self._executor.add_node(node)
        self.thread = threading.Thread(target=self._run, name=f"spin-{node.get_name()}", daemon=True)

    def _run(self) -> None:
        try:
            while not self._stopping.is_set() and self._executor.context.ok():
                self._executor.spin_once(timeout_sec=SPIN_WAKE_S)
        except ExternalShutdownException:
            pass

    def stop(self) -> None:
        """Leave the executor's wait at once (its guard condition), wait for the thread to end, and shut the
        executor down while the context is valid.

        An executor that is never shut down destroys its guard conditions when it is collected: after
        ``shutdown`` that printed ``Exception ignored in: Executor.__del__ ... InvalidHandle`` at the exit of a
        node that spun in the background (tests/ros2/test_discovery_matrix.py's probes, 6 runs in 8 on 25 Dec)."""
        self._stopping.set()
        if self._executor.context.ok():
            self._executor.wake()
        if self.thread is not threading.current_thread():
            self.thread.join(SPIN_JOIN_S)
        self._executor.remove_node(self.node)
        if self._executor.context.ok() and not self.thread.is_alive():
            self._executor.shutdown(timeout_sec=SPIN_JOIN_S)


class Node(RclpyNode):
    """rclpy's ``Node``, whose ``destroy_node`` first stops a background spin of it (module docstring)."""

    def destroy_node(self) -> None:
        for spin in [spin for spin in _background if spin.node is self]:
            _background.remove(spin)
            spin.stop()
        super().destroy_node()


def spin_in_background(node: RclpyNode) -> threading.Thread:
    """Spin ``node`` in a daemon thread, ending quietly at ``destroy_node`` or shutdown."""
    sys.setswitchinterval(GIL_SWITCH_INTERVAL_S)
    spin = _BackgroundSpin(node)
    _background.append(spin)
    spin.thread.start()
    return spin.thread


def shutdown(*, context: Any = None) -> None:
    """``rclpy.shutdown``, then wait for the background spin threads to return.

    A daemon thread still inside rcl's wait when the interpreter exits can abort the process
    ("terminate called without an active exception", SIGABRT) after the node finished cleanly.
    """
    rclpy.shutdown(context=context)
    _join_background()


def try_shutdown(*, context: Any = None) -> None:
    """``rclpy.try_shutdown`` (no error when already shut down), then as :func:`shutdown`."""
    rclpy.try_shutdown(context=context)
    _join_background()


def _join_background() -> None:
    while _background:
        spin = _background.pop()
        if spin.thread is not threading.current_thread():
            spin.thread.join(SPIN_JOIN_S)


__all__ = [
    "BACKEND", "Clock", "ClockType", "DurabilityPolicy", "Duration", "ExternalShutdownException",
    "HistoryPolicy", "LivelinessPolicy", "Node", "Parameter", "ParameterDescriptor", "QoSProfile",
    "ReliabilityPolicy", "Time", "get_message", "init", "ok", "qos_profile_clock", "qos_profile_default",
    "qos_profile_parameter_events", "qos_profile_sensor_data", "qos_profile_system_default", "shutdown",
    "spin", "spin_in_background", "spin_once", "try_shutdown",
]
