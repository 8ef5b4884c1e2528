"""The signal gate (msgs_bridge/backends/signals.py): SIGINT and SIGTERM are raised between spin steps.

The gate's rules are tested in child processes that signal themselves (real signals, no middleware);
the spin of the dds backend in a child node that is signalled from inside a callback. The rclpy
backend's spin is tested with the same child in tests/ros2/test_rclpy_backend.py.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

HERE = Path(__file__).parent
MESSAGES = 2000
SIGNALLED_AT = 500  # the message whose callback sends SIGINT; the dds backend takes 256 per read

GATE_CHILD_PREAMBLE = """
import json, os, signal, time
from msgs_bridge.backends import signals
signals.install()
events = []
def step(*kills, pause_s=0.0):
    for kill in kills:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(pause_s)
        events.append("after kill")
    events.append("step ended")
"""


def run_gate_child(body: str) -> list[str]:
    """Run ``body`` after :data:`GATE_CHILD_PREAMBLE` in a fresh interpreter; the events it printed."""
    code = GATE_CHILD_PREAMBLE + textwrap.dedent(body) + "\nprint(json.dumps(events))\n"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1])


def test_a_signal_during_a_spin_step_is_raised_once_the_step_has_ended() -> None:
    events = run_gate_child("""
        try:
            signals.delivering(step, 1)
        except KeyboardInterrupt:
            events.append("interrupted")
    """)
    assert events == ["after kill", "step ended", "interrupted"]


def test_two_signals_close_together_are_both_held() -> None:
    """As when ros2 launch forwards the Ctrl-C that the terminal already sent to the node."""
    events = run_gate_child("""
        try:
            signals.delivering(step, 1, 2, pause_s=0.05)
        except KeyboardInterrupt:
            events.append("interrupted")
    """)
    assert events == ["after kill", "after kill", "step ended", "interrupted"]


def test_a_step_that_holds_a_signal_past_the_limit_is_interrupted_by_the_next() -> None:
    events = run_gate_child("""
        try:
            signals.delivering(step, 1, 2, pause_s=signals.HOLD_LIMIT_S + 0.2)
        except KeyboardInterrupt:
            events.append("interrupted")
    """)
    assert events == ["after kill", "interrupted"]


def test_a_c_call_is_never_interrupted() -> None:
    events = run_gate_child("""
        try:
            signals.held(lambda: step(1, 2, 3, pause_s=signals.HOLD_LIMIT_S + 0.2))
        except KeyboardInterrupt:
            events.append("interrupted")
    """)
    assert events == ["after kill", "after kill", "after kill", "step ended", "interrupted"]


def test_outside_a_step_a_signal_is_raised_at_once() -> None:
    events = run_gate_child("""
        try:
            step(1, pause_s=0.5)
        except KeyboardInterrupt:
            events.append("interrupted")
    """)
    assert events == ["interrupted"]


def signalled_child(env: dict[str, str], python: str = sys.executable) -> dict[str, int]:
    """Run signal_in_callback_child.py in ``env``; its counts."""
    result = subprocess.run([python, str(HERE / "signal_in_callback_child.py"), str(MESSAGES), str(SIGNALLED_AT)],
                            env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(importlib.util.find_spec("cyclonedds") is None or importlib.util.find_spec("rclpy") is not None,
                    reason="needs the dds backend (cyclonedds, no rclpy)")
def test_a_sigint_from_a_callback_loses_no_message_of_the_dds_spin() -> None:
    """Before the gate, the dds backend's spin lost the signalled message and the rest of its read (1988 of 2000
    counted): the KeyboardInterrupt came out of the callback, in the middle of a batch of taken samples."""
    env = {**os.environ, "MSGS_BRIDGE_BACKEND": "dds", "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "ROS_DOMAIN_ID": str(40 + os.getpid() % 50)}
    counts = signalled_child(env)
    assert counts["at_interrupt"] > SIGNALLED_AT, counts  # the signalled callback ended before the interrupt
    assert counts["counted"] == counts["distinct"] == MESSAGES, counts
