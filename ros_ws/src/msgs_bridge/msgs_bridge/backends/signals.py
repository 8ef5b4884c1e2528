"""SIGINT and SIGTERM wait while the main thread delivers a message or runs Python from C.

Python runs a signal's handler at the next bytecode of the main thread, wherever that is. Two places
must not be cut short by the ``KeyboardInterrupt`` (SIGINT) or ``ExternalShutdownException`` (SIGTERM)
that the handlers raise:

- **cyclonedds calls that run Python from C.** cyclonedds' take and built-in topic reads build
  Python objects (each sample's ``SampleInfo``, each discovered endpoint) from C. A Ctrl-C during a
  take raised inside one of those constructors: the call failed with ``Exception: Sampleinfo errored.``
  or ``Callfunc endpoint constructor errored.`` (a traceback and exit 1 instead of a node's clean way
  out, 10 recorders in 30 at a 1 ms graph search), and at times the process died of SIGSEGV.
- **A spin's delivery.** A spin takes samples from the readers and then runs their callbacks; a
  signal raised in between, or inside a callback, lost what was taken and not yet handled. A recorder
  that was behind when it was stopped lost one message in the middle of its bag (rclpy: 1 in 20 000,
  4 runs in 33 of ``tests/ros2/test_rclpy_backend.py``'s burst) or the rest of a taken batch (dds).

:func:`install` (called by ``init`` in the main thread, under either backend) puts a gate in front of
the process's SIGINT and SIGTERM handlers. :func:`held` runs a C call with the gate closed, and
:func:`delivering` a spin step: a signal that arrives then is kept, and its handler runs right after
the call returns. So that a callback that never returns can still be stopped, a further signal that
comes :data:`HOLD_LIMIT_S` or more after the kept one, while only a spin step holds the gate, runs its
handler at once. The gate costs two integer updates per call; other threads pass straight through
(Python runs handlers in the main thread only).
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

GATED_SIGNALS = (signal.SIGINT, signal.SIGTERM)
HOLD_LIMIT_S = 1.0  # a signal held this long by a callback that has not returned lets the next one through
_MAIN_THREAD_ID = threading.main_thread().ident
Result = TypeVar("Result")
Handler = Callable[[int, Any], Any]


class _Gate:
    """How deep the main thread is in gated calls (and in C ones), and the first signal that came meanwhile."""

    depth = 0
    c_depth = 0
    pending: tuple[Handler, int, float] | None = None


def install() -> None:
    """Gate the present Python handlers of SIGINT and SIGTERM (main thread only; idempotent)."""
    if threading.get_ident() != _MAIN_THREAD_ID:
        return
    for signum in GATED_SIGNALS:
        handler = signal.getsignal(signum)
        if callable(handler) and not getattr(handler, "gated", False):
            signal.signal(signum, _gated(handler))


def _gated(handler: Handler) -> Handler:
    def gate(signum: int, frame: Any) -> Any:
        if not _Gate.depth:
            return handler(signum, frame)
        now = time.monotonic()
        if _Gate.pending is None:
            _Gate.pending = (handler, signum, now)
        elif not _Gate.c_depth and now - _Gate.pending[2] >= HOLD_LIMIT_S:
            _Gate.pending = None
            return handler(signum, frame)
        return None

    gate.gated = True  # type: ignore[attr-defined]
    return gate


def held(call: Callable[..., Result], *args: Any) -> Result:
    """``call(*args)``, a C call, with the gate closed in the main thread; then the handler of a signal that came."""
    if threading.get_ident() != _MAIN_THREAD_ID:
        return call(*args)
    _Gate.c_depth += 1
    try:
        return delivering(call, *args)
    finally:
        _Gate.c_depth -= 1


def delivering(call: Callable[..., Result], *args: Any, **kwargs: Any) -> Result:
    """``call(*args, **kwargs)``, a spin step, with the gate closed in the main thread; then a kept signal's handler."""
    if threading.get_ident() != _MAIN_THREAD_ID:
        return call(*args, **kwargs)
    _Gate.depth += 1
    try:
        return call(*args, **kwargs)
    finally:
        _Gate.depth -= 1
        if _Gate.depth == 0 and _Gate.pending is not None:
            handler, signum, _since = _Gate.pending
            _Gate.pending = None
            handler(signum, None)
