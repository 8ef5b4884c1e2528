"""Table 2 of Meng 2014 in process: its six rows, the published figures, our runs and the checks.

Each row is a closed loop of the zju plant (behind the rig's 16-bit DAC, as over topics), its
sensors (with the scripted position fault when asked) and a registered controller, from rest at the
reference's start. e1M and e1rms are taken over the last ``window_s`` (the paper: the last 10 s) of
the measured error, as the paper defines them (§5.1). Shared by ``scripts/zju_table.py`` and the tests.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import signal

from controller_nodes.reference_params import ReferenceParams
from controller_nodes.references import CentredSine, Reference, SmoothSquare
from controller_nodes.registry import make_controller
from plant_nodes.models.zju import load_zju_params
from plant_nodes.rig import Rig
from plant_nodes.scenarios import ScenarioDraw
from rig_experiments.closed_loop import ClosedLoopResult, run_closed_loop
from rig_experiments.compare import as_closed_loop_result, load_records, slug
from rig_experiments.experiment import ExperimentSpec
from rig_experiments.metrics import steady_errors
from rig_experiments.reports import write_report
from rig_experiments.studies.tables import markdown_table, ratio, ratio_text
from rig_experiments.sweep import RunCases

RIG = "zju"
PAPER_CONTROLLERS = ("c1", "c2")
AMPLITUDE_M = 0.125  # Table 2
TRAVEL_M = (-0.25, 0.25)  # DGC-25-500, origin at mid-stroke
SQUARE_MAX_VELOCITY = 0.3  # m/s, §5.3
SQUARE_MAX_ACCELERATION = 0.75 * math.pi  # m/s^2, §5.3
SQUARE_DWELL_S = 1.0  # s at each level: not in the paper (Fig. 11 only), assumed
LIGHT_KG, HEAVY_KG = 1.88, 5.04  # Table 2
MM = 1e3


@dataclass(frozen=True)
class Row:
    """One row of Table 2: the trajectory (a sine's w in rad/s, or the smooth square), the plant's mass."""

    name: str
    kind: str  # "sine" or "smooth_square"
    omega_rad_s: float
    mass_kg: float

    def reference(self) -> Reference:
        """The row's reference on the zju travel."""
        if self.kind == "sine":
            return CentredSine(AMPLITUDE_M, self.omega_rad_s, *TRAVEL_M)
        return SmoothSquare(AMPLITUDE_M, SQUARE_MAX_VELOCITY, SQUARE_MAX_ACCELERATION, SQUARE_DWELL_S, *TRAVEL_M)

    def reference_params(self) -> ReferenceParams:
        """The same reference as the parameters of a reference node (for runs over topics)."""
        if self.kind == "sine":
            return ReferenceParams(reference="centred_sine", offset=0.0, amplitude=AMPLITUDE_M,
                                   frequency=self.omega_rad_s / (2.0 * math.pi))
        return ReferenceParams(reference="smooth_square", offset=0.0, amplitude=AMPLITUDE_M,
                               max_velocity=SQUARE_MAX_VELOCITY, max_acceleration=SQUARE_MAX_ACCELERATION,
                               dwell=SQUARE_DWELL_S)

    @property
    def start_m(self) -> float:
        """Where the piston starts: on the reference at t = 0."""
        return self.reference().derivatives(0.0)[0]


ROWS = (Row("0.125 sin(0.5 pi t), 1.88 kg", "sine", 0.5 * math.pi, LIGHT_KG),
        Row("0.125 sin(pi t), 1.88 kg", "sine", math.pi, LIGHT_KG),
        Row("0.125 sin(1.5 pi t), 1.88 kg", "sine", 1.5 * math.pi, LIGHT_KG),
        Row("0.125 sin(0.5 pi t), 5.04 kg", "sine", 0.5 * math.pi, HEAVY_KG),
        Row("0.125 sin(pi t), 5.04 kg", "sine", math.pi, HEAVY_KG),
        Row("smooth square, 1.88 kg", "smooth_square", 0.0, LIGHT_KG))

# Table 2 (experiment), metres: row -> {controller: (e1M, e1rms)}.
PAPER: dict[str, dict[str, tuple[float, float]]] = {
    ROWS[0].name: {"c1": (0.96e-3, 0.45e-3), "c2": (1.48e-3, 0.78e-3)},
    ROWS[1].name: {"c1": (1.91e-3, 0.89e-3), "c2": (2.85e-3, 1.41e-3)},
    ROWS[2].name: {"c1": (4.13e-3, 2.51e-3), "c2": (4.64e-3, 3.21e-3)},
    ROWS[3].name: {"c1": (1.31e-3, 0.57e-3), "c2": (3.21e-3, 1.56e-3)},
    ROWS[4].name: {"c1": (2.51e-3, 1.39e-3), "c2": (2.72e-3, 1.67e-3)},
    ROWS[5].name: {"c1": (2.64e-3, 0.68e-3), "c2": (2.91e-3, 0.86e-3)},
}


def paper_of(controller: str) -> str:
    """The paper's column a controller is compared with (c1_tuned -> c1, c2_tuned -> c2)."""
    return controller.split("_", 1)[0]


# Plant run options of the "rig" scenario, fixed before any run (not fitted to a figure): the
# sensors' own noise levels of config/zju.yaml switched on, and a valve null 0.1 V off the nominal
# 5 V the controllers assume (the paper: "the valve null voltage is not 5 V"; docs/zju.md "## Model"
# gives 5.0 +/- 0.1 V as the example offset). The plant model itself is unchanged.
# "spool" switches on the MPYE's spool dynamics alone (config/zju.yaml valve.spool_*, numbers fixed
# from the valve's published figures before any run) and "rig_spool" adds them to "rig", so that
# each effect can be read on its own (docs/zju.md "## Table 2").
RIG_OPTIONS: dict[str, Any] = {"sensors.noise": True, "valve.null_voltage": 5.1}
SPOOL_OPTIONS: dict[str, Any] = {"valve.spool_dynamics": True}
SCENARIOS: dict[str, dict[str, Any]] = {
    "ideal": {},
    "rig": RIG_OPTIONS,
    "spool": SPOOL_OPTIONS,
    "rig_spool": {**RIG_OPTIONS, **SPOOL_OPTIONS},
}


def simulate(controller: str, row: Row, duration_s: float, *, fault_step_m: float = 0.0,
             overrides: Mapping[str, Any] | None = None, scenario: str = "ideal",
             record_truth: bool = True, plant_overrides: Mapping[str, Any] | None = None,
             timing: str = "ideal", plant_scenario: ScenarioDraw | None = None) -> ClosedLoopResult:
    """One closed-loop run of ``row`` with ``controller`` for ``duration_s`` (s).

    The plant gets the row's mass (the controller keeps its own 1.88 kg), the ``scenario``'s run
    options and then ``plant_overrides`` (dotted names, e.g. a sensitivity run's
    ``valve.spool_frequency``); ``fault_step_m`` sets the sensors' scripted position step (7.7-12.7 s).
    ``overrides`` go to the controller. ``timing`` is the I/O-timing profile: ``ideal`` (the paper's
    sampled system, the command of sample k applied at once) or ``rig`` (config/zju.yaml's
    ``zju_io_timing_rig``: the DS1103's one-sample compute delay, DAC latched at the tick).
    ``plant_scenario`` (:mod:`plant_nodes.scenarios`) is a drawn plant: its overrides come first, its
    load-mass factor multiplies the row's mass, and its I/O timing profile replaces ``timing``.
    """
    law = make_controller(RIG, controller, overrides)
    rig = Rig.build(RIG, overrides=plant_of(row, law.spec.period_s, fault_step_m=fault_step_m, scenario=scenario,
                                            plant_overrides=plant_overrides, plant_scenario=plant_scenario),
                    io_timing_profile=timing_of(timing, plant_scenario))
    n = round(duration_s / law.spec.period_s)
    return run_closed_loop(rig, law, row.reference(), n_periods=n, x0=row.start_m, record_truth=record_truth)


def plant_of(row: Row, period_s: float, *, fault_step_m: float = 0.0, scenario: str = "ideal",
             plant_overrides: Mapping[str, Any] | None = None,
             plant_scenario: ScenarioDraw | None = None) -> dict[str, Any]:
    """The dotted plant overrides :func:`simulate` builds its rig with (its arguments of the same names): the
    draw's, the law's period, the row's mass (times the draw's factor), the fault, the scenario's options."""
    drawn, mass = scenario_overrides(plant_scenario, row.mass_kg)
    return {**drawn, "period": period_s, "load.mass": mass,  # at the law's period
            "sensors.position_fault_step": fault_step_m, **SCENARIOS[scenario], **(plant_overrides or {})}


def timing_of(timing: str, plant_scenario: ScenarioDraw | None) -> str:
    """The I/O-timing profile :func:`simulate` runs: ``timing``, or ``rig`` if the drawn plant asks for it."""
    if plant_scenario is not None and plant_scenario.io_timing_profile == "rig":
        return "rig"
    return timing


def scenario_overrides(draw: ScenarioDraw | None, row_mass_kg: float) -> tuple[dict[str, Any], float]:
    """A drawn plant's overrides without its load mass, and the row's mass times the draw's mass factor.

    The scenario's mass range is a factor on config/zju.yaml's 1.88 kg; a row of Table 2 sets its own
    load (1.88 or 5.04 kg), so the factor applies to the row's mass.
    """
    if draw is None:
        return {}, row_mass_kg
    overrides = dict(draw.overrides)
    drawn_mass = overrides.pop("load.mass", None)
    factor = 1.0 if drawn_mass is None else drawn_mass / load_zju_params().load.mass
    return overrides, row_mass_kg * factor


def errors(result: ClosedLoopResult, window_s: float, period_s: float) -> tuple[float, float]:
    """(e1M, e1rms) in m of the measured error over the last ``window_s`` (s) of the run."""
    e_max, e_rms, _ = steady_errors(result.t, result.y, result.r, window_s, period_s)
    return e_max, e_rms


THETA_NAMES = tuple(f"theta{i}" for i in range(1, 7))


def run_checks(result: ClosedLoopResult, controller: str) -> dict[str, Any]:
    """Pressures against [patm, ps] and the estimates against their bounds, over the whole run."""
    gas = load_zju_params().pneumatics
    out: dict[str, Any] = {}
    if result.truth:
        pa, pb = result.truth["pa"], result.truth["pb"]
        out["p_min_pa"] = float(min(pa.min(), pb.min()))
        out["p_max_pa"] = float(max(pa.max(), pb.max()))
        out["pressures_inside"] = bool(out["p_min_pa"] >= gas.atmospheric_pressure
                                       and out["p_max_pa"] <= gas.supply_pressure)
    law = make_controller(RIG, controller)
    ad = law.params.adaptation
    inside = True
    final = {}
    for i, name in enumerate(THETA_NAMES):
        values = result.signals[name]
        inside &= bool(np.all(values >= ad.theta_min[i]) and np.all(values <= ad.theta_max[i]))
        final[name] = float(values[-1])
    out["theta_inside"] = inside
    out["theta_final"] = final
    out["saturated_fraction"] = result.stats["saturated_steps"] / max(1, result.stats["steps"])
    return out


def run_row(controller: str, row: Row, duration_s: float, window_s: float,
            scenario: str = "ideal", plant_overrides: Mapping[str, Any] | None = None,
            law_overrides: Mapping[str, Any] | None = None, timing: str = "ideal",
            plant_scenario: ScenarioDraw | None = None) -> dict[str, Any]:
    """Figures and checks of one row and controller (``law_overrides``: the controller's, for a diagnostic)."""
    result = simulate(controller, row, duration_s, scenario=scenario, plant_overrides=plant_overrides,
                      overrides=law_overrides, timing=timing, plant_scenario=plant_scenario)
    e_max, e_rms = errors(result, window_s, result.t[1] - result.t[0])
    return {"e1M_m": e_max, "e1rms_m": e_rms, "duration_s": duration_s, "window_s": window_s,
            **run_checks(result, controller)}


FAULT_ROW = 1  # 0.125 sin(pi t), 1.88 kg: the paper's "0.5 Hz" of Fig. 20 (true 0.5 Hz)
FAULT_STEP_M = 0.01  # "a large step signal" (§5.4): size not printed, assumed
FAULT_START_S, FAULT_END_S = 7.7, 12.7
SETTLE_S = 0.5  # the spikes are judged transient if the error is back to normal this long after an edge


def fault_test(controller: str, duration_s: float = 16.0, step_m: float = FAULT_STEP_M,
               scenario: str = "ideal", plant_overrides: Mapping[str, Any] | None = None,
               timing: str = "ideal", plant_scenario: ScenarioDraw | None = None) -> dict[str, Any]:
    """The disturbance test of Fig. 20: the measured error with and without the sensor step.

    Returns the spike at each edge, the largest error in the quiet windows (from ``SETTLE_S`` after
    an edge to the next edge) with the fault and without it (same windows), all in m.
    """
    row = ROWS[FAULT_ROW]
    runs = {}
    for name, step in (("fault", step_m), ("clean", 0.0)):
        res = simulate(controller, row, duration_s, fault_step_m=step, scenario=scenario, record_truth=False,
                       plant_overrides=plant_overrides, timing=timing, plant_scenario=plant_scenario)
        runs[name] = (res.t, np.abs(res.y - res.r))
    t, e = runs["fault"]
    _, e0 = runs["clean"]
    quiet = (((t >= 3.0) & (t < FAULT_START_S)) | ((t >= FAULT_START_S + SETTLE_S) & (t < FAULT_END_S))
             | (t >= FAULT_END_S + SETTLE_S))

    def spike(edge: float) -> float:
        m = (t >= edge) & (t < edge + SETTLE_S)
        return float(e[m].max())

    return {"step_m": step_m, "spike_on_m": spike(FAULT_START_S), "spike_off_m": spike(FAULT_END_S),
            "quiet_max_fault_m": float(e[quiet].max()), "quiet_max_clean_m": float(e0[quiet].max()),
            "settle_s": SETTLE_S, "duration_s": duration_s}


def within(ours: float, paper: float, low: float = 0.3, high: float = 3.0) -> bool:
    """True if ours / paper lies in [low, high]."""
    return low * paper <= ours <= high * paper


def acceptance(table: Mapping[str, Mapping[str, Mapping[str, Any]]], c1: str, c2: str) -> dict[str, Any]:
    """The issue's checks on the rows present: C1 beats C2 on e1rms in every row and on e1M in all but
    at most one; every figure within 0.3x-3x of the paper's; pressures and estimates inside bounds."""
    rows = [name for name in table if c1 in table[name] and c2 in table[name]]
    rms_wins = [table[r][c1]["e1rms_m"] < table[r][c2]["e1rms_m"] for r in rows]
    max_wins = [table[r][c1]["e1M_m"] < table[r][c2]["e1M_m"] for r in rows]
    ratios_ok = all(within(table[r][c][key], PAPER[r][paper_of(c)][j])
                    for r in rows for c in (c1, c2) for j, key in enumerate(("e1M_m", "e1rms_m")))
    physical = all(table[r][c].get("pressures_inside", True) and table[r][c]["theta_inside"]
                   for r in rows for c in (c1, c2))
    return {"rows": len(rows), "c1_wins_e1rms": sum(rms_wins), "c1_wins_e1M": sum(max_wins),
            "ratios_within_0.3_3": ratios_ok, "pressures_and_estimates_inside": physical,
            "met": bool(all(rms_wins) and sum(max_wins) >= len(rows) - 1 and ratios_ok and physical)}


def _mm(value: float | None) -> str:
    return "n/a" if value is None else f"{value * MM:.3f}"


def comparison_markdown(table: Mapping[str, Mapping[str, Mapping[str, Any]]], c1: str, c2: str) -> str:
    """Table 2 side by side: paper and ours (mm) for C1 and C2, with ours/paper."""
    head = ["trajectory, plant mass", "paper C1 e1M", f"ours {c1} e1M", "ratio", "paper C1 e1rms",
            f"ours {c1} e1rms", "ratio", "paper C2 e1M", f"ours {c2} e1M", "ratio", "paper C2 e1rms",
            f"ours {c2} e1rms", "ratio"]
    return "\n".join(markdown_table(head, (_row_cells(name, runs, c1, c2) for name, runs in table.items()))) + "\n"


def _row_cells(name: str, runs: Mapping[str, Mapping[str, Any]], c1: str, c2: str) -> list[str]:
    """A row of Table 2: paper, ours and ratio of e1M and e1rms for C1, then for C2."""
    cells = [name]
    for c in (c1, c2):
        paper = PAPER[name][paper_of(c)]
        for j, key in enumerate(("e1M_m", "e1rms_m")):
            ours = runs.get(c, {}).get(key)
            cells += [_mm(paper[j]), _mm(ours), ratio_text(ratio(ours, paper[j]))]
    return cells


def rows_named(names: Sequence[str]) -> tuple[Row, ...]:
    """The rows of Table 2 with these names, in order."""
    by_name = {r.name: r for r in ROWS}
    return tuple(by_name[n] for n in names)


def report_over_topics(out: Path, short: bool, run_cases: RunCases) -> str:
    """Table 2 over ROS 2 topics (C1 and C2, e1M and e1rms over the last 10 s) with a report per row
    (``scripts/compare.py --paper zju``): the runs by ``run_cases``, table.json and report.md in ``out``;
    returns the comparison table and the acceptance line."""
    duration, window = (12.0, 6.0) if short else (20.0, 10.0)
    rows = ROWS[:1] + ROWS[-1:] if short else ROWS
    specs = [ExperimentSpec(rig=RIG, controller=name, reference=row.reference_params(), duration=duration,
                            out=out / "runs" / slug(row.name) / name, steady_window_s=window,
                            plant_overrides=f"{{load.mass: {row.mass_kg}}}", initial_position=row.start_m)
             for row in rows for name in PAPER_CONTROLLERS]
    run_cases(specs)
    table: dict[str, dict[str, dict]] = {}
    for row in rows:
        records = load_records([out / "runs" / slug(row.name) / name for name in PAPER_CONTROLLERS])
        table[row.name] = {r.label: {"e1M_m": r.metrics["e_max_ss"], "e1rms_m": r.metrics["e_rms_ss"],
                                     **run_checks(as_closed_loop_result(r), r.label)} for r in records}
        write_report(records, out / slug(row.name), title=f"zju, {row.name}")
    verdict = acceptance(table, *PAPER_CONTROLLERS)
    text = comparison_markdown(table, *PAPER_CONTROLLERS)
    (out / "table.json").write_text(json.dumps({"rig": RIG, "duration_s": duration, "window_s": window,
                                                "runs": table, "acceptance": verdict}, indent=2))
    links = "\n".join(f"- [{name}]({slug(name)}/report.md)" for name in table)
    (out / "report.md").write_text(f"# Meng 2014, Table 2, over ROS 2 topics\n\n{text}\n"
                                   f"Acceptance: `{json.dumps(verdict)}`\n\n## Reports per row\n\n{links}\n")
    return f"{text}\nacceptance: {verdict}"


# ---- the spool study (scripts/zju_spool_study.py, docs/zju.md "What the spool does") ---------------
CHANNELS = ("position", "velocity", "pa", "pb", "ps")
RAIL_V = 4.9  # |u - u0| beyond which a command counts as at a rail [V]
PROBE_PA = 500.0  # +/- pa reading for the finite differences [Pa]
PROBE_LAWS = {"c1": None, "c2": None, "c1_tuned": None,
              "c1 (k3 = h3 = 1)": ("c1", {"gains.k3": 1.0, "gains.h3": 1.0}),
              "c2 (k3 = h3 = 1)": ("c2", {"gains.k3": 1.0, "gains.h3": 1.0})}


def critical_gain(h: float, spool_hz: float | None, zeta: float, delay_samples: int = 0) -> float:
    """Largest K for which K/s (times the spool, if any) under a zero-order hold at ``h`` is stable [1/s].

    ``delay_samples``: whole periods of compute delay in the loop (1 = the DS1103's, z^-1).
    """
    if spool_hz is None and delay_samples == 0:
        return 2.0 / h
    if spool_hz is None:
        num, den = np.array([h]), np.array([1.0, -1.0])  # ZOH of 1/s: h / (z - 1)
    else:
        wn = 2.0 * math.pi * spool_hz
        num, den, _ = signal.cont2discrete(([wn * wn], np.polymul([1.0, 0.0], [1.0, 2.0 * zeta * wn, wn * wn])),
                                           h, "zoh")
        num = np.squeeze(num)
    den = np.polymul(den, [1.0] + [0.0] * delay_samples)

    def stable(k: float) -> bool:
        return bool(np.all(np.abs(np.roots(np.polyadd(den, k * num))) < 1.0))

    low, high = 1.0, 1.0e5
    for _ in range(60):
        mid = math.sqrt(low * high)
        low, high = (mid, high) if stable(mid) else (low, mid)
    return low


def loop_gain(name: str, overrides: Mapping[str, Any] | None, seconds: float = 3.0) -> dict[str, float]:
    """d q_ld / d pa [1/s] of law ``name`` along a run of row 1 on the plant without the spool."""
    rig = Rig.build(RIG, actuator="ideal")  # the law's command as computed
    law = make_controller("zju", name, overrides)
    row, h = ROWS[0], law.spec.period_s
    reference = row.reference()
    rig.reset(row.start_m)
    rig.advance(0)
    gains = []
    for k in range(round(seconds / h)):
        t = k * h
        readings = rig.sensors.sample(rig.state, t)
        y = [readings[c] for c in CHANNELS]
        if k == 0:
            law.reset(t, y)
        if k * h > 1.0 and k % 97 == 0:
            q = []
            for dp in (-PROBE_PA, PROBE_PA):
                probe, yy = copy.deepcopy(law), list(y)
                yy[2] += dp
                probe.step(t, yy, reference.derivatives(t))
                q.append(probe.signals["q_ld"])  # bar/s
            gains.append(-(q[1] - q[0]) / (2.0 * PROBE_PA / 1e5))
        rig.accept(law.step(t, y, reference.derivatives(t)))
        rig.apply(k)
        rig.advance(k + 1)
    g = np.array(gains)
    return {"median_1_per_s": float(np.median(g)), "p10": float(np.percentile(g, 10)),
            "p90": float(np.percentile(g, 90)), "samples": int(g.size)}


def cycle(name: str, scenario: str, seconds: float = 12.0, settle: float = 4.0) -> dict[str, float]:
    """Rails, dominant spool frequency and e1's high-frequency share in a run of row 1."""
    res = simulate(name, ROWS[0], seconds, scenario=scenario)
    u0 = load_zju_params().valve.null_voltage
    late = res.t >= settle
    u, spool, e = res.u[late, 0], res.truth["spool"][late], (res.y - res.r)[late]
    freq = np.fft.rfftfreq(int(late.sum()), res.t[1] - res.t[0])
    spool_spec = np.abs(np.fft.rfft(spool - spool.mean()))
    power = np.abs(np.fft.rfft(e - e.mean())) ** 2
    above5 = freq > 5.0
    return {"command_at_rails": float(np.mean(np.abs(u - u0) > RAIL_V)),
            "spool_at_rails": float(np.mean(np.abs(spool - u0) > RAIL_V)),
            "mean_abs_du_v": float(np.mean(np.abs(np.diff(u)))),
            "spool_peak_hz": float(freq[above5][np.argmax(spool_spec[above5])]),
            "e1_variance_above_10hz": float(power[freq > 10.0].sum() / power.sum()),
            "e1rms_m": float(np.sqrt(np.mean(e**2)))}


def critical_gains(h: float, spool_frequency: float, spool_damping: float) -> dict[str, float]:
    """:func:`critical_gain` without the spool, at 90 Hz, at the valve's ``spool_frequency`` and at 125 Hz,
    each without and with the DS1103's one-sample delay [1/s]."""
    limits = {"no spool": critical_gain(h, None, spool_damping)}
    for hz in (90.0, spool_frequency, 125.0):
        limits[f"{hz:g} Hz"] = critical_gain(h, hz, spool_damping)
    limits["no spool, DS1103 delay"] = critical_gain(h, None, spool_damping, delay_samples=1)
    for hz in (90.0, spool_frequency, 125.0):
        limits[f"{hz:g} Hz, DS1103 delay"] = critical_gain(h, hz, spool_damping, delay_samples=1)
    return limits
