"""Liu, Li, Zhang, Chen 2021 Table 8 (robustness) and the ordering of FETSM, ETSM, ESM under a mismatched arm.

Table 8, "the averages of the maximum error caused by disturbances", is read three ways (all computed,
``fetsm_robustness.table8`` in ``rig_experiments/config/robustness.yaml``):

- ``peaks`` (the reading used): per joint, the windows where the disturbance abs(delta_j) is at least
  ``fraction`` of its peak (curve 1: one window around the Gaussian's peak at 5 s; curve 2: one per half
  period of the sine), samples before ``settle`` dropped; the cell is the mean over the windows of the
  maximum abs(e_j) in each;
- ``settled``: the maximum abs(e_j) after ``settle``, one number per run;
- ``intervals``: the mean over the curve's intervals (Tables 1-4) of the maximum abs(e_j) after ``settle``.

The mismatch: the plant's masses m1, m2 drawn in nominal (1 +/- m) per seed, a payload added to m2, and
Table 5's disturbance amplitudes scaled; the laws keep their nominal model and kappa. Every run is
:func:`liu2021_fetsm.simulate`'s closed loop at the study's period (0.1 ms, full state), in worker processes.

:func:`run_study` runs the runs of one law (with its overrides), one case and one period together, as the
plants of one batch (:func:`rig_experiments.batch_loop.run_closed_loops`: one compiled call per period for
the arms, the laws in a loop), each built and run as ``simulate`` builds and runs it; every row equals the
per-run path's (``batched=False``: one :func:`run_one` a run), bit for bit
(tests/rig_experiments/studies/test_liu2021_fetsm_robustness.py).
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from controller_nodes.errors import ParameterError
from controller_nodes.registry import make_controller
from msgs_bridge.params import load_parameters, param
from msgs_bridge.share import config_file
from plant_nodes.models.two_link import load_two_link_params
from rig_experiments.batch_loop import run_closed_loops
from rig_experiments.closed_loop import ClosedLoopResult
from rig_experiments.metrics import average_error
from rig_experiments.studies import liu2021_fetsm as fs
from rig_experiments.studies.mismatch_robustness import band_text, fraction_below, relative_draw, spread
from rig_experiments.studies.tables import markdown_table, ratio, significant
from rig_experiments.sweep import map_in_processes, rows_in_parts

LAWS = ("fetsm", "etsm", "esm")
READINGS = ("peaks", "settled", "intervals")
AXES = ("nominal", "diagnostics", "masses", "payload", "disturbance")
DIAGNOSTIC_PERIOD, DIAGNOSTIC_LAYER = "diagnostic: rig period", "diagnostic: FETSM layer"
CONFIG, NODE = "robustness.yaml", "fetsm_robustness"
# Table 8 (rad), columns as fs.COLUMNS; the text's overall averages and robustness gains (§4.1).
PAPER_TABLE8 = {"fetsm": (9.74e-5, 9.17e-5, 9.84e-5, 8.79e-5), "etsm": (3.31e-5, 2.53e-4, 3.03e-5, 2.22e-4),
                "esm": (1.18e-3, 4.94e-3, 1.46e-3, 4.25e-3)}
PAPER_OVERALL = {"fetsm": 9.39e-5, "etsm": 1.35e-4, "esm": 2.96e-3}
PAPER_GAIN = {"etsm": 0.3024, "esm": 0.9683}  # 1 - FETSM / other, overall


@dataclass(frozen=True)
class Table8Params:
    """The reading of Table 8 (module docstring)."""

    fraction: float = param(unit="1", doc="window: abs(delta_j) >= fraction * its peak", low=0.0, high=1.0,
                            low_exclusive=True)
    settle: float = param(unit="s", doc="samples before it are left out", low=0.0)


@dataclass(frozen=True)
class MassAxis:
    """m1, m2 of the plant drawn in nominal (1 +/- magnitude), ``seeds`` draws per magnitude."""

    magnitudes: tuple[float, ...] = param(unit="1", doc="relative half-widths, each in (0, 1)")
    seeds: int = param(unit="1", doc="draws per magnitude", low=1)


@dataclass(frozen=True)
class Diagnostics:
    """Table 8 on the nominal plant with one setting changed, to explain the ratios (not a reproduction)."""

    period: float = param(unit="s", doc="the rig's control period instead of the study's", low=0.0,
                          low_exclusive=True)
    boundary_layer: float = param(unit="1", doc="the FETSM's fuzzy layer sigma instead of the paper's",
                                  low=0.0, low_exclusive=True)


@dataclass(frozen=True)
class RobustnessParams:
    """Node ``fetsm_robustness`` of ``config/robustness.yaml``."""

    table8: Table8Params
    diagnostics: Diagnostics
    masses: MassAxis
    payloads: tuple[float, ...] = param(unit="kg", doc="added to m2 of the plant")
    disturbance_scales: tuple[float, ...] = param(unit="1", doc="Table 5's amplitudes times this")

    def __post_init__(self) -> None:
        if any(not 0.0 < m < 1.0 for m in self.masses.magnitudes):
            raise ParameterError(f"masses.magnitudes {self.masses.magnitudes}: each must lie in (0, 1) "
                                 "(a mass drawn at nominal (1 - m) must stay positive)")
        if any(p <= 0.0 for p in self.payloads):
            raise ParameterError(f"payloads {self.payloads}: each must be > 0 kg")
        if any(s < 0.0 for s in self.disturbance_scales):
            raise ParameterError(f"disturbance_scales {self.disturbance_scales}: each must be >= 0")


def load_robustness_params(path: str | Path | None = None,
                           overrides: Mapping[str, Any] | None = None) -> RobustnessParams:
    """The study's parameters from ``rig_experiments/config/robustness.yaml`` (or ``path``)."""
    source = config_file("rig_experiments", CONFIG) if path is None else Path(path)
    return load_parameters(RobustnessParams, source, NODE, overrides=overrides)


# ---- the mismatch (one function: the scenario draw) ------------------------------------------------
def nominal_masses() -> dict[str, float]:
    """The plant's own m1, m2 (plant_nodes/config/two_link.yaml) as dotted names."""
    arm = load_two_link_params().arm
    return {"arm.mass1": arm.mass1, "arm.mass2": arm.mass2}


def mass_draw(seed: int, magnitude: float) -> dict[str, float]:
    """Plant overrides m1, m2 = nominal (1 + magnitude u), u uniform in [-1, 1] per mass from ``seed``."""
    return relative_draw(seed, magnitude, nominal_masses(), (("arm.mass1",), ("arm.mass2",)))


def payload(kg: float) -> dict[str, float]:
    """Plant override: ``kg`` added to m2, the point mass at link 2's end."""
    return {"arm.mass2": nominal_masses()["arm.mass2"] + kg}


def disturbance_scaled(study: fs.StudyParams, case: str, scale: float) -> dict[str, float]:
    """Plant overrides: Table 5's Gaussian and sine amplitudes of ``case`` times ``scale``."""
    out = {}
    for joint in ("joint1", "joint2"):
        d = getattr(study.case(case).disturbance, joint)
        out[f"disturbance.{joint}.gaussian_amplitude"] = d.gaussian_amplitude * scale
        out[f"disturbance.{joint}.sine_amplitude"] = d.sine_amplitude * scale
    return out


# ---- Table 8's readings ------------------------------------------------------------------------------
def windows(t: np.ndarray, delta: np.ndarray, fraction: float, settle: float) -> list[tuple[int, int]]:
    """Index ranges [a, b) where abs(delta) >= fraction * max abs(delta) and t >= settle."""
    peak = float(np.max(np.abs(delta)))
    inside = (np.abs(delta) >= fraction * peak) & (t >= settle) if peak > 0.0 else np.zeros(t.size, bool)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], inside.astype(np.int8), [0]))))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def mean_of_maxima(error: np.ndarray, ranges: Sequence[tuple[int, int]]) -> float | None:
    """Mean over ``ranges`` of max abs(error) in each; None without a range."""
    maxima = [float(np.max(np.abs(error[a:b]))) for a, b in ranges if b > a]
    return float(np.mean(maxima)) if maxima else None


def interval_ranges(t: np.ndarray, starts: Sequence[float], settle: float) -> list[tuple[int, int]]:
    """Index ranges of the curve's intervals (their starts, s), each cut to t >= settle."""
    out = []
    for a, b in itertools.pairwise([*starts, float("inf")]):
        idx = np.flatnonzero((t >= max(a, settle)) & (t < b))
        if idx.size:
            out.append((int(idx[0]), int(idx[-1]) + 1))
    return out


def table8_cells(t: np.ndarray, e: np.ndarray, delta: np.ndarray, starts: Sequence[Sequence[float]],
                 reading: Table8Params) -> dict[str, list[float | None]]:
    """{reading: [joint 1, joint 2]} of one run: e and delta have a column per joint."""
    out: dict[str, list[float | None]] = {r: [] for r in READINGS}
    late = [(int(np.searchsorted(t, reading.settle)), t.size)]
    for j in range(e.shape[1]):
        out["peaks"].append(mean_of_maxima(e[:, j], windows(t, delta[:, j], reading.fraction, reading.settle)))
        out["settled"].append(mean_of_maxima(e[:, j], late))
        out["intervals"].append(mean_of_maxima(e[:, j], interval_ranges(t, starts[j], reading.settle)))
    return out


def _curve_starts(study: fs.StudyParams, case: str) -> list[list[float]]:
    c = study.case(case)
    return [list(getattr(study.curves, c.joint1).starts), list(getattr(study.curves, c.joint2).starts)]


# ---- runs --------------------------------------------------------------------------------------------
def run_one(spec: Mapping[str, Any]) -> dict[str, Any]:
    """One run: ``spec`` = law, case, plant overrides, the Table 8 reading (a dict) and ``keep`` (the trace)."""
    study = fs.load_study_params()
    result = fs.simulate(study, spec["law"], spec["case"], period=spec.get("period"),
                         overrides=spec.get("law_overrides"), plant=spec["plant"])
    return _row(spec, result, study)


def _row(spec: Mapping[str, Any], result: ClosedLoopResult, study: fs.StudyParams) -> dict[str, Any]:
    """A run's figures from its closed loop's result (the same whichever path ran it)."""
    reading = Table8Params(**spec["reading"])
    e = fs.tracking_errors(result)
    delta = np.column_stack([result.truth["disturbance1"], result.truth["disturbance2"]])
    out = {"law": spec["law"], "case": spec["case"], "axis": spec["axis"], "magnitude": spec["magnitude"],
           "seed": spec["seed"], "plant": dict(spec["plant"]),
           "table8": table8_cells(result.t, e, delta, _curve_starts(study, spec["case"]), reading),
           "average_error_rad": average_error(e),
           "max_abs_torque_nm": [float(v) for v in np.max(np.abs(result.u), axis=0)]}
    if spec.get("keep"):
        step = max(1, result.t.size // 5000)
        out["trace"] = {"t": result.t[::step].tolist(), "e": e[::step].T.tolist(), "delta": delta[::step].T.tolist()}
    return out


def _group(spec: Mapping[str, Any]) -> tuple[str, str, float | None, str]:
    """What the runs of one batch share: the law, its overrides, the case (reference, start) and the period."""
    law_overrides = json.dumps(sorted((spec.get("law_overrides") or {}).items()))
    return spec["law"], spec["case"], spec.get("period"), law_overrides


def _parts(items: Sequence[Mapping[str, Any]]) -> list[list[int]]:
    """Indices of the runs per batch (one law with its overrides, one case, one period), the largest first
    (so that the worker processes finish together; a run at the rig's period is a tenth of one at the
    study's)."""
    groups: dict[tuple[str, str, float | None, str], list[int]] = {}
    for i, spec in enumerate(items):
        groups.setdefault(_group(spec), []).append(i)
    study_period = fs.load_study_params().period
    return sorted(groups.values(), key=lambda p: -len(p) / (items[p[0]].get("period") or study_period))


def _run_part(part: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The rows of runs of one law and one case at one period, their plants one batch, each plant built and
    run as :func:`liu2021_fetsm.simulate` builds and runs it (its law, plant overrides, period, start and
    length); the laws' signals, which no row reads, not recorded."""
    study = fs.load_study_params()
    first = part[0]
    case, h = first["case"], study.period if first.get("period") is None else first["period"]
    law_overrides = {"period": h, "velocity.estimator": study.velocity, **(first.get("law_overrides") or {})}
    laws = [make_controller(fs.RIG, first["law"], law_overrides) for _ in part]
    plants = [{**fs.plant_overrides(study, case), **spec["plant"], "period": h} for spec in part]
    results = run_closed_loops(fs.RIG, laws, fs.reference(study, case), n_periods=fs.n_periods(study, h),
                               plant_overrides=plants, x0=tuple(study.case(case).start), actuator="ideal",
                               record_signals=False)
    return [_row(spec, result, study) for spec, result in zip(part, results, strict=True)]


def specs(params: RobustnessParams, axes: Sequence[str] = AXES,
          laws: Sequence[str] = LAWS) -> list[dict[str, Any]]:
    """Every run of the study: (axis, magnitude, seed) x case x law."""
    study = fs.load_study_params()
    reading = {f.name: getattr(params.table8, f.name) for f in fields(params.table8)}
    draws: list[tuple[str, float, int, Mapping[str, float] | None]] = []
    if "nominal" in axes:
        draws.append(("nominal", 0.0, 0, None))
    if "masses" in axes:
        draws += [("masses", m, s, mass_draw(s, m)) for m in params.masses.magnitudes
                  for s in range(params.masses.seeds)]
    if "payload" in axes:
        draws += [("payload", p, 0, payload(p)) for p in params.payloads]
    out = []
    for axis, magnitude, seed, plant in draws:
        for case in fs.CASES:
            for law in laws:
                out.append({"law": law, "case": case, "axis": axis, "magnitude": magnitude, "seed": seed,
                            "plant": plant or {}, "reading": reading, "keep": axis == "nominal"})
    if "diagnostics" in axes:
        d = params.diagnostics
        for axis, period, law_overrides in ((DIAGNOSTIC_PERIOD, d.period, None),
                                            (DIAGNOSTIC_LAYER, None, {"fuzzy.boundary_layer": d.boundary_layer})):
            for case in fs.CASES:
                for law in (laws if axis == DIAGNOSTIC_PERIOD else ("fetsm",)):
                    out.append({"law": law, "case": case, "axis": axis, "magnitude": 0.0, "seed": 0, "plant": {},
                                "reading": reading, "keep": False, "period": period, "law_overrides": law_overrides})
    if "disturbance" in axes:
        for scale in params.disturbance_scales:
            for case in fs.CASES:
                for law in laws:
                    out.append({"law": law, "case": case, "axis": "disturbance", "magnitude": scale, "seed": 0,
                                "plant": disturbance_scaled(study, case, scale), "reading": reading, "keep": False})
    return out


def run_study(params: RobustnessParams, processes: int = 2, axes: Sequence[str] = AXES,
              laws: Sequence[str] = LAWS, batched: bool = True) -> list[dict[str, Any]]:
    """Every run's figures (:func:`run_one`'s rows, in :func:`specs`' order), in ``processes`` worker processes
    (1: in this one): the runs of one law, one case and one period as the plants of one batch, or one run at
    a time (``batched=False``; the same rows)."""
    return run_specs(specs(params, axes, laws), processes, batched)


def run_specs(items: Sequence[Mapping[str, Any]], processes: int = 2, batched: bool = True) -> list[dict[str, Any]]:
    """The rows of ``items`` (:func:`specs`' runs, any subset), in their order; see :func:`run_study`."""
    if not batched:
        return [run_one(s) for s in items] if processes == 1 else map_in_processes(run_one, items, processes)
    return rows_in_parts(items, _parts(items), _run_part, processes)


# ---- tables ------------------------------------------------------------------------------------------
def columns(runs: Sequence[Mapping[str, Any]], law: str, reading: str, axis: str = "nominal",
            magnitude: float = 0.0, seed: int = 0) -> list[float | None]:
    """Table 8's four columns (fs.COLUMNS) of ``law`` for one draw."""
    by_case = {r["case"]: r for r in runs if r["law"] == law and r["axis"] == axis
               and r["magnitude"] == magnitude and r["seed"] == seed}
    return [by_case[c]["table8"][reading][j] if c in by_case else None for c, j in fs.COLUMNS]


def overall(values: Sequence[float | None]) -> float | None:
    """The paper's overall figure: the mean of the four columns (None if one is missing)."""
    return None if any(v is None for v in values) else float(np.mean(values))


def table8(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Paper / ours / ratio per cell and reading on the nominal plant, with the overall averages and gains;
    the diagnostics' rows (``<law>, <diagnostic>``) where they were run."""
    out: dict[str, Any] = {}
    for reading in READINGS:
        rows = {}
        for law in LAWS:
            ours = columns(runs, law, reading)
            rows[law] = {"paper": list(PAPER_TABLE8[law]), "ours": ours,
                         "ratio": [ratio(o, p) for o, p in zip(ours, PAPER_TABLE8[law], strict=True)],
                         "overall": overall(ours), "paper_overall": PAPER_OVERALL[law]}
        f = rows["fetsm"]["overall"]
        gains = {other: (None if f is None or not rows[other]["overall"] else 1.0 - f / rows[other]["overall"])
                 for other in ("etsm", "esm")}
        for axis in (DIAGNOSTIC_PERIOD, DIAGNOSTIC_LAYER):
            for law in LAWS:
                ours = columns(runs, law, reading, axis)
                if all(v is None for v in ours):
                    continue
                rows[f"{law}, {axis}"] = {"paper": list(PAPER_TABLE8[law]), "ours": ours,
                                          "ratio": [ratio(o, p) for o, p in zip(ours, PAPER_TABLE8[law], strict=True)],
                                          "overall": overall(ours), "paper_overall": PAPER_OVERALL[law]}
        out[reading] = {"rows": rows, "fetsm_gain": gains, "paper_gain": PAPER_GAIN}
    return out


def curves(runs: Sequence[Mapping[str, Any]], reading: str = "peaks") -> dict[str, Any]:
    """Per axis, magnitude and law: the overall Table 8 figure over seeds (median, min, max) and the
    fraction of draws in which FETSM beats ETSM; plus the mean Table 7 error (same statistics)."""
    out: dict[str, Any] = {}
    nominal = [r for r in runs if r["axis"] == "nominal"]
    for axis in [a for a in ("masses", "payload", "disturbance") if any(r["axis"] == a for r in runs)]:
        sub = [r for r in runs if r["axis"] == axis]
        rows = []
        for magnitude in sorted({r["magnitude"] for r in sub}):
            draws = sorted({r["seed"] for r in sub if r["magnitude"] == magnitude})
            row: dict[str, Any] = {"magnitude": magnitude, "seeds": len(draws)}
            per_law = {}
            for law in LAWS:
                t8 = [overall(columns(sub, law, reading, axis, magnitude, s)) for s in draws]
                t7 = [_overall_t7(sub, law, axis, magnitude, s) for s in draws]
                per_law[law] = t8
                row[law] = {"table8": spread(t8), "table7": spread(t7)}
            row["fetsm_beats_etsm"] = fraction_below(per_law["fetsm"], per_law["etsm"])
            row["fetsm_beats_esm"] = fraction_below(per_law["fetsm"], per_law["esm"])
            rows.append(row)
        out[axis] = rows
    if nominal:
        out["nominal"] = {law: overall(columns(nominal, law, reading)) for law in LAWS}
    return out


def _overall_t7(runs: Sequence[Mapping[str, Any]], law: str, axis: str, magnitude: float, seed: int) -> float | None:
    by_case = {r["case"]: r for r in runs if r["law"] == law and r["axis"] == axis
               and r["magnitude"] == magnitude and r["seed"] == seed}
    values = [by_case[c]["average_error_rad"][j] if c in by_case else None for c, j in fs.COLUMNS]
    return overall(values)


def table8_markdown(t8: Mapping[str, Any]) -> str:
    """Paper / ours / ratio per cell for each reading, the overall averages and FETSM's gains."""
    head = ["reading", "law", *(f"{c} j{j + 1}: paper / ours / ratio" for c, j in fs.COLUMNS), "overall: paper / ours"]
    rows = []
    for reading, block in t8.items():
        for law, row in block["rows"].items():
            rows.append([reading, law, *(f"{significant(p)} / {significant(o)} / {significant(r, digits=2)}"
                                         for p, o, r in zip(row["paper"], row["ours"], row["ratio"], strict=True)),
                         f"{significant(row['paper_overall'])} / {significant(row['overall'])}"])
    lines = markdown_table(head, rows)
    lines.append("")
    for reading, block in t8.items():
        g = block["fetsm_gain"]
        lines.append(f"- {reading}: FETSM overall {_pct(g['etsm'])} better than ETSM (paper 30.24 %), "
                     f"{_pct(g['esm'])} better than ESM (paper 96.83 %)")
    return "\n".join(lines) + "\n"


def curves_markdown(c: Mapping[str, Any]) -> str:
    """Per axis: the overall Table 8 figure (median [min, max] over seeds) of each law, and FETSM's wins."""
    lines = []
    for axis, rows in c.items():
        if axis == "nominal":
            continue
        head = ["magnitude", "seeds", *(f"{law} overall Table 8 (rad)" for law in LAWS),
                "FETSM < ETSM", "FETSM < ESM", *(f"{law} Table 7 (rad)" for law in LAWS)]
        body = [[f"{r['magnitude']:g}", str(r["seeds"]), *(band_text(r[law]["table8"]) for law in LAWS),
                 _pct(r["fetsm_beats_etsm"]), _pct(r["fetsm_beats_esm"]),
                 *(band_text(r[law]["table7"]) for law in LAWS)] for r in rows]
        lines += [f"**{axis}**", "", *markdown_table(head, body), ""]
    return "\n".join(lines)


def _pct(value: float | None) -> str:
    return "n/a" if value is None else f"{100.0 * value:.1f} %"


# ---- figures -----------------------------------------------------------------------------------------
def error_figure(runs: Sequence[Mapping[str, Any]], params: RobustnessParams, path: Path) -> None:
    """abs(e) of the three laws against time (the paper's Fig. 7), log scale, with Table 8's windows."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for ax, (case, j) in zip(axes.flat, fs.COLUMNS, strict=True):
        for law in LAWS:
            r = next(x for x in runs if x["axis"] == "nominal" and x["law"] == law and x["case"] == case)
            t, e = np.asarray(r["trace"]["t"]), np.abs(np.asarray(r["trace"]["e"][j]))
            ax.semilogy(t, np.maximum(e, 1e-9), lw=0.6, label=law)
            delta = np.asarray(r["trace"]["delta"][j])
        for a, b in windows(t, delta, params.table8.fraction, params.table8.settle):
            ax.axvspan(t[a], t[b - 1], color="0.9")
        for law in LAWS:
            ax.axhline(PAPER_TABLE8[law][fs.COLUMNS.index((case, j))], ls=":", lw=0.8, color="k")
        ax.set_title(f"{case}, joint {j + 1} (grey: Table 8 windows; dotted: the paper's cells)", fontsize=9)
        ax.set_ylabel("abs(e) [rad]")
        ax.legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def curves_figure(c: Mapping[str, Any], path: Path) -> None:
    """The overall Table 8 figure of each law against each mismatch axis (median, min-max band)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes_names = [a for a in c if a != "nominal"]
    fig, axes = plt.subplots(1, len(axes_names), figsize=(5 * len(axes_names), 4), squeeze=False)
    labels = {"masses": "m1, m2 drawn in nominal (1 +/- m): m", "payload": "payload on m2 [kg]",
              "disturbance": "Table 5 amplitudes x"}
    for ax, axis in zip(axes[0], axes_names, strict=True):
        rows = c[axis]
        x = [0.0 if axis in ("masses", "payload") else 1.0] + [r["magnitude"] for r in rows]
        for law in LAWS:
            med = [c["nominal"][law]] + [r[law]["table8"]["median"] for r in rows]
            lo = [c["nominal"][law]] + [r[law]["table8"]["min"] for r in rows]
            hi = [c["nominal"][law]] + [r[law]["table8"]["max"] for r in rows]
            order = np.argsort(x)
            xs = np.asarray(x)[order]
            ax.semilogy(xs, np.asarray(med)[order], "o-", label=law)
            ax.fill_between(xs, np.asarray(lo)[order], np.asarray(hi)[order], alpha=0.2)
        ax.set_xlabel(labels.get(axis, axis))
        ax.set_ylabel("overall Table 8 figure [rad]")
        ax.grid(True, which="both", lw=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
