"""Ali et al. 2021 on the AUTAREP arm: does the ISMC's LuGre compensation keep its advantage when the
plant's friction is not the controller's copy, and with a payload?

The plant's LuGre set (the same on every joint, Ali Table 1) is drawn about the controllers' copy by the
rig's ``mismatch`` scenario (:func:`plant_nodes.scenarios.draw_scenario`, ranges and sources in
``plant_nodes/config/scenarios.yaml``), of which only the friction is kept (``draw: friction``; ``all``
keeps the torque constant too); the mismatch magnitude is the scenario's ``scale`` (0 = the exact copy,
1 = the cited ranges, 2 = twice as far), ``seeds`` draws per scale, each with and without the payload.
The controllers keep Table 1. Cases: the
0.1 rad elbow step (Fig. 5; 2 % settling, error at 1 s, IAE) and the 0.1 rad, 0.016 Hz waist sine
(Fig. 6; max and RMS error after 1 s), each run as :func:`ali2021_autarep.simulate` runs it, on worker
processes: :func:`run_study` runs the draws of one law and one case (every scale, seed and payload)
together, as the plants of one batch (:func:`rig_experiments.batch_loop.run_closed_loops`: one compiled
call per period for the arms, the laws in a loop); every row equals the per-run path's (``batched=False``:
one :func:`run_one` a run), bit for bit (tests/rig_experiments/studies/test_ali2021_autarep_robustness.py).
The advantage of compensation is the ratio ISMC / ISMC + LuGre of each figure (> 1: compensation better).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from controller_nodes.errors import ParameterError
from controller_nodes.joint_references import JointLimits, JointReference
from controller_nodes.registry import make_controller
from msgs_bridge.params import load_parameters, param
from msgs_bridge.share import config_file
from plant_nodes.models.autarep import load_autarep_params
from plant_nodes.rig import Rig
from plant_nodes.scenarios import draw_scenario
from rig_experiments.batch_loop import run_closed_loops
from rig_experiments.closed_loop import ClosedLoopResult
from rig_experiments.studies import ali2021_autarep as aa
from rig_experiments.studies.mismatch_robustness import band_text, spread
from rig_experiments.studies.tables import markdown_table
from rig_experiments.sweep import map_in_processes, rows_in_parts

CONFIG, NODE = "robustness.yaml", "autarep_robustness"
LAWS = ("ismc_lugre", "ismc")
DRAWS = ("friction", "all")
# (case, figure): smaller is better for each.
FIGURES = (("elbow step", "settling_time_s"), ("elbow step", "iae_rad_s"), ("base sine", "max_error_rad"),
           ("base sine", "rms_error_rad"))


@dataclass(frozen=True)
class FrictionAxis:
    """The plant's LuGre set drawn about Table 1 by the rig's mismatch scenario."""

    scales: tuple[float, ...] = param(unit="1", doc="scenario scales, each > 0 (1: the cited ranges)")
    seeds: int = param(unit="1", doc="draws per scale", low=1)
    draw: str = param(doc="the part of the mismatch draw kept", choices=DRAWS)


@dataclass(frozen=True)
class RobustnessParams:
    """Node ``autarep_robustness`` of ``config/robustness.yaml``."""

    friction: FrictionAxis
    payloads: tuple[float, ...] = param(unit="kg", doc="point masses at the tool")
    step_duration: float = param(unit="s", doc="elbow step run", low=0.0, low_exclusive=True)
    sine_duration: float = param(unit="s", doc="waist sine run", low=0.0, low_exclusive=True)

    def __post_init__(self) -> None:
        if not self.friction.scales or any(not m > 0.0 for m in self.friction.scales):
            raise ParameterError(f"friction.scales {self.friction.scales}: each must be > 0 (0 is the exact "
                                 "copy, always run)")
        if any(p < 0.0 for p in self.payloads):
            raise ParameterError(f"payloads {self.payloads}: each must be >= 0 kg")

    def cases(self) -> tuple[aa.Case, aa.Case]:
        """The elbow step and the waist sine at the study's lengths, ISMC with and without compensation."""
        return (aa.Case("elbow step", "step", 2, self.step_duration, LAWS),
                aa.Case("base sine", "sine", 0, self.sine_duration, LAWS))


def load_robustness_params(path: str | Path | None = None,
                           overrides: Mapping[str, Any] | None = None) -> RobustnessParams:
    """The study's parameters from ``rig_experiments/config/robustness.yaml`` (or ``path``)."""
    source = config_file("rig_experiments", CONFIG) if path is None else Path(path)
    return load_parameters(RobustnessParams, source, NODE, overrides=overrides)


def nominal_friction() -> dict[str, float]:
    """The plant's LuGre set (plant_nodes/config/autarep.yaml, Ali Table 1) as dotted names."""
    f = load_autarep_params().friction
    return {f"friction.{k}": getattr(f, k) for k in ("sigma0", "sigma1", "sigma2", "static_torque",
                                                      "coulomb_torque", "stribeck_velocity")}


def friction_draw(seed: int, scale: float, draw: str = "friction") -> dict[str, float]:
    """The mismatched plant's overrides: the rig's mismatch scenario under ``seed`` at ``scale``, its
    friction only (or, ``all``, everything but the payload, which is the study's own axis)."""
    overrides = draw_scenario(aa.RIG, "mismatch", seed, scale).overrides
    keep = (lambda k: k.startswith("friction.")) if draw == "friction" else (lambda k: k != "robot.payload")
    return {k: float(v) for k, v in overrides.items() if keep(k)}


def build_plant(overrides: Mapping[str, Any]) -> Rig:
    """The rig with ``overrides``, torques applied as computed (as :func:`ali2021_autarep.default_plant`)."""
    return Rig.build(aa.RIG, overrides=dict(overrides), actuator="ideal")


def run_one(spec: Mapping[str, Any]) -> dict[str, Any]:
    """One run: ``spec`` = law, case (an ali2021_autarep.Case), magnitude (the scale), seed, payload, plant
    overrides."""
    result = aa.simulate(functools.partial(build_plant, spec["plant"]), spec["case"], spec["law"])
    return _row(spec, result)


def _row(spec: Mapping[str, Any], result: ClosedLoopResult) -> dict[str, Any]:
    """A run's row: its spec with the case's name, and its metrics (the same whichever path ran it)."""
    m = aa.case_metrics(result, spec["case"])
    return {**{k: v for k, v in spec.items() if k != "case"}, "case": spec["case"].name, "metrics": m}


def _parts(items: Sequence[Mapping[str, Any]]) -> list[list[int]]:
    """Indices of the runs per batch (one law, one case), the longest first (so that the worker processes
    finish together)."""
    groups: dict[tuple[str, str], list[int]] = {}
    for i, spec in enumerate(items):
        groups.setdefault((spec["law"], spec["case"].name), []).append(i)
    return sorted(groups.values(), key=lambda p: -len(p) * items[p[0]]["case"].duration_s)


def _run_part(part: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The rows of runs of one law and one case, their plants one batch, each run as
    :func:`ali2021_autarep.simulate` runs it (the law of its RUNS label, the reference on its rig's joint
    limits, torques as computed, from rest at q = 0); the laws' signals, which no row reads, not recorded."""
    law, case = part[0]["law"], part[0]["case"]
    controller, overrides = aa.RUNS[law]
    laws = [make_controller(aa.RIG, controller, overrides) for _ in part]
    plants = [dict(spec["plant"]) for spec in part]
    results = run_closed_loops(aa.RIG, laws, _references(case, plants),
                               n_periods=round(case.duration_s / laws[0].spec.period_s), plant_overrides=plants,
                               x0=0.0, actuator="ideal", record_signals=False)
    return [_row(spec, result) for spec, result in zip(part, results, strict=True)]


def _references(case: aa.Case, plants: Sequence[Mapping[str, Any]]) -> list[JointReference]:
    """The case's reference on each plant's joint limits (simulate's, from its rig), one object per distinct
    limits."""
    limits = []
    for overrides in plants:
        model = build_plant(overrides).model
        limits.append(JointLimits(aa.JOINTS, tuple(model.lower), tuple(model.upper)))
    built = {lim: case.reference(lim) for lim in dict.fromkeys(limits)}
    return [built[lim] for lim in limits]


def specs(params: RobustnessParams) -> list[dict[str, Any]]:
    """Every run: (magnitude, seed) x payload x case x law; magnitude 0 (the exact copy) once."""
    draws = [(0.0, 0)] + [(m, s) for m in params.friction.scales for s in range(params.friction.seeds)]
    out = []
    for magnitude, seed in draws:
        friction = friction_draw(seed, magnitude, params.friction.draw) if magnitude else {}
        for kg in params.payloads:
            for case in params.cases():
                for law in LAWS:
                    out.append({"law": law, "case": case, "magnitude": magnitude, "seed": seed, "payload": kg,
                                "plant": {**friction, "robot.payload": kg}})
    return out


def run_study(params: RobustnessParams, processes: int = 2, batched: bool = True) -> list[dict[str, Any]]:
    """Every run's metrics (:func:`run_one`'s rows, in :func:`specs`' order) on ``processes`` worker processes
    (1: in this one): the draws of a law and a case as one batch, or one run at a time (``batched=False``;
    the same rows)."""
    return run_specs(specs(params), processes, batched)


def run_specs(items: Sequence[Mapping[str, Any]], processes: int = 2, batched: bool = True) -> list[dict[str, Any]]:
    """The rows of ``items`` (:func:`specs`' runs, any subset), in their order; see :func:`run_study`."""
    if not batched:
        return [run_one(s) for s in items] if processes == 1 else map_in_processes(run_one, items, processes)
    return rows_in_parts(items, _parts(items), _run_part, processes)


def _value(runs: Sequence[Mapping[str, Any]], law: str, case: str, figure: str, magnitude: float, seed: int,
           kg: float) -> float | None:
    for r in runs:
        if (r["law"], r["case"], r["magnitude"], r["seed"], r["payload"]) == (law, case, magnitude, seed, kg):
            return r["metrics"].get(figure)
    return None


def advantage(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Per payload, figure and magnitude: each law's figure and the ratio ISMC / ISMC + LuGre over the
    seeds (median, min, max), and the fraction of draws in which compensation is better."""
    out: dict[str, Any] = {}
    for kg in sorted({r["payload"] for r in runs}):
        per_figure = {}
        for case, figure in FIGURES:
            rows = []
            for magnitude in sorted({r["magnitude"] for r in runs}):
                seeds = sorted({r["seed"] for r in runs if r["magnitude"] == magnitude})
                comp = [_value(runs, "ismc_lugre", case, figure, magnitude, s, kg) for s in seeds]
                plain = [_value(runs, "ismc", case, figure, magnitude, s, kg) for s in seeds]
                ratios = [_ratio(c, p) for c, p in zip(comp, plain, strict=True)]
                wins = [(c is not None and (p is None or c < p)) for c, p in zip(comp, plain, strict=True)]
                rows.append({"magnitude": magnitude, "seeds": len(seeds), "ismc_lugre": spread(comp),
                             "ismc": spread(plain), "ratio": spread(ratios), "never_settled":
                             {"ismc_lugre": sum(c is None for c in comp), "ismc": sum(p is None for p in plain)},
                             "compensation_better": sum(wins) / len(wins)})
            per_figure[f"{case}: {figure}"] = rows
        out[f"payload {kg:g} kg"] = per_figure
    return out


def _ratio(comp: float | None, plain: float | None) -> float | None:
    """plain / comp; 0 if only the compensated run never settled (compensation infinitely worse), None if
    the plain one never did or both."""
    if plain is None:
        return None
    if comp is None:
        return 0.0
    return plain / comp if comp else None


def lost_from(rows: Sequence[Mapping[str, Any]]) -> float | None:
    """The smallest scale at which compensation is not better in every draw (None: it always is)."""
    return next((r["magnitude"] for r in rows if r["compensation_better"] < 1.0), None)


def advantage_markdown(adv: Mapping[str, Any]) -> str:
    """One table per payload: each figure's values (median [min, max]) and compensation's wins."""
    lines = []
    for payload_name, per_figure in adv.items():
        head = ["figure", "scale", "seeds", "ISMC + LuGre", "ISMC", "ISMC / ISMC + LuGre",
                "compensation better", "never settled (LuGre / plain)"]
        body = []
        for name, rows in per_figure.items():
            scale = 1e3 if name.endswith("_rad") or name.endswith("_rad_s") else 1.0
            unit = {"settling_time_s": "s", "iae_rad_s": "mrad s", "max_error_rad": "mrad",
                    "rms_error_rad": "mrad"}[name.split(": ")[1]]
            for r in rows:
                ns = r["never_settled"]
                body.append([f"{name} ({unit})", f"{r['magnitude']:g}", str(r["seeds"]),
                             band_text(r["ismc_lugre"], scale=scale), band_text(r["ismc"], scale=scale),
                             band_text(r["ratio"], digits=2), f"{100 * r['compensation_better']:.0f} %",
                             f"{ns['ismc_lugre']} / {ns['ismc']}"])
        lines += [f"**{payload_name}**", "", *markdown_table(head, body), ""]
    return "\n".join(lines)


def level_points(runs: Sequence[Mapping[str, Any]], case: str, figure: str) -> list[dict[str, Any]]:
    """Per draw: the plant's friction level F_s / F_s of the copy and ISMC / ISMC + LuGre of ``figure``
    (None where one never settled): what decides whether compensation helps."""
    nominal = nominal_friction()["friction.static_torque"]
    out = []
    for r in runs:
        if r["law"] != "ismc_lugre" or r["case"] != case:
            continue
        comp = r["metrics"].get(figure)
        plain = _value(runs, "ismc", case, figure, r["magnitude"], r["seed"], r["payload"])
        out.append({"magnitude": r["magnitude"], "seed": r["seed"], "payload": r["payload"],
                    "level": r["plant"].get("friction.static_torque", nominal) / nominal,
                    "ratio": _ratio(comp, plain)})
    return out


def advantage_figure(adv: Mapping[str, Any], path: Path, runs: Sequence[Mapping[str, Any]] = ()) -> None:
    """ISMC / ISMC + LuGre of each figure against the friction mismatch, per payload (median, min-max; a
    compensated run that never settles counts as 0, off the log scale);
    with ``runs`` a last panel of the sine's ratio against the plant's friction level, per draw."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = len(FIGURES) + (1 if runs else 0)
    fig, axes = plt.subplots(1, panels, figsize=(4.2 * panels, 3.8), squeeze=False)
    for ax, (case, figure) in zip(axes[0][:len(FIGURES)], FIGURES, strict=True):
        for payload_name, per_figure in adv.items():
            rows = per_figure[f"{case}: {figure}"]
            x = [r["magnitude"] for r in rows]
            med = [r["ratio"]["median"] for r in rows]
            lo = [r["ratio"]["min"] for r in rows]
            hi = [r["ratio"]["max"] for r in rows]
            line, = ax.plot(x, med, "o-", label=payload_name)
            ax.fill_between(x, [v if v is not None else float("nan") for v in lo],
                            [v if v is not None else float("nan") for v in hi], alpha=0.2, color=line.get_color())
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_yscale("log")
        ax.set_title(f"{case}: {figure}", fontsize=9)
        ax.set_xlabel("mismatch scale (1: the cited ranges)")
        ax.set_ylabel("ISMC / ISMC + LuGre (> 1: compensation better)")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=8)
    if runs:
        ax = axes[0][-1]
        points = level_points(runs, "base sine", "max_error_rad")
        for kg in sorted({p["payload"] for p in points}):
            mine = [p for p in points if p["payload"] == kg and p["ratio"] is not None]
            ax.plot([p["level"] for p in mine], [p["ratio"] for p in mine], "o", label=f"payload {kg:g} kg")
        ax.axhline(1.0, color="k", lw=0.8)
        ax.axvline(1.0, color="k", lw=0.5, ls=":")
        ax.set_yscale("log")
        ax.set_title("base sine: max_error_rad, every draw", fontsize=9)
        ax.set_xlabel("plant F_s / the controller's F_s")
        ax.set_ylabel("ISMC / ISMC + LuGre")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
