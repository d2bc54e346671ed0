"""``EpisodeQueries``: what a batch's current episodes are, read on demand (not per step).

The metrics of an episode so far, its recorded signals, its road and the current signal
values: methods of :class:`~.core.BatchedSuspension`, kept apart from its reset and step.
"""

from __future__ import annotations

import numpy as np

from .episode_roads import EpisodeRoad


class EpisodeQueries:
    """Read-only queries of :class:`~.core.BatchedSuspension` (a base class of it)."""

    def _metrics(self, idx: np.ndarray) -> dict[str, np.ndarray]:
        if self.sums is not None:
            return self.sums.metrics(idx, self.tick - self.first_tick[idx], self.static_loads[:, idx],
                                     self.dt, self.clipped[idx])
        return self.records.metrics(idx, self.first_tick[idx], self.tick, self.asm, self.static_loads,
                                    self.dt, self.clipped)

    def episode_metrics(self, i: int) -> dict[str, float]:
        """Metrics of vehicle ``i``'s current episode over the steps taken so far (those of the
        episode that just ended, until the next reset)."""
        if self.draws[i] is None:
            raise ValueError("no episode yet: call reset() first")
        if self.tick == self.first_tick[i]:
            raise ValueError("no step taken in this episode yet: the metrics need at least one")
        m = self._metrics(np.array([i]))
        return {k: float(v[0]) for k, v in m.items()}

    def signals(self, cols) -> dict[str, np.ndarray]:
        """Recorded end-of-step signals of the current episodes of vehicles ``cols`` (sharing a
        start), by name, each (M, steps): what the episode metrics are computed from."""
        cols = np.atleast_1d(np.asarray(cols, dtype=np.int64))
        return self.records.gathered(int(self.first_tick[cols[0]]), self.tick, cols)

    def episode_road(self, i: int) -> EpisodeRoad:
        """Vehicle ``i``'s current episode road, rebuilt with the roads module."""
        if self.draws[i] is None:
            raise ValueError("no episode yet: call reset() first")
        return self.roads.episode_road(self.draws[i])

    def values(self, names: tuple[str, ...], i: int) -> dict[str, float]:
        """Current recorded/extra signals of vehicle ``i`` by name (for rendering)."""
        lay, out = self.layout, self.plant.out
        res = {n: float(out[r, i]) for n, r in zip(lay.rec_names, lay.rec_rows)}
        res.update({n: float(out[lay.extra.start + k, i]) for k, n in enumerate(lay.extra_names)})
        return {n: res[n] for n in names} if names else res
