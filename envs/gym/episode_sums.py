"""``EpisodeSums``: running sums behind the episode metrics of a batch, O(1) at an episode end.

:class:`~suspension_gym.envs.gym.records.EpisodeRecords` computes the metrics of an ending
episode from its recorded signals, with the comfort module: work proportional to the episode's
length at every end. Where episodes end a few at a time (early and biased policies drive into
the travel limits; vehicles then reset scattered over the steps) that gather dominated a step,
so a batch also keeps, per vehicle, the sums the metrics are made of: squares of the weighted
accelerations, tyre forces and actuator forces, fourth powers of the accelerations (VDV), the
largest ``|deflection|`` and ``sum |F v|`` (actuator energy). Each step adds one record block;
an end reads the sums of the vehicles that end.

Same definitions as :mod:`.metrics` (``rms = sqrt(sum x^2 / T)``, ``vdv = (sum a^4 / fs)^(1/4)``,
``rms(F_dyn) / F_static``), combined into the metrics by the same :func:`.metrics.assemble`:
the two agree to rounding (summation order), which the tests hold against each other.
"""

from __future__ import annotations

import numpy as np

from .layout import Layout
from .metrics import assemble


class EpisodeSums:
    """Running sums of ``n`` vehicles' current episodes (see module docstring).

    ``comfort``: the weighted-acceleration record names; ``corners``: output suffixes.
    """

    def __init__(self, layout: Layout, comfort: tuple[str, ...], corners: tuple[str, ...], n: int) -> None:
        where = {name: k for k, name in enumerate(layout.rec_names)}
        # Rows of the record block (layout.rec order), squared together in one pass.
        sq = [*(where[s] for s in comfort), *(where[f"tire_force{c}"] for c in corners),
              *(where[f"actuator_force{c}"] for c in corners)]
        start = layout.rec.start
        rec_rows = np.asarray(layout.rec_rows) - start
        self._sq = self._rows(rec_rows, sq)
        self._defl = self._rows(rec_rows, [where[f"susp_defl{c}"] for c in corners])
        self._force = self._rows(rec_rows, [where[f"actuator_force{c}"] for c in corners])
        self._vel = self._rows(rec_rows, [where[f"susp_vel{c}"] for c in corners])
        self.comfort, self.corners = comfort, corners
        nc, nk = len(comfort), len(corners)
        self.nc, self.nk = nc, nk
        self.squares = np.zeros((len(sq), n))
        """Sums of squares: comfort signals, tyre forces, actuator forces (rows in that order)."""
        self.fourth = np.zeros((nc, n))
        self.max_abs = np.zeros((nk, n))
        self.power = np.zeros((nk, n))
        """``sum |F v|`` per corner [W x steps]."""
        self._buf = np.empty((len(sq), n))
        self._buf4 = np.empty((nc, n))
        self._bufk = np.empty((nk, n))

    @staticmethod
    def _rows(rec_rows: np.ndarray, names_k: list[int]) -> slice | np.ndarray:
        """Block rows of records ``names_k``: a slice where they are contiguous (a view)."""
        rows = rec_rows[names_k]
        if rows.size and np.all(np.diff(rows) == 1):
            return slice(int(rows[0]), int(rows[-1]) + 1)
        return rows

    def clear(self, cols) -> None:
        """Start the sums of vehicles ``cols`` afresh (their episode begins)."""
        for a in (self.squares, self.fourth, self.max_abs, self.power):
            a[:, cols] = 0.0

    def add(self, block: np.ndarray) -> None:
        """Add one step's record block ((n_records, n), :attr:`Layout.rec` rows) to the sums."""
        sq = np.square(block[self._sq], out=self._buf)
        self.squares += sq
        nc = self.nc
        self.fourth += np.square(sq[:nc], out=self._buf4)
        k = self._bufk
        np.abs(block[self._defl], out=k)
        np.maximum(self.max_abs, k, out=self.max_abs)
        np.multiply(block[self._force], block[self._vel], out=k)
        self.power += np.abs(k, out=k)

    def metrics(self, idx: np.ndarray, steps: np.ndarray, static_loads: np.ndarray, dt: float,
                clipped: np.ndarray) -> dict[str, np.ndarray]:
        """:func:`~.metrics.episode_metrics` of vehicles ``idx`` after ``steps`` (M,) steps of their
        episodes; ``static_loads`` (n_corners, M) [N] and ``clipped`` (M,) are theirs."""
        t = np.asarray(steps, dtype=float)
        nc, nk = self.nc, self.nk
        sq = self.squares[:, idx]
        return assemble(self.comfort, self.corners, aw=np.sqrt(sq[:nc] / t),
                        dose=(self.fourth[:, idx] * dt) ** 0.25,
                        tyre=np.sqrt(sq[nc:nc + nk] / t) / static_loads, travel=self.max_abs[:, idx],
                        energy=self.power[:, idx] * dt, force_ms=sq[nc + nk:] / t,
                        clipped=clipped, steps=t)
