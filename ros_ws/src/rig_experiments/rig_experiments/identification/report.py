"""What an identification writes into ``--out``: ``estimates.yaml`` (dotted plant overrides), ``report.json``,
``report.md`` and PNG figures (measured against predicted signals, residuals, estimates with intervals)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from rig_experiments.identification import fit as fitting
from rig_experiments.identification.identify import Identification, Prediction

UNITS = {"position": ("mm", 1e3), "velocity": ("mm/s", 1e3), "p1": ("kPa", 1e-3), "p2": ("kPa", 1e-3),
         "pa": ("kPa", 1e-3), "pb": ("kPa", 1e-3),  # per predicted channel: display unit, factor from SI
         **{joint: ("mrad", 1e3) for joint in ("waist", "shoulder", "elbow", "wrist_pitch", "wrist_roll")},
         "hub_angle": ("mrad", 1e3), "hub_velocity": ("mrad/s", 1e3), "accel_tangential": ("m/s^2", 1.0)}
FIGURE_SPAN_S = 1.0  # seconds of each bag shown in the time plots (the whole bag would be a smear)
FIGURE_DPI = 80  # the figures go into the docs: readable, and about 100 kB each


def report_data(ident: Identification) -> dict[str, Any]:
    rec = ident.recording
    return {"rig": ident.rig, "bag": str(rec.path), "bag_complete": rec.complete, "bag_damage": rec.damage,
            "duration_s": rec.duration, "samples": len(rec.t), "window_samples": ident.params.window_samples,
            "plant_overrides": ident.overrides, "fit": fitting.summary(ident.result),
            "predictions": [{"bag": p.bag, "model": p.label, "signals": p.statistics()} for p in ident.predictions],
            "notes": list(ident.notes), **({"rig_specific": ident.extras["json"]} if ident.extras else {})}


def write_report(ident: Identification, out: Path, truth: dict[str, float] | None = None) -> dict[str, Path]:
    """Every output file, by kind. ``truth``: the values the bag's plant really had, drawn in the estimates'
    figure (a validation on the emulator knows them; the estimator never sees them)."""
    out.mkdir(parents=True, exist_ok=True)
    files = {"estimates": out / "estimates.yaml", "json": out / "report.json", "markdown": out / "report.md"}
    files["estimates"].write_text(ident.estimates_yaml())
    data = report_data(ident)
    files["json"].write_text(json.dumps(data, indent=2))
    figures = write_figures(ident, out, truth)
    files.update(figures)
    files["markdown"].write_text(markdown(ident, data, {k: v.name for k, v in figures.items()}))
    return files


def markdown(ident: Identification, data: dict[str, Any], figures: dict[str, str]) -> str:
    rec, result = ident.recording, ident.result
    level = f"{result.confidence:.0%}"
    runs = f" in {result.runs} runs of the optimiser" if result.runs > 1 else ""
    cut = "" if rec.complete else f" **The bag was cut short** ({rec.damage}): its intact samples were used."
    lines = [f"# Identification of {ident.rig} from `{rec.path}`", "",
             f"{rec.duration:.3f} s, {len(rec.t)} samples, windows of {ident.params.window_samples} samples; "
             f"{result.nfev} simulations of the bag{runs}, cost {result.cost_start:.4g} -> {result.cost:.4g} "
             f"({result.status}).{cut}", "",
             f"| parameter | start | estimate | {level} interval | unit | |", "|---|---|---|---|---|---|"]
    for e in result.estimates:
        flag = "**not identifiable**" if not e.identifiable else ("at a bound" if e.at_bound else "")
        interval = f"+- {e.half_width:.3g}" if e.profile is None else (
            f"+- {e.half_width:.3g} (profile [{e.profile.low:.4g}, {e.profile.high:.4g}])")
        lines.append(f"| `{e.name}` | {e.start:.4g} | {e.value:.4g} | {interval} | {e.unit} | {flag} |")
    lines += ["", "Interval inflation tau per signal (residual autocorrelation): "
              + ", ".join(f"{k} {v:.2f}" for k, v in result.inflation.items()), "",
              "| bag | model | signal | RMS | mean | std | autocorrelation lag 1, 5, window |",
              "|---|---|---|---|---|---|---|"]
    for p in data["predictions"]:
        for name, s in p["signals"].items():
            unit, k = UNITS[name]
            rho = [v for key, v in s.items() if key.startswith("autocorrelation")]
            lines.append(f"| `{p['bag']}` | {p['model']} | {name} | {s['rms'] * k:.4g} {unit} | {s['mean'] * k:.3g} | "
                         f"{s['std'] * k:.4g} | {', '.join(f'{r:.2f}' for r in rho)} |")
    lines += ident.extras.get("markdown", [])
    if ident.notes:
        lines += ["", "Notes:", ""] + [f"- {n}" for n in ident.notes]
    lines += [""] + [f"![{kind}]({name})" for kind, name in figures.items()]
    return "\n".join(lines) + "\n"


def write_figures(ident: Identification, out: Path, truth: dict[str, float] | None = None) -> dict[str, Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files: dict[str, Path] = {}
    bags = sorted({p.bag for p in ident.predictions}, key=[p.bag for p in ident.predictions].index)
    for i, bag in enumerate(bags):
        pair = [p for p in ident.predictions if p.bag == bag]
        name = "fit" if i == 0 else f"validation_{i}"
        files[name] = out / f"{name}.png"
        _signals_figure(plt, pair, files[name], "identification bag" if i == 0 else f"validation bag {i}")
    files["estimates_figure"] = out / "estimates.png"
    _estimates_figure(plt, ident, files["estimates_figure"], truth or {})
    return files


def _signals_figure(plt: Any, pair: list[Prediction], path: Path, title: str) -> None:
    first = pair[0]
    channels = first.channels
    fig, axes = plt.subplots(len(channels), 2, figsize=(11, 2.4 * len(channels)), squeeze=False)
    shown = first.t <= first.t[0] + FIGURE_SPAN_S
    for i, name in enumerate(channels):
        unit, k = UNITS[name]
        ax = axes[i, 0]
        ax.plot(first.t[shown], first.measured[shown, i] * k, "k.", ms=1.5, label="measured")
        for p in pair:
            ax.plot(p.t[shown], p.predicted[shown, i] * k, lw=0.9, label=f"{p.label} model")
        ax.set_ylabel(f"{name} [{unit}]")
        ax = axes[i, 1]
        for p in pair:
            r = (p.predicted[:, i] - p.measured[:, i]) * k
            ax.plot(p.t[p.mask], r[p.mask], lw=0.5, label=f"{p.label}: RMS {np.sqrt(np.mean(r[p.mask] ** 2)):.3g}")
        ax.set_ylabel(f"residual [{unit}]")
        ax.legend(fontsize=7, loc="upper right")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[0, 0].set_title(f"{title}: first {FIGURE_SPAN_S:g} s, windows of {first.window} samples")
    axes[0, 1].set_title("prediction residual, whole bag")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def _estimates_figure(plt: Any, ident: Identification, path: Path, truth: dict[str, float]) -> None:
    """Each estimate over its start, with its interval; not identifiable ones in grey; true values as x; the
    calibration terms (fitted from 0) in a panel of their own, offsets in kPa or mm and gain errors in %."""
    estimates = [e for e in ident.result.estimates if not e.signed]
    signed = [e for e in ident.result.estimates if e.signed]
    rows = [len(estimates), len(signed)] if signed else [len(estimates)]
    fig, axes = plt.subplots(len(rows), 1, figsize=(8, 0.35 * sum(rows) + 1.2 * len(rows)), squeeze=False,
                             gridspec_kw={"height_ratios": [r + 2 for r in rows]})
    ax = axes[0, 0]
    _ratio_panel(ax, estimates, truth)
    ax.set_xlabel(f"estimate / start, {ident.result.confidence:.0%} interval (grey: not identifiable)")
    if signed:
        _signed_panel(axes[1, 0], signed, truth)
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def _signed_scale(e: fitting.Estimate) -> float:
    """Display factor of a calibration term: % for a gain, kPa or mm for an offset."""
    return 100.0 if e.unit == "1" else {"Pa": 1e-3, "m": 1e3}.get(e.unit, 1.0)


def _signed_panel(ax: Any, estimates: list[fitting.Estimate], truth: dict[str, float]) -> None:
    for j, e in enumerate(estimates):
        k = _signed_scale(e)
        ax.errorbar(e.value * k, j, xerr=e.half_width * k, fmt="o", color="C0" if e.identifiable else "0.6",
                    capsize=3)
        if e.name in truth:
            ax.plot(truth[e.name] * k, j, "rx")
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_yticks(range(len(estimates)), [e.name + ("" if e.identifiable else " (n.i.)") for e in estimates],
                  fontsize=7)
    ax.set_xlabel("sensor calibration: offsets in kPa (pressures) or mm, gain errors in %")


def _ratio_panel(ax: Any, estimates: list[fitting.Estimate], truth: dict[str, float]) -> None:
    for j, e in enumerate(estimates):
        ratio, half = e.value / e.start, e.half_width / e.start
        colour = "C0" if e.identifiable else "0.6"
        ax.errorbar(ratio, j, xerr=half, fmt="o", color=colour, capsize=3, label="estimate" if j == 0 else None)
        if e.name in truth:
            ax.plot(truth[e.name] / e.start, j, "rx", label="true" if j == 0 else None)
    ax.axvline(1.0, color="k", lw=0.6)
    labels = [e.name + ("" if e.identifiable else " (n.i.)") for e in estimates]
    ax.set_yticks(range(len(estimates)), labels, fontsize=7)
    ax.set_xlim(0.0, 2.5)
    ax.legend(fontsize=7, loc="lower right")
