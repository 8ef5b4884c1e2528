"""Controllers compared live: side by side in one graph, one shared reference, one bag.

Every controller gets its own plant instance in its own namespace (a lane, ``/<rig>/<controller>``);
one reference node publishes ``/<rig>/reference``, which every lane's controller reads (remapped),
and one recorder writes every lane's topics into one bag. The first lane's plant publishes
``/clock`` (the recorder's sim time); the others publish their clock in their lane
(``/<rig>/<controller>/clock``) and start after the first ``/clock`` tick, so that the recorder,
which (as rosbag2 with sim time) drops what comes before its first ``/clock``, keeps their first
sample. The reference node follows all the clocks and stays at most one sample ahead of the
slowest, so in lock-step every lane is the same sampled system as a run of its own: the numbers
equal a single experiment's.

The bag's run metadata lists the lanes; :func:`rig_experiments.compare.load_records` reads such a
bag as one record per lane. The graph's DDS domain follows :func:`msgs_bridge.domains.run_domain`
(private unless ``domain_id`` or ``ROS_DOMAIN_ID`` names one) and is in the metadata.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from controller_nodes.reference_params import ReferenceParams
from msgs_bridge.domains import RunDomain, run_domain
from msgs_bridge.errors import ParameterError
from msgs_bridge.interfaces import CONTROLLER_SIGNALS_TOPIC, RigInterface
from msgs_bridge.launching.description import LaunchDescription, NodeSpec
from msgs_bridge.live_view_node import check_address, live_view_node
from msgs_bridge.progress import ProgressLine, wanted
from rig_experiments.compare import RunRecord, load_records
from rig_experiments.experiment import (
    DRAIN_S,
    LOCKSTEP_SLOWDOWN,
    STARTUP_ALLOWANCE_S,
    ExperimentSpec,
    exclusive_topics,
    progress_graph,
    run_metadata,
    validate,
    wait_for_plants,
    with_progress,
)


@dataclass(frozen=True)
class LiveCompareSpec:
    """Controllers of one rig on one reference, each against its own plant, in one graph."""

    rig: str
    controllers: tuple[str, ...]
    reference: ReferenceParams
    duration: float
    out: Path
    domain_id: int | str | None = None  # as in ExperimentSpec: an id, "auto", or None (see run_domain)
    lockstep_timeout: float = 5.0
    steady_window_s: float | None = None
    live_view: str = ""  # "[HOST:]PORT": serve every lane's topics to Foxglove; "": none
    scenario: str = "nominal"  # every lane's plant gets the same draw (plant_nodes.scenarios)
    scenario_seed: int = 0
    scenario_scale: float = 1.0
    scenario_file: str = ""

    def lane(self, controller: str) -> ExperimentSpec:
        """The single-experiment spec of one lane (validation and metadata are shared with it)."""
        return ExperimentSpec(rig=self.rig, controller=controller, reference=self.reference,
                              duration=self.duration, out=self.out, domain_id=self.domain_id,
                              lockstep_timeout=self.lockstep_timeout, steady_window_s=self.steady_window_s,
                              scenario=self.scenario, scenario_seed=self.scenario_seed,
                              scenario_scale=self.scenario_scale, scenario_file=self.scenario_file)


def _check(spec: LiveCompareSpec) -> RigInterface:
    if len(spec.controllers) < 1 or len(set(spec.controllers)) != len(spec.controllers):
        raise ParameterError(f"controllers must be one or more distinct names, got {list(spec.controllers)}")
    if spec.live_view:
        check_address(spec.live_view)
    interface = None
    for controller in spec.controllers:
        interface = validate(spec.lane(controller))
    assert interface is not None
    return interface


def lane_namespace(rig: str, controller: str) -> str:
    return f"/{rig}/{controller}"


def _lane_topics(interface: RigInterface, namespace: str) -> list[str]:
    relative = [g.topic for g in interface.sensor_groups] + [interface.command.topic, interface.ground_truth.topic,
                                                            CONTROLLER_SIGNALS_TOPIC]
    return [f"{namespace}/{t}" for t in relative]


def _metadata(spec: LiveCompareSpec, interface: RigInterface, domain: RunDomain | None) -> dict[str, Any]:
    shared = f"/{spec.rig}"
    lanes = []
    for controller in spec.controllers:
        single = run_metadata(spec.lane(controller), interface, domain)
        lanes.append({"controller": controller, "namespace": lane_namespace(spec.rig, controller),
                      "reference_namespace": shared, "plant_node": f"plant_{controller}",
                      "controller_parameters": single["controller_parameters"],
                      "command_limits": single["command_limits"]})
    common = run_metadata(spec.lane(spec.controllers[0]), interface, domain)
    for key in ("controller", "controller_parameters", "controller_overrides", "command_limits"):
        common.pop(key, None)
    return {**common, "namespace": shared, "lanes": lanes}


def graph_for(spec: LiveCompareSpec, interface: RigInterface, domain: RunDomain | None = None, *,
              progress: bool = False) -> LaunchDescription:
    """Recorder and reference first, then each lane's controller and plant (``domain``: for the metadata;
    ``progress``: the plants write progress reports on their stderr, :mod:`msgs_bridge.progress`)."""
    shared = f"/{spec.rig}"
    reference_topic = f"{shared}/{interface.reference.topic}"
    lanes = [lane_namespace(spec.rig, c) for c in spec.controllers]
    clocks = ["/clock", *(f"{ns}/clock" for ns in lanes[1:])]
    topics = [t for ns in lanes for t in _lane_topics(interface, ns)] + [reference_topic, "/clock", "/diagnostics"]
    reference = {"rig": spec.rig, "clock_topics": clocks,
                 **{k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(spec.reference).items()}}
    nodes = [
        NodeSpec("msgs_bridge", "recorder", "recorder", shared,
                 parameters=[{"topics": topics, "output": str(spec.out / "bag"), "follow_clock": True,
                              "exclusive_topics": exclusive_topics(topics),
                              "run_metadata": json.dumps(_metadata(spec, interface, domain))}]),
        NodeSpec("controller_nodes", "reference", "reference", shared, parameters=[reference], required=False),
    ]
    for i, (controller, ns) in enumerate(zip(spec.controllers, lanes, strict=True)):
        nodes.append(NodeSpec("controller_nodes", "controller", f"controller_{controller}", ns,
                              parameters=[{"rig": spec.rig, "controller": controller}],
                              remappings=[(interface.reference.topic, reference_topic)], required=False))
        nodes.append(_plant(spec, interface, ns, f"plant_{controller}", clocks[i], len(lanes), reference_topic,
                            progress))
    if spec.live_view:
        nodes.insert(1, live_view_node(spec.live_view, shared, topics, follow_clock=True))
    return LaunchDescription(nodes)


def _plant(spec: LiveCompareSpec, interface: RigInterface, namespace: str, name: str, clock: str, lanes: int,
           reference_topic: str, progress: bool) -> NodeSpec:
    expected = {**{f"{namespace}/{g.topic}": 2 for g in interface.sensor_groups},
                f"{namespace}/{interface.ground_truth.topic}": 1, f"{namespace}/{interface.command.topic}": 2,
                clock: 2 if clock == "/clock" else 1, reference_topic: lanes + 1, "/diagnostics": 1}
    parameters = {"mode": "lockstep", "duration": float(spec.duration), "wait_for_subscribers": json.dumps(expected),
                  "lockstep_timeout": float(spec.lockstep_timeout), "clock_topic": clock,
                  "start_after_clock": "" if clock == "/clock" else "/clock", "scenario": spec.scenario,
                  "scenario_seed": int(spec.scenario_seed), "scenario_scale": float(spec.scenario_scale),
                  "scenario_file": spec.scenario_file, **({"progress_reports": True} if progress else {})}
    # Not 'required': the first lane to finish must not stop the graph under the others.
    return NodeSpec("plant_nodes", spec.rig, name, namespace, parameters=[parameters], required=False)


@dataclass(frozen=True)
class LiveCompareResult:
    exit_code: int
    message: str
    bag: Path
    records: list[RunRecord]


def run_live_compare(spec: LiveCompareSpec, *, progress: bool = False) -> LiveCompareResult:
    """Run every lane to the end in one graph and load the bag as one record per lane.

    ``progress``: draw a progress line on stderr if it is a terminal (the slowest lane's simulated time).
    """
    interface = _check(spec)
    bag = spec.out / "bag"
    if bag.exists():
        raise ParameterError(f"output '{bag}' already exists: choose another --out or remove it")
    spec.out.mkdir(parents=True, exist_ok=True)
    plants = [f"plant_{c}" for c in spec.controllers]
    limit = STARTUP_ALLOWANCE_S + spec.duration * LOCKSTEP_SLOWDOWN * len(plants)
    line = ProgressLine(spec.duration, plants) if wanted(not progress) else None
    with run_domain(spec.domain_id) as domain:
        graph = progress_graph(graph_for(spec, interface, domain, progress=line is not None), domain, line)
        graph.announce(f"DDS domain {domain.describe()}")
        with graph:
            message = wait_for_plants(graph, plants, limit, spec.lockstep_timeout + DRAIN_S,
                                      with_progress(None, line))
            time.sleep(DRAIN_S)
    records = load_records([bag]) if bag.exists() else []
    return LiveCompareResult(0 if message is None else 1, message or "ok", bag, records)
