"""``BankReset``: a batch's reset on the road bank through the compiled kernels (:mod:`.reset_kernel`).

:meth:`~.core.BatchedSuspension.reset` with a road bank, the equilibrium map and the plain
observation (no sensor noise or preview) on the exact linear or contact plant: the draws of
:meth:`.BankReader.draws` (PCG64's ``next_double`` in one compiled pass), the window starts of
:meth:`.BankReader.start` and the core's counters in one kernel pass, the equilibrium as one
BLAS product, and its outputs and observations in another pass. The obstacle draws (a fifth
of the episodes by default) and their patches stay in Python, in the reader's own code.
Views of the core's arrays are taken at every reset, never kept (see :mod:`.compiled_step`).
"""

from __future__ import annotations

import numpy as np

from . import bank_kernel
from . import reset_kernel as kernel
from .bank_reader import _NEVER, CHUNK
from .config import OBSTACLE_RANGES
from .contact_plant import ContactPlant
from .episode_roads import GRID, EpisodeDraw
from .plant import LinearPlant, matmul_columns

_PCG64 = np.random.PCG64


class EpisodeDraws:
    """Each vehicle's :class:`.EpisodeDraw` of its current episode (or None before its first),
    a sequence of ``n``: the compiled reset keeps a bank episode's draws, its obstacle's too,
    as numbers and makes the tuples when they are read (making and storing them took 0.13 ms
    of a reset of 84 half cars, for tuples that are rarely read); any other reset stores the
    tuple."""

    def __init__(self, n: int, classes: tuple[str, ...], types: tuple[str, ...] = (),
                 names: tuple[tuple[str, str], ...] = ()) -> None:
        self.classes = classes
        self.types, self.names = tuple(types), tuple(names)
        self.items: list = [None] * n
        self.lazy = np.zeros(n, dtype=bool)
        """Vehicles whose draws are the numbers below, not ``items``."""
        self.cls = np.zeros(n, dtype=np.int64)
        self.speed = np.zeros(n)
        self.offset = np.zeros(n, dtype=np.int64)
        self.obstacle = np.empty(n, dtype=object)
        """An obstacle tuple where the reset drew it in Python, else None."""
        self.kind = np.full(n, -1, dtype=np.int64)
        """The obstacle's type (index into ``types``) where the kernels drew it, else -1; its
        two parameters (``names``) and position [m] are ``values``."""
        self.values = np.zeros((n, 3))

    def _obstacle(self, i: int) -> tuple | None:
        """Vehicle ``i``'s obstacle as :meth:`.EpisodeRoads.obstacle` makes it."""
        k = int(self.kind[i])
        if k < 0:
            return self.obstacle[i]
        x, y, z = self.values[i].tolist()
        return self.types[k], ((self.names[k][0], x), (self.names[k][1], y), ("position", z))

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, i: int) -> EpisodeDraw | None:
        if self.lazy[i]:
            self.items[i] = EpisodeDraw(self.classes[self.cls[i]], float(self.speed[i]), None,
                                        self._obstacle(i), int(self.offset[i]))
            self.lazy[i] = False
        return self.items[i]

    def __setitem__(self, i: int, draw: EpisodeDraw) -> None:
        self.items[i] = draw
        self.lazy[i] = False

    def __iter__(self):
        return (self[i] for i in range(len(self)))


class BankReset:
    """The compiled reset of a batch ``core`` (see module docstring)."""

    def __init__(self, core) -> None:
        if not self.applies(core):
            raise ValueError("BankReset needs numba, a batch on the road bank, the equilibrium map, "
                             "the plain observation and the exact linear or contact plant")
        self.core = core
        ring = core.ring
        self.k = 4 if ring._obstacle_draw else 3
        self.starts = np.ascontiguousarray(ring.bank.starts, dtype=np.int64)
        self.sizes = np.ascontiguousarray(ring.bank.sizes, dtype=np.int64)
        self.speeds = np.ascontiguousarray(ring.speeds, dtype=float)
        self.exact = np.array([c for c, (_, _, frac) in enumerate(ring.channels) if frac is None],
                              dtype=np.int64)
        # Per interpolated channel: (channel, offset [m], grid steps and residues per sample,
        # its streams and each stream's first sample).
        self.fractional = []
        for c, pattern in ring._pattern.items():
            firsts = ring._firsts[c]
            self.fractional.append((c, float(ring.roads.offsets[c]), np.ascontiguousarray(pattern[0]),
                                    np.ascontiguousarray(pattern[1]),
                                    np.array([k for k, _ in firsts], dtype=np.int64),
                                    np.array([m for _, m in firsts], dtype=np.int64)))
        lay = core.layout
        self.obs_rows = np.ascontiguousarray(lay.obs_rows, dtype=np.int64)
        k = self.obs_rows.size
        self.low = np.ascontiguousarray(lay.obs_low[:k], dtype=float)
        self.high = np.ascontiguousarray(lay.obs_high[:k], dtype=float)
        self.classes = ring._classes
        self.class_names = np.array(self.classes, dtype=object)
        self._none = np.full(core.n, "none", dtype=object)
        # The obstacle types: two parameters each, a height (a pothole's depth, negative) and a
        # length [m], drawn in the kernels; another set of parameters is drawn in Python.
        cfg = ring.roads.config
        ranges = [OBSTACLE_RANGES[t] for t in cfg.obstacle_types]
        self.types = cfg.obstacle_types
        self.names = [tuple(r) for r in ranges]
        self.type_names = np.array(self.types, dtype=object)
        core.draws = EpisodeDraws(core.n, self.classes, self.types, self.names)
        self.obstacles_compiled = all(k in (("height", "length"), ("depth", "length")) for k in self.names)
        if self.obstacles_compiled:
            self.lows = np.array([[lo for lo, _ in r.values()] for r in ranges]).reshape(-1, 2)
            self.highs = np.array([[hi for _, hi in r.values()] for r in ranges]).reshape(-1, 2)
            self.sign = np.array([-1.0 if "depth" in r else 1.0 for r in ranges])
        self.run = ring.roads.samples - ring.roads.lookahead - 1  # physics steps an episode drives
        # Per vehicle, the bit generator whose state address is cached (held, so it stays valid).
        self._bits: list = [None] * core.n
        self._addr = np.zeros(core.n, dtype=np.uint64)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_bits"] = [None] * len(self._bits)  # addresses are not valid in another process
        return state

    def _addresses(self, cols: list[int], rngs: list) -> np.ndarray | None:
        """The state addresses of generators ``rngs`` of vehicles ``cols``, or None where one is
        not PCG64 (a generator's ``ctypes`` interface costs about 1 us a call)."""
        held, addr = self._bits, self._addr
        for i, rng in zip(cols, rngs):
            bits = rng.bit_generator
            if bits is not held[i]:
                if type(bits) is not _PCG64:
                    return None
                held[i], addr[i] = bits, bits.ctypes.state_address
        return addr[cols]

    @staticmethod
    def applies(core) -> bool:
        """Whether ``core`` resets through the kernels (see module docstring)."""
        return (kernel.AVAILABLE and bank_kernel.AVAILABLE and core.n > 1 and core._bank
                and core._eq is not None and core._plain_obs and core.sums is not None
                and type(core.plant) in (LinearPlant, ContactPlant))

    def reset(self, cols: np.ndarray, rngs: list, first_tick: int, steps: int | None
              ) -> tuple[np.ndarray, dict[str, list]] | None:
        """:meth:`~.core.BatchedSuspension.reset` of vehicles ``cols`` (int64), or None where a
        generator is not PCG64 (the caller resets in numpy)."""
        if not bank_kernel.AVAILABLE:
            return None
        col_list = cols.tolist()
        addrs = self._addresses(col_list, rngs)
        if addrs is None:
            return None
        u = bank_kernel.uniforms_at(addrs, self.k)
        core, ring, plant = self.core, self.core.ring, self.core.plant
        m = cols.size
        cls = np.empty(m, dtype=np.int64)
        speed = np.empty(m)
        offset = np.empty(m, dtype=np.int64)
        g = np.empty((core.nr + 2, m))
        sums = core.sums
        bufs = plant._bufs
        draws = core.draws
        length = core.T if steps is None else min(core.T, steps)
        sel = np.empty(m, dtype=np.int64)
        first_end, n_sel, n_had = kernel.start(
            u, len(self.classes), self.speeds.size, self.starts, self.sizes, self.speeds, cols,
            first_tick, length, self.exact, ring.roads.lead, ring.bank.flat, ring.t0, ring.base,
            ring.on, ring.off, _NEVER,
            core.first_tick, core.end_tick, core.clipped, sums.squares, sums.fourth, sums.max_abs, sums.power,
            bufs[0][plant.front - 2], bufs[1][plant.front - 2], cls, speed, offset, g, draws.cls,
            draws.speed, draws.offset, draws.lazy, ring.roads.config.obstacle_probability, sel)
        core._next_end = int(first_end)
        h = ring.roads.h
        for c, off, grid_steps, r, first_k, first_m in self.fractional:
            _, whole, frac = ring.channels[c]
            kernel.start_channel(cols, offset, speed, GRID, h, ring.roads.lead, off, grid_steps, r,
                                 whole, frac, first_k, first_m, ring._a, ring._keep, ring._frac,
                                 ring.bank.flat, g[c])
        draws.obstacle[cols] = None
        draws.kind[cols] = -1
        kinds = self._none[:m].copy()
        early = False
        if n_sel:
            sel = sel[:n_sel]
            obstacle, early = self._obstacles(sel, cols, rngs, addrs, speed, u, first_tick)
            if self.obstacles_compiled:  # kept as numbers, made into tuples when read
                kind, values = obstacle
                draws.kind[cols[sel]] = kind
                draws.values[cols[sel]] = values
                kinds[sel] = self.type_names[kind]
            else:
                for b, d in zip(sel.tolist(), obstacle):
                    draws.obstacle[col_list[b]] = d
                    kinds[b] = d[0]
        ring._obstacles += n_sel - n_had  # np.count_nonzero(ring.off >= 0)
        if ring._tau0 is not None and first_tick < ring._tau0 + CHUNK:
            ring._copy_new(cols, ring._tau0)  # the rest of this chunk for the new episodes
        if early:  # an obstacle under a wheel at t = 0
            window = np.empty((ring._rows, m))
            ring._fill(window, cols, first_tick)
            row = 0
            for c, (w, _, _) in enumerate(ring.channels):
                g[c] = window[row]
                row += w
        block = matmul_columns(core._eq, g, np.empty((core._eq.shape[0], m)))
        obs = np.empty((m, core.n_obs), dtype=np.float32)
        kernel.set_block(block, cols, plant.out, self.obs_rows, self.low, self.high, obs)
        if type(plant) is ContactPlant:
            plant.mode[cols] = 0  # at rest in static equilibrium every tyre is on the road
            plant._n_flight = int(np.count_nonzero(plant.mode))
        if core.hist is not None:
            core.hist[:, cols] = obs
        return obs, {"speed": speed, "road_class": self.class_names[cls], "obstacle": kinds}

    def _obstacles(self, sel, cols, rngs, addrs, speed, u, tick0) -> tuple[list[tuple] | tuple, bool]:
        """The obstacles of the vehicles ``sel`` of a reset (their fourth uniform below the
        obstacle probability), placed as :meth:`.ObstaclePatches._place` places them, and
        whether a window reaches one at ``tick0``: drawn in the kernels, their types and values
        (the numbers of :meth:`.EpisodeRoads.obstacle`'s tuples), else the tuples."""
        ring = self.core.ring
        if not self.obstacles_compiled:
            v = speed[sel].tolist()
            obstacle = [ring.roads.obstacle(rngs[b], x, float(u[b, 3])) for b, x in zip(sel.tolist(), v)]
            placed = [(int(cols[b]), EpisodeDraw(None, x, None, d, 0)) for b, x, d in zip(sel, v, obstacle)]
            ring._place(placed, tick0)
            return obstacle, bool(np.any(ring.on[cols[sel]] <= tick0))
        v = speed[sel]
        kind, values = kernel.obstacle_draws(addrs[sel], len(self.types), self.lows, self.highs,
                                             v * self.run * ring.roads.h)
        rows = cols[sel]
        lead = ring.roads.lead
        lo, hi = np.full(sel.size, lead), np.full(sel.size, lead + ring.w0 + 1)
        for _, whole, frac in ring.channels:
            if frac is not None:
                np.minimum(lo, whole[0, rows], out=lo)
                np.maximum(hi, whole[-1, rows] + 1, out=hi)
        longest, early = kernel.place(rows, v, kind, values, self.sign, lead, ring.roads.h, GRID,
                                      ring.roads.n_pts, lo, hi, ring.w0, tick0, ring._shape, ring.g0, ring.g1,
                                      ring._ready, ring.on, ring.off)
        if longest > ring._patch_len:
            raise AssertionError("obstacle longer than its patch")
        return (kind, values), bool(early)
