"""The analog sensor banks of N plants, sampled by one compiled call per period, each bit for bit its own bank.

Plant i's bank is an :class:`~plant_nodes.sensors.analog.AnalogSensors` built by the rig's single-plant
sensor class from ``numpy.random.default_rng(seed_i)`` (so its calibration errors are drawn exactly as
there). Its noise is drawn ahead in blocks of :data:`NOISE_BLOCK` periods from that generator: a block
of ``standard_normal((B, k))`` is the same stream as B calls of ``standard_normal(k)`` (NumPy's
Generator draws its normals one after the other), so every plant's readings equal the single bank's.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from msgs_bridge.errors import ParameterError
from plant_nodes.sensors.analog import AnalogSensors, _measure

NOISE_BLOCK = 256  # periods of noise drawn ahead per plant (one generator call per plant per block)


def check_seed(seed: object, what: str) -> int:
    """``seed`` as a generator seed: a non-negative integer; ParameterError naming ``what`` otherwise."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"{what} must be a non-negative integer, got {seed!r}")
    return int(seed)


class AnalogBatch:
    """N banks of ``channels`` analog channels: ``sample(values)`` with values (N, channels) gives (N, channels)."""

    def __init__(self, n: int, channels: int) -> None:
        self._tables = np.empty((n, 10, channels))
        self._std = np.zeros((n, channels))
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._noise = np.zeros((n, NOISE_BLOCK, channels))
        self._next = np.zeros(n, dtype=np.int64)

    def __len__(self) -> int:
        return self._tables.shape[0]

    def adopt(self, i: int, bank: AnalogSensors, rng: np.random.Generator, noise: bool) -> None:
        """Make plant ``i``'s bank ``bank`` (built from ``rng``, which then draws its noise)."""
        if bank._table.shape != self._tables.shape[1:]:
            raise ParameterError(f"plant {i}'s sensor bank has {bank._table.shape[1]} channels, the batch "
                                 f"{self._tables.shape[2]}")
        self._tables[i] = bank._table
        self._rngs[i] = rng if noise else None
        self._std[i] = bank._noise_std if noise else 0.0
        self._refill(i)

    def _refill(self, i: int) -> None:
        rng = self._rngs[i]
        if rng is None:
            self._noise[i] = 0.0
        else:  # the single bank's noise_std * standard_normal(k), a block of periods at once
            self._noise[i] = self._std[i] * rng.standard_normal(self._noise.shape[1:])
        self._next[i] = 0

    def sample(self, values: np.ndarray) -> np.ndarray:
        """Readings of the true ``values`` (N, channels), each plant's bank with its next noise row."""
        out = np.empty(values.shape)
        _measure_batch(np.ascontiguousarray(values, dtype=float), self._noise, self._next, self._tables, out)
        for i in np.flatnonzero(self._next == NOISE_BLOCK):
            self._refill(int(i))
        return out


@njit(cache=True)
def _measure_batch(values: np.ndarray, noise: np.ndarray, nxt: np.ndarray, tables: np.ndarray,
                   out: np.ndarray) -> None:
    """The single bank's chain per plant, with the plant's next noise row (then advanced)."""
    for i in range(values.shape[0]):
        _measure(values[i], noise[i, nxt[i]], tables[i], out[i])
        nxt[i] += 1
