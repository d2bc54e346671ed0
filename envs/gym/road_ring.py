"""``RoadRing``: the road samples every vehicle's physics steps read, stored once per episode.

Filled at reset by :class:`~suspension_gym.envs.gym.episode_roads.EpisodeRoads`; read every
step through a tick shared by the whole batch, so the window of a step is one slice.
"""

from __future__ import annotations

import math

import numpy as np

LANES = 8
"""Vehicles interleaved per block of the road ring (see :class:`RoadRing`). Measured on the
2-core machine at N = 4096 (QuarterCar-v0): a step takes 0.47 ms with 4 lanes, 0.37 ms with 8
and 0.37 ms with 16 (the read of a step's window touches one page per block), while a whole
single-vehicle reset takes 232, 246 and 268 us; 8 keeps nearly all of the gain."""


class RoadRing:
    """Rings of road samples shared by ``n`` vehicles (see module docstring).

    One ring per road input ("channel") ``c``, holding a sample every ``rates[c]`` physics
    steps (the front road on its own grid needs no samples in between: it is linear there).
    Logical sample ``q`` of a channel lives at column ``q mod L_c``; the first columns are
    mirrored after ``L_c`` so that every window and look-ahead is one slice.

    Memory is ``(blocks, columns, LANES)``: blocks of :data:`LANES` vehicles, time, then the
    vehicles of the block. A step reads short contiguous runs (the block's vehicles x its
    samples); a reset of a single vehicle writes nearly consecutive cache lines. (Time-major
    rows made single-vehicle resets 10x dearer, vehicle-major rows every step, and in long
    runs vehicles do reset a few at a time.)
    """

    def __init__(self, n: int, substeps: int, samples: int, lookahead: int,
                 rates: tuple[int, ...]) -> None:
        if any(substeps % q for q in rates):
            raise ValueError(f"every sample rate {rates} must divide the substeps {substeps}")
        self.n = n
        self.S = substeps
        self.rates = tuple(rates)
        self.samples = samples
        self.L = math.ceil(samples / substeps) * substeps
        self.lanes = min(LANES, n)
        self.blocks = math.ceil(n / self.lanes)
        self.data = []
        for q in self.rates:
            width = self.L // q + substeps // q + 1 + math.ceil(lookahead / q) + 1
            arr = np.empty((self.blocks, width, self.lanes))
            # Touch every page now: first-touch page faults would otherwise land in the resets.
            arr.fill(0.0)
            self.data.append(arr)
        self._single = self._single_plan() if n == 1 else None

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_single"] = None  # views of data: rebuilt, or a pickle would copy them apart
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._single = self._single_plan() if self.n == 1 else None

    def _single_plan(self) -> list[tuple[np.ndarray, int, int, int]]:
        """Per channel, for one vehicle: its samples (a flat view), the samples a step
        advances, the ring length and the window width (precomputed: read every step)."""
        return [(d.reshape(-1), self.S // q, self.L // q, self.S // q + 1)
                for d, q in zip(self.data, self.rates)]

    def column(self, tick: int, channel: int = 0) -> int:
        """Column of channel ``channel`` holding the sample at the start of step ``tick``."""
        q = self.rates[channel]
        return (tick * self.S // q) % (self.L // q)

    def row(self, channel: int, vehicle: int) -> np.ndarray:
        """All columns of one vehicle's ring of ``channel`` (a strided view)."""
        return self.data[channel][vehicle // self.lanes, :, vehicle % self.lanes]

    def flat_index(self, channel: int, vehicles: np.ndarray, column) -> np.ndarray:
        """Indices into ``data[channel].reshape(-1)`` of ``(vehicle, column)`` pairs."""
        width = self.data[channel].shape[1]
        return ((vehicles // self.lanes) * width + column) * self.lanes + vehicles % self.lanes

    def read(self, tick: int, dest: np.ndarray) -> None:
        """Write the samples of step ``tick`` into ``dest`` ((sum of S / rate + 1), N): channel
        0's samples in its first rows, then channel 1's, ..."""
        row, n = 0, self.n
        if n == 1:  # a single environment: one short slice per channel
            for src, per_tick, length, w in self._single:
                col = (tick * per_tick) % length
                dest[row:row + w, 0] = src[col:col + w]
                row += w
            return
        for c, q in enumerate(self.rates):
            col, w = (tick * self.S // q) % (self.L // q), self.S // q + 1
            block = self.data[c][:, col:col + w].transpose(1, 0, 2)  # (w, blocks, lanes)
            if self.blocks * self.lanes == n:
                dest[row:row + w].reshape(w, self.blocks, self.lanes)[...] = block
            else:
                dest[row:row + w] = block.reshape(w, -1)[:, :n]
            row += w

    def write(self, channel: int, cols, tick0: int, samples: np.ndarray) -> None:
        """Store ``samples`` (M, J) of ``channel`` for vehicles ``cols`` (slice or index array):
        sample ``j`` is what step ``tick0 + k`` sees at physics substep ``j rate - k S``."""
        data, length = self.data[channel], self.L // self.rates[channel]
        p0 = self.column(tick0, channel)
        J = samples.shape[1]
        n1 = min(J, length - p0)
        mirror = data.shape[1] - length
        lanes = self.lanes
        if isinstance(cols, slice) and cols.start % lanes == 0 and (cols.stop - cols.start) % lanes == 0:
            blocks = slice(cols.start // lanes, cols.stop // lanes)
            view = samples.reshape(-1, lanes, J).transpose(0, 2, 1)  # whole blocks at once
            data[blocks, p0:p0 + n1] = view[:, :n1]
            if n1 < J:
                data[blocks, :J - n1] = view[:, n1:]
            data[blocks, length:] = data[blocks, :mirror]
            return
        vehicles = range(cols.start, cols.stop) if isinstance(cols, slice) else cols
        for m, i in enumerate(vehicles):
            b, lane = int(i) // lanes, int(i) % lanes
            data[b, p0:p0 + n1, lane] = samples[m, :n1]
            if n1 < J:
                data[b, :J - n1, lane] = samples[m, n1:]
            data[b, length:, lane] = data[b, :mirror, lane]
