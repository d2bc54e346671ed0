"""Compiled reset of a batch on the road bank (:class:`.bank_reset.BankReset`).

A reset's work per vehicle is a few numbers (its bank window, the road under its wheels, its
equilibrium, zeroed sums and counters), but written with numpy it is some forty calls, each
a fancy-indexed write into a feature-major array: about 150 us fixed per reset of a few
vehicles (4096 quarter cars, load ~1), where an early policy resets some 20 vehicles at
every step. These kernels write them vehicle by vehicle in one pass each, with the same
operations on the same operands as :meth:`.core.BatchedSuspension.reset`,
:meth:`.bank_reader.BankReader.draws` and :meth:`.bank_reader.BankReader.start` (equal to
them bit for bit, tested). The equilibrium's product stays a BLAS call (its rounding is
BLAS's). Without numba (``pip install suspension-gym[fast]``) the numpy reset runs.
"""

from __future__ import annotations

import numpy as np

try:
    from numba import njit
except ImportError:  # the numpy reset runs instead
    njit = None

AVAILABLE = njit is not None
"""Whether numba is installed, so that the compiled reset runs."""


def _start(u, nc, ns, starts, sizes, speeds, cols, tick0, length, exact, lead, flat, t0, base,
           on, off, never, first_tick, end_tick, clipped, squares, fourth, max_abs, power, speed0,
           speed1, cls, speed, offset, g, draw_cls, draw_speed, draw_offset, lazy, p, sel):
    """Vehicle ``cols[b]``'s episode from its uniforms ``u[b]`` (class, speed, bank offset, as
    :meth:`.BankReader.draws`), written into the reader's and the core's arrays and the
    draws' (:class:`.bank_reset.EpisodeDraws`); the road of the exact channels ``exact`` at
    t = 0, the speed and 1 into columns of ``g`` (the equilibrium map's input). The vehicles
    with an obstacle (fourth uniform below ``p``) into ``sel``. Returns (the first time limit
    of the batch, the vehicles with an obstacle, those whose last episode had one)."""
    nr = g.shape[0] - 2
    n_sel, n_had = 0, 0
    for b in range(cols.shape[0]):
        if u.shape[1] > 3 and u[b, 3] < p:
            sel[n_sel] = b
            n_sel += 1
        c = min(int(u[b, 0] * nc), nc - 1)
        s = min(int(u[b, 1] * ns), ns - 1)
        j = c * ns + s
        size = sizes[j]
        o = starts[j] + min(int(u[b, 2] * size), size - 1)
        v = speeds[s]
        cls[b], speed[b], offset[b] = c, v, o
        i = cols[b]
        draw_cls[i], draw_speed[i], draw_offset[i], lazy[i] = c, v, o, True
        t0[i], base[i] = tick0, o
        for q in range(exact.shape[0]):
            g[exact[q], b] = flat[o + lead]
        g[nr, b], g[nr + 1, b] = v, 1.0
        n_had += off[i] >= 0
        on[i], off[i] = never, -1
        first_tick[i], end_tick[i] = tick0, tick0 + length
        clipped[i] = 0
        for k in range(squares.shape[0]):
            squares[k, i] = 0.0
        for k in range(fourth.shape[0]):
            fourth[k, i] = 0.0
        for k in range(max_abs.shape[0]):
            max_abs[k, i], power[k, i] = 0.0, 0.0
        speed0[i], speed1[i] = v, v
    first = end_tick[0]
    for i in range(1, end_tick.shape[0]):
        first = end_tick[i] if end_tick[i] < first else first
    return first, n_sel, n_had


def _start_channel(cols, offset, speed, grid, h, lead, off, steps, r, whole, frac, first_k, first_m,
                   a, keep, fracs, flat, g_row):
    """A wheel between grid points (channel at ``off`` [m]) of vehicles ``cols``: its grid
    points and fractions per sample, its streams' first ones, and the road under it at
    t = 0 into ``g_row``, as :meth:`.BankReader.start` computes them."""
    for b in range(cols.shape[0]):
        i = cols[b]
        dx = grid * speed[b] * h
        for m in range(r.shape[0]):
            u0 = lead + (off / dx + r[m] / grid)
            i0 = np.floor(u0)
            whole[m, i] = int(i0) + steps[m]
            frac[m, i] = u0 - i0
        j, t = offset[b] + whole[0, i], frac[0, i]
        g_row[b] = flat[j] * (1.0 - t) + flat[j + 1] * t
        for q in range(first_k.shape[0]):
            k, m = first_k[q], first_m[q]
            a[k, i], fracs[k, i] = whole[m, i], frac[m, i]
            keep[k, i] = 1.0 - frac[m, i]


def _set_block(block, cols, out, obs_rows, low, high, obs):
    """The equilibrium outputs ``block`` into the columns ``cols`` of ``out``, and the
    observations of them (clipped to the sensor range, then cast, as the plain observation)."""
    for b in range(cols.shape[0]):
        i = cols[b]
        for r in range(block.shape[0]):
            out[r, i] = block[r, b]
        for k in range(obs_rows.shape[0]):
            x, lo, hi = block[obs_rows[k], b], low[k], high[k]
            x = hi if x > hi else x  # np.minimum, then np.maximum
            obs[b, k] = np.float32(lo if x < lo else x)


def _place(cols, speed, kind, values, sign, lead, h, grid, n_pts, lo, hi, w0, tick0, shape, g0, g1,
           ready, on, off):
    """:meth:`.bank_obstacles.ObstaclePatches._place` of the obstacles ``values`` (M, 3: the
    two parameters of type ``kind`` and the position [m]) of vehicles ``cols``: their grid
    points and the ticks their windows reach them (``lo``, ``hi``: each vehicle's first and
    one past its last grid point a step reads, from its step's first); returns the longest
    patch, in grid points, and whether a window reaches its obstacle at ``tick0``."""
    longest, early = 0, False
    for b in range(cols.shape[0]):
        i = cols[b]
        step = grid * speed[b] * h
        first = values[b, 2] + lead * step  # the episode grid starts at x0 = 0
        length = values[b, 1]
        shape[i, 0], shape[i, 1] = values[b, 0] * sign[kind[b]], length
        shape[i, 2], shape[i, 3] = first, step
        a = max(int(np.floor(first / step)) - 1, 0)
        z = min(int(np.ceil((first + length) / step)) + 2, n_pts)
        g0[i], g1[i] = a, z
        longest = max(longest, z - a)
        ready[i] = False
        on[i] = tick0 + max((a - hi[b]) // w0 - 1, 0)
        off[i] = tick0 + (z - lo[b]) // w0 + 1
        early = early or on[i] <= tick0
    return longest, early


_MASK32 = np.uint64(0xFFFFFFFF)
_obstacle_fill = None


def obstacle_draws(addrs: np.ndarray, n_types: int, lows: np.ndarray, highs: np.ndarray,
                   distance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The obstacles of the PCG64 states ``addrs`` (one each), as
    :meth:`.EpisodeRoads.obstacle` draws them after its first draw: the type
    (``Generator.integers(n_types)``: Lemire's bounded draw on PCG64's ``next_uint32``, its
    buffered half output included; no draw for one type), then ``random(3)``: its two
    parameters ``lo + (hi - lo) u`` (``lows``, ``highs``: (n_types, 2)) and the position over
    the middle 20-80 % of ``distance`` [m]. Returns (types (M,), values (M, 3)). Compiled at
    the first call (function pointers are constants of the code, which numba does not cache)."""
    global _obstacle_fill
    if _obstacle_fill is None:
        bits = np.random.PCG64().ctypes  # one C function each for every PCG64
        next_uint32, next_double = bits.next_uint32, bits.next_double

        def fill(addrs, n_types, lows, highs, distance, kind, values):
            n = np.uint64(n_types)
            for b in range(addrs.shape[0]):
                a = addrs[b]
                j = np.uint64(0)
                if n_types > 1:
                    m = np.uint64(next_uint32(a)) * n
                    left = m & _MASK32
                    if left < n:
                        threshold = (_MASK32 - (n - np.uint64(1))) % n
                        while left < threshold:
                            m = np.uint64(next_uint32(a)) * n
                            left = m & _MASK32
                    j = m >> np.uint64(32)
                k = int(j)
                kind[b] = k
                for q in range(2):
                    lo = lows[k, q]
                    values[b, q] = lo + (highs[k, q] - lo) * next_double(a)
                values[b, 2] = (0.2 + (0.8 - 0.2) * next_double(a)) * distance[b]

        _obstacle_fill = njit(fill)
    kind = np.empty(addrs.size, dtype=np.int64)
    values = np.empty((addrs.size, 3))
    _obstacle_fill(addrs, n_types, lows, highs, distance, kind, values)
    return kind, values


if AVAILABLE:
    place = njit(cache=True)(_place)
    start = njit(cache=True)(_start)
    start_channel = njit(cache=True)(_start_channel)
    set_block = njit(cache=True)(_set_block)
else:
    start = start_channel = set_block = place = None
