"""``BankReader``: every vehicle's road samples read from the road bank, a few steps at a time.

With a road bank (:mod:`.road_bank`) an episode's road is a window of its (class, speed)
bank, on the same grid ``dx = GRID v h`` and with the same meaning as the per-episode roads
of :class:`~.episode_roads.EpisodeRoads`: the ISO profile on the grid plus the random obstacle
sampled on its points, linear in between. A reset writes almost nothing: the reader keeps, per
vehicle, where its window starts in the bank (the interface of :class:`~.road_ring.RoadRing`,
which stores whole episodes at every reset instead).

Reading each step's samples from wherever 4096 episodes lie in a 50 MB bank is a random
access per vehicle and step (0.2 ms a step for the quarter car, 0.5 ms with the half car's
interpolated rear wheel). So every :data:`CHUNK` steps the reader copies, per vehicle and
stream (a wheel's samples of one grid phase), the contiguous run of bank points those steps
read into a column of a small time-major buffer (sample, vehicle), and each step copies
whole rows of it over the vehicles (a reset copies its vehicles' columns for the rest of the
chunk; with the buffer vehicle-major, a step's read was a gather of a few samples from every
vehicle's row, 0.11-0.12 ms for 4096 quarter cars and 0.28 ms for half cars, against
0.015 and 0.04 ms time-major). A random obstacle is a short patch of
grid points per vehicle, added to the samples of the few vehicles whose window reaches it
(:mod:`.bank_obstacles`).
"""

from __future__ import annotations

import math

import numpy as np

from . import bank_kernel
from .bank_obstacles import ObstaclePatches
from .config import OBSTACLE_RANGES
from .episode_roads import GRID, EpisodeDraw, EpisodeRoads
from .road_bank import BankSet, RoadBankConfig, bank_speeds

_NEVER = np.iinfo(np.int64).max // 4
CHUNK = 16
"""Steps of bank points copied into the row buffers at a time."""
_BLOCK = 512
"""Vehicles per copy (bounds the temporary of a fancy-indexed copy)."""


class BankReader(ObstaclePatches):
    """Road windows of ``n`` vehicles from the bank ``bank`` (see module docstring).

    Channel ``c`` (a wheel at offset ``offsets[c]`` [m], a sample every ``rates[c]`` physics
    steps) reads, at episode step ``k``, sample ``m`` at grid position ``u = lead + offset / dx
    + k S / GRID + rate m / GRID``: one bank point where ``u`` is whole (the front wheel on its
    grid), else ``(1 - t) z[floor u] + t z[floor u + 1]`` as :meth:`.EpisodeRoads.fill` does.
    """

    def __init__(self, roads: EpisodeRoads, bank: RoadBankConfig, n: int, substeps: int) -> None:
        cfg = roads.config
        if not cfg.iso_classes or roads.exact:
            raise ValueError("road_bank needs random ISO 8608 roads (road.iso_classes, no road.profile "
                             "or road.obstacles)")
        if roads.lookahead:
            raise ValueError("road_bank does not support preview observations")
        if substeps % GRID:
            raise ValueError(f"road_bank needs a multiple of {GRID} physics steps per control step")
        self.roads, self.n, self.S = roads, n, substeps
        self.rates = roads.rates
        self.samples, self.lookahead = roads.samples, 0
        self.T = (roads.samples - 1) // substeps
        """Episode steps: a vehicle reads at most one step past them (awaiting its reset)."""
        self.w0 = substeps // GRID
        self.speeds = bank_speeds(cfg.speed, bank.speed_step)
        # An episode reads its n_pts grid points, and one step more before a reset; rounded up,
        # so that vehicles with other wheelbases share one set (the key holds the tail).
        tail = -(-(roads.n_pts + (CHUNK + 1) * substeps + 2) // 4096) * 4096
        self.bank = BankSet(cfg.iso_classes, self.speeds, roads.h, bank.length, bank.seed, tail)
        roads.bank = self.bank
        self._starts, self._sizes = self.bank.starts.tolist(), self.bank.sizes.tolist()
        if min(self._sizes) < roads.n_pts:
            raise ValueError(f"road_bank.length {bank.length:g} m is shorter than an episode's road")
        self._classes, self._speeds = cfg.iso_classes, self.speeds.tolist()
        self._obstacle_draw = cfg.obstacle_probability > 0
        self.base = np.zeros(n, dtype=np.int64)
        """Flat bank index of each vehicle's episode grid point 0."""
        self.t0 = np.zeros(n, dtype=np.int64)
        # Per channel: (window size, whole offsets (w, n) or (w, 1), fractions (w, n) or None).
        self.channels = []
        lead = roads.lead
        for off, q in zip(roads.offsets, self.rates):
            w = substeps // q + 1
            if off == 0.0 and q == GRID:
                self.channels.append((w, lead + np.arange(w, dtype=np.int64)[:, None], None))
            else:
                self.channels.append((w, np.zeros((w, n), dtype=np.int64), np.zeros((w, n))))
        # Interpolated channels: per sample m, whole grid steps from episode point 0 beyond
        # the first and the residue of rate m in GRID (EpisodeRoads._wheel's r).
        self._pattern = {}
        for c, (q, (w, _, frac)) in enumerate(zip(self.rates, self.channels)):
            if frac is not None:
                m = np.arange(w)
                r = (q * m) % GRID
                self._pattern[c] = ((q * m - r) // GRID, r)
        rows = sum(c[0] for c in self.channels)
        # Streams: the samples of a channel with one grid phase r (rate m mod GRID): sample m
        # of a step lies (rate m - r) / GRID whole grid steps past the stream's first point
        # floor(u0), u0 = lead + offset / dx + r / GRID, at the fraction u0 - floor(u0).
        self.streams = []
        row = 0
        for c, ((w, _, frac), q) in enumerate(zip(self.channels, self.rates)):
            m = np.arange(w)
            for r in sorted(set(((q * m) % GRID).tolist())):
                ms = m[(q * m) % GRID == r]
                step = int(ms[1] - ms[0]) if ms.size > 1 else 1
                exact = frac is None
                p = ms.size
                self.streams.append({
                    "channel": c, "r": r, "rows": slice(row + int(ms[0]), row + int(ms[-1]) + 1, step),
                    "p": p, "exact": exact})
            row += w
        # Per stream and vehicle: the stream's first grid point (whole steps from the episode's
        # point 0), 1 - t and t, and the row of samples of the current chunk.
        ns = len(self.streams)
        self._a = np.full((ns, n), lead, dtype=np.int64)
        self._keep, self._frac = np.ones((ns, n)), np.zeros((ns, n))
        self._exact = np.array([st["exact"] for st in self.streams])
        # Time-major (stream, sample, vehicle): a step reads whole rows over the vehicles.
        self._bufs = np.zeros((ns, CHUNK * self.w0 + max(st["p"] for st in self.streams) + 1, n))
        for k, st in enumerate(self.streams):
            st["k"] = k  # an index, not views: a pickle would copy views apart from the arrays
        # Per interpolated channel: its streams and the sample of each stream's first point.
        self._firsts = {c: [(st["k"], int(np.flatnonzero(pattern[1] == st["r"])[0]))
                            for st in self.streams if st["channel"] == c]
                        for c, pattern in self._pattern.items()}
        self._plan = [(st["rows"], st["k"], st["p"]) for st in self.streams]
        self._plan_array = np.array([(r.start, r.step or 1, k, p) for r, k, p in self._plan], dtype=np.int64)
        self._tau0 = None
        self._g = np.empty(n, dtype=np.int64)
        self._idx = np.empty((max(c[0] for c in self.channels), n), dtype=np.int64)
        self._z = np.empty((2, self._idx.shape[0], n))
        self._rows = rows
        # Obstacles: per vehicle a zero-padded patch of grid points from episode point g0, and
        # the ticks during which its windows may reach it.
        longest = max(max(r["length"][1] for r in OBSTACLE_RANGES.values()), 0.0)
        self._patch_len = math.ceil(longest / (GRID * cfg.speed[0] * roads.h)) + 6
        self.patch = np.zeros((n, self._patch_len + 2))
        self.g0 = np.zeros(n, dtype=np.int64)
        self.g1 = np.zeros(n, dtype=np.int64)
        self._shape = np.zeros((n, 4))
        """Per vehicle: height, length, start [m] of its obstacle and the grid step [m]."""
        self._ready = np.ones(n, dtype=bool)
        self.on = np.full(n, _NEVER, dtype=np.int64)
        self.off = np.full(n, -1, dtype=np.int64)
        self._obstacles = 0
        self.compiled = True
        """Copy the rows with the compiled kernel (:mod:`.bank_kernel`) where numba is installed."""
        self._empty = np.zeros(0)
        self._empty2 = np.zeros((0, 0))
        self._todo = np.empty(n, dtype=np.int64)
        # The vehicles reset during the current chunk (compiled batch): their samples in a
        # vehicle-major side buffer, read over their columns of the time-major one.
        self._side = None
        self._fresh = np.empty(n, dtype=np.int64)
        self._n_fresh = 0
        self._last = np.empty(n, dtype=np.int64)  # read_side's work row

    # --- reset ---------------------------------------------------------------------------
    def draw(self, rng: np.random.Generator) -> EpisodeDraw:
        """One episode's draws, in a fixed order: class, speed, bank offset, then the obstacle
        as :meth:`.EpisodeRoads.draw` draws it (its first draw in the same ``random(4)``)."""
        if self._obstacle_draw:  # one call: a scalar draw costs about as much as four
            u0, u1, u2, u3 = rng.random(4).tolist()
        else:
            (u0, u1, u2), u3 = rng.random(3).tolist(), None
        speeds = self._speeds
        nc, ns = len(self._classes), len(speeds)
        c, s = min(int(u0 * nc), nc - 1), min(int(u1 * ns), ns - 1)
        b = c * ns + s
        size = self._sizes[b]
        offset = self._starts[b] + min(int(u2 * size), size - 1)
        return EpisodeDraw(self._classes[c], speeds[s], None, self.roads.obstacle(rng, speeds[s], u3), offset)

    def draws(self, rngs: list[np.random.Generator]) -> list[EpisodeDraw]:
        """``[draw(rng) for rng in rngs]``, the first ``random(4)`` of every generator in one
        compiled pass (:func:`.bank_kernel.uniforms`) where they are more than a few: the same
        numbers, and the same operations on them, vehicle by vehicle."""
        k = 4 if self._obstacle_draw else 3
        u = bank_kernel.uniforms(rngs, k) if len(rngs) >= 4 else None
        if u is None:
            return [self.draw(rng) for rng in rngs]
        nc, ns = len(self._classes), len(self._speeds)
        c = np.minimum((u[:, 0] * nc).astype(np.int64), nc - 1)
        s = np.minimum((u[:, 1] * ns).astype(np.int64), ns - 1)
        b = c * ns + s
        size = self.bank.sizes[b]
        offset = (self.bank.starts[b] + np.minimum((u[:, 2] * size).astype(np.int64), size - 1)).tolist()
        speed = self.speeds[s].tolist()
        p = self.roads.config.obstacle_probability
        u3 = u[:, 3].tolist() if k == 4 else [1.0] * len(rngs)
        classes = [self._classes[i] for i in c.tolist()]
        return [EpisodeDraw(cls, v, None, self.roads.obstacle(rng, v, x) if x < p else None, o)
                for cls, v, o, x, rng in zip(classes, speed, offset, u3, rngs)]

    def start(self, cols: np.ndarray, tick0: int, draws: list[EpisodeDraw]) -> np.ndarray:
        """Start the episodes ``draws`` of vehicles ``cols`` at tick ``tick0``; returns the road
        under each wheel at t = 0 (M, n_road)."""
        roads = self.roads
        self.t0[cols] = tick0
        base = np.array([d.bank_offset for d in draws], dtype=np.int64)
        self.base[cols] = base
        flat = self.bank.flat
        r0 = np.empty((len(cols), len(self.channels)))
        dx = None
        for c, ((_, whole, frac), off) in enumerate(zip(self.channels, roads.offsets)):
            if frac is None:
                r0[:, c] = flat[base + int(whole[0, 0])]
                continue
            if dx is None:
                dx = GRID * np.array([d.speed for d in draws]) * roads.h
            steps, r = self._pattern[c]
            u0 = roads.lead + (off / dx[None, :] + (r / GRID)[:, None])  # as EpisodeRoads._wheel
            i0 = np.floor(u0)
            a = i0.astype(np.int64)
            a += steps[:, None]
            t = u0 - i0
            whole[:, cols] = a
            frac[:, cols] = t
            j = base + a[0]
            r0[:, c] = flat[j] * (1.0 - t[0]) + flat[j + 1] * t[0]  # the read's arithmetic
            for k, first in self._firsts[c]:
                self._a[k, cols], self._frac[k, cols] = a[first], t[first]
                self._keep[k, cols] = 1.0 - t[first]
        self.on[cols], self.off[cols] = _NEVER, -1
        placed = [(int(cols[k]), d) for k, d in enumerate(draws) if d.obstacle is not None]
        if placed:
            self._place(placed, tick0)
        self._obstacles = int(np.count_nonzero(self.off >= 0))
        if self._tau0 is not None and tick0 < self._tau0 + CHUNK:
            self._copy_new(cols, self._tau0)  # the rest of this chunk for the new episodes
        if placed and np.any(self.on[cols] <= tick0):  # an obstacle under a wheel at t = 0
            window = np.empty((self._rows, len(cols)))
            self._fill(window, cols, tick0)
            row = 0
            for c, (w, _, _) in enumerate(self.channels):
                r0[:, c] = window[row]
                row += w
        return r0

    # --- step ----------------------------------------------------------------------------
    def column(self, tick: int, channel: int = 0) -> int:
        """Unused without preview (the ring's logical sample): 0."""
        return 0

    def read(self, tick: int, dest: np.ndarray) -> None:
        """Write the samples of step ``tick`` into ``dest`` (rows: channel 0's samples, then
        channel 1's, ...; one column per vehicle), as :meth:`.RoadRing.read`: the samples
        :meth:`direct` reads, from the row buffers."""
        tau0 = self._tau0
        if tau0 is None or not tau0 <= tick < tau0 + CHUNK:
            self._tau0 = tau0 = tick
            self._copy(slice(None), tick)
            self._n_fresh = 0
            if self._obstacles and self.n > 1:
                self._patches_ahead(tick, tick + CHUNK)
        k = (tick - tau0) * self.w0
        bufs = self._bufs
        if self._n_fresh and not (self.compiled and bank_kernel.AVAILABLE):  # switched off since
            self._copy(self._fresh[:self._n_fresh].copy(), tau0)
            self._n_fresh = 0
        if self.n == 1:  # a single env: 1-D copies
            column = dest[:, 0]
            for rows, s, p in self._plan:
                column[rows] = bufs[s, k:k + p, 0]
        elif self.compiled and bank_kernel.AVAILABLE:
            bank_kernel.read_rows(bufs, k, self._plan_array, dest)
            if self._n_fresh:
                bank_kernel.read_side(self._side, k, self._plan_array, self._fresh, self._n_fresh, dest,
                                      self._last)
            if self._obstacles:
                self._add_compiled(dest, tick)
            return
        else:
            for rows, s, p in self._plan:
                dest[rows] = bufs[s, k:k + p]
        if self._obstacles:
            self._add_obstacles(dest, slice(None), tick)

    def _copy_new(self, cols: np.ndarray, tau0: int) -> None:
        """:meth:`_copy` of a reset's vehicles ``cols``: into the side buffer on the compiled
        path of a batch (a reset's column of the time-major buffer would take a cache line per
        sample: 0.1 ms for 20 quarter cars), else into the row buffers."""
        m = self._n_fresh
        if not (self.compiled and bank_kernel.AVAILABLE and self.n > 1 and m + len(cols) <= self.n):
            if m:  # the side buffer is full: its vehicles into the rows
                self._copy(self._fresh[:m].copy(), tau0)
                self._n_fresh = 0
            self._copy(cols, tau0)
            return
        if self._side is None:
            self._side = np.zeros((self._bufs.shape[0], self.n, self._bufs.shape[1]))
        k0 = np.minimum(tau0 - self.t0[cols], self.T)
        k0 *= self.w0
        k0 += self.base[cols]
        bank_kernel.copy_side(self.bank.flat, k0, cols, self._a, self._keep, self._frac, self._exact,
                              self._side, m)
        self._fresh[m:m + len(cols)] = cols
        self._n_fresh = m + len(cols)

    def _copy(self, cols, tau0: int) -> None:
        """Fill the stream rows of vehicles ``cols`` with the samples of steps ``tau0`` to
        ``tau0 + CHUNK`` of their episodes (clipped one step past their end): bank points, or
        for a fractional stream ``z0 (1 - t) + z1 t`` of its points, as :meth:`direct` does."""
        flat = self.bank.flat
        k0 = np.minimum(tau0 - self.t0[cols], self.T)
        k0 *= self.w0
        k0 += self.base[cols]
        vehicles = np.arange(self.n) if isinstance(cols, slice) else cols
        if self.compiled and bank_kernel.AVAILABLE:
            bank_kernel.copy_rows(flat, k0, vehicles, self._a, self._keep, self._frac, self._exact,
                                  self._bufs)
            return
        width = self._bufs.shape[1]
        for st in self.streams:
            k = st["k"]
            buf = self._bufs[k]
            starts = k0 + self._a[k, cols]
            view = np.lib.stride_tricks.sliding_window_view(flat, width + (not st["exact"]))
            for b in range(0, vehicles.size, _BLOCK):
                rows = vehicles[b:b + _BLOCK]
                z = view[starts[b:b + _BLOCK]]
                if st["exact"]:
                    buf[:, rows] = z.T
                else:
                    part = np.multiply(z[:, :-1], self._keep[k, rows, None])
                    part += z[:, 1:] * self._frac[k, rows, None]
                    buf[:, rows] = part.T

    def direct(self, tick: int, dest: np.ndarray) -> None:
        """:meth:`read` by gathering every sample from the bank (the reference of the tests)."""
        self._fill(dest, slice(None), tick)

    def _steps(self, cols, tick) -> np.ndarray:
        """Flat bank index of the episode grid point 0 of step ``tick`` of vehicles ``cols``
        (clipped to the episode and one step past it)."""
        if isinstance(cols, slice):
            k = np.subtract(tick, self.t0, out=self._g)
        else:
            k = np.asarray(tick, dtype=np.int64) - self.t0[cols]
        np.minimum(k, self.T, out=k)  # a vehicle's tick is never before its episode's first
        k *= self.w0
        k += self.base[cols]
        return k

    def _fill(self, dest: np.ndarray, cols, tick) -> None:
        full = isinstance(cols, slice)
        flat = self.bank.flat
        row = 0
        g = self._steps(cols, tick)
        for w, whole, frac in self.channels:
            out = dest[row:row + w]
            if full:
                idx, z0, z1 = self._idx[:w], self._z[0, :w], self._z[1, :w]
            else:
                idx = np.empty((w, g.size), dtype=np.int64)
                z0, z1 = np.empty((w, g.size)), np.empty((w, g.size))
            a = whole if frac is None or full else whole[:, cols]
            np.add(g[None, :], a, out=idx)
            if frac is None:
                flat.take(idx, out=out, mode="clip")
            else:
                t = frac if full else frac[:, cols]
                flat.take(idx, out=z0, mode="clip")
                idx += 1
                flat.take(idx, out=z1, mode="clip")
                np.multiply(z0, 1.0 - t, out=out)
                z1 *= t
                out += z1
            row += w
        if self._obstacles:
            self._add_obstacles(dest, cols, tick)

    def front(self, i: int, j: np.ndarray) -> np.ndarray:
        """Channel 0 at its logical samples ``j`` (``tick S / rate`` from tick 0) of vehicle
        ``i``'s episode, nearest grid point (for rendering)."""
        q = self.rates[0]
        rel = np.asarray(j, dtype=np.int64) - int(self.t0[i]) * self.S // q
        g = self.roads.lead + (rel * q) // GRID
        z = self.bank.flat[int(self.base[i]) + g]
        if self.on[i] != _NEVER:
            if not self._ready[i]:
                self._patches(np.array([i]))
            z = z + self.patch[i, np.clip(g - self.g0[i] + 1, 0, self._patch_len + 1)]
        return z

    def window(self, draw: EpisodeDraw) -> np.ndarray:
        """The bank's grid points of the episode ``draw`` (n_pts,), without the obstacle."""
        return self.bank.flat[draw.bank_offset:draw.bank_offset + self.roads.n_pts]
