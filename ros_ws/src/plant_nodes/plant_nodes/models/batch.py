"""What every rig's batch form shares: N single-plant models whose arrays are rows of the batch's.

A batch (:mod:`~plant_nodes.models.hust_batch`, :mod:`~plant_nodes.models.zju_batch`,
:mod:`~plant_nodes.models.two_link_batch`, :mod:`~plant_nodes.models.sandia_batch`,
:mod:`~plant_nodes.models.press_batch`, :mod:`~plant_nodes.models.autarep_batch`) holds one model of the rig
per plant, makes the model's state and constants rows of its own arrays (so the model's reset, state and
truth read and write the batch) and steps all of them by one compiled call per period that runs the single
model's own compiled step per plant (press: the model's own discretised matrices and BLAS call, which its
numpy step makes). This base holds the bookkeeping around that call: the plants' parameters checked, their
time since reset, which are frozen after a failed period, and the checks of a command and a step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from msgs_bridge.errors import ParameterError
from plant_nodes.errors import CommandError, PlantDivergedError


def check_batch_size(n: int, what: str) -> int:
    """``n`` as a batch size: an integer of at least 1; ParameterError naming ``what`` otherwise."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ParameterError(f"{what}: the batch size must be an integer of at least 1 plant, got {n!r}")
    return int(n)


class PlantBatch:
    """N plants of one rig; a subclass sets the class attributes and :meth:`_adopt` and steps them.

    ``rig`` names the rig in messages, ``params_type`` and ``model_type`` are its parameter and model
    classes, ``command_doc`` describes one plant's command row (e.g. ``"u1, u2"``).
    """

    rig: str
    params_type: type
    model_type: type
    command_doc: str

    def __init__(self, params: Sequence[Any]) -> None:
        params = list(params)
        n = check_batch_size(len(params), type(self).__name__)
        self._period = params[0].period if isinstance(params[0], self.params_type) else None
        self._first_models = [self._checked_model(i, p) for i, p in enumerate(params)]
        self._models: list[Any] = [None] * n
        self._active = np.ones(n, dtype=np.bool_)
        self.failed = np.zeros(n, dtype=np.bool_)  # the plants that failed in the last period
        self._t = np.zeros(n)

    def _adopt_all(self) -> None:
        """Adopt the models checked in ``__init__`` (once the subclass made its arrays)."""
        for i, model in enumerate(self._first_models):
            self._adopt(i, model)
        del self._first_models

    def _adopt(self, i: int, model: Any) -> None:
        raise NotImplementedError

    def _checked_model(self, i: int, p: Any) -> Any:
        """A model of plant ``i``'s parameters ``p``; ParameterError for the wrong type or period."""
        name = type(self).__name__
        if not isinstance(p, self.params_type):
            raise ParameterError(f"{name}: plant {i}'s parameters must be {self.params_type.__name__}, got "
                                 f"{type(p).__name__}")
        if p.period != self._period:
            raise ParameterError(f"{name}: plant {i}'s period {p.period!r} s is not plant 0's {self._period!r} s "
                                 "(a batch steps all plants by one period)")
        return self.model_type(p)

    def __len__(self) -> int:
        return len(self._models)

    @property
    def models(self) -> tuple[Any, ...]:
        """The plants, each a model of the rig reading and writing its row of the batch (reset, state, truth)."""
        return tuple(self._models)

    @property
    def params(self) -> tuple[Any, ...]:
        return tuple(m.params for m in self._models)

    @property
    def period(self) -> float:
        return float(self._period)  # type: ignore[arg-type]

    @property
    def t(self) -> np.ndarray:
        """Simulated time of each plant since its reset [s]."""
        return self._t.copy()

    @property
    def diverged(self) -> np.ndarray:
        """Indices of the plants frozen by a failed period (their last good state kept)."""
        return np.flatnonzero(~self._active)

    def _reset_positions(self, x0: float | Sequence[float]) -> None:
        """Every plant to rest at ``x0`` [m] (one position, or one per plant), by the subclass's ``reset_plant``."""
        starts = np.asarray(x0, dtype=float)
        if starts.shape not in ((), (len(self),)):
            raise ParameterError(f"{type(self).__name__}.reset: x0 must be one position or one per plant "
                                 f"({len(self)}), got shape {starts.shape}")
        starts = np.broadcast_to(starts, (len(self),))
        for i in range(len(self)):
            self.reset_plant(i, float(starts[i]))  # type: ignore[attr-defined]

    def _reset_model(self, i: int, x0: Any) -> None:
        """Plant ``i``'s model to rest at ``x0`` (None: the model's default start), active again."""
        if x0 is None:
            self._models[i].reset()
        else:
            self._models[i].reset(x0=x0)
        self._active[i], self.failed[i], self._t[i] = True, False, 0.0

    def _checked_step(self, u: Any, h: float, mask: np.ndarray | None, channels: int) -> tuple[np.ndarray,
                                                                                                np.ndarray]:
        """(``u`` as a contiguous (N, channels) array, the plants to step); CommandError for a command of the
        wrong shape, a non-finite one for a plant to step (naming the plants), or a bad ``h``."""
        u = np.ascontiguousarray(u, dtype=float)
        if u.shape != (len(self), channels):
            raise CommandError(f"batch command of the {self.rig} batch must have shape ({len(self)}, {channels}) "
                               f"({self.command_doc} per plant), got shape {u.shape}")
        run = self._active if mask is None else self._active & np.asarray(mask, dtype=np.bool_)
        if not np.isfinite(u).all() and not np.isfinite(u[run]).all():
            bad = np.flatnonzero(run & ~np.isfinite(u).all(axis=1))
            raise CommandError(f"batch command of the {self.rig} batch not finite for plants {bad.tolist()}")
        if not (h > 0.0 and math.isfinite(h)):
            raise CommandError(f"step h = {h!r} s must be positive and finite")
        return u, run

    def _freeze(self, run: np.ndarray, failed: np.ndarray, h: float) -> None:
        """After a period: the plants that ``failed`` frozen from now on, the others of ``run`` ``h`` on."""
        self.failed = failed
        self._active[failed] = False
        self._t[run & ~failed] += h

    def check(self) -> None:
        """PlantDivergedError naming the frozen plants, if any."""
        bad = self.diverged
        if bad.size:
            raise PlantDivergedError(f"{self.rig} batch: plants {bad.tolist()} diverged{self._failure_detail(bad)}; "
                                     "each is frozen at its last good state")

    def _failure_detail(self, bad: np.ndarray) -> str:
        return ""
