"""The simulation study of Liu, Li, Zhang, Chen 2021 §4: cases, metrics, the published figures, the comparison.

Cases (``config/fetsm_study.yaml``): the 1st and the 2nd position curve, each driving both joints
(Tables 1-4), with Table 5's disturbances and starting points. Controllers: fetsm, etsm, esm, pid
(registry rig ``two_link``). Metrics (:mod:`rig_experiments.metrics`, where they are defined):

- average tracking error (Table 7): mean over the samples of |qd_j - q_j| (rad), q the true angle
  (:func:`~rig_experiments.metrics.average_error`);
- convergence time (§4.1): with e_ref = |e_j| of the ESM at t = 1 s on the same curve and joint, the
  first sample time at which |e_j| <= e_ref (s; :func:`~rig_experiments.metrics.convergence_time`);
- chattering time (Table 9, s) and maximum chattering amplitude (Table 10, N m) of the torque tau_j
  (:func:`~rig_experiments.metrics.chattering`), with the measure's window and amplitude threshold
  of ``chattering`` in the study's YAML.

:func:`simulate` builds the plant (``plant_nodes``) and runs one case in process with :func:`run_closed_loop`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Literal

import numpy as np

from controller_nodes.errors import ParameterError
from controller_nodes.joint_curves import (
    CASE_NAMES,
    CURVES_CONFIG,
    CURVES_NODE,
    CaseCurvesParams,
    CurveSetParams,
    JointCurves,
    case_reference,
)
from controller_nodes.registry import make_controller
from msgs_bridge.params import load_parameters, param
from msgs_bridge.share import config_file
from plant_nodes.rig import Rig
from plant_nodes.scenarios import ScenarioChoice
from rig_experiments.closed_loop import ClosedLoopResult, run_closed_loop
from rig_experiments.metrics import average_error, chattering, convergence_time
from rig_experiments.studies.tables import markdown_table, ratio, significant

RIG = "two_link"
CONTROLLERS = ("fetsm", "etsm", "esm", "pid")
CASES = CASE_NAMES
COLUMNS = (("curve1", 0), ("curve1", 1), ("curve2", 0), ("curve2", 1))  # Table 7's four columns

# ---- the paper's figures (Liu 2021 §4) ------------------------------------------------------------
# Table 7: average tracking error (rad), columns (curve, joint) as COLUMNS.
PAPER_TABLE7 = {"fetsm": (4.34e-4, 1.16e-4, 2.11e-4, 2.14e-4), "etsm": (4.26e-4, 1.37e-4, 1.70e-4, 2.79e-4),
                "esm": (2.30e-3, 2.00e-3, 1.40e-3, 3.40e-3), "pid": (3.80e-3, 1.70e-3, 6.00e-3, 2.00e-3)}
# §4.1: time (s) to reach the ESM's error at 1 s.
PAPER_CONVERGENCE = {"fetsm": (0.195, 0.260, 0.175, 0.045), "etsm": (0.195, 0.260, 0.175, 0.047)}
# Table 9: chattering time (s); Table 10: maximum chattering amplitude (N m).
PAPER_CHATTER_TIME = {"fetsm": (0.55, 0.58, 0.42, 0.11), "etsm": (9.67, 8.81, 6.76, 6.76)}
PAPER_CHATTER_AMPLITUDE = {"fetsm": (10.24, 2.21, 10.26, 2.22), "pid": (2.85e3, 1.68e3, 1.30e3, 1.87e3)}
PAPER_CHATTER_TIME_REDUCTION = 0.9475  # FETSM vs ETSM, mean over the four columns (abstract, §4.2)
PAPER_AMPLITUDE_REDUCTION_MIN = 0.9921  # FETSM vs PID, smallest over the four columns


# ---- parameters --------------------------------------------------------------------------------
@dataclass(frozen=True)
class DisturbanceOverride:
    """delta_j(t) = A exp(-a (t - tc)^2) + B sin(w t + phi) (N m): the plant's disturbance fields."""

    gaussian_amplitude: float = param(unit="N m", doc="A")
    gaussian_rate: float = param(unit="1/s^2", doc="a", low=0.0)
    gaussian_centre: float = param(unit="s", doc="tc")
    sine_amplitude: float = param(unit="N m", doc="B")
    sine_rate: float = param(unit="rad/s", doc="w")
    sine_phase: float = param(unit="rad", doc="phi")


@dataclass(frozen=True)
class CaseDisturbance:
    """Table 5's disturbance of each joint for one case."""

    joint1: DisturbanceOverride
    joint2: DisturbanceOverride


@dataclass(frozen=True)
class CaseParams(CaseCurvesParams):
    """One case: the curve of each joint, the starting point and the disturbances (Table 5)."""

    start: tuple[float, ...] = param(unit="rad", doc="[q1, q2] at t = 0, at rest")
    disturbance: CaseDisturbance


@dataclass(frozen=True)
class CasesParams:
    """The paper's two cases."""

    curve1: CaseParams
    curve2: CaseParams


@dataclass(frozen=True)
class ChatteringParams:
    """The chattering measure of the module docstring."""

    window: float = param(unit="s", doc="a reversal marks +/- window/2 around it as chattering", low=0.0,
                          low_exclusive=True)
    amplitude_threshold: float = param(unit="N m", doc="smallest reversal amplitude that counts", low=0.0,
                                       low_exclusive=True)

    @property
    def measure(self) -> dict[str, float]:
        """The keyword arguments of :func:`rig_experiments.metrics.chattering`."""
        return {"window": self.window, "amplitude_threshold": self.amplitude_threshold}


@dataclass(frozen=True)
class StudyParams(CurveSetParams):
    """Everything the study needs besides the controllers' own YAML (node ``fetsm_study``): the curves'
    part (continuity, rounding, curves, the cases' tables) is the references' (joint_curves)."""

    cases: CasesParams
    duration: float = param(unit="s", doc="length of a run", low=0.0, low_exclusive=True)
    period: float = param(unit="s", doc="control (and plant step) period of the reproduction", low=0.0,
                          low_exclusive=True)
    velocity: Literal["measured", "difference"] = param(doc="joint rates of the laws: the true ones (the "
                                                        "paper's full state) or from the encoders")
    counts_per_rev: int = param(unit="counts/rev", doc="encoder resolution of the runs; 0 = ideal", low=0)
    chattering: ChatteringParams

    def case(self, name: str) -> CaseParams:
        """The case ``name`` ('curve1' or 'curve2')."""
        if name not in CASES:
            raise ParameterError(f"no case '{name}' (cases: {', '.join(CASES)})")
        return getattr(self.cases, name)


def load_study_params(path: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> StudyParams:
    """The study's parameters from ``config/fetsm_study.yaml`` (or ``path``) with dotted ``overrides``."""
    source = config_file("controller_nodes", CURVES_CONFIG) if path is None else Path(path)
    return load_parameters(StudyParams, source, CURVES_NODE, overrides=overrides)


def reference(study: StudyParams, case: str) -> JointCurves:
    """The two-joint reference of ``case`` (the study's tables, as ``joint_curves`` makes them)."""
    return case_reference(study, case)


def plant_overrides(study: StudyParams, case: str) -> dict[str, Any]:
    """Dotted plant-parameter overrides of ``case``: its disturbances, its start, the encoder resolution."""
    c = study.case(case)
    out: dict[str, Any] = {"initial.q": list(c.start), "encoders.counts_per_rev": study.counts_per_rev}
    for joint in ("joint1", "joint2"):
        d = getattr(c.disturbance, joint)
        for f in fields(d):
            out[f"disturbance.{joint}.{f.name}"] = getattr(d, f.name)
    return out


def simulate(study: StudyParams, controller: str, case: str, *, period: float | None = None,
             overrides: Mapping[str, Any] | None = None, scenario: ScenarioChoice | None = None,
             plant: Mapping[str, Any] | None = None) -> ClosedLoopResult:
    """One run of ``controller`` on ``case`` in process, at ``period`` (s; default ``study.period``),
    on ``scenario``'s plant (:mod:`plant_nodes.scenarios`; None: the nominal one); ``plant``: dotted plant
    overrides on top of the case's (a mismatched arm, scaled disturbances)."""
    h = study.period if period is None else period
    law_overrides = {"period": h, "velocity.estimator": study.velocity, **(overrides or {})}
    law = make_controller(RIG, controller, law_overrides)
    # The paper's simulation: torques applied as computed (no range check), at the study's period.
    rig = Rig.build(RIG, overrides={**plant_overrides(study, case), **(plant or {}), "period": h}, actuator="ideal",
                    scenario=scenario)
    return run_closed_loop(rig, law, reference(study, case), n_periods=n_periods(study, h),
                           x0=tuple(study.case(case).start))


def n_periods(study: StudyParams, period: float) -> int:
    """A run's samples at ``period`` (s): t_k = k h < duration, the curves' span."""
    return math.floor(study.duration / period + 1e-9)


# ---- metrics --------------------------------------------------------------------------------------
def tracking_errors(result: ClosedLoopResult) -> np.ndarray:
    """qd - q (rad), one column per joint, q the plant's true angles."""
    true = np.column_stack([result.truth["q1"], result.truth["q2"]])
    return result.r - true


def run_metrics(result: ClosedLoopResult, study: StudyParams) -> dict[str, Any]:
    """Per-joint average error, chattering time and amplitude, saturation of one run."""
    errors = tracking_errors(result)
    period = float(result.t[1] - result.t[0])
    chatter = [chattering(result.u[:, j], period, **study.chattering.measure) for j in range(result.u.shape[1])]
    return {"average_error_rad": average_error(errors), "chattering_time_s": [c[0] for c in chatter],
            "chattering_amplitude_nm": [c[1] for c in chatter],
            "max_abs_torque_nm": [float(v) for v in np.max(np.abs(result.u), axis=0)],
            "saturated_steps": result.stats.get("saturated_steps", 0), "period_s": period}


def run_study(study: StudyParams, controllers: Sequence[str] = CONTROLLERS, cases: Sequence[str] = CASES, *,
              period: float | None = None, progress: bool = False,
              scenario: ScenarioChoice | None = None) -> dict[str, Any]:
    """{case: {controller: metrics}} plus the convergence times against the ESM's error at 1 s."""
    runs: dict[str, dict[str, Any]] = {}
    for case in cases:
        runs[case] = {}
        errors: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for name in controllers:
            result = simulate(study, name, case, period=period, scenario=scenario)
            runs[case][name] = run_metrics(result, study)
            errors[name] = (result.t, tracking_errors(result))
            if progress:
                m = runs[case][name]
                print(f"{case} {name:6s} mean|e| {m['average_error_rad']}  chatter "
                      f"{m['chattering_time_s']} s  {m['chattering_amplitude_nm']} N m", flush=True)
        if "esm" in errors:
            t_esm, e_esm = errors["esm"]
            k = int(np.argmin(np.abs(t_esm - 1.0)))
            for name, (t, e) in errors.items():
                refs = [abs(float(e_esm[k, j])) for j in range(e.shape[1])]
                runs[case][name]["convergence_s"] = [convergence_time(t, e[:, j], refs[j])
                                                     for j in range(e.shape[1])]
    return runs


# ---- comparison with the paper ---------------------------------------------------------------------
def column(runs: Mapping[str, Any], controller: str, metric: str) -> list[float | None]:
    """The four Table-7 columns of ``metric`` for ``controller`` (None where not run)."""
    out: list[float | None] = []
    for case, joint in COLUMNS:
        m = runs.get(case, {}).get(controller)
        out.append(None if m is None or metric not in m else m[metric][joint])
    return out


def comparison(runs: Mapping[str, Any]) -> dict[str, Any]:
    """Paper vs ours vs ratio for Tables 7, 9, 10 and §4.1, and the acceptance checks."""
    tables = {"table7_average_error_rad": (PAPER_TABLE7, "average_error_rad"),
              "convergence_s": (PAPER_CONVERGENCE, "convergence_s"),
              "table9_chattering_time_s": (PAPER_CHATTER_TIME, "chattering_time_s"),
              "table10_chattering_amplitude_nm": (PAPER_CHATTER_AMPLITUDE, "chattering_amplitude_nm")}
    out: dict[str, Any] = {}
    for key, (paper, metric) in tables.items():
        rows = {}
        for name, values in paper.items():
            ours = column(runs, name, metric)
            rows[name] = {"paper": list(values), "ours": ours,
                          "ratio": [ratio(o, p) for o, p in zip(ours, values, strict=True)]}
        out[key] = rows
    out["checks"] = acceptance(runs)
    return out


def _reduction(ours: Sequence[float | None], other: Sequence[float | None]) -> list[float | None]:
    return [None if a is None or not b else 1.0 - a / b for a, b in zip(ours, other, strict=True)]


def acceptance(runs: Mapping[str, Any]) -> dict[str, Any]:
    """The issue's acceptance figures: orderings of Table 7, chattering reductions, 0.5x-2x of Table 7."""
    err = {name: column(runs, name, "average_error_rad") for name in CONTROLLERS}
    out: dict[str, Any] = {}
    if all(None not in err[n] for n in CONTROLLERS):
        worst_tsm = [max(a, b) for a, b in zip(err["fetsm"], err["etsm"], strict=True)]  # type: ignore[type-var]
        best_other = [min(a, b) for a, b in zip(err["esm"], err["pid"], strict=True)]  # type: ignore[type-var]
        out["tsm_ahead_of_esm_and_pid"] = [w / b for w, b in zip(worst_tsm, best_other, strict=True)]
        out["table7_within_half_to_double"] = {
            name: [0.5 <= o / p <= 2.0 for o, p in zip(err[name], PAPER_TABLE7[name], strict=True)]  # type: ignore[operator]
            for name in CONTROLLERS}
    time_f, time_e = column(runs, "fetsm", "chattering_time_s"), column(runs, "etsm", "chattering_time_s")
    amp_f, amp_p = column(runs, "fetsm", "chattering_amplitude_nm"), column(runs, "pid", "chattering_amplitude_nm")
    cut_time, cut_amp = _reduction(time_f, time_e), _reduction(amp_f, amp_p)
    out["chattering_time_reduction_vs_etsm"] = {"per_column": cut_time, "paper_mean": PAPER_CHATTER_TIME_REDUCTION,
                                                "mean": _mean(cut_time)}
    out["amplitude_reduction_vs_pid"] = {"per_column": cut_amp, "paper_min": PAPER_AMPLITUDE_REDUCTION_MIN,
                                         "min": min((v for v in cut_amp if v is not None), default=None)}
    return out


def _mean(values: Sequence[float | None]) -> float | None:
    known = [v for v in values if v is not None]
    return sum(known) / len(known) if known else None


def comparison_markdown(comp: Mapping[str, Any], title: str) -> str:
    """Paper | ours | ratio per column, one block per table."""
    head = ["controller", *(f"{c} j{j + 1} paper / ours / ratio" for c, j in COLUMNS)]
    lines = [f"### {title}", ""]
    for key, rows in comp.items():
        if key == "checks":
            continue
        lines += [f"**{key}**", "", *markdown_table(head, (_comparison_cells(name, row) for name, row in rows.items())),
                  ""]
    checks = comp["checks"]
    t, a = checks["chattering_time_reduction_vs_etsm"], checks["amplitude_reduction_vs_pid"]
    lines += [f"FETSM chattering time vs ETSM: {_pct(t['mean'])} shorter on average (paper "
              f"{_pct(t['paper_mean'])}); per column {', '.join(_pct(v) for v in t['per_column'])}.",
              f"FETSM maximum chattering amplitude vs PID: at least {_pct(a['min'])} lower (paper at least "
              f"{_pct(a['paper_min'])}); per column {', '.join(_pct(v) for v in a['per_column'])}.", ""]
    return "\n".join(lines)


def _comparison_cells(controller: str, row: Mapping[str, Any]) -> list[str]:
    """The controller, then paper / ours / ratio in each column."""
    return [controller, *(f"{significant(p)} / {significant(o)} / {significant(r, digits=2)}"
                          for p, o, r in zip(row["paper"], row["ours"], row["ratio"], strict=True))]


def _pct(value: float | None) -> str:
    return "n/a" if value is None else f"{100.0 * value:.2f} %"
