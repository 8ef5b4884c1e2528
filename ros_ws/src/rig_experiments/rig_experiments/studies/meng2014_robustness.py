"""Meng 2014 under plant mismatch: does C1's dynamic friction compensation keep its lead over C2?

Every run of :mod:`rig_experiments.studies.meng2014_zju` is made against a plant that is exactly the
controllers' copy, so the RLSE (Eq. 36-50) has nothing to learn. Here the plant is drawn from the
``mismatch`` scenario of :mod:`plant_nodes.scenarios` (friction sigma0, sigma1, sigma2, the Coulomb
and static levels together, the Stribeck velocity, the mass, the valve area and null, a constant load
force; config/scenarios.yaml cites each range) at a growing ``scale`` of the ranges about the
nominal, under several seeds; each draw is one plant that C1 and C2 both run on. Two rows of Table 2:
0.125 sin(pi t) with the 1.88 kg carriage and with the 3.16 kg load (5.04 kg), the paper's own
load change ("without any controller retuning", §5.4). Figures are e1M and e1rms over the last
``window_s`` of each run, as in Table 2; the RLSE's final estimates are kept beside the plant's
true values (theta1 = sigma0, theta2 = sigma1, theta3 = sigma1 + sigma2, theta4 = -FL: Eq. 10 adds
theta4 to the force, the plant's FL opposes +x).

:func:`run_study` runs the draws of one controller and one row together (every scale and seed), as the
plants of one batch (:func:`rig_experiments.batch_loop.run_closed_loops`: one compiled call per period for
the plants, the laws in a loop), each plant built as :func:`meng2014_zju.simulate` builds it
(:func:`meng2014_zju.plant_of`); every row equals the per-run path's (``batched=False``: one
:func:`run_case` per run), bit for bit (tests/rig_experiments/studies/test_meng2014_robustness.py). A run
on a draw whose timing the batch does not step (the ``rig`` scenario's DS1103 delay) goes the per-run path.
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from controller_nodes.registry import make_controller
from plant_nodes.models.zju import load_zju_params
from plant_nodes.scenarios import ScenarioDraw, draw_scenario
from rig_experiments.batch_loop import run_closed_loops
from rig_experiments.closed_loop import ClosedLoopResult
from rig_experiments.studies.meng2014_zju import (
    RIG,
    ROWS,
    Row,
    errors,
    plant_of,
    scenario_overrides,
    simulate,
    timing_of,
)

CONTROLLERS = ("c1", "c2")
THETAS = ("theta1", "theta2", "theta3", "theta4")
THETA_LABELS = ("theta1 = sigma0 (N/m)", "theta2 = sigma1 (N s/m)", "theta3 = sigma1 + sigma2 (N s/m)",
                "theta4 = -FL (N)")
TRACE_CASE = (1.0, 2)  # scale and seed of the estimate traces figure (a draw C1 wins)
STUDY_ROWS = (ROWS[1], ROWS[4])  # 0.125 sin(pi t): 1.88 kg, and with the 3.16 kg load (5.04 kg)


@dataclass(frozen=True)
class StudyConfig:
    """The study's grid: mismatch scales, seeds per scale, rows, run length and figure window (s)."""

    scales: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0)
    seeds: int = 8
    rows: tuple[Row, ...] = STUDY_ROWS
    duration_s: float = 20.0
    window_s: float = 10.0
    scenario: str = "mismatch"


SHORT = StudyConfig(scales=(0.0, 1.0), seeds=1, rows=(ROWS[1],), duration_s=4.0, window_s=2.0)


def true_theta(values: dict[str, float]) -> dict[str, float]:
    """The plant's theta1..theta4 (Eq. 10) for a draw's values (the nominal where a value was not drawn)."""
    nominal = load_zju_params().friction
    sigma0 = values.get("friction.sigma0", nominal.sigma0)
    sigma1 = values.get("friction.sigma1", nominal.sigma1)
    sigma2 = values.get("friction.sigma2", nominal.sigma2)
    force = values.get("load.external_force", load_zju_params().load.external_force)
    return {"theta1": sigma0, "theta2": sigma1, "theta3": sigma1 + sigma2, "theta4": -force}


def run_case(controller: str, row: Row, scale: float, seed: int, config: StudyConfig) -> dict[str, Any]:
    """One controller on one drawn plant: e1M, e1rms (m) and the RLSE's final estimates against the truth."""
    draw = _draw(scale, seed, config)
    result = simulate(controller, row, config.duration_s, record_truth=False, plant_scenario=draw)
    estimates = {name: float(result.signals[name][-1]) for name in THETAS if name in result.signals}
    return _case(Run(controller, row, scale, seed), draw, result, estimates, config)


@dataclass(frozen=True)
class Run:
    """One run of the study: a controller on a row's reference and the plant drawn at (scale, seed)."""

    controller: str
    row: Row
    scale: float
    seed: int


def runs(config: StudyConfig) -> list[Run]:
    """Every run, in the study's order: row, scale, seed, controller; scale 0 is the nominal plant (one seed)."""
    return [Run(controller, row, scale, seed) for row in config.rows for scale in config.scales
            for seed in range(1 if scale == 0.0 else config.seeds) for controller in CONTROLLERS]


def batchable(draw: ScenarioDraw) -> bool:
    """Whether the zju batch loop takes a run on this draw: simulate's timing for it is the ideal one (the
    ``rig`` scenario's draws run the DS1103's one-sample delay, which the batch does not step)."""
    return timing_of("ideal", draw) == "ideal"


def run_study(config: StudyConfig, on_case: Callable[[dict[str, Any]], None] | None = None,
              batched: bool = True) -> list[dict[str, Any]]:
    """Every run's row (:func:`run_case`'s, in :func:`runs`' order). ``batched``: the draws of one controller
    and one row as the plants of one batch (:func:`rig_experiments.batch_loop.run_closed_loops`), the same
    rows; False, or a draw the batch cannot take: one :func:`run_case` a run. ``on_case`` gets each row in
    that order, as soon as it and the rows before it are done."""
    items = runs(config)
    draws = {(r.scale, r.seed): _draw(r.scale, r.seed, config) for r in items}
    rows: dict[int, dict[str, Any]] = {}
    reported = 0
    for part, as_batch in _parts(items, draws, batched):
        run_part = _run_batch if as_batch else _run_alone
        rows.update(zip(part, run_part([items[i] for i in part], draws, config), strict=True))
        while reported in rows:
            if on_case is not None:
                on_case(rows[reported])
            reported += 1
    return [rows[i] for i in range(len(items))]


def _draw(scale: float, seed: int, config: StudyConfig) -> ScenarioDraw:
    return draw_scenario("zju", config.scenario, seed=seed, scale=scale)


def _parts(items: Sequence[Run], draws: Mapping[tuple[float, int], ScenarioDraw],
           batched: bool) -> list[tuple[list[int], bool]]:
    """Indices of the runs per batch (one controller, one row: every scale and seed; True) and of each run
    alone (False), in the order of their first run."""
    groups: dict[tuple[str, str], list[int]] = {}
    alone = []
    for i, r in enumerate(items):
        if batched and batchable(draws[(r.scale, r.seed)]):
            groups.setdefault((r.controller, r.row.name), []).append(i)
        else:
            alone.append([i])
    parts = [(part, True) for part in groups.values()] + [(part, False) for part in alone]
    return sorted(parts, key=lambda part: part[0][0])


def _run_alone(part: Sequence[Run], draws: Mapping[tuple[float, int], ScenarioDraw],
               config: StudyConfig) -> list[dict[str, Any]]:
    """The row of a part's one run, by :func:`run_case` (simulate)."""
    (run,) = part
    return [run_case(run.controller, run.row, run.scale, run.seed, config)]


def _run_batch(part: Sequence[Run], draws: Mapping[tuple[float, int], ScenarioDraw],
               config: StudyConfig) -> list[dict[str, Any]]:
    """The rows of runs of one controller and one row, their plants one batch; each run as simulate runs it
    (the same plant overrides, period, start and reference), the signals not recorded."""
    first = part[0]
    laws = [make_controller(RIG, first.controller) for _ in part]
    period = laws[0].spec.period_s  # the plant steps at the law's period, as simulate has it
    plants = [draws[(r.scale, r.seed)] for r in part]
    results = run_closed_loops(RIG, laws, first.row.reference(), n_periods=round(config.duration_s / period),
                               plant_overrides=[plant_of(first.row, period, plant_scenario=d) for d in plants],
                               x0=first.row.start_m, record_truth=False, record_signals=False)
    return [_case(r, d, result, _final_estimates(law), config)
            for r, d, result, law in zip(part, plants, results, laws, strict=True)]


def _final_estimates(law: Any) -> dict[str, float]:
    """The law's last signals' theta1..theta4: what a run's recorded signals end with. The batch does not
    record the signals (22 a period per plant), only these are kept."""
    signals = getattr(law, "signals", {})
    return {name: float(signals[name]) for name in THETAS if name in signals}


def _case(run: Run, draw: ScenarioDraw, result: ClosedLoopResult, estimates: dict[str, float],
          config: StudyConfig) -> dict[str, Any]:
    """A run's row: e1M and e1rms over the last window, the final estimates, the plant's truth and values."""
    e_max, e_rms = errors(result, config.window_s, float(result.t[1] - result.t[0]))
    plant = {**draw.values, "load.mass": scenario_overrides(draw, run.row.mass_kg)[1]}  # the row's mass, scaled
    return {"controller": run.controller, "row": run.row.name, "scale": run.scale, "seed": run.seed,
            "e1M_m": e_max, "e1rms_m": e_rms, "theta_final": estimates, "theta_true": true_theta(draw.values),
            "plant": plant}


def summary(cases: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per row and scale: each controller's median, min and max e1M and e1rms over the seeds, and how
    many draws C1 wins (lower e1rms on the same plant)."""
    rows: list[dict[str, Any]] = []
    keys = sorted({(c["row"], c["scale"]) for c in cases}, key=lambda k: (_row_order(k[0]), k[1]))
    for row, scale in keys:
        here = [c for c in cases if c["row"] == row and c["scale"] == scale]
        entry: dict[str, Any] = {"row": row, "scale": scale, "draws": len(here) // len(CONTROLLERS)}
        for controller in CONTROLLERS:
            mine = [c for c in here if c["controller"] == controller]
            for figure in ("e1M_m", "e1rms_m"):
                values = [c[figure] for c in mine]
                entry[f"{controller}_{figure}"] = {"median": statistics.median(values), "min": min(values),
                                                   "max": max(values)}
        by_seed = {(c["seed"], c["controller"]): c["e1rms_m"] for c in here}
        seeds = sorted({c["seed"] for c in here})
        entry["c1_wins"] = sum(by_seed[(s, "c1")] < by_seed[(s, "c2")] for s in seeds)
        entry["c1_over_c2_e1rms"] = entry["c1_e1rms_m"]["median"] / entry["c2_e1rms_m"]["median"]
        rows.append(entry)
    return rows


def _row_order(name: str) -> int:
    return [r.name for r in ROWS].index(name)


def headline(rows: Sequence[dict[str, Any]]) -> list[str]:
    """One sentence per Table 2 row: the draws C1 wins and the median e1rms ratio, scale by scale."""
    out = []
    for row in dict.fromkeys(r["row"] for r in rows):
        mine = [r for r in rows if r["row"] == row]
        scales = ", ".join(f"{r['scale']:g}" for r in mine)
        wins = ", ".join(f"{r['c1_wins']}/{r['draws']}" for r in mine)
        ratios = ", ".join(f"{r['c1_over_c2_e1rms']:.2f}" for r in mine)
        out.append(f"{row}: at scales {scales}, C1 beats C2 on {wins} draws; median e1rms C1/C2 {ratios}")
    return out


def markdown(rows: Sequence[dict[str, Any]]) -> str:
    """The summary as a table (mm): median [min, max] over the draws."""
    def cell(entry: dict[str, float]) -> str:
        return f"{entry['median'] * 1e3:.2f} [{entry['min'] * 1e3:.2f}, {entry['max'] * 1e3:.2f}]"

    lines = ["| row | scale | draws | C1 e1M (mm) | C2 e1M (mm) | C1 e1rms (mm) | C2 e1rms (mm) | "
             "C1/C2 e1rms | C1 wins |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['row']} | {r['scale']:g} | {r['draws']} | {cell(r['c1_e1M_m'])} | {cell(r['c2_e1M_m'])} "
                     f"| {cell(r['c1_e1rms_m'])} | {cell(r['c2_e1rms_m'])} | {r['c1_over_c2_e1rms']:.2f} "
                     f"| {r['c1_wins']}/{r['draws']} |")
    return "\n".join(lines) + "\n"


def estimates_markdown(cases: Sequence[dict[str, Any]]) -> str:
    """C1's final RLSE estimates against the plant's true theta, per draw (ratio estimate / truth)."""
    lines = ["| row | scale | seed | theta1 (sigma0) | theta2 (sigma1) | theta3 (sigma1+sigma2) | theta4 (-FL, N) |",
             "|---|---|---|---|---|---|---|"]
    for c in cases:
        if c["controller"] != "c1" or not c["theta_final"]:
            continue
        cells = []
        for name in ("theta1", "theta2", "theta3"):
            est, true = c["theta_final"][name], c["theta_true"][name]
            cells.append(f"{est:.4g} / {true:.4g} ({est / true:.2f}x)")
        cells.append(f"{c['theta_final']['theta4']:.2f} / {c['theta_true']['theta4']:.2f}")
        lines.append(f"| {c['row']} | {c['scale']:g} | {c['seed']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def figure(rows: Sequence[dict[str, Any]], path: Path) -> None:
    """e1rms of C1 and C2 against the mismatch scale, median with the min-max band over the draws."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(r["row"] for r in rows))
    fig, axes = plt.subplots(1, len(names), figsize=(5.5 * len(names), 3.8), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        mine = [r for r in rows if r["row"] == name]
        scales = np.array([r["scale"] for r in mine])
        for controller, colour in zip(CONTROLLERS, ("tab:blue", "tab:orange"), strict=True):
            key = f"{controller}_e1rms_m"
            median = np.array([r[key]["median"] for r in mine]) * 1e3
            low = np.array([r[key]["min"] for r in mine]) * 1e3
            high = np.array([r[key]["max"] for r in mine]) * 1e3
            ax.plot(scales, median, "o-", color=colour, label=controller.upper())
            ax.fill_between(scales, low, high, color=colour, alpha=0.2)
        ax.set_title(name)
        ax.set_xlabel("mismatch scale (0 = nominal, 1 = cited ranges)")
        ax.set_ylabel("e1rms, last window (mm)")
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def estimates_figure(row: Row, scale: float, seed: int, config: StudyConfig, path: Path) -> None:
    """C1's RLSE estimates theta1..theta4 over one run against the drawn plant's true values."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    draw = draw_scenario("zju", config.scenario, seed=seed, scale=scale)
    result = simulate("c1", row, config.duration_s, record_truth=False, plant_scenario=draw)
    truth = true_theta(draw.values)
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for ax, name, label in zip(axes.flat, THETAS, THETA_LABELS, strict=True):
        ax.plot(result.t, result.signals[name], label="C1 estimate")
        ax.axhline(truth[name], color="k", linestyle="--", label="plant")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend()
    for ax in axes[1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(f"{row.name}, mismatch scale {scale:g}, seed {seed}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write(cases: Sequence[dict[str, Any]], config: StudyConfig, out: Path) -> str:
    """robustness.json, robustness.md and robustness.png in ``out``; returns the markdown."""
    out.mkdir(parents=True, exist_ok=True)
    rows = summary(cases)
    text = ("# Meng 2014 under plant mismatch\n\n" + "\n".join(f"- {h}" for h in headline(rows)) + "\n\n"
            + markdown(rows) + "\n## C1's final RLSE estimates against the plant (estimate / true)\n\n"
            + estimates_markdown(cases))
    config_doc = {**asdict(config), "rows": [r.name for r in config.rows]}
    (out / "robustness.json").write_text(json.dumps({"config": config_doc, "summary": rows, "cases": list(cases)},
                                                    indent=1) + "\n")
    (out / "robustness.md").write_text(text)
    figure(rows, out / "robustness.png")
    scale, seed = TRACE_CASE if TRACE_CASE[0] in config.scales else (max(config.scales), 0)
    estimates_figure(config.rows[0], scale, min(seed, config.seeds - 1), config, out / "robustness_estimates.png")
    return text
