"""The identification's windows predicted as one batch of plants (issue 20, item 2): the same predictions as the
window-by-window model, bit for bit, on a recording simulated by the rig's own model; and the plants a batch
would not carry across windows (a valve lag, a spool) predicted window by window."""

from __future__ import annotations

import numpy as np
import pytest

from plant_nodes.models.hust_batch import HustBatch
from plant_nodes.models.zju_batch import ZjuBatch
from rig_experiments.identification.autarep import AutarepPredictor
from rig_experiments.identification.config import load_identification_params
from rig_experiments.identification.data import Recording
from rig_experiments.identification.hust import HustPredictor
from rig_experiments.identification.sandia import SandiaPredictor
from rig_experiments.identification.shooting import CALIBRATION_PREFIX, ShootingPredictor
from rig_experiments.identification.zju import ZjuPredictor
from tests.rig_experiments.simulated_recordings import (
    autarep_recording,
    hust_recording,
    sandia_recording,
    zju_recording,
)


class WindowByWindow:
    """A predictor of the same rig with no batch form: the one-model path."""

    def new_batch(self, plant, size: int) -> None:
        return None


def both(predictor_type: type[ShootingPredictor], recording: Recording, base: dict, params
         ) -> tuple[ShootingPredictor, ShootingPredictor]:
    one_by_one = type("OneByOne", (WindowByWindow, predictor_type), {})
    return predictor_type(recording, base, params), one_by_one(recording, base, params)


def trial_values(predictor: ShootingPredictor, scale: float) -> dict[str, float]:
    """The starting values of the estimated parameters, each moved by ``scale`` (a trial of the fit)."""
    start = predictor.starting_params(predictor.base)
    values = {}
    for name in predictor.params.estimate.names:
        value = start
        for part in name.split("."):
            value = getattr(value, part)
        values[name] = float(value) * scale
    return values


@pytest.mark.parametrize("scale", [1.0, 1.3, 0.7])
def test_hust_windows_as_a_batch_predict_what_the_single_model_predicts(scale: float) -> None:
    params = load_identification_params("hust")
    batched, single = both(HustPredictor, hust_recording(), {}, params)
    assert isinstance(batched.new_batch(batched.plant_params({}), 2), HustBatch)
    values = trial_values(batched, scale)
    values.update({f"{CALIBRATION_PREFIX}p1.offset": 3.0e3, f"{CALIBRATION_PREFIX}p2.gain": -0.02})
    nodes = batched.node_guess * scale
    batched.predict(values, batched.node_guess)  # the batch is kept for the next prediction of the same values
    got, want = batched.predict(values, nodes), single.predict(values, nodes)
    assert batched.windows >= 15 and (len(batched.recording.t) - 1) % params.window_samples  # a short last window
    np.testing.assert_array_equal(got, want)
    assert np.abs(got - batched.measured).max() > 0.0  # the predictions are the model's, not the readings


@pytest.mark.parametrize("scale", [1.0, 1.3])
def test_zju_windows_as_a_batch_predict_what_the_single_model_predicts(scale: float) -> None:
    params = load_identification_params("zju")
    batched, single = both(ZjuPredictor, zju_recording(), {}, params)
    assert isinstance(batched.new_batch(batched.plant_params({}), 2), ZjuBatch)
    values = trial_values(batched, scale)
    nodes = batched.nodes_of(batched.fit_variables(batched.node_guess) + 0.3 * (scale - 1.0))
    np.testing.assert_array_equal(batched.predict(values, nodes), single.predict(values, nodes))


@pytest.mark.parametrize(("predictor_type", "recording"), [(SandiaPredictor, sandia_recording),
                                                            (AutarepPredictor, autarep_recording)])
def test_the_beam_and_the_arm_windows_as_a_batch_predict_what_the_single_model_predicts(predictor_type,
                                                                                        recording) -> None:
    params = load_identification_params(predictor_type.RIG)
    batched, single = both(predictor_type, recording(), {}, params)
    values = trial_values(batched, 1.2)
    nodes = batched.nodes_of(batched.fit_variables(batched.node_guess) + 0.01)
    got = batched.predict(values, nodes)
    np.testing.assert_array_equal(got, single.predict(values, nodes))
    assert batched.windows >= 2 and np.abs(got - batched.measured).max() > 0.0


def test_a_plant_that_carries_a_state_across_windows_is_predicted_window_by_window() -> None:
    hust_params, zju_params = load_identification_params("hust"), load_identification_params("zju")
    lagged = HustPredictor(hust_recording(), {"valves.lag_time_constant": 0.01}, hust_params)
    delayed = HustPredictor(hust_recording(), {"valves.dead_time": 0.004}, hust_params)
    spool = ZjuPredictor(zju_recording(), {"valve.spool_dynamics": True}, zju_params)
    for predictor in (lagged, delayed, spool):
        plant = predictor.plant_params({})
        assert predictor.new_batch(plant, predictor.windows) is None, predictor.base
        predicted = predictor.predict(trial_values(predictor, 1.0), predictor.node_guess)
        assert np.isfinite(predicted).all() and np.abs(predicted - predictor.measured).max() > 0.0
