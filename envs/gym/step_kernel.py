"""Compiled batch step: the product of the exact linear plant, then reward, termination,
records, running sums and observation.

After the plant's product, :meth:`~.core.BatchedSuspension.step` on a batch is a dozen numpy
passes over every vehicle's output rows (the travel clamp, the squares and term weights, the
limit maxima, the penalties and flags, the record and running-sum updates, the observation
clip and cast), each a trip through memory for a few operations. :func:`finish` makes them
one pass per block of :data:`BLOCK` vehicles, while the block's rows are in the cache, writing
into preallocated buffers, and shares the blocks out over numba's threads (``prange``; a
vehicle's numbers do not depend on the threads, tested bit for bit). For the linear plant
(:class:`~.plant.LinearPlant`, one map for the batch) a block first gets its outputs from the
map's nonzero entries (:func:`_product`, four terms a pass): on one thread about BLAS's
speed (quarter car 161 vs 199 us at N=4096, half car 713 vs 905 us, the column-blocked
single-thread BLAS of :func:`~.plant.matmul_columns`), and on two about half. The contact
plant's step runs in the same blocks from :mod:`.contact_step`.
The same operations on the same operands as the numpy path, except that the product's and
the term weights' sums run in another order than BLAS's (agreeing to rounding, a few 1e-16
relative; tested to 1e-12). The loops run over contiguous row slices of a block, which the
compiler vectorises (indexing whole rows at an offset was 2.6x slower). :func:`mode_check` is
the contact plant's test of its switching rows against each vehicle's mode (per block:
:func:`_mode_rows`). Without numba
(``pip install suspension-gym[fast]``) the numpy path runs. The thread count is numba's
(``NUMBA_NUM_THREADS``, :func:`numba.set_num_threads`).
"""

from __future__ import annotations

import numpy as np

try:
    from numba import njit, prange
except ImportError:  # the numpy step runs instead
    njit, prange = None, range

AVAILABLE = njit is not None
"""Whether numba is installed, so that the compiled step runs."""

BLOCK = 512
"""Vehicles per block: their rows of the output block stay in the cache between passes."""

# Integer parameters, packed into one array (a kernel call unboxes each argument).
(P_TRAVEL0, P_TRAVEL1, P_LIM1, P_COST0, P_NCOMF, P_TRAVEL_TERM, P_LIFT_TERM, P_T, P_TICK,
 P_OBS, P_SUMS) = range(11)
N_PARAMS = 11


def _in_range(a):
    """Whether every element of ``a`` is finite and in [-1, 1] (NaN fails both tests)."""
    flat = a.ravel()
    for k in range(flat.size):
        x = flat[k]
        if not (x >= -1.0 and x <= 1.0):
            return False
    return True


def _product(ptr, cols, vals, src, dest, v0, v1):
    """``dest[:, v0:v1] = M @ src[:, v0:v1]`` for ``M`` in compressed sparse rows (row ``r``:
    ``vals[ptr[r]:ptr[r + 1]]`` at columns ``cols[...]``), the terms of a row summed four at
    a time in column order (four input rows a pass: a pass per term was memory-bound).
    ``src`` and ``dest`` are C-contiguous; they are read through flat views at unsigned
    offsets, which need no wraparound test (row slices of them cost 10-13 % more)."""
    n = src.shape[1]
    s, d = src.reshape(-1), dest.reshape(-1)
    width = v1 - v0
    u = np.uint64
    for r in range(ptr.size - 1):
        o = u(r * n + v0)
        q, end = ptr[r], ptr[r + 1]
        if q == end:
            for b in range(width):
                d[o + u(b)] = 0.0
            continue
        first = True
        while q < end:
            if end - q >= 4:
                m0, m1, m2, m3 = vals[q], vals[q + 1], vals[q + 2], vals[q + 3]
                b0, b1 = u(cols[q] * n + v0), u(cols[q + 1] * n + v0)
                b2, b3 = u(cols[q + 2] * n + v0), u(cols[q + 3] * n + v0)
                if first:
                    for b in range(width):
                        k = u(b)
                        d[o + k] = m0 * s[b0 + k] + m1 * s[b1 + k] + m2 * s[b2 + k] + m3 * s[b3 + k]
                else:
                    for b in range(width):
                        k = u(b)
                        d[o + k] += m0 * s[b0 + k] + m1 * s[b1 + k] + m2 * s[b2 + k] + m3 * s[b3 + k]
                q += 4
            else:
                m0, b0 = vals[q], u(cols[q] * n + v0)
                if first:
                    for b in range(width):
                        k = u(b)
                        d[o + k] = m0 * s[b0 + k]
                else:
                    for b in range(width):
                        k = u(b)
                        d[o + k] += m0 * s[b0 + k]
                q += 1
            first = False


def _block(ip, fp, out, W, obs_rows, obs_low, obs_high, rec_rows, sq_rows, defl_rows, force_rows,
           vel_rows, first_tick, end_tick, active, quad, reward, term_pen, lift_pen, terminated,
           truncated, record, squares, fourth, max_abs, power, obs, ended, v0):
    """:func:`_finish` of the block of vehicles from ``v0``; its ended episodes go to
    ``ended[v0:]``. Returns (their number, vehicles at a limit)."""
    travel0, travel1, lim1, cost0 = ip[P_TRAVEL0], ip[P_TRAVEL1], ip[P_LIM1], ip[P_COST0]
    tick, n_quad, n_cost = ip[P_TICK], W.shape[0], W.shape[1]
    top_t, top_l = np.empty(BLOCK), np.empty(BLOCK)
    q = np.empty(BLOCK)
    n_ended, n_hit = 0, 0
    n = out.shape[1]
    width = min(BLOCK, n - v0)
    v1 = v0 + width
    for b in range(width):
        top_t[b], top_l[b] = -np.inf, -np.inf
    for r in range(travel0, travel1):  # the ramps' penalty is max(p, 0)^2; > 1: the stop
        row = out[r, v0:v1]
        for b in range(width):
            x = row[b]
            row[b] = 0.0 if x < 0.0 else x
            top_t[b] = x if x > top_t[b] else top_t[b]
    for r in range(travel1, lim1):
        row = out[r, v0:v1]
        for b in range(width):
            x = row[b]
            top_l[b] = x if x > top_l[b] else top_l[b]
    for k in range(n_quad):
        for b in range(width):
            q[b] = 0.0
        for j in range(n_cost):
            w = W[k, j]
            if w != 0.0:
                row = out[cost0 + j, v0:v1]
                for b in range(width):
                    x = row[b]
                    q[b] += w * (x * x)
        dest = quad[k, v0:v1]
        for b in range(width):
            dest[b] = q[b]
    total = quad[n_quad - 1, v0:v1]
    # The task's rules (Task.end): first as if no vehicle were at a limit (branch-free
    # passes), then, in a block where one is or an episode reaches its time limit, vehicle
    # by vehicle (a branch per vehicle in every block cost about 0.04 ms a step of 4096).
    worst = -np.inf
    for b in range(width):
        x = top_t[b] if top_t[b] > top_l[b] else top_l[b]
        worst = x if x > worst else worst
    rew, t_row, l_row = reward[v0:v1], term_pen[v0:v1], lift_pen[v0:v1]
    te, tr, last = terminated[v0:v1], truncated[v0:v1], end_tick[v0:v1]
    n_trunc = 0
    for b in range(width):
        rew[b], t_row[b], l_row[b], te[b] = total[b], 0.0, 0.0, False
        trunc = last[b] <= tick
        tr[b] = trunc
        n_trunc += trunc
    if worst > 1.0 or n_trunc:
        for b in range(width):
            v = v0 + b
            travel_hit, lift_hit = top_t[b] > 1.0, top_l[b] > 1.0
            term = False
            if travel_hit or lift_hit:
                n_hit += 1
                term = (travel_hit and ip[P_TRAVEL_TERM] != 0) or (lift_hit and ip[P_LIFT_TERM] != 0)
                t_pen = fp[0] * (ip[P_T] - (tick - first_tick[v])) if term else 0.0
                l_pen = -fp[1] if (lift_hit and fp[1] > 0.0) else 0.0
                term_pen[v], lift_pen[v] = t_pen, l_pen
                reward[v] = total[b] + l_pen + t_pen
                terminated[v] = term
            if (term or tr[b]) and active[v]:
                ended[v0 + n_ended] = v
                n_ended += 1
    for k in range(rec_rows.size):
        src, dest = out[rec_rows[k], v0:v1], record[k, v0:v1]
        for b in range(width):
            dest[b] = src[b]
    if ip[P_SUMS] != 0:  # as EpisodeSums.add
        nc = ip[P_NCOMF]
        for k in range(sq_rows.size):
            src, dest = out[sq_rows[k], v0:v1], squares[k, v0:v1]
            for b in range(width):
                x = src[b]
                dest[b] += x * x
            if k < nc:
                dest4 = fourth[k, v0:v1]
                for b in range(width):
                    x = src[b]
                    x2 = x * x
                    dest4[b] += x2 * x2
        for k in range(defl_rows.size):
            d_row, m_row = out[defl_rows[k], v0:v1], max_abs[k, v0:v1]
            f_row, u_row, p_row = out[force_rows[k], v0:v1], out[vel_rows[k], v0:v1], power[k, v0:v1]
            for b in range(width):
                d = abs(d_row[b])
                m_row[b] = d if d > m_row[b] else m_row[b]
                p_row[b] += abs(f_row[b] * u_row[b])
    if ip[P_OBS] != 0:  # clipped to the sensor range, then the cast
        for k in range(obs_rows.size):
            src, lo, hi = out[obs_rows[k], v0:v1], obs_low[k], obs_high[k]
            for b in range(width):
                v = v0 + b
                x = src[b]
                x = lo if x < lo else x
                obs[v, k] = np.float32(hi if x > hi else x)
    return n_ended, n_hit


def _finish(ip, fp, out, W, obs_rows, obs_low, obs_high, rec_rows, sq_rows, defl_rows, force_rows,
            vel_rows, first_tick, end_tick, active, quad, reward, term_pen, lift_pen, terminated,
            truncated, record, squares, fourth, max_abs, power, obs, ended, ptr, cols, vals, src):
    """Everything after the plant for every vehicle (its outputs a column of ``out``), each
    row a pass over a block of vehicles, the blocks shared out over numba's threads; with a
    map (``ptr`` longer than 1) a block first gets its outputs ``out = M @ src`` (see
    :func:`_product`). Returns (episodes ended among the ``active``, their vehicles in
    ``ended``; vehicles at a limit). A vehicle's numbers do not depend on the threads."""
    n = out.shape[1]
    if n <= BLOCK:  # one block: no threads to wake (a parallel region costs tens of us)
        if ptr.size > 1:
            _product(ptr, cols, vals, src, out, 0, n)
        return _block(ip, fp, out, W, obs_rows, obs_low, obs_high, rec_rows, sq_rows, defl_rows,
                      force_rows, vel_rows, first_tick, end_tick, active, quad, reward, term_pen,
                      lift_pen, terminated, truncated, record, squares, fourth, max_abs, power, obs,
                      ended, 0)
    n_blocks = (n + BLOCK - 1) // BLOCK
    counts = np.zeros((n_blocks, 2), dtype=np.int64)
    for c in prange(n_blocks):
        v0 = c * BLOCK
        if ptr.size > 1:
            _product(ptr, cols, vals, src, out, v0, min(n, v0 + BLOCK))
        counts[c, 0], counts[c, 1] = _block(
            ip, fp, out, W, obs_rows, obs_low, obs_high, rec_rows, sq_rows, defl_rows, force_rows,
            vel_rows, first_tick, end_tick, active, quad, reward, term_pen, lift_pen, terminated,
            truncated, record, squares, fourth, max_abs, power, obs, ended, v0)
    return _compact(counts, ended)


def _compact(counts, ended):
    """The blocks' ended vehicles (block ``c``'s ``counts[c, 0]`` of them from ``ended[c BLOCK]``)
    moved together in block order; returns (their number, vehicles at a limit: ``counts[:, 1]``)."""
    n_ended, n_hit = 0, 0
    for c in range(counts.shape[0]):  # n_ended <= c BLOCK: nothing is overwritten before it moves
        v0 = c * BLOCK
        for k in range(counts[c, 0]):
            ended[n_ended + k] = ended[v0 + k]
        n_ended += counts[c, 0]
        n_hit += counts[c, 1]
    return n_ended, n_hit


def _mode_rows(check, r0, mode, flags, points, low, bad, v0, v1):
    """Vehicles ``v0:v1`` whose ``mu`` rows ``check[r0:]`` (tyre-major, ``points`` a tyre)
    disagree with their contact mode somewhere in the step (``mu < 0`` where a tyre of the mode
    is on the road, or ``>= 0`` where it flies), into ``bad``; returns their number (``low``:
    work row of ``v1 - v0``)."""
    width = v1 - v0
    first = check[r0, v0:v1]
    for b in range(width):
        low[b] = first[b]
    for r in range(r0 + 1, check.shape[0]):
        row = check[r, v0:v1]
        for b in range(width):
            x = row[b]
            low[b] = x if x < low[b] else low[b]
    k = 0
    for b in range(width):
        v = v0 + b
        m = mode[v]
        if m == 0:
            wrong = low[b] < 0.0
        else:
            wrong = False
            for t in range(flags.shape[1]):
                for p in range(points):
                    if (check[r0 + t * points + p, v] < 0.0) != flags[m, t]:
                        wrong = True
        if wrong:
            bad[k] = v
            k += 1
    return k


def _mode_check(check, mode, flags, points, low, bad):
    """:func:`_mode_rows` of every vehicle, ``check`` the ``mu`` rows alone."""
    return _mode_rows(check, 0, mode, flags, points, low, bad, 0, check.shape[1])


if AVAILABLE:
    in_range = njit(cache=True)(_in_range)
    _product = njit(cache=True)(_product)
    _block = njit(cache=True)(_block)
    _compact = njit(cache=True)(_compact)
    finish = njit(cache=True, parallel=True)(_finish)
    _mode_rows = njit(cache=True)(_mode_rows)
    mode_check = njit(cache=True)(_mode_check)
else:
    in_range = finish = mode_check = None
