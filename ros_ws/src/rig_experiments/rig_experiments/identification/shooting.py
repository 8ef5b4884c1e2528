"""A rig's plant model in prediction-error form, multiple shooting: what every rig's predictor shares.

The recording is cut into windows of ``window_samples`` samples. At the start of each, the rig's own
model is put (its ``set_state``) at the window's start state and whatever the sensors do not see at a
steady state (the bristle deflection for the start velocity); it is then stepped with the recorded
commands, one period each, and its outputs after every step predict the next samples. A window is a
short simulation from a measured start, so the fit does not diverge however far the starting
parameters are: multiple shooting with the shooting nodes at the measurements (Bock & Plitt 1984).

The rig's ``NODES`` are the start-state entries fitted per window with the parameters (node
variables): hust's velocity, which no sensor measures; for a rig whose sensors measure a node entry
(zju: position, velocity, pressures), the node is fitted too and its reading at the window start
enters the residual like any other sample (node minus reading, over the channel's scale), so the
noise of a window's start is not taken for a model error (errors in variables). The fit sees such a
node as its offset from the reading in scales (bounded by ``node_bound``): fitted in pascals, the
pressure nodes' size would make the optimiser's step tolerance (relative to the whole vector) stop it
before the parameters settle. The other start entries are the readings.

Sensor calibration (the config's ``calibration.channels``): a channel's offset o and gain error g, fitted
with the parameters, map the model's value y to what the sensor reads, ``ref + (1 + g) (y - ref) + o``
(ref: the bottom of its measuring range, :meth:`ShootingPredictor.calibration_reference`), the way the
emulator's analog sensors draw a calibration error. A window then starts from the readings mapped back
through the inverse, and its predictions are mapped forward before they meet the readings, so the
residual stays in the sensor's own units and the model's state stays physical.

A rig supplies a :class:`ShootingPredictor` subclass: the channels it predicts, the scale of each
(:class:`~rig_experiments.identification.config.Scales`), its node variables, which parameters must
stay ordered, how its model is built from parameter values and how a window starts.
:data:`~rig_experiments.identification.identify.PREDICTORS` lists them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from scipy import sparse

from msgs_bridge.errors import ParameterError
from msgs_bridge.interfaces import RigInterface
from plant_nodes.errors import PlantDivergedError
from rig_experiments.identification import fit as fitting
from rig_experiments.identification.config import IdentificationParams
from rig_experiments.identification.data import Recording, check_excitation, filtered_velocity

CALIBRATION_PREFIX = "calibration."  # the fitted sensor calibration terms: calibration.<channel>.offset / .gain


class ShootingPredictor(ABC):
    """Window-wise predictions of a recording's sensors for parameter values and window-start states (nodes)."""

    RIG: ClassVar[str]
    CHANNELS: ClassVar[tuple[str, ...]]  # the recording's channels predicted, in this order
    SCALE_OF: ClassVar[Mapping[str, str]]  # channel -> field of Scales
    # the start-state entries fitted per window: "velocity" (unmeasured unless in CHANNELS) or a channel
    NODES: ClassVar[tuple[str, ...]] = ("velocity",)
    # (upper, lower) name suffixes of parameters fitted as lower + a positive excess (fit.Parameterisation)
    ORDERED: ClassVar[tuple[tuple[str, str], ...]] = ()
    # plant overrides that turn the rig's sensor noise on, and the name of its noise seed (the validation's runs)
    NOISE: ClassVar[Mapping[str, Any]] = {"sensors.noise": True}
    NOISE_SEED: ClassVar[str] = "sensors.seed"
    # what the validation on drawn plants found wrong with the rig's estimates or intervals: every fit of the
    # rig says it (its notes, report and estimates.yaml), so that no one takes the intervals at their word
    CAVEATS: ClassVar[tuple[str, ...]] = ()
    # the channels whose sensor calibration (offset, gain error) the rig's predictor can fit: it knows their
    # reference (:meth:`calibration_reference`) and the validation their drawn errors (:meth:`true_calibration`)
    CALIBRATABLE: ClassVar[tuple[str, ...]] = ()

    def __init__(self, recording: Recording, base: Mapping[str, Any], params: IdentificationParams) -> None:
        missing = [c for c in self.CHANNELS if c not in recording.channels]
        if missing:
            raise ParameterError(f"{self.RIG} recording channels {recording.channels} lack {missing}")
        self.recording = recording
        self.base = dict(base)
        self.params = params
        self.measured = recording.y[:, [recording.channels.index(c) for c in self.CHANNELS]]
        n = len(recording.t)
        self.starts = np.arange(0, n - 1, params.window_samples)
        self.predicted = np.ones(n, dtype=bool)
        self.predicted[0] = False  # every later sample is the last step of a window or inside one
        # the window of each predicted sample (sample k is predicted by the window that starts before it)
        self.window_of = (np.arange(1, n) - 1) // params.window_samples
        self.measured_nodes = tuple(i for i, name in enumerate(self.NODES) if name in self.CHANNELS)
        self.check_calibration(params)
        self._kept: tuple[tuple[tuple[str, float], ...], Any, Any] | None = None  # (plant values, params, batch)
        self.node_guess = self._node_guess(None)  # the readings (unmeasured nodes: for the starting values)

    @classmethod
    def check_calibration(cls, params: IdentificationParams) -> None:
        """ParameterError for a calibrated channel this rig does not predict, or whose sensor's calibration it
        does not model (:attr:`CALIBRATABLE`)."""
        for channel in params.calibration.channels:
            if channel not in cls.CHANNELS:
                raise ParameterError(f"calibration.channels: {cls.RIG} predicts {list(cls.CHANNELS)}, not "
                                     f"'{channel}'")
            if channel not in cls.CALIBRATABLE:
                raise ParameterError(f"calibration.channels: {cls.RIG} cannot fit the calibration of '{channel}' "
                                     f"(it can for: {', '.join(cls.CALIBRATABLE) or 'none of its channels'})")

    def calibration_reference(self, channel: str) -> float:
        """The value where ``channel``'s gain error reads true (the bottom of its measuring range, in the
        channel's unit); a rig that calibrates a channel says it."""
        raise ParameterError(f"{self.RIG} predictor: no calibration reference for the channel '{channel}'")

    @classmethod
    def true_calibration(cls, plant_parameters: Mapping[str, Any]) -> dict[str, float]:
        """The calibration terms a run's sensors had, from its run metadata's ``plant_parameters`` (for the
        validation on the emulator, which knows them); none for a rig that calibrates no channel."""
        return {}

    def calibration_terms(self) -> dict[str, fitting.Additive]:
        """The fitted calibration terms, ``calibration.<channel>.offset`` and ``.gain``, with their units and bounds."""
        c = self.params.calibration
        terms = {}
        for channel in c.channels:
            scale = self.scale_of(channel)
            if "offset" in c.terms:
                terms[f"{CALIBRATION_PREFIX}{channel}.offset"] = fitting.Additive(
                    scale, c.offset_bound, c.offset_resolution * scale, self.channel_unit(channel))
            if "gain" in c.terms:
                terms[f"{CALIBRATION_PREFIX}{channel}.gain"] = fitting.Additive(1.0, c.gain_bound, c.gain_resolution,
                                                                                "1")
        return terms

    def channel_unit(self, channel: str) -> str:
        """The SI unit of a predicted channel, from its scale's field (m, m/s, Pa)."""
        return {"position": "m", "velocity": "m/s", "pressure": "Pa"}[self.SCALE_OF[channel]]

    def split(self, values: Mapping[str, float]) -> tuple[dict[str, float], np.ndarray, np.ndarray]:
        """(the plant parameters of ``values``, the offsets and the gain errors per ``CHANNELS`` entry: 0 where
        the channel is not calibrated or ``values`` has no term for it)."""
        plant = {k: v for k, v in values.items() if not k.startswith(CALIBRATION_PREFIX)}
        offsets, gains = np.zeros(len(self.CHANNELS)), np.zeros(len(self.CHANNELS))
        for i, channel in enumerate(self.CHANNELS):
            offsets[i] = values.get(f"{CALIBRATION_PREFIX}{channel}.offset", 0.0)
            gains[i] = values.get(f"{CALIBRATION_PREFIX}{channel}.gain", 0.0)
        return plant, offsets, gains

    def readings(self, values: Mapping[str, float] | None) -> np.ndarray:
        """The measured ``CHANNELS`` as the model should see them under the calibration of ``values`` (None or no
        calibration: the readings themselves)."""
        if values is None or not self.params.calibration.channels:
            return self.measured
        _plant, offsets, gains = self.split(values)
        return self.true_values(self.measured, offsets, gains)

    def _references(self) -> np.ndarray:
        return np.array([self.calibration_reference(c) if c in self.params.calibration.channels else 0.0
                         for c in self.CHANNELS])

    def true_values(self, readings: np.ndarray, offsets: np.ndarray, gains: np.ndarray) -> np.ndarray:
        """Sensor ``readings`` (rows of ``CHANNELS``) mapped back through the calibration: what the model is."""
        ref = self._references()
        return ref + (readings - ref - offsets) / (1.0 + gains)

    def as_read(self, values: np.ndarray, offsets: np.ndarray, gains: np.ndarray) -> np.ndarray:
        """Model ``values`` (rows of ``CHANNELS``) as the calibrated sensors read them."""
        ref = self._references()
        return ref + (1.0 + gains) * (values - ref) + offsets

    @classmethod
    @abstractmethod
    def starting_params(cls, overrides: Mapping[str, Any]) -> Any:
        """The rig's YAML with the user's overrides: where the fit starts and what it keeps fixed."""

    @classmethod
    def check_excitation(cls, recording: Recording, interface: RigInterface, params: IdentificationParams) -> None:
        """IdentificationInputError when the bag does not excite what is fitted: the pneumatic rigs' checks
        (:func:`.data.check_excitation`) unless the rig has its own."""
        check_excitation(recording, interface, params)

    @classmethod
    def report_extras(cls, ident: Any) -> dict[str, Any]:
        """A rig's own report sections for an :class:`.identify.Identification`: 'json' (report.json's
        ``rig_specific``), 'markdown' lines and 'yaml_comments' (estimates.yaml); none by default."""
        return {}

    @abstractmethod
    def plant_params(self, values: Mapping[str, float]) -> Any:
        """The plant's parameters with the fitted ``values``, at the recording's period and the fit's sub-steps."""

    @abstractmethod
    def new_model(self, plant: Any) -> Any:
        """A model of the rig with ``plant`` parameters (``set_state``, ``step``, ``state``)."""

    @abstractmethod
    def start_state(self, model: Any, measured: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """The model's public state at a window start from the ``measured`` row (``CHANNELS``) and the
        window's node variables ``nodes`` (``NODES``), which replace what they name."""

    @abstractmethod
    def outputs(self, state: np.ndarray) -> tuple[float, ...]:
        """The predicted ``CHANNELS`` from the model's public state."""

    def initial_velocity(self) -> np.ndarray:
        """First guess of the velocity at every sample: the Savitzky-Golay derivative of the position."""
        return filtered_velocity(self.recording.channel("position"), self.recording.period, self.params)

    @property
    def windows(self) -> int:
        return len(self.starts)

    def _node_guess(self, values: Mapping[str, float] | None) -> np.ndarray:
        """(windows, NODES) first guess of the node variables: the readings, or the unmeasured nodes' guess
        for the parameter ``values`` (None: the starting ones)."""
        guess = np.empty((self.windows, len(self.NODES)))
        readings = self.readings(values)
        for i, name in enumerate(self.NODES):
            if name in self.CHANNELS:
                guess[:, i] = readings[self.starts, self.CHANNELS.index(name)]
            else:
                guess[:, i] = self.unmeasured_node(name, values)[0][self.starts]
        return guess

    def unmeasured_node(self, name: str, values: Mapping[str, float] | None = None) -> tuple[np.ndarray, float,
                                                                                              float]:
        """A node entry no sensor reads: its guess at every sample for the parameter ``values`` (None: the
        starting ones) and its bounds. The velocity: the position's derivative (:meth:`initial_velocity`),
        within +-``window_velocity_bound``."""
        if name != "velocity":
            raise ParameterError(f"{self.RIG} predictor: no guess for the unmeasured node '{name}'")
        bound = self.params.window_velocity_bound
        return self.initial_velocity(), -bound, bound

    def node_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(windows, NODES) bounds of the fit's node variables: a measured node's offset within
        +-``node_bound`` scales, an unmeasured one within its :meth:`unmeasured_node` bounds."""
        low, high = np.empty(self.node_guess.shape), np.empty(self.node_guess.shape)
        for i, name in enumerate(self.NODES):
            if i in self.measured_nodes:
                low[:, i], high[:, i] = -self.params.node_bound, self.params.node_bound
            else:
                _, low[:, i], high[:, i] = self.unmeasured_node(name)
        return low, high

    def _node_units(self, values: Mapping[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Per NODES entry, the fit variable's origin and unit: (reading, scale) measured, (0, 1) not. The
        reading is taken through the calibration of ``values`` (:meth:`readings`), so that a measured node's
        residual, its variable, is the node against what the sensor says under that calibration."""
        origin = np.zeros(self.node_guess.shape)
        unit = np.ones(len(self.NODES))
        readings = self.readings(values)
        for i in self.measured_nodes:
            origin[:, i] = readings[self.starts, self.CHANNELS.index(self.NODES[i])]
            unit[i] = self.scale_of(self.NODES[i])
        return origin, unit

    def fit_variables(self, nodes: np.ndarray, values: Mapping[str, float] | None = None) -> np.ndarray:
        """The fit's flat node variables of physical ``nodes`` (windows, NODES) under ``values``' calibration."""
        origin, unit = self._node_units(values)
        return ((np.asarray(nodes, dtype=float).reshape(origin.shape) - origin) / unit).ravel()

    def nodes_of(self, variables: np.ndarray, values: Mapping[str, float] | None = None) -> np.ndarray:
        """Physical (windows, NODES) node values of the fit's flat node ``variables`` under ``values``'
        calibration."""
        origin, unit = self._node_units(values)
        return origin + np.asarray(variables, dtype=float).reshape(origin.shape) * unit

    def scale_of(self, channel: str) -> float:
        return float(getattr(self.params.scales, self.SCALE_OF[channel]))

    @property
    def signals(self) -> tuple[str, ...]:
        """The residual's signals: the predicted channels, then the measured nodes at the window starts."""
        return (*self.CHANNELS, *(f"{self.NODES[i]} at window starts" for i in self.measured_nodes))

    def problem(self, values: Mapping[str, float] | None = None) -> fitting.Problem:
        """The weighted residuals of the window predictions, channel after channel, then of the measured
        nodes against their readings (rows of a known scale: the reading's noise); their sparsity in the
        node variables (a window's nodes move its own samples and its own node rows only). The node
        variables start at their guess for the parameter ``values`` (None: the starting ones): a model's
        bristles guessed with another model's friction can leave its node fit in a worse minimum (seen
        on zju: twice the cost)."""
        scales = np.array([self.scale_of(c) for c in self.CHANNELS])
        mask = self.predicted
        count = int(mask.sum())
        m, windows, measured_nodes = len(self.NODES), self.windows, list(self.measured_nodes)
        rows, columns = [], []
        for c in range(len(self.CHANNELS)):
            for i in range(m):
                rows.append(c * count + np.arange(count))
                columns.append(self.window_of * m + i)
        first = len(self.CHANNELS) * count
        for n, i in enumerate(measured_nodes):
            rows.append(first + n * windows + np.arange(windows))
            columns.append(np.arange(windows) * m + i)
        row, column = np.concatenate(rows), np.concatenate(columns)
        pattern = sparse.csr_matrix((np.ones(row.size), (row, column)),
                                    shape=(first + len(measured_nodes) * windows, windows * m))
        signal_of = np.concatenate([np.repeat(np.arange(len(self.CHANNELS)), count),
                                    len(self.CHANNELS) + np.repeat(np.arange(len(measured_nodes)), windows)])

        def residuals(values: dict[str, float], variables: np.ndarray) -> np.ndarray:
            nodes = self.nodes_of(variables, values)
            predicted = ((self.predict(values, nodes) - self.measured)[mask] / scales).T.ravel()
            return np.concatenate([predicted, variables.reshape(windows, m)[:, measured_nodes].T.ravel()])

        low, high = self.node_bounds()
        guess = self.node_guess if values is None else self._node_guess(values)
        known = tuple(range(len(self.CHANNELS), len(self.CHANNELS) + len(measured_nodes)))
        return fitting.Problem(residuals, signal_of.astype(int), self.fit_variables(guess, values), low.ravel(),
                               high.ravel(), pattern, known)

    def new_batch(self, plant: Any, size: int) -> Any | None:
        """A batch of ``size`` models of ``plant`` (:mod:`plant_nodes.models.batch`), one per window, or None:
        the rig has no batch form, or ``plant`` carries a state from one window into the next that a batch,
        whose windows start afresh, would not (a valve lag, a spool); the windows are then predicted one
        after the other by one model (:meth:`predict`)."""
        return None

    def batch_outputs(self, batch: Any) -> np.ndarray:
        """The predicted ``CHANNELS`` (plants, channels) of a batch's plants (:meth:`outputs` of each state)."""
        return np.array([self.outputs(state) for state in batch.state])

    def predict(self, values: Mapping[str, float], nodes: np.ndarray) -> np.ndarray:
        """Predicted ``CHANNELS`` at every sample (sample 0: the measured one), window j starting from the
        readings and its node variables ``nodes[j]`` (``NODES``); a window predicts the N samples after its
        start, the last of which is the next window's start. A step that diverges leaves the model at its
        last good state, which the rest of the window then predicts.

        The windows are independent simulations, so where the rig has a batch form (:meth:`new_batch`) they
        are one batch, stepped together: one compiled call per sample of a window instead of one Python
        step per sample of the bag, with the same arithmetic per window (tests/rig_experiments/
        test_identification_batch.py: equal to the window-by-window prediction)."""
        nodes = np.asarray(nodes, dtype=float).reshape(self.windows, len(self.NODES))
        plant, offsets, gains = self.split(values)
        model_params, batch = self._models_for(plant)
        y = self.readings(values)
        if batch is None:
            out = self._predict_one_by_one(self.new_model(model_params), y, nodes)
        else:
            out = self._predict_batched(batch, y, nodes)
        if not self.params.calibration.channels:
            return out
        out = self.as_read(out, offsets, gains)
        out[0] = self.measured[0]  # the start is the reading itself, not its round trip through the calibration
        return out

    def _models_for(self, plant: Mapping[str, float]) -> tuple[Any, Any | None]:
        """(the plant parameters of the ``plant`` values, the windows' batch or None), kept from the last prediction
        while the values stay the same: the fit's finite differences in the window starts change no plant value
        (a prediction per group of node columns: with the default configs, autarep 15 of its Jacobian's 21,
        zju 5 of 14, hust 1 of 18), and building a plant's YAML (about 1.2 ms) and batch (autarep: 1.2 ms a
        plant) is a large part of a prediction. A kept batch's frozen plants are revived."""
        key = tuple(sorted(plant.items()))
        if self._kept is None or self._kept[0] != key:
            model_params = self.plant_params(plant)
            self._kept = (key, model_params, self.new_batch(model_params, self.windows))
        _key, model_params, batch = self._kept
        if batch is not None:
            for i in batch.diverged:
                batch.reset_plant(int(i))
        return model_params, batch

    def _predict_one_by_one(self, model: Any, y: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """:meth:`predict`'s model values, the windows one after the other by one ``model``."""
        rec, h = self.recording, self.recording.period
        out = y.copy()
        window = self.params.window_samples
        for j, k0 in enumerate(self.starts):
            model.set_state(self.start_state(model, y[k0], nodes[j]))
            state = model.state
            for k in range(k0, min(k0 + window, len(y) - 1)):
                try:
                    model.step(rec.u[k], h)
                    state = model.state
                except PlantDivergedError:
                    pass
                out[k + 1] = self.outputs(state)
        return out

    def _predict_batched(self, batch: Any, y: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """:meth:`predict`'s model values, window j plant j of ``batch``: sample s of every window in one step.
        A plant that fails is frozen at its last good state (:class:`plant_nodes.models.batch.PlantBatch`),
        which its window then predicts."""
        rec, h = self.recording, self.recording.period
        out = y.copy()
        last = len(y) - 1  # the last sample a window can step to
        for model, k0, window_nodes in zip(batch.models, self.starts, nodes, strict=True):
            model.set_state(self.start_state(model, y[k0], window_nodes))
        for s in range(self.params.window_samples):
            k = self.starts + s
            live = k < last
            if not live.any():
                break
            batch.step(rec.u[np.minimum(k, last - 1)], h, live)
            out[k[live] + 1] = self.batch_outputs(batch)[live]
        return out
