"""What the identification tests of every rig share: real lock-step runs of a drawn plant, the tool's config
cut down to a fast fit, bags with topics or messages lost, and scripts/identify.py's main in this process."""

from __future__ import annotations

import os
import runpy
from collections.abc import Mapping, Sequence
from pathlib import Path

import pytest
import yaml

from controller_nodes.reference_params import ReferenceParams
from msgs_bridge.bags.metadata import RUN_METADATA
from msgs_bridge.bags.reader import open_bag
from msgs_bridge.bags.writer import BagWriter
from rig_experiments.experiment import ExperimentSpec, run_experiment
from rig_experiments.identification.fit import Estimate
from rig_experiments.identification.identify import PREDICTORS, Identification

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "identify.py"
CONFIG = ROOT / "ros_ws" / "src" / "rig_experiments" / "config" / "identification.yaml"


def record_run(out: Path, rig: str, controller: str, reference: ReferenceParams, duration: float, *,
               plant_overrides: str, scenario_seed: int, controller_overrides: str = "") -> Path:
    """A real lock-step run over topics of ``rig``'s ``mismatch`` draw ``scenario_seed`` into ``out``; the
    caller holds a free DDS domain (tests.helpers.free_domain)."""
    spec = ExperimentSpec(rig=rig, controller=controller, reference=reference, duration=duration, out=out,
                          domain_id=int(os.environ["ROS_DOMAIN_ID"]), plant_overrides=plant_overrides,
                          controller_overrides=controller_overrides, scenario="mismatch",
                          scenario_seed=scenario_seed)
    result = run_experiment(spec)
    assert result.exit_code == 0, result.message
    return out


def fast_config(tmp_path: Path, rig: str, max_nfev: int, fitted: Sequence[str] | None = None,
                bounds: dict[str, tuple[float, float]] | None = None, calibrated: Sequence[str] | None = None,
                name: str = "identification.yaml") -> Path:
    """The tool's config (as ``name`` in ``tmp_path``) with ``rig``'s fit limited to one run of ``max_nfev``
    evaluations and, given ``fitted``, to those parameters (with the config's bounds, or ``bounds``), and given
    ``calibrated``, the sensor calibration fitted for those channels."""
    document = yaml.safe_load(CONFIG.read_text())
    node = document[f"{rig}_identification"]["ros__parameters"]
    if fitted is not None:
        estimate = node["estimate"]
        given = dict(zip(estimate["names"], zip(estimate["low"], estimate["high"], strict=True), strict=True))
        given.update(bounds or {})
        node["estimate"] = {"names": list(fitted), "low": [given[n][0] for n in fitted],
                            "high": [given[n][1] for n in fitted]}
    node["least_squares"].update(max_nfev=max_nfev, continuations=0)
    if calibrated is not None:
        node["calibration"]["channels"] = list(calibrated)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(document))
    return path


def truth_of(run: Path, rig: str | None = None) -> dict[str, float]:
    """The drawn plant (run metadata 'scenario') and, with ``rig``, its sensors' calibration errors (from the run's
    plant parameters): read by the tests only, never by the estimator."""
    metadata = open_bag(run / "bag").run_metadata
    assert metadata is not None
    truth = dict(metadata["scenario"]["values"])
    if rig is not None:
        truth.update(PREDICTORS[rig].true_calibration(metadata["plant_parameters"]))
    return truth


def estimates_around_truth(ident: Identification, truth: Mapping[str, float]) -> dict[str, Estimate]:
    """The fit's estimates by name, each printed beside its true and starting value (the test log's
    figures), after checking that every true value lies inside its reported interval."""
    by_name = {e.name: e for e in ident.result.estimates}
    for e in by_name.values():
        print(f"{e.name}: {e.value:.6g} +- {e.half_width:.3g} (true {truth[e.name]:.6g}, start {e.start:.6g})")
    assert set(by_name) <= set(truth)
    outside = [(e.name, e.low, truth[e.name], e.high) for e in by_name.values() if not e.low <= truth[e.name] <= e.high]
    assert not outside
    return by_name


def copy_bag(source: Path, target: Path, *, drop: tuple[str, ...] = (), metadata: dict | None = None,
             lose: tuple[str, range] | None = None) -> Path:
    """A copy of ``source``'s bag without the ``drop`` topics, its run metadata replaced by ``metadata``, and
    ``lose = (topic, indices)``: those messages of that topic lost."""
    bag = open_bag(source / "bag")
    seen: dict[str, int] = {}
    with BagWriter(target, flush_period_s=float("inf")) as writer:
        for name, values in bag.mcap_metadata.items():
            writer.add_metadata(name, metadata if metadata and name == RUN_METADATA else values)
        for info in bag.topics.values():
            if info.name not in drop:
                writer.add_topic_info(info)
        for message in bag.messages():
            index = seen[message.topic] = seen.get(message.topic, -1) + 1
            if message.topic in drop or (lose and message.topic == lose[0] and index in lose[1]):
                continue
            writer.write(message.topic, message.log_time_ns, message.data, publish_time_ns=message.publish_time_ns)
    return target


def cli(capsys: pytest.CaptureFixture[str], *args: object) -> tuple[int, str]:
    """scripts/identify.py's main in this process (its module run as a script is tested once per rig)."""
    code = runpy.run_path(str(SCRIPT))["main"]([str(a) for a in args])
    return code, capsys.readouterr().err
