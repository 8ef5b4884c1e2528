"""The rclpy backend is a full backend: every rig's lock-step run under rclpy gives the dds backend's bag.

Each case runs ``scripts/run_experiment.py`` twice on its own domain, as a user would: once in the
project's venv with ``MSGS_BRIDGE_BACKEND=dds``, once in the ROS 2 environment with
``MSGS_BRIDGE_BACKEND=rclpy`` (every node an rclpy node, under each RMW). Lock-step makes both
deterministic, so every recorded message of every topic (sensors, reference, commands, ground truth,
the laws' signals, /clock) must be the same bytes in the same order, and the metrics equal. (Log
times are the recorder's /clock at reception, which may be one period apart for a message sent
ahead of its tick, such as the reference, under either backend; the stamps inside are compared.)
``/diagnostics`` carries wall-clock figures (loop timing) and is compared by count only.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from msgs_bridge.bags import open_bag
from msgs_bridge.interfaces import rig_interface
from msgs_bridge.messages import deserialize
from msgs_bridge.runs import load_run
from tests.ros2.cases import CASES, assert_same_run, final_diagnostics, recorded, run_args
from tests.ros2.conftest import Ros2, stop

HERE = Path(__file__).resolve().parent


def rclpy_run(ros2: Ros2, rig: str, out: Path, *options: str, extra_env: dict[str, str] | None = None) -> None:
    """``scripts/run_experiment.py`` of the rig's case (plus ``options``) with every node under rclpy."""
    result = ros2.run(["python", *run_args(rig, out), *options], timeout=600, check=False,
                      extra_env={"MSGS_BRIDGE_BACKEND": "rclpy", **(extra_env or {})})
    assert result.returncode == 0, result.stderr[-4000:]
    assert_clean(result.stderr)


def assert_clean(stderr: str) -> None:
    """No traceback, and no log line that rclpy could not publish (a node's last words at shutdown)."""
    assert "Traceback" not in stderr, stderr[-4000:]
    assert "Failed to publish log message" not in stderr, stderr[-4000:]


@pytest.mark.parametrize("rig", list(CASES))
def test_a_lockstep_run_under_rclpy_records_the_dds_backends_bag(ros2: Ros2, rig: str, dds_runs: dict[str, Path],
                                                                  tmp_path: Path) -> None:
    out = tmp_path / "run"
    rclpy_run(ros2, rig, out)
    assert_same_run(out, dds_runs[rig])
    assert open_bag(out / "bag").run_metadata["rig"] == rig


@pytest.mark.parametrize("rig", list(CASES))
def test_a_realtime_run_under_rclpy_records_every_sample_and_is_evaluated(ros2: Ros2, rig: str,
                                                                          dds_runs: dict[str, Path],
                                                                          tmp_path: Path) -> None:
    """Realtime is not deterministic (wall-clock arrival of each command), so its bag is compared by shape:
    the plant never skips a sample, so each sensor topic holds one message per step of the plant's final
    /diagnostics, the same topics as the lock-step run, and it evaluates to the same metrics."""
    out = tmp_path / "run"
    rclpy_run(ros2, rig, out, "--realtime")
    ours, lockstep = recorded(out / "bag"), recorded(dds_runs[rig] / "bag")
    assert sorted(ours) == sorted(lockstep)
    steps = int(final_diagnostics(out / "bag")["steps"])
    interface = rig_interface(rig)
    for relative in [group.topic for group in interface.sensor_groups] + [interface.ground_truth.topic]:
        topic = f"/{rig}/{relative}"
        assert len(ours[topic]) == steps, f"{topic}: {len(ours[topic])} of {steps}; {missing_samples(out, topic)}"
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["bag_complete"] is True
    assert set(json.loads((dds_runs[rig] / "metrics.json").read_text())) <= set(metrics)


BURST = 20_000  # messages: rclpy's executor takes them well after the publisher has sent them


def test_a_recorder_stopped_while_behind_records_what_its_readers_hold(ros2_cyclone: Ros2, tmp_path: Path) -> None:
    """A run stops its recorder once the plant's last samples are acknowledged, that is in the recorder's reader
    queues; a recorder behind (rclpy, a loaded machine) takes them before closing the bag. Here it is stopped
    as soon as a burst is acknowledged: without the drain it had recorded 3 600-6 800 of 20 000. With the drain
    but a SIGINT raised inside an executor step, one message taken and not yet written was lost (4 runs in 33);
    the signal is now raised between steps (msgs_bridge/backends/signals.py): 45 runs in 45 kept all.

    Under Cyclone DDS only: under Fast DDS the same burst kept 3 634-6 721 with or without the drain (its reader
    queue holds fewer samples than the depth asked), so it cannot show the drain; a run's recorder is seconds
    behind there before it loses a sample."""
    bag = tmp_path / "recorded"
    recorder = ros2_cyclone.popen(
        ["python", "-m", "msgs_bridge.recorder_node", "--ros-args", "-p", f"output:={bag}",
         "-p", "topics:=['/burst']", "-p", f"queue_depth:={2 * BURST}"], extra_env={"MSGS_BRIDGE_BACKEND": "rclpy"})
    try:
        published = ros2_cyclone.run(["python", str(HERE / "burst_publisher_child.py"), str(BURST)], timeout=300,
                                     extra_env={"MSGS_BRIDGE_BACKEND": "rclpy"})
        assert f"acked {BURST}" in published.stdout, published.stderr[-2000:]
    finally:
        _out, log = stop(recorder, timeout=60)
    assert recorder.returncode == 0, log[-3000:]
    assert_clean(log)
    run = load_run(bag)
    burst = run.topic("/burst")
    sent = np.arange(BURST, dtype=np.int64) * 1_000_000
    missing = np.setdiff1d(sent, burst.stamp_ns) // 1_000_000
    assert len(burst) == BURST, f"messages {missing.tolist()[:20]} of 0..{BURST - 1} missing; {log[-2000:]}"
    np.testing.assert_array_equal(burst.stamp_ns, sent)


SIGNALLED_MESSAGES, SIGNALLED_AT = 2000, 500


def test_a_sigint_from_a_callback_loses_no_message_of_the_rclpy_spin(ros2: Ros2) -> None:
    """The node sends itself SIGINT from one message's callback, before it counts that message, then takes the rest
    (tests/msgs_bridge/signal_in_callback_child.py). rclpy's executor had taken that message, and a
    KeyboardInterrupt raised inside the callback lost it; the gate raises it after the step."""
    child = HERE.parent / "msgs_bridge" / "signal_in_callback_child.py"
    result = ros2.run(["python", str(child), str(SIGNALLED_MESSAGES), str(SIGNALLED_AT)], timeout=120,
                      extra_env={"MSGS_BRIDGE_BACKEND": "rclpy"})
    counts = json.loads(result.stdout.strip().splitlines()[-1])
    assert counts["at_interrupt"] > SIGNALLED_AT, counts
    assert counts["counted"] == counts["distinct"] == SIGNALLED_MESSAGES, counts


def missing_samples(run: Path, topic: str) -> str:
    """Which samples of ``topic`` the bag lacks (by header stamp), and what the recorder logged."""
    bag = open_bag(run / "bag")
    try:
        stamps = [deserialize(bytes(m.data), bag.topics[topic].msgtype).header.stamp for m in bag.messages()
                  if m.topic == topic]
    except AttributeError:
        return f"{topic} has no header stamps"
    ns = np.array([s.sec * 10**9 + s.nanosec for s in stamps], dtype=np.int64)
    gaps = np.flatnonzero(np.diff(ns) > 1.5 * np.median(np.diff(ns))) if len(ns) > 2 else []
    where = [f"after {ns[i] / 1e9:.4f} s up to {ns[i + 1] / 1e9:.4f} s" for i in gaps]
    return f"first stamp {ns[0] / 1e9 if len(ns) else None} s, last {ns[-1] / 1e9 if len(ns) else None} s, gaps {where}"


CHURNED_NODES = 40


def test_destroying_a_node_that_spins_in_the_background_leaves_no_traceback(ros2: Ros2) -> None:
    """A node destroyed while its background executor is busy: rclpy alone would build the next wait set
    from entities being destroyed (``InvalidHandle`` in the spin thread, 39 of 40 nodes before the fix)."""
    result = ros2.run([ros2.python(), str(Path(__file__).with_name("background_spin_churn.py")),
                       str(CHURNED_NODES)], timeout=120, extra_env={"MSGS_BRIDGE_BACKEND": "rclpy"})
    assert result.stdout.strip() == f"destroyed {CHURNED_NODES}", result.stderr[-4000:]
    assert_clean(result.stderr)
