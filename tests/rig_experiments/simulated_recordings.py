"""Recordings of a rig's own model driven open loop, with a little noise: what a bag of the rig holds, without
the middleware, for tests and benchmarks of the identification's predictors (not of the bag reading)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from plant_nodes.models.autarep import N_JOINTS, AutarepModel, load_autarep_params
from plant_nodes.models.hust import HustModel, load_hust_params
from plant_nodes.models.sandia import SandiaModel, load_sandia_params
from plant_nodes.models.zju import ZjuModel, load_zju_params
from rig_experiments.identification.autarep import JOINTS
from rig_experiments.identification.data import Recording
from rig_experiments.identification.hust import HustPredictor
from rig_experiments.identification.sandia import SandiaPredictor
from rig_experiments.identification.zju import ZjuPredictor

DURATION_S = 0.9  # samples for 20-odd windows, the last one short


def simulated(rig: str, model: Any, commands: Callable[[float], np.ndarray], outputs: Callable[[Any], np.ndarray],
              channels: tuple[str, ...], duration_s: float = DURATION_S) -> Recording:
    """A recording of ``model`` driven by ``commands(t)`` (rows per sample), read by ``outputs(model)`` with a
    little noise: what a bag of the rig holds, without the middleware (the predictor is what is measured)."""
    period = model.params.period
    t = np.arange(round(duration_s / period)) * period
    u = np.array([commands(ti) for ti in t])
    y = np.empty((t.size, len(channels)))
    for k in range(t.size):
        y[k] = outputs(model)
        model.step(u[k], period)
    y += np.random.default_rng(4).standard_normal(y.shape) * np.abs(y).mean(axis=0) * 1e-3
    return Recording(Path(f"simulated-{rig}"), rig, period, t, y, u, channels, True, "")


def hust_recording(duration_s: float = DURATION_S) -> Recording:
    model = HustModel(load_hust_params())
    swing = lambda t: 2.0 * np.sin(2.0 * np.pi * 1.5 * t)  # noqa: E731
    return simulated("hust", model, lambda t: np.array([5.0 + swing(t), 5.0 - swing(t)]),
                     lambda m: m.state[[0, 2, 3]], HustPredictor.CHANNELS, duration_s)


def zju_recording(duration_s: float = DURATION_S) -> Recording:
    model = ZjuModel(load_zju_params())
    null = model.params.valve.null_voltage
    return simulated("zju", model, lambda t: np.array([null + 0.6 * np.sin(2.0 * np.pi * 1.5 * t)]),
                     lambda m: m.state[:4], ZjuPredictor.CHANNELS, duration_s)


def sandia_recording(duration_s: float = DURATION_S) -> Recording:
    model = SandiaModel(load_sandia_params())
    return simulated("sandia", model, lambda t: np.array([1.5 * np.sin(2.0 * np.pi * 0.8 * t)]),
                     lambda m: np.array([m.truth()[name] for name in SandiaPredictor.CHANNELS]),
                     SandiaPredictor.CHANNELS, duration_s)


def autarep_recording(duration_s: float = DURATION_S) -> Recording:
    model = AutarepModel(load_autarep_params())
    return simulated("autarep", model, lambda t: 0.3 * np.sin(2.0 * np.pi * 0.7 * t + np.arange(N_JOINTS)),
                     lambda m: m.state[:N_JOINTS], JOINTS, duration_s)


RECORDINGS = {"hust": hust_recording, "zju": zju_recording, "sandia": sandia_recording, "autarep": autarep_recording}
