"""One experiment: plant, reference, controller and recorder as separate processes over ROS 2 topics.

:func:`run_experiment` validates everything first (rig, controller, reference, duration: a clear
error before any node starts), starts the graph through :mod:`msgs_bridge.launching`, waits for the
plant to finish, stops the rest (the recorder closes its bag), then computes the metrics from the
bag alone (:func:`evaluate_bag`) and writes ``metrics.json``. A node that dies makes the run fail
with its name; the bag written so far stays readable.

A run may also be split between two launches (``nodes``): a *mixed graph*, e.g. the plant and the
recorder on the dds backend in one environment and the controller and reference as rclpy nodes in
a ROS 2 one, or on two hosts. Each launch is given the same case; the nodes of both find each other
over DDS and the lock-step handshake is the same (the plant waits for every reader it expects,
wherever it runs). The launch with the plant (and so the recorder) ends the run and evaluates the
bag; the other one runs its nodes until it is stopped (Ctrl-C, SIGTERM) or they exit.

The graph is private by default: :func:`msgs_bridge.domains.run_domain` leases a free DDS domain for
the run unless ``domain_id`` (or ``ROS_DOMAIN_ID`` in the environment) names one to join; the log
and the run metadata (``domain_id``, ``domain_source``) say which. A node that finds a second
publisher on a topic it owns, or stamps that go backwards (:mod:`msgs_bridge.ownership`), stops the
run; the recorder marks the bag not evaluable and :func:`evaluate_bag` refuses it.
"""

from __future__ import annotations

import datetime
import functools
import importlib.metadata
import json
import math
import os
import subprocess
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from controller_nodes.reference_params import ReferenceParams, build_reference
from controller_nodes.registry import load_controller_params, make_controller
from msgs_bridge.bags.reader import open_bag
from msgs_bridge.domains import (
    AUTO_DOMAIN,
    DomainSource,
    RunDomain,
    check_ros_environment,
    domain_id_from_env,
    run_domain,
)
from msgs_bridge.errors import LaunchError, NotEvaluableError, ParameterError
from msgs_bridge.interfaces import CONTROLLER_SIGNALS_TOPIC, RigInterface, rig_interface
from msgs_bridge.launching.description import LaunchDescription, NodeSpec
from msgs_bridge.launching.launcher import launch
from msgs_bridge.launching.supervision import Graph, describe_returncode
from msgs_bridge.live_view_node import check_address, live_view_node
from msgs_bridge.params import parse_yaml
from msgs_bridge.progress import ProgressLine, wanted
from plant_nodes.faults import faults_metadata, parse_faults
from plant_nodes.io_timing import load_io_timing
from plant_nodes.limits import motion_limits
from plant_nodes.rigs import build_plant
from plant_nodes.scenarios import ScenarioChoice, ScenarioDraw, draw_choice
from plant_nodes.watchdog import load_watchdog
from rig_experiments.compare import load_record
from rig_experiments.metrics import SINE_KINDS, short_run_warning
from rig_experiments.reference_limits import check_reference_limits

NAMESPACE_OF_RIG = "/{rig}"
INTERRUPTED_EXIT_CODE = 130  # 128 + SIGINT, as a shell reports a command stopped by Ctrl-C
STARTUP_ALLOWANCE_S = 60.0  # discovery, imports and numba's first compile
LOCKSTEP_SLOWDOWN = 20.0  # a lock-step run must not take longer than this times its simulated time
DRAIN_S = 1.0  # after the plant's last sample, time for the recorder to take what is in flight
NODE_ROLES = ("recorder", "controller", "reference", "plant")  # the graph's nodes, in start order
DIAGNOSTICS_TOPIC = "/diagnostics"


@dataclass(frozen=True)
class ExperimentSpec:
    """Everything that defines a run."""

    rig: str
    controller: str
    reference: ReferenceParams
    duration: float
    out: Path
    realtime: bool = False
    domain_id: int | str | None = None  # an id to join, "auto" to lease one; None: ROS_DOMAIN_ID if set, else leased
    plant_overrides: str = ""
    controller_overrides: str = ""
    lockstep_timeout: float = 5.0
    steady_window_s: float | None = None  # None: the metrics' default (last 10 s or last full period)
    initial_position: tuple[float, ...] | float = ()  # where the plant starts at rest; () = the model's default
    extra_env: dict[str, str] = field(default_factory=dict)
    io_timing_profile: str = "ideal"  # the rig's I/O timing: ideal (papers' simulation) or rig (as it ran)
    io_timing: str = ""  # YAML mapping overriding fields of that profile (plant_nodes.io_timing)
    faults: str = ""  # YAML list of faults to inject (plant_nodes.faults)
    scenario: str = "nominal"  # plant scenario (plant_nodes.scenarios): nominal, mismatch or rig
    scenario_seed: int = 0  # seed of its draws
    scenario_scale: float = 1.0  # scale of its ranges about the nominal (0 = nominal)
    scenario_file: str = ""  # its ranges; empty = plant_nodes' config/scenarios.yaml
    watchdog_periods: float = 0.0  # realtime: periods without a valid command before the safe state; 0 = the rig's
    # default (plant_nodes/config/watchdog.yaml)
    nodes: tuple[str, ...] = NODE_ROLES  # the nodes this launch starts (a mixed graph: the others run elsewhere)
    external_readers: int = 0  # readers outside the graph (e.g. a `ros2 bag record`) every first message must reach
    live_view: str = ""  # "[HOST:]PORT": serve the graph's topics to Foxglove (msgs_bridge.live_view_node); "": none


@dataclass(frozen=True)
class ExperimentResult:
    exit_code: int
    message: str
    bag: Path
    metrics: dict[str, Any] | None


def validate(spec: ExperimentSpec) -> RigInterface:
    """Check the whole spec before any node starts; ParameterError (or LookupError) names the problem."""
    rig_interface(spec.rig)  # an unknown rig is named before anything else
    _check_nodes(spec.nodes)
    environment = {**os.environ, **spec.extra_env}
    if spec.domain_id == AUTO_DOMAIN:
        environment.pop("ROS_DOMAIN_ID", None)  # the run leases a domain instead (run_domain)
    elif spec.domain_id is not None:
        environment["ROS_DOMAIN_ID"] = str(spec.domain_id)
    check_ros_environment(environment)  # DomainError, once, rather than one traceback per node
    if not (isinstance(spec.duration, (int, float)) and math.isfinite(spec.duration) and spec.duration > 0):
        raise ParameterError(f"duration must be a positive number of seconds, got {spec.duration!r}")
    for text, what in ((spec.plant_overrides, "plant overrides"), (spec.controller_overrides, "controller overrides"),
                       (spec.io_timing, "I/O timing overrides")):
        if text and not isinstance(parse_yaml(text, what), dict):
            raise ParameterError(f"{what} must be a YAML mapping, got {text!r}")
    # The built plant's interface: it includes the optional sensors its parameters switch on.
    plant = build_plant(spec.rig, plant_overrides(spec))
    interface = plant.interface
    reference = build_reference(spec.reference, interface)
    # What the rig can physically do, from the same parameters (with the run's overrides) the plant runs on.
    check_reference_limits(reference, motion_limits(spec.rig, plant.params), interface.tracked_joints,
                           float(spec.duration), float(plant.params.period), spec.reference.reference)
    _law_inputs(spec)
    if spec.steady_window_s is not None and not (isinstance(spec.steady_window_s, (int, float))
                                                 and math.isfinite(spec.steady_window_s) and spec.steady_window_s > 0):
        raise ParameterError(f"steady window must be a positive number of seconds, got {spec.steady_window_s!r}")
    _timing(spec).check(float(plant.params.period))
    if spec.live_view:
        check_address(spec.live_view)
    parse_faults(spec.faults, interface, realtime=spec.realtime)
    readers = spec.external_readers
    if isinstance(readers, bool) or not isinstance(readers, int) or readers < 0:
        raise ParameterError(f"external_readers must be a whole number >= 0, got {readers!r}")
    if not (spec.watchdog_periods == 0.0 or spec.watchdog_periods >= 1.0):
        raise ParameterError(f"watchdog_periods = {spec.watchdog_periods} is shorter than one period "
                             f"({plant.params.period * 1e3:.3f} ms)")
    return interface


def _check_nodes(nodes: tuple[str, ...]) -> None:
    """The roles a launch starts: known ones, at least one, and the recorder only with the plant (it is the
    plant's launch that knows when the run is over and evaluates the bag)."""
    unknown = [n for n in nodes if n not in NODE_ROLES]
    if unknown or not nodes:
        raise ParameterError(f"nodes {list(nodes)!r}: expected a non-empty list of {', '.join(NODE_ROLES)}")
    if ("recorder" in nodes) != ("plant" in nodes):
        raise ParameterError(f"nodes {list(nodes)!r}: the recorder and the plant run in the same launch "
                             "(that launch ends the run and evaluates the bag)")


def steady_window_warning(spec: ExperimentSpec) -> str | None:
    """A warning when the run is too short for the default steady window (its steady-state errors
    would include the start transient), None otherwise (:func:`rig_experiments.metrics.short_run_warning`)."""
    reference = spec.reference
    frequency = reference.frequency if reference.reference in SINE_KINDS else None
    return short_run_warning(float(spec.duration), reference.reference, frequency, spec.steady_window_s)


def _timing(spec: ExperimentSpec) -> Any:
    overrides = parse_yaml(spec.io_timing) if spec.io_timing else {}
    if not isinstance(overrides, dict):
        raise ParameterError(f"io_timing must be a YAML mapping, got {spec.io_timing!r}")
    draw = scenario_draw(spec)
    return load_io_timing(spec.rig, overrides={**draw.io_timing, **overrides}, profile=io_timing_profile(spec))


def scenario_draw(spec: ExperimentSpec) -> ScenarioDraw:
    """The spec's plant scenario, drawn as the plant node will draw it (ParameterError names a bad choice)."""
    return draw_choice(spec.rig, ScenarioChoice(spec.scenario, spec.scenario_seed, spec.scenario_scale,
                                                spec.scenario_file))


def plant_overrides(spec: ExperimentSpec) -> dict[str, Any]:
    """The plant's overrides as the plant node applies them: the scenario's draw, then the spec's own."""
    own = parse_yaml(spec.plant_overrides, "plant overrides") if spec.plant_overrides else {}
    return {**scenario_draw(spec).overrides, **own}


def io_timing_profile(spec: ExperimentSpec) -> str:
    """The I/O timing profile the plant runs with: the rig scenario's own, or the spec's."""
    return "rig" if scenario_draw(spec).io_timing_profile == "rig" else spec.io_timing_profile


def _law_inputs(spec: ExperimentSpec) -> frozenset[str]:
    """The channels the spec's law reads (building it checks its parameters; built once per spec)."""
    return _law_inputs_of(spec.rig, spec.controller, spec.controller_overrides)


def _law_inputs_of(rig: str, controller: str, overrides: str) -> frozenset[str]:
    return _law_io_of(rig, controller, overrides)[0]


def command_limits(spec: ExperimentSpec) -> dict[str, list[float]]:
    """The law's output range per command channel ({"low": [...], "high": [...]}, command unit): what
    :func:`rig_experiments.metrics.saturated_steps` measures a recorded run's saturation against."""
    low, high = _law_io_of(spec.rig, spec.controller, spec.controller_overrides)[1]
    return {"low": list(low), "high": list(high)}


@functools.lru_cache(maxsize=16)
def _law_io_of(rig: str, controller: str,
               overrides: str) -> tuple[frozenset[str], tuple[tuple[float, ...], tuple[float, ...]]]:
    """(the law's input channels, (low, high) of its outputs); building it checks its parameters."""
    law = make_controller(rig, controller, parse_yaml(overrides) if overrides else None)
    outputs = law.spec.outputs
    return (frozenset(c.name for c in law.spec.inputs),
            (tuple(float(c.low) for c in outputs), tuple(float(c.high) for c in outputs)))


def recorded_topics(interface: RigInterface, namespace: str) -> list[str]:
    relative = [g.topic for g in interface.sensor_groups] + [interface.command.topic, interface.reference.topic,
                                                            interface.ground_truth.topic, CONTROLLER_SIGNALS_TOPIC]
    return [f"{namespace}/{t}" for t in relative] + ["/clock", "/diagnostics"]


def run_metadata(spec: ExperimentSpec, interface: RigInterface, domain: RunDomain | None = None) -> dict[str, Any]:
    """What the bag says about its run (the recorder stores it as the MCAP record ``servo_rigs_run``).

    Every parameter as the nodes use it: the law's and the plant's after their overrides, the
    reference's, and the run's own; the DDS domain and where it came from (``domain``; None: the
    environment's, as under ``ros2 launch``); plus the software version, git revision and start time (UTC).
    """
    if domain is None:
        domain = RunDomain(domain_id_from_env(), DomainSource.ENVIRONMENT)
    controller_overrides = parse_yaml(spec.controller_overrides) if spec.controller_overrides else None
    return {
        "rig": spec.rig, "controller": spec.controller, "mode": "realtime" if spec.realtime else "lockstep",
        "period_s": interface.period, "duration_s": float(spec.duration), "steady_window_s": spec.steady_window_s,
        "reference": _reference_parameters(spec.reference),
        "controller_parameters": asdict(load_controller_params(spec.rig, spec.controller, controller_overrides)),
        "controller_overrides": spec.controller_overrides, "command_limits": command_limits(spec),
        "plant_parameters": asdict(build_plant(spec.rig, plant_overrides(spec)).params),
        "plant_overrides": spec.plant_overrides, "scenario": scenario_draw(spec).metadata(),
        "lockstep_timeout_s": float(spec.lockstep_timeout),
        "initial_position": _start(spec.initial_position),
        "namespace": NAMESPACE_OF_RIG.format(rig=spec.rig),
        "io_timing_profile": io_timing_profile(spec), "io_timing": asdict(_timing(spec)),
        "faults": faults_metadata(parse_faults(spec.faults, interface, realtime=spec.realtime)),
        "watchdog_periods": float(spec.watchdog_periods), **domain.metadata(),
        "watchdog": asdict(load_watchdog(spec.rig).with_trip(float(spec.watchdog_periods))),
        "software": {"name": "servo-rigs", "version": _version("controller_nodes"), **_git_revision()},
        "start_time": datetime.datetime.now(datetime.UTC).isoformat(timespec="milliseconds"),
    }


def _version(distribution: str) -> str | None:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def _git_revision() -> dict[str, Any]:
    """``git_revision`` and ``git_dirty`` (tracked files changed) of the source tree, if it is a git checkout."""
    here = str(Path(__file__).resolve().parent)
    try:
        revision = subprocess.run(["git", "-C", here, "rev-parse", "HEAD"], capture_output=True, text=True,
                                  timeout=5, check=True).stdout.strip()
        status = subprocess.run(["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True, timeout=5, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return {"git_revision": None}
    return {"git_revision": revision, "git_dirty": bool(status.strip())}


def graph_for(spec: ExperimentSpec, interface: RigInterface, domain: RunDomain | None = None, *,
              progress: bool = False) -> LaunchDescription:
    """Recorder, controller and reference first, then the plant, which waits for all of them.

    ``domain`` is the run's, for its metadata (None: the environment's); ``progress``: the plant
    writes progress reports on its stderr (:mod:`msgs_bridge.progress`)."""
    namespace = NAMESPACE_OF_RIG.format(rig=spec.rig)
    topics = recorded_topics(interface, namespace)
    law_reads = _law_inputs(spec)
    # The recorder reads every sensor topic, the controller those with a channel its law reads.
    sensors = {g.topic: 1 + bool(law_reads & set(g.channels)) for g in interface.sensor_groups}
    expected = {**sensors, interface.ground_truth.topic: 1, interface.command.topic: 2,
                interface.reference.topic: 2, "/clock": 2, "/diagnostics": 1}
    if spec.external_readers:
        # A recorder outside the graph (``ros2 bag record`` of every recorded topic) must have matched
        # too before the first message of each, or its bag would lack the run's first samples.
        expected = {topic: count + spec.external_readers for topic, count in
                    {**expected, CONTROLLER_SIGNALS_TOPIC: 1}.items()}
    plant = {"mode": "realtime" if spec.realtime else "lockstep", "duration": float(spec.duration),
             "rig_overrides": spec.plant_overrides, "wait_for_subscribers": json.dumps(expected),
             "lockstep_timeout": float(spec.lockstep_timeout), "initial_position": _start(spec.initial_position),
             "io_timing_profile": spec.io_timing_profile, "io_timing": spec.io_timing, "faults": spec.faults,
             "watchdog_periods": float(spec.watchdog_periods), "scenario": spec.scenario,
             "scenario_seed": int(spec.scenario_seed), "scenario_scale": float(spec.scenario_scale),
             "scenario_file": spec.scenario_file, **({"progress_reports": True} if progress else {})}
    # The first reference and the first command wait until their writers have matched every reader
    # the plant waits for (msgs_bridge.matching): a sample written before that would be lost.
    reference = {"rig": spec.rig, **_reference_parameters(spec.reference),
                 "wait_for_readers": expected[interface.reference.topic]}
    controller = {"rig": spec.rig, "controller": spec.controller,
                  "controller_overrides": spec.controller_overrides,
                  "wait_for_readers": expected[interface.command.topic]}
    env = dict(spec.extra_env)
    # Controller and reference are not 'required': when one dies the graph goes on, so that the
    # plant notices the missing commands, puts the rig in its safe state and says so on the
    # recorded /diagnostics before the run is stopped.
    nodes = [
        NodeSpec("msgs_bridge", "recorder", "recorder", namespace,
                 parameters=[{"topics": topics, "output": str(spec.out / "bag"), "follow_clock": True,
                              "exclusive_topics": exclusive_topics(topics),
                              "run_metadata": json.dumps(run_metadata(spec, interface, domain))}], env=env),
        NodeSpec("controller_nodes", "controller", "controller", namespace, parameters=[controller], env=env,
                 required=False),
        NodeSpec("controller_nodes", "reference", "reference", namespace, parameters=[reference], env=env,
                 required=False),
        NodeSpec("plant_nodes", spec.rig, f"{spec.rig}_plant", namespace, parameters=[plant], env=env),
    ]
    chosen = [node for role, node in zip(NODE_ROLES, nodes, strict=True) if role in spec.nodes]
    if spec.live_view and "plant" in spec.nodes:  # next to the recorder, before the plant's first sample
        chosen.insert(1, live_view_node(spec.live_view, namespace, topics, follow_clock=True, env=env))
    return LaunchDescription(chosen)


def exclusive_topics(topics: list[str]) -> list[str]:
    """The recorded topics that must have one publisher each: all but ``/diagnostics``, which every
    node may publish on (``diagnostic_msgs`` convention)."""
    return [t for t in topics if t != DIAGNOSTICS_TOPIC]


def _start(position: tuple[float, ...] | float) -> list[float]:
    """The plant's ``initial_position`` parameter: a list of floats (empty: the model's default)."""
    return [float(position)] if isinstance(position, (int, float)) else [float(p) for p in position]


def _reference_parameters(params: ReferenceParams) -> dict[str, Any]:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(params).items()}


def run_experiment(spec: ExperimentSpec, *, monitor: Callable[[Graph], None] | None = None,
                   progress: bool = False) -> ExperimentResult:
    """Run the graph to the end of the plant's duration and evaluate the bag.

    ``monitor`` is called with the running graph about every 50 ms (fault injection, sampling).
    ``progress``: draw a progress line on stderr if it is a terminal (:mod:`msgs_bridge.progress`;
    the plant reports its phase and simulated time on its stderr, read by the launcher).
    """
    interface = validate(spec)
    if "plant" not in spec.nodes:
        code = launch(graph_for(spec, interface), domain_id=spec.domain_id)
        return ExperimentResult(code, "ok" if code == 0 else f"the graph ended with exit code {code}",
                                spec.out / "bag", None)
    spec.out.mkdir(parents=True, exist_ok=True)
    bag = spec.out / "bag"
    if bag.exists():
        raise ParameterError(f"output '{bag}' already exists: choose another --out or remove it")
    plant_name = f"{spec.rig}_plant"
    limit = STARTUP_ALLOWANCE_S + spec.duration * (1.0 if spec.realtime else LOCKSTEP_SLOWDOWN)
    interrupted = False
    line = ProgressLine(spec.duration, [plant_name]) if wanted(not progress) else None
    with run_domain(spec.domain_id) as domain:
        graph = progress_graph(graph_for(spec, interface, domain, progress=line is not None), domain, line)
        graph.announce(f"DDS domain {domain.describe()}")
        try:
            with graph:
                message = wait_for_plants(graph, [plant_name], limit, spec.lockstep_timeout + DRAIN_S,
                                          with_progress(monitor, line))
                time.sleep(DRAIN_S)  # let the recorder take what is still in flight
        except KeyboardInterrupt:  # Ctrl-C: the graph has been stopped (its nodes close their bag), evaluate what ran
            interrupted, message = True, "interrupted"
    code = INTERRUPTED_EXIT_CODE if interrupted else 0 if message is None else 1
    metrics = None
    if bag.exists():
        try:
            metrics = evaluate_bag(bag)
            if interrupted:
                reached = _recorded_span_s(bag)
                metrics.update(partial=True, interrupted_at_s=reached)
                message = f"interrupted at t = {reached:.3f} s"
            (spec.out / "metrics.json").write_text(json.dumps(metrics, indent=2))
        except NotEvaluableError as exc:  # the graph was not this run's alone: say why first
            message = f"{exc}" + (f" ({message})" if message else "")
            code = code or 1
        except (OSError, ValueError, KeyError, LookupError) as exc:
            message = message or f"could not evaluate the bag {bag}: {exc}"
            code = code or 1
    return ExperimentResult(code, message or "ok", bag, metrics)


def progress_graph(description: LaunchDescription, domain: RunDomain, line: ProgressLine | None) -> Graph:
    """The run's graph on ``domain``, with ``line`` (if any) drawn from its nodes' reports from now on."""
    graph = Graph(description, domain_id=domain.domain_id, reports=None if line is None else line.on_line)
    if line is not None:
        line.attach(graph.status)
    return graph


def with_progress(monitor: Callable[[Graph], None] | None,
                  line: ProgressLine | None) -> Callable[[Graph], None] | None:
    """``monitor`` and the progress line's refresh (its start-up phase's elapsed time), as one monitor."""
    if line is None:
        return monitor

    def both(graph: Graph) -> None:
        line.refresh()
        if monitor is not None:
            monitor(graph)
    return both


def _recorded_span_s(bag: Path) -> float:
    """Simulated time the bag reaches (its log times are the run's /clock)."""
    recorded = open_bag(bag)
    return (recorded.end_ns - recorded.start_ns) / 1e9 if recorded.message_count else 0.0


def wait_for_plants(graph: Graph, plant_names: list[str], limit_s: float, grace_s: float,
                     monitor: Callable[[Graph], None] | None) -> str | None:
    """None when every plant finished cleanly, else what went wrong, naming the nodes.

    When another node dies, the plants get ``grace_s`` to notice it and go to their safe state.
    """
    deadline = time.monotonic() + limit_s
    plants = [graph.process(name) for name in plant_names]
    while time.monotonic() < deadline:
        graph.poll()  # reaps exited children, so returncodes are current
        dead = _dead_nodes(graph, plant_names)
        if all(p.returncode is not None for p in plants) or graph.exit_code is not None:
            break
        if dead:
            deadline = min(deadline, time.monotonic() + grace_s)
        if monitor is not None:
            monitor(graph)
        time.sleep(0.05)
    else:
        if not _dead_nodes(graph, plant_names):
            raise LaunchError(f"node(s) {', '.join(repr(n) for n in plant_names)} did not finish within "
                              f"{limit_s:.0f} s")
    dead = _dead_nodes(graph, plant_names)
    unfinished = [(p.name, p.returncode) for p in plants if p.returncode != 0]
    if not unfinished and not dead:
        return None
    states = [f"node '{name}' {'is still running' if code is None else describe_returncode(code)}"
              for name, code in unfinished]
    return "; ".join(dead + states)


def _dead_nodes(graph: Graph, plant_names: list[str]) -> list[str]:
    """'name' and how it ended, for every node but the plants that ended on its own, before a stop."""
    return [f"node '{p.name}' {describe_returncode(p.returncode)}" for p in graph.processes
            if p.name not in plant_names and p.returncode is not None and not graph.stopping]


def evaluate_bag(bag: Path) -> dict[str, Any]:
    """The run's metrics from its bag alone (its run metadata says what it is): see
    :func:`rig_experiments.compare.run_metrics`."""
    return load_record(bag).metrics
