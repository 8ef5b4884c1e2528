"""Tran 2021 on the hust cylinder: MSS, the printed MSS + LuGre and the tuned variant when the plant's friction
is not the controllers' copy. Is the tuned variant's win robust, or an artefact of an exact copy?

The plant's LuGre set (Tran's ref. [23], both directions) is drawn about the copy the two observers carry
by the rig's ``mismatch`` scenario (:func:`plant_nodes.scenarios.draw_scenario`, ranges and sources in
``plant_nodes/config/scenarios.yaml``; a direction's F_st and F_cl share one factor), of which only the
friction is kept (``draw: friction``; ``all`` keeps the mass and valve coefficients too); the mismatch
magnitude is the scenario's ``scale`` (0 = the exact copy, 1 = the cited ranges), ``seeds`` draws per
scale; the controllers keep the paper's set. Cases: the 0.25 m step (rise time 10-90 %, steady max
error) and the 0.1 Hz and 1 Hz sines of the table (steady max error over the last period), each run as
:func:`tran2021_hust.run_spec` runs it (the table's ``simulate``: 12-bit DAC, the rig's sensors).

:func:`run_study` runs the draws of one law and one case together, as the plants of one batch
(:func:`rig_experiments.batch_loop.run_closed_loops`: one compiled call per period for the plants, the
laws in a loop), the batches on worker processes; every row equals the per-run path's
(``batched=False``: one :func:`tran2021_hust.run_spec` per run), bit for bit
(tests/rig_experiments/studies/test_tran2021_hust_robustness.py). A run whose plant the batch cannot take
(a valve dead time: the hust batch has no command history) goes the per-run path.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from controller_nodes.errors import ParameterError
from controller_nodes.references import Reference
from controller_nodes.registry import make_controller
from msgs_bridge.params import load_parameters, param
from msgs_bridge.share import config_file
from plant_nodes.models.hust import load_hust_params
from plant_nodes.scenarios import draw_scenario
from rig_experiments.batch_loop import run_closed_loops
from rig_experiments.studies import tran2021_hust as th
from rig_experiments.studies.mismatch_robustness import band_text, fraction_below, spread
from rig_experiments.studies.tables import markdown_table
from rig_experiments.sweep import rows_in_parts

CONFIG, NODE = "robustness.yaml", "hust_robustness"
LAWS = th.CONTROLLERS  # mss, mss_lugre (printed), mss_lugre_tuned
DRAWS = ("friction", "all")
STEP, SLOW, FAST = "step 0.25 m", "sine 0.1 Hz", "sine 1 Hz"
# (case, metric): smaller is better for each.
FIGURES = ((STEP, "rise_time_s"), (STEP, "e_max_ss"), (SLOW, "e_max_ss"), (FAST, "e_max_ss"))


@dataclass(frozen=True)
class FrictionAxis:
    """The plant's LuGre set drawn about the paper's by the rig's mismatch scenario."""

    scales: tuple[float, ...] = param(unit="1", doc="scenario scales, each > 0 (1: the cited ranges)")
    seeds: int = param(unit="1", doc="draws per scale", low=1)
    draw: str = param(doc="the part of the mismatch draw kept", choices=DRAWS)


@dataclass(frozen=True)
class RobustnessParams:
    """Node ``hust_robustness`` of ``config/robustness.yaml``."""

    friction: FrictionAxis
    step_duration: float = param(unit="s", doc="0.25 m step run", low=0.0, low_exclusive=True)
    step_window: float = param(unit="s", doc="steady window of the step", low=0.0, low_exclusive=True)
    sine_periods: int = param(unit="1", doc="periods of each sine run; the steady window is the last", low=2)

    def __post_init__(self) -> None:
        if not self.friction.scales or any(not m > 0.0 for m in self.friction.scales):
            raise ParameterError(f"friction.scales {self.friction.scales}: each must be > 0 (0 is the exact "
                                 "copy, always run)")
        if self.step_window >= self.step_duration:
            raise ParameterError(f"step_window {self.step_window} s must be shorter than step_duration "
                                 f"{self.step_duration} s")

    def cases(self) -> tuple[th.Case, ...]:
        """The step and the two sines at the study's lengths."""
        return (th.Case(STEP, "step", 0.25, self.step_duration, self.step_window),
                *(th.Case(name, "sine", f, self.sine_periods / f, 1.0 / f) for name, f in ((SLOW, 0.1), (FAST, 1.0))))


def load_robustness_params(path: str | Path | None = None,
                           overrides: Mapping[str, Any] | None = None) -> RobustnessParams:
    """The study's parameters from ``rig_experiments/config/robustness.yaml`` (or ``path``)."""
    source = config_file("rig_experiments", CONFIG) if path is None else Path(path)
    return load_parameters(RobustnessParams, source, NODE, overrides=overrides)


def nominal_friction() -> dict[str, float]:
    """The plant's LuGre set (plant_nodes/config/hust.yaml, Tran's ref. [23]) as dotted names."""
    lugre = load_hust_params().lugre
    out = {"lugre.sigma0": lugre.sigma0, "lugre.sigma1": lugre.sigma1}
    for side in ("positive", "negative"):
        branch = getattr(lugre, side)
        for key in ("static_force", "coulomb_force", "stribeck_velocity", "viscous"):
            out[f"lugre.{side}.{key}"] = getattr(branch, key)
    return out


def friction_draw(seed: int, scale: float, draw: str = "friction") -> dict[str, float]:
    """The mismatched plant's overrides: the rig's mismatch scenario under ``seed`` at ``scale``, its
    friction (``lugre.*``) only, or everything it draws (``all``)."""
    overrides = draw_scenario(th.RIG, "mismatch", seed, scale).overrides
    return {k: float(v) for k, v in overrides.items() if draw == "all" or k.startswith("lugre.")}


def run_one(spec: Mapping[str, Any]) -> dict[str, Any]:
    """One run: ``spec`` = controller, case (a tran2021_hust.Case), magnitude, seed, plant overrides."""
    out = th.run_spec({"controller": spec["controller"], "case": spec["case"], "plant": spec["plant"]})
    return _row(spec, out["metrics"])


def _row(spec: Mapping[str, Any], metrics: Mapping[str, Any]) -> dict[str, Any]:
    """A run's row: its spec with the case's name, and its metrics."""
    return {**{k: v for k, v in spec.items() if k != "case"}, "case": spec["case"].name, "metrics": metrics}


def specs(params: RobustnessParams) -> list[dict[str, Any]]:
    """Every run: (magnitude, seed) x case x controller; magnitude 0 (the exact copy) once."""
    draws = [(0.0, 0)] + [(m, s) for m in params.friction.scales for s in range(params.friction.seeds)]
    return [{"controller": law, "case": case, "magnitude": m, "seed": s,
             "plant": friction_draw(s, m, params.friction.draw) if m else {}}
            for m, s in draws for case in params.cases() for law in LAWS]


def run_study(params: RobustnessParams, processes: int = 2, batched: bool = True) -> list[dict[str, Any]]:
    """Every run's metrics (:func:`run_one`'s rows, in :func:`specs`' order) on ``processes`` worker processes
    (1: in this one): the draws of a law and a case as one batch, or one run at a time (``batched=False``)."""
    return run_specs(specs(params), processes, batched)


def run_specs(items: Sequence[Mapping[str, Any]], processes: int = 2, batched: bool = True) -> list[dict[str, Any]]:
    """The rows of ``items`` (:func:`specs`' runs, any subset), in their order; see :func:`run_study`."""
    parts = _parts(items) if batched else [[i] for i in range(len(items))]
    return rows_in_parts(items, parts, _run_part, processes)


def batchable(spec: Mapping[str, Any]) -> bool:
    """Whether the hust batch takes the run's plant (not one with a valve dead time)."""
    return float(spec["plant"].get("valves.dead_time", 0.0)) <= 0.0


def _parts(items: Sequence[Mapping[str, Any]]) -> list[list[int]]:
    """Indices of the runs per batch (one law, one case) and of the runs alone, the longest first (so that
    the worker processes finish together)."""
    groups: dict[tuple[str, str], list[int]] = {}
    alone = []
    for i, spec in enumerate(items):
        if batchable(spec):
            groups.setdefault((spec["controller"], spec["case"].name), []).append(i)
        else:
            alone.append([i])
    parts = [*groups.values(), *alone]
    return sorted(parts, key=lambda p: -len(p) * items[p[0]]["case"].duration_s)


def _run_part(part: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The rows of runs of one law and one case, one batch (or the one run of a part of one)."""
    if len(part) == 1 and not batchable(part[0]):
        return [run_one(part[0])]
    law, case = part[0]["controller"], part[0]["case"]
    controllers = [make_controller(th.RIG, law) for _ in part]
    period = controllers[0].spec.period_s  # the plant steps at the law's period, as tran2021_hust.simulate
    overrides = [{"period": period, **spec["plant"]} for spec in part]
    results = run_closed_loops(th.RIG, controllers, _references(case, overrides),
                               n_periods=round(case.duration_s / period), plant_overrides=overrides)
    return [_row(spec, th.metrics_of(result, case, period)) for spec, result in zip(part, results, strict=True)]


def _references(case: th.Case, overrides: Sequence[Mapping[str, Any]]) -> list[Reference]:
    """The case's reference on each plant's stroke (simulate's), one object per distinct stroke."""
    nominal = load_hust_params().cylinder.stroke
    strokes = [load_hust_params(overrides=dict(o)).cylinder.stroke if "cylinder.stroke" in o else nominal
               for o in overrides]
    built = {stroke: case.reference(stroke) for stroke in set(strokes)}
    return [built[stroke] for stroke in strokes]


def _values(runs: Sequence[Mapping[str, Any]], law: str, case: str, metric: str, magnitude: float,
            seeds: Sequence[int]) -> list[float | None]:
    index = {(r["controller"], r["case"], r["magnitude"], r["seed"]): r["metrics"].get(metric) for r in runs}
    return [index.get((law, case, magnitude, s)) for s in seeds]


def curves(runs: Sequence[Mapping[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """Per figure and magnitude: each controller's figure over the seeds (median, min, max), the ratio
    tuned / MSS and tuned / printed, and the fraction of draws the tuned variant wins against each."""
    out: dict[str, list[dict[str, Any]]] = {}
    for case, metric in FIGURES:
        rows = []
        for magnitude in sorted({r["magnitude"] for r in runs}):
            seeds = sorted({r["seed"] for r in runs if r["magnitude"] == magnitude})
            v = {law: _values(runs, law, case, metric, magnitude, seeds) for law in LAWS}
            tuned = v["mss_lugre_tuned"]
            row: dict[str, Any] = {"magnitude": magnitude, "seeds": len(seeds), **{law: spread(v[law]) for law in LAWS}}
            for other in ("mss", "mss_lugre"):
                row[f"tuned_over_{other}"] = spread([None if t is None or not o else t / o
                                                      for t, o in zip(tuned, v[other], strict=True)])
                row[f"tuned_beats_{other}"] = fraction_below(tuned, v[other])
            rows.append(row)
        out[f"{case}: {metric}"] = rows
    return out


def curves_markdown(c: Mapping[str, Sequence[Mapping[str, Any]]]) -> str:
    """One table: per figure and mismatch each controller's value (median [min, max]) and the tuned's wins."""
    head = ["figure", "scale", "seeds", "MSS", "MSS + LuGre (printed)", "tuned", "tuned / MSS",
            "tuned beats MSS", "tuned beats printed"]
    body = []
    for name, rows in c.items():
        scale, unit = (1.0, "s") if name.endswith("rise_time_s") else (th.MM, "mm")
        for r in rows:
            body.append([f"{name} ({unit})", f"{r['magnitude']:g}", str(r["seeds"]),
                         *(band_text(r[law], scale=scale) for law in LAWS), band_text(r["tuned_over_mss"], digits=2),
                         _pct(r["tuned_beats_mss"]), _pct(r["tuned_beats_mss_lugre"])])
    return "\n".join(markdown_table(head, body)) + "\n"


def _pct(value: float | None) -> str:
    return "n/a" if value is None else f"{100 * value:.0f} %"


def curves_figure(c: Mapping[str, Sequence[Mapping[str, Any]]], path: Path) -> None:
    """Each figure of the three controllers against the friction mismatch (median, min-max over seeds)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(c), figsize=(4.2 * len(c), 3.8), squeeze=False)
    labels = {"mss": "MSS", "mss_lugre": "MSS + LuGre (printed)", "mss_lugre_tuned": "tuned"}
    for ax, (name, rows) in zip(axes[0], c.items(), strict=True):
        scale, unit = (1.0, "s") if name.endswith("rise_time_s") else (th.MM, "mm")
        x = [r["magnitude"] for r in rows]
        for law in LAWS:
            med = [_scaled(r[law]["median"], scale) for r in rows]
            line, = ax.plot(x, med, "o-", label=labels[law])
            ax.fill_between(x, [_scaled(r[law]["min"], scale) for r in rows],
                            [_scaled(r[law]["max"], scale) for r in rows], alpha=0.2, color=line.get_color())
        ax.set_yscale("log")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("mismatch scale (1: the cited ranges)")
        ax.set_ylabel(unit)
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _scaled(value: float | None, scale: float) -> float:
    return float("nan") if value is None else value * scale
