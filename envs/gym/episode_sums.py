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

An episode end's metrics from the sums are some twenty numpy calls on a few vehicles (about
60 us, where an early policy ends some 20 episodes at every step); with numba (extra
``[fast]``) :func:`_from_sums` makes them in one pass, the same operations in the same order
as :meth:`EpisodeSums.metrics` and :func:`.metrics.assemble` (equal bit for bit, tested),
except the VDV's fourth root, which stays numpy's ``power`` (numpy may vectorise it with its
own ``pow``).
"""

from __future__ import annotations

import numpy as np

from .layout import Layout
from .metrics import assemble

try:
    from numba import njit
except ImportError:  # the numpy metrics run instead
    njit = None


def _from_sums(idx, steps, squares, max_abs, power, loads, dose, dt, clipped, nc, nk, out):
    """The rows of :func:`.metrics.assemble` (its key order) of vehicles ``idx`` into ``out``
    (n_keys, M), from their sums, ``steps`` (M,), ``loads`` (n_corners, M), ``clipped`` (M,)
    and ``dose`` (n_comfort, M), as :meth:`EpisodeSums.metrics` computes them."""
    for b in range(idx.shape[0]):
        i, t = idx[b], float(steps[b])
        r = 2
        a2, top = 0.0, 0.0
        for k in range(nc):  # np.mean(aw * aw, axis=0), np.max(dose, axis=0): row after row
            aw = np.sqrt(squares[k, i] / t)
            a2 = aw * aw if k == 0 else a2 + aw * aw
            d = dose[k, b]
            top = d if k == 0 or d > top or d != d else top
            if nc > 1:
                out[r + k, b], out[r + nc + k, b] = aw, d
        out[0, b], out[1, b] = np.sqrt(a2 / nc), top
        r += 2 * nc if nc > 1 else 0
        y2, far = 0.0, 0.0
        for k in range(nk):
            y = np.sqrt(squares[nc + k, i] / t) / loads[k, b]
            y2 = y * y if k == 0 else y2 + y * y
            x = max_abs[k, i]
            far = x if k == 0 or x > far or x != x else far
            if nk > 1:
                out[r + 2 + k, b], out[r + 2 + nk + k, b] = y, x
        out[r, b], out[r + 1, b] = np.sqrt(y2 / nk), far
        r += 2 + (2 * nk if nk > 1 else 0)
        e, f = 0.0, 0.0
        for k in range(nk):
            e = power[k, i] * dt if k == 0 else e + power[k, i] * dt
            f = squares[nc + nk + k, i] / t if k == 0 else f + squares[nc + nk + k, i] / t
        out[r, b], out[r + 1, b] = e, np.sqrt(f / nk)
        out[r + 2, b], out[r + 3, b] = float(clipped[b]), t


from_sums = njit(cache=True)(_from_sums) if njit is not None else None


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
        self.compiled = True
        """Compute the metrics in one compiled pass (:func:`_from_sums`) where numba is installed."""
        self._keys = None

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
        nc, nk = self.nc, self.nk
        if from_sums is not None and self.compiled:
            if self._keys is None:  # assemble's keys, in its order
                one = self._numpy_metrics(idx[:1], steps[:1], static_loads[:, :1], dt, clipped[:1])
                self._keys = tuple(one)
            out = np.empty((len(self._keys), idx.size))
            dose = np.power(self.fourth[:, idx] * dt, 0.25)
            from_sums(idx, steps, self.squares, self.max_abs, self.power, static_loads, dose, dt, clipped,
                      nc, nk, out)
            return dict(zip(self._keys, out))
        return self._numpy_metrics(idx, steps, static_loads, dt, clipped)

    def _numpy_metrics(self, idx: np.ndarray, steps: np.ndarray, static_loads: np.ndarray, dt: float,
                       clipped: np.ndarray) -> dict[str, np.ndarray]:
        t = np.asarray(steps, dtype=float)
        nc, nk = self.nc, self.nk
        sq = self.squares[:, idx]
        return assemble(self.comfort, self.corners, aw=np.sqrt(sq[:nc] / t),
                        dose=(self.fourth[:, idx] * dt) ** 0.25,
                        tyre=np.sqrt(sq[nc:nc + nk] / t) / static_loads, travel=self.max_abs[:, idx],
                        energy=self.power[:, idx] * dt, force_ms=sq[nc + nk:] / t,
                        clipped=clipped, steps=t)
