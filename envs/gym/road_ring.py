"""``RoadRing``: the road samples every vehicle's physics steps read, stored once per episode.

Filled at reset by :class:`~suspension_gym.envs.gym.episode_roads.EpisodeRoads`; read every
step through a tick shared by the whole batch, so the window of a step is one block.
"""

from __future__ import annotations

import math

import numpy as np


class RoadRing:
    """Rings of road samples shared by ``n`` vehicles (see module docstring).

    One ring per road input ("channel") ``c``, holding a sample every ``rates[c]`` physics
    steps (the front road on its own grid needs no samples in between: it is linear there).
    Logical sample ``p`` of a channel belongs to step slot ``p // w0 mod slots`` (``w0 = S /
    rate`` samples a step), and each slot also repeats the first sample of the next one.

    Memory is ``(slots, n, w0 + 1)``: step, vehicle, then the samples of that step. A step
    reads one contiguous block (all vehicles' windows, 4096 x 6 doubles for the quarter car:
    a fifth of the time of reading the same windows from 8-vehicle blocks of a sample-major
    ring), and a vehicle's episode is one short run of its own per step, so a single reset
    writes one cache line a step (a sample-major ring writes one a sample).
    """

    def __init__(self, n: int, substeps: int, samples: int, lookahead: int,
                 rates: tuple[int, ...]) -> None:
        if any(substeps % q for q in rates):
            raise ValueError(f"every sample rate {rates} must divide the substeps {substeps}")
        self.n = n
        self.S = substeps
        self.rates = tuple(rates)
        self.samples = samples
        self.lookahead = lookahead
        self.L = math.ceil(samples / substeps) * substeps
        """Physics steps of road per ring period: an episode, its look-ahead, to whole steps."""
        self.slots = self.L // substeps
        self.data = []
        for q in self.rates:
            arr = np.empty((self.slots, n, substeps // q + 1))
            # Touch every page now: first-touch page faults would otherwise land in the resets.
            arr.fill(0.0)
            self.data.append(arr)
        self._single = self._single_plan() if n == 1 else None
        self._index_cache: dict[tuple[int, int, int], np.ndarray] = {}

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_single"] = None  # views of data: rebuilt, or a pickle would copy them apart
        state["_index_cache"] = {}
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._single = self._single_plan() if self.n == 1 else None

    def _single_plan(self) -> list[np.ndarray]:
        """Per channel, one vehicle's windows, (slots, w0 + 1) views (read every step)."""
        return [d[:, 0] for d in self.data]

    def column(self, tick: int, channel: int = 0) -> int:
        """Logical sample (mod the ring) of ``channel`` at the start of step ``tick``."""
        q = self.rates[channel]
        return (tick * self.S // q) % (self.L // q)

    def flat_index(self, channel: int, vehicles: np.ndarray, sample) -> np.ndarray:
        """Indices into ``data[channel].reshape(-1)`` of logical samples ``sample`` (any
        integers, taken mod the ring) of ``vehicles`` (broadcast against each other)."""
        w0 = self.S // self.rates[channel]
        slot, k = np.divmod(np.asarray(sample) % (self.slots * w0), w0)
        return (slot * self.n + vehicles) * (w0 + 1) + k

    def row(self, channel: int, vehicle: int) -> np.ndarray:
        """One vehicle's ring of ``channel`` in sample order, followed by its first samples
        again (one window and the look-ahead), so any of them is one slice (a copy)."""
        w0 = self.S // self.rates[channel]
        ring = self.data[channel][:, vehicle, :w0].reshape(-1)
        extra = w0 + 1 + math.ceil(self.lookahead / self.rates[channel]) + 1
        return np.concatenate([ring, ring[:extra]])

    def front(self, i: int, j: np.ndarray) -> np.ndarray:
        """Channel 0 at its logical samples ``j`` of vehicle ``i``'s episode (for rendering)."""
        return self.row(0, i)[np.asarray(j) % (self.L // self.rates[0])]

    def read(self, tick: int, dest: np.ndarray) -> None:
        """Write the samples of step ``tick`` into ``dest`` ((sum of S / rate + 1), N): channel
        0's samples in its first rows, then channel 1's, ..."""
        slot, row = tick % self.slots, 0
        if self.n == 1:  # a single environment: one short slice per channel
            for windows in self._single:
                w = windows.shape[1]
                dest[row:row + w, 0] = windows[slot]
                row += w
            return
        for data in self.data:
            w = data.shape[2]
            dest[row:row + w] = data[slot].T
            row += w

    def write(self, channel: int, cols, tick0: int, samples: np.ndarray) -> None:
        """Store ``samples`` (M, J) of ``channel`` for vehicles ``cols`` (slice or index array):
        sample ``j`` is what step ``tick0 + k`` sees at physics substep ``j rate - k S``."""
        data = self.data[channel]
        w = data.shape[2]
        m, J = samples.shape
        # Every sample's own slot (p // w0): the windows of the episode's steps and look-ahead,
        # overlapping by one sample (the last one's tail repeats the last sample: never read).
        steps = (J - 1) // (w - 1) + 1
        if steps > self.slots:
            raise ValueError(f"{J} samples of channel {channel} do not fit the ring")
        s0 = tick0 % self.slots
        first = min(steps, self.slots - s0)
        if isinstance(cols, slice):
            # A run of vehicles (they reset together): one gather builds the windows already
            # in the ring's (step, vehicle, sample) order, a contiguous block per step (numpy
            # copies short inner rows of a strided view, 6 samples a step, several times slower).
            stage = np.take(samples.reshape(-1), self._block_index(m, J, w, steps))
            data[s0:s0 + first, cols] = stage[:first]
            if first < steps:
                data[:steps - first, cols] = stage[first:]
            return
        # Scattered vehicles: (vehicle, step, sample) windows from one index that depends on
        # the record's length only (the count of vehicles varies from step to step).
        stage = np.take(samples, self._window_index(J, w, steps), axis=1)
        for k, i in enumerate(cols):
            data[s0:s0 + first, int(i)] = stage[k, :first]
            if first < steps:
                data[:steps - first, int(i)] = stage[k, first:]

    def _window_index(self, J: int, w: int, steps: int) -> np.ndarray:
        """(steps, w) sample indices of the windows of a J-sample record (cached per shape)."""
        return self._cached((J, w), lambda: np.minimum(
            np.arange(steps)[:, None] * (w - 1) + np.arange(w)[None, :], J - 1).astype(np.intp))

    def _block_index(self, m: int, J: int, w: int, steps: int) -> np.ndarray:
        """Flat indices into (m, J) samples of the (steps, m, w) windows (cached per shape)."""
        return self._cached((m, J, w), lambda: (np.arange(m)[None, :, None] * J + self._window_index(
            J, w, steps)[:, None, :]).astype(np.intp))

    def _cached(self, key: tuple[int, ...], build) -> np.ndarray:
        idx = self._index_cache.get(key)
        if idx is None:
            if len(self._index_cache) > 8:
                self._index_cache.clear()
            idx = self._index_cache[key] = build()
        return idx
