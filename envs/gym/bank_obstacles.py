"""``ObstaclePatches``: the random obstacles of the road bank's episodes, a patch per vehicle.

A random obstacle is a short patch of grid points per vehicle (its raised cosine, or a
pothole's negative one), added to the samples of the few vehicles whose window reaches it.
Methods of :class:`~.bank_reader.BankReader` (a base class of it), apart from its reads.
"""

from __future__ import annotations

import math

import numpy as np

from . import bank_kernel
from .episode_roads import GRID, EpisodeDraw


class ObstaclePatches:
    """The obstacle part of :class:`~.bank_reader.BankReader` (see module docstring)."""

    def _place(self, placed: list[tuple[int, EpisodeDraw]], tick0: int) -> None:
        """The obstacles of vehicles ``placed`` (vehicle, draw): their grid points and the
        ticks their windows reach them (the patch itself is made when one first does: most
        episodes of an early policy end before their obstacle)."""
        lead, h = self.roads.lead, self.roads.h
        rows, params, g0, g1 = [], [], [], []
        for i, d in placed:
            kind, values = d.obstacle
            p = dict(values)
            step = GRID * d.speed * h
            first = p["position"] + lead * step  # the episode grid starts at x0 = 0
            rows.append(i)
            params.append((p["height"] if kind == "cosine_bump" else -float(p["depth"]), p["length"],
                           first, step))
            g0.append(max(math.floor(first / step) - 1, 0))
            g1.append(min(math.ceil((first + p["length"]) / step) + 2, self.roads.n_pts))
        if max(b - a for a, b in zip(g0, g1)) > self._patch_len:
            raise AssertionError("obstacle longer than its patch")
        rows, g0, g1 = np.array(rows), np.array(g0), np.array(g1)
        self._shape[rows] = params
        self.g0[rows], self.g1[rows] = g0, g1
        self._ready[rows] = False
        # Grid points a step's windows read: k w0 + [lo, hi]; reached while they meet [g0, g1).
        lo, hi = lead, lead + self.w0 + 1
        for _, whole, frac in self.channels:
            if frac is not None:
                lo = np.minimum(lo, whole[0, rows])
                hi = np.maximum(hi, whole[-1, rows] + 1)
        w0 = self.w0
        self.on[rows] = tick0 + np.maximum((g0 - hi) // w0 - 1, 0)
        self.off[rows] = tick0 + (g1 - lo) // w0 + 1

    def _patches(self, rows: np.ndarray) -> None:
        """The patches of vehicles ``rows``: their raised cosines (a pothole is one of negative
        height) on grid points ``g0, g0 + 1, ...`` below ``g1``, evaluated as
        :class:`~suspension_gym.envs.roads.CosineBump` does, bit for bit."""
        height, length, a, dx = (self._shape[rows, k, None] for k in range(4))
        g = self.g0[rows, None] + np.arange(self._patch_len)
        x = 0.0 + dx * g
        z = 0.5 * height * (1.0 - np.cos(2.0 * np.pi * np.clip(x - a, 0.0, length) / length))
        z[(x < a) | (x >= a + length) | (g >= self.g1[rows, None])] = 0.0
        self.patch[rows, 0] = 0.0
        self.patch[rows, 1:1 + self._patch_len] = z
        self.patch[rows, -1] = 0.0
        self._ready[rows] = True

    def _patches_ahead(self, tick: int, until: int) -> None:
        """The patches that windows first reach in ticks ``tick`` to ``until - 1``, made in one
        pass (not one pass in each step where some vehicle first reaches its obstacle)."""
        todo = np.flatnonzero((self.on < until) & (self.off >= tick) & ~self._ready)
        if todo.size:
            self._patches(todo)

    def _add_compiled(self, dest: np.ndarray, tick: int) -> None:
        """:meth:`_add_obstacles` of every vehicle with the compiled kernels (bit for bit)."""
        m = bank_kernel.unready(self.on, self.off, self._ready, tick, self._todo)
        if m:
            self._patches(self._todo[:m].copy())
        row = 0
        for w, whole, frac in self.channels:
            bank_kernel.add_patches(dest[row:row + w], tick, self.on, self.off, self.t0, self.T, self.w0,
                                    self.g0, self.patch, whole, self._empty2 if frac is None else frac,
                                    frac is None)
            row += w

    def _add_obstacles(self, dest: np.ndarray, cols, tick) -> None:
        """Add the patches of the vehicles whose windows reach their obstacle at ``tick``."""
        if self.n == 1 and not self.on[0] <= tick <= self.off[0]:  # a single env: no arrays
            return
        t = np.asarray(tick, dtype=np.int64)
        if isinstance(cols, slice):  # every vehicle: no index arrays
            hit = np.flatnonzero(np.less_equal(self.on, t) & np.greater_equal(self.off, t))
            i = hit
        else:
            vehicles = np.asarray(cols)
            hit = np.flatnonzero((t >= self.on[vehicles]) & (t <= self.off[vehicles]))
            i = vehicles[hit]
        if not hit.size:
            return
        todo = i[~self._ready[i]]
        if todo.size:
            self._patches(todo)
        k = np.minimum((t if t.ndim == 0 else t[hit]) - self.t0[i], self.T) * self.w0
        local = k - self.g0[i] + 1  # patch column of episode grid point 0 of this step
        rows = i[None, :]
        row = 0
        last = self._patch_len + 1
        for w, whole, frac in self.channels:
            a = whole if frac is None else whole[:, i]
            j = np.clip(local[None, :] + a, 0, last)
            p0 = self.patch[rows, j]
            if frac is None:
                dest[row:row + w, hit] += p0
            else:
                t_ = frac[:, i]
                p1 = self.patch[rows, np.clip(local[None, :] + a + 1, 0, last)]
                dest[row:row + w, hit] += p0 * (1.0 - t_) + p1 * t_
            row += w
