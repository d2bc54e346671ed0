"""``EpisodeRecords``: the end-of-step signals of every vehicle's episode, and its metrics.

A ring of ``T + 1`` rows, time-major, then signal, then vehicle: a step writes one
contiguous block, and a signal over a batch of vehicles is a run of contiguous rows. An
episode's ``T`` records and the NEXT_STEP autoreset step fill exactly one period, so episodes
that end together start on the same row again and their records stay one block of the ring:
:func:`~suspension_gym.envs.gym.metrics.episode_metrics` reads them in place, without copies.
"""

from __future__ import annotations

import numpy as np

from .assembly import Assembly
from .layout import Layout
from .metrics import episode_metrics

GATHER_MAX = 64
"""Vehicles ending together from which their records are read in place rather than gathered
(and the most gathered at once)."""


class EpisodeRecords:
    """Records of ``n`` vehicles over episodes of ``steps`` control steps (see module docstring).

    Row ``tick mod (steps + 1)`` holds the outputs ``layout.rec`` at the end of step ``tick``.
    """

    def __init__(self, layout: Layout, n: int, steps: int) -> None:
        self.layout = layout
        self.rows = steps + 1
        self.data = np.empty((self.rows, layout.rec.stop - layout.rec.start, n))
        self.data.fill(0.0)  # touch every page now, not in the first episode's steps
        self._where = {name: row - layout.rec.start for name, row in zip(layout.rec_names, layout.rec_rows)}

    def write(self, tick: int, block: np.ndarray) -> None:
        """Store the recorded rows of the outputs, (n_signals, n), at the end of step ``tick``."""
        self.data[tick % self.rows] = block

    def metrics(self, idx: np.ndarray, starts: np.ndarray, tick: int, asm: Assembly,
                static_loads: np.ndarray, dt: float, clipped: np.ndarray) -> dict[str, np.ndarray]:
        """Episode metrics of vehicles ``idx`` (sorted) whose episodes ran from ticks
        ``starts`` (one per vehicle) to ``tick - 1``; ``static_loads`` and ``clipped`` are
        over all vehicles."""
        out: dict[str, np.ndarray] = {}
        groups = [(int(starts[0]), idx, np.arange(idx.size))] if (starts == starts[0]).all() else [
            (int(s), idx[starts == s], np.flatnonzero(starts == s)) for s in np.unique(starts)]
        for s, group, where in groups:
            first, span = int(group[0]), int(group[-1] - group[0] + 1)
            if group.size >= GATHER_MAX and span <= 2 * group.size:
                # Many vehicles side by side (they ended together): the ring's rows in place,
                # over the whole span; the vehicles in between (finite records of another
                # episode) are evaluated too and dropped, cheaper than gathering the rest.
                cols = slice(first, first + span)
                m = episode_metrics(self.segments(s, tick, cols), asm.comfort_outputs, asm.corners,
                                    static_loads[:, cols], dt, clipped[cols], axis=0)
                pick = None if span == group.size else group - first
                for k, v in m.items():
                    out.setdefault(k, np.empty(idx.size))[where] = v if pick is None else v[pick]
                continue
            # A few: their records gathered time-last (the rows of the ring are far apart, and
            # short rows make slow reductions).
            for b in range(0, group.size, GATHER_MAX):
                cols = group[b:b + GATHER_MAX]
                m = episode_metrics(self.gathered(s, tick, cols), asm.comfort_outputs, asm.corners,
                                    static_loads[:, cols], dt, clipped[cols], axis=-1)
                for k, v in m.items():
                    out.setdefault(k, np.empty(idx.size))[where[b:b + GATHER_MAX]] = v
        return out

    def _ring_rows(self, start: int, tick: int) -> tuple[slice, ...]:
        """The rows of the ring from tick ``start`` to ``tick - 1``, one slice or two."""
        r0 = start % self.rows
        r1 = r0 + (tick - start)
        if r1 <= self.rows:
            return (slice(r0, r1),)
        return slice(r0, self.rows), slice(0, r1 - self.rows)

    def segments(self, start: int, tick: int, cols) -> dict[str, np.ndarray]:
        """Records of ticks ``start .. tick - 1`` of vehicles ``cols``, each (steps, M), time
        first (views of the ring when ``cols`` is a slice and the rows do not wrap)."""
        parts = [self.data[rows, :, cols] for rows in self._ring_rows(start, tick)]
        seg = parts[0] if len(parts) == 1 else np.concatenate(parts)
        return {name: seg[:, k] for name, k in self._where.items()}

    def gathered(self, start: int, tick: int, cols: np.ndarray) -> dict[str, np.ndarray]:
        """Records of ticks ``start .. tick - 1`` of vehicles ``cols``, each (M, steps)
        contiguous (``np.take`` gathers 4x faster than fancy indexing here)."""
        parts = [np.take(self.data[rows], cols, axis=2) for rows in self._ring_rows(start, tick)]
        seg = parts[0] if len(parts) == 1 else np.concatenate(parts)
        seg = np.ascontiguousarray(seg.transpose(1, 2, 0))  # (signal, vehicle, time)
        return {name: seg[k] for name, k in self._where.items()}
