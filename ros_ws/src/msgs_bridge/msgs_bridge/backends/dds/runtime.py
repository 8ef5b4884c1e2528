"""Process-wide state of the dds backend: ``init``, ``shutdown``, ``ok`` and the executor's ``spin``.

As in rclpy, ``init`` keeps the process's ROS arguments (``--ros-args ...``) for every node. SIGINT
raises ``KeyboardInterrupt`` as usual, and SIGTERM :class:`ExternalShutdownException`, in the main
thread, as the rclpy backend has it (``msgs_bridge.backends.rclpy_backend``): the node's ``finally``
then runs on a valid context (safe state, last words, bag closed) and shuts it down. A handler that
shut the context down itself did so under whatever the main thread was doing, and a publish or a
take in progress failed with ``DDSException: PRECONDITION_NOT_MET`` and a traceback.
"""

from __future__ import annotations

import signal
import sys
import threading
from typing import TYPE_CHECKING, Any

from msgs_bridge.backends import signals
from msgs_bridge.backends.dds.context import Context
from msgs_bridge.ros_args import RosArgs, parse_ros_args

if TYPE_CHECKING:
    from msgs_bridge.backends.dds.node import Node


class ExternalShutdownException(Exception):
    """The context was shut down (SIGTERM or another thread) while spinning."""


# A process that spins in the background while its main thread runs a fixed-step loop hands the GIL
# between the two threads at most this long after one asks (Python's default, 5 ms, is four
# control periods of a 1 kHz rig).
GIL_SWITCH_INTERVAL_S = 1e-4

# The longest a spinning main thread waits in DDS before Python's signal handlers get to run.
SPIN_WAKE_S = 0.1

_lock = threading.RLock()
_context: Context | None = None
_args: RosArgs | None = None
_nodes: list[Node] = []
_shutdown = threading.Event()
_initialised = False


def init(args: list[str] | None = None, *, domain_id: int | None = None,
         signal_handler_options: Any = None) -> None:
    """Start the ROS client library for this process (idempotent errors as in rclpy)."""
    global _context, _args, _initialised
    with _lock:
        if _initialised and not _shutdown.is_set():
            raise RuntimeError("msgs_bridge.init() was already called and not shut down")
        parsed = parse_ros_args(list(sys.argv[1:] if args is None else args[1:]))
        context = Context(domain_id)  # raises before any state changes on a bad domain or config
        _args, _context = parsed, context
        _shutdown.clear()
        _initialised = True
    if threading.current_thread() is threading.main_thread() and signal_handler_options is not False:
        signal.signal(signal.SIGTERM, _on_sigterm)
        signals.install()  # neither signal raises inside a take or a spin's delivery (backends/signals.py)


def _on_sigterm(_signum: int, _frame: Any) -> None:
    raise ExternalShutdownException("SIGTERM")


def global_args() -> RosArgs | None:
    return _args


def default_context() -> Context:
    if _context is None or _shutdown.is_set():
        raise RuntimeError("msgs_bridge.init() must be called before creating a node")
    return _context


def register_node(node: Node) -> None:
    with _lock:
        _nodes.append(node)


def unregister_node(node: Node) -> None:
    with _lock:
        if node in _nodes:
            _nodes.remove(node)


def ok() -> bool:
    return _initialised and not _shutdown.is_set()


def shutdown() -> None:
    """Shut the context down: wake every spinning node, withdraw the nodes, delete the participant."""
    if not _initialised or _shutdown.is_set():
        raise RuntimeError("msgs_bridge.shutdown() called on a context that is not running")
    _shutdown.set()
    with _lock:
        for node in list(_nodes):
            node.wake()
        _nodes.clear()
        if _context is not None:
            _context.shutdown()


def try_shutdown() -> None:
    """Shut down unless already shut down (rclpy's ``try_shutdown``)."""
    if ok():
        shutdown()


def spin_once(node: Node, *, timeout_sec: float | None = None) -> None:
    """Wait up to ``timeout_sec`` and run what is ready; a signal meanwhile is raised after it (backends/signals.py)."""
    if not ok():
        raise ExternalShutdownException()
    signals.delivering(node.spin_some, timeout_sec)


def spin(node: Node) -> None:
    """Run the node's callbacks until shutdown; raise ExternalShutdownException when shut down.

    A signal is raised between two spin steps, never inside one: what a step took, it delivers."""
    while ok():
        signals.delivering(node.spin_some, SPIN_WAKE_S)
    raise ExternalShutdownException()


def spin_in_background(node: Node) -> threading.Thread:
    """Spin ``node`` in a daemon thread (for processes whose main thread runs a fixed-step loop)."""

    def run() -> None:
        try:
            spin(node)
        except ExternalShutdownException:
            pass

    sys.setswitchinterval(GIL_SWITCH_INTERVAL_S)
    thread = threading.Thread(target=run, name=f"spin-{node.get_name()}", daemon=True)
    thread.start()
    return thread
