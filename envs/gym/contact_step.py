"""Compiled batch step of the contact plant (:class:`~.contact_plant.ContactPlant`), fused.

The contact plant's numpy step is the all-contact product of the batch, per-mode products
of the vehicles in flight, the mode test, and the located re-step of the vehicles whose mode
changes (:meth:`~.contact_plant.ContactPlant.fine`); at random actions on the default roads
some 60 of 4096 quarter cars are in flight or change mode every step, and gathering them,
re-stepping them and scattering them back was some forty small array operations, more than
the product itself (0.35 vs 0.2 ms a step). :func:`finish` does all of it block by block
inside the compiled step (:func:`.step_kernel.finish`'s blocks and threads): a block gets its
outputs and ``mu`` rows from the all-contact map's nonzero entries, a vehicle in flight its
mode's map (dense), a vehicle whose ``mu`` disagrees with its mode the walk of
:func:`~suspension_gym.envs.sim.contact_kernel._walk` (the same maps, decisions and order as
:meth:`~suspension_gym.envs.sim.contact.ContactModes.step`) and the layout's ``G`` on its end
point, and then the rest of the step (:func:`.step_kernel._block`). The same operations as
the numpy path except for the order of some sums (tested to 1e-12). A vehicle's numbers do
not depend on the threads. numba caches each kernel by its own file: after editing a kernel
it calls in another module, clear ``__pycache__``.
"""

from __future__ import annotations

import numpy as np

from ..sim import contact_kernel
from . import step_kernel

try:
    from numba import njit, prange
except ImportError:  # the numpy step runs instead
    njit, prange = None, range

# Integer parameters of the contact step, packed into one array.
C_NOUT, C_FRONT, C_NW, C_NA, C_NX, C_NR, C_POINTS, C_GRID, C_DAMPED = range(9)
N_CPARAMS = 9


def _restep(v, src, dest, cp, h, u_scale, mode, reduce, gptr, gcols, gvals, tail_x, tail_mu, psub, mu,
            flags, gmap, mugrid, outs, vv, road, chk, z, buf, xs, xe, y, g, here):
    """Vehicle ``v`` again from the start of the step, each mode change located (as
    :meth:`~.contact_plant.ContactPlant.fine`): its output column of ``dest`` and its mode."""
    n_out, front, nw, na, nx, nr = cp[C_NOUT], cp[C_FRONT], cp[C_NW], cp[C_NA], cp[C_NX], cp[C_NR]
    n_road = reduce.shape[0]
    S = n_road // nr - 1
    for k in range(nx):
        vv[k] = src[front + k, v]
    for r in range(n_road):  # the window's samples at the substep boundaries, sample-major
        acc = 0.0
        for c in range(nw):
            acc += reduce[r, c] * src[c, v]
        vv[nx + r] = acc
        road[r // nr, r % nr] = acc
    for a in range(na):
        vv[nx + n_road + a] = src[nw + a, v] * u_scale
    vv[nx + n_road + na] = 1.0
    for c in range(chk.size):
        chk[c] = dest[n_out + c, v]
    contact_kernel._walk(vv, road, mode[v], chk, True, tail_x, tail_mu, psub, mu, flags, gmap, mugrid,
                         cp[C_GRID], h, cp[C_DAMPED] != 0, nx, nr, xe, z, buf, xs, here)
    # The end point z = [x, r, r_rate, u, 1], its mode's outputs, then out = G [x, y, r, speed, 1].
    contact_kernel._point(z, xe, road[S], road[S - 1], road[S], h, vv[nx + n_road:], nx, nr)
    m = contact_kernel._mode(mu, z)
    contact_kernel._matvec(outs[m], z, y)
    ny = y.size
    g[:nx] = xe
    g[nx:nx + ny] = y
    for k in range(nr):
        g[nx + ny + k] = road[S, k]
    g[nx + ny + nr] = src[front - 2, v]
    g[nx + ny + nr + 1] = src[front - 1, v]
    for r in range(n_out):
        acc = 0.0
        for q in range(gptr[r], gptr[r + 1]):
            acc += gvals[q] * g[gcols[q]]
        dest[r, v] = acc
    mode[v] = m


def _plant_block(v0, v1, src, dest, cp, h, u_scale, ptr, cols, vals, M, mode, reduce, gptr, gcols, gvals,
                 tail_x, tail_mu, psub, mu, flags, gmap, mugrid, outs):
    """The contact plant's step of vehicles ``v0:v1``; returns how many are in flight after it."""
    n_out, points = cp[C_NOUT], cp[C_POINTS]
    nt, nz = mu.shape
    step_kernel._product(ptr, cols, vals, src, dest, v0, v1)
    nin = M.shape[2]
    for v in range(v0, v1):  # a vehicle in flight: its mode's map
        m = mode[v]
        if m != 0:
            for r in range(M.shape[1]):
                acc = 0.0
                for c in range(nin):
                    acc += M[m, r, c] * src[c, v]
                dest[r, v] = acc
    bad = np.empty(v1 - v0, dtype=np.int64)
    n_bad = step_kernel._mode_rows(dest, n_out, mode, flags, points, np.empty(v1 - v0), bad, v0, v1)
    nv = tail_x.shape[-1]
    vv, road, chk = np.empty(nv), np.empty((reduce.shape[0] // cp[C_NR], cp[C_NR])), np.empty(nt * points)
    z, buf, xs, xe = np.empty(nz), np.empty(nz), np.empty(cp[C_NX]), np.empty(cp[C_NX])
    y = np.empty(outs.shape[1])
    g = np.empty(cp[C_NX] + outs.shape[1] + cp[C_NR] + 2)
    here = np.empty(cp[C_NR])
    for k in range(n_bad):
        _restep(bad[k], src, dest, cp, h, u_scale, mode, reduce, gptr, gcols, gvals, tail_x, tail_mu, psub,
                mu, flags, gmap, mugrid, outs, vv, road, chk, z, buf, xs, xe, y, g, here)
    n_flight = 0
    for v in range(v0, v1):
        n_flight += mode[v] != 0
    return n_flight


def _finish(ip, fp, out, W, obs_rows, obs_low, obs_high, rec_rows, sq_rows, defl_rows, force_rows,
            vel_rows, first_tick, end_tick, active, quad, reward, term_pen, lift_pen, terminated,
            truncated, record, squares, fourth, max_abs, power, obs, ended, ptr, cols, vals, src, dest,
            cp, h, u_scale, M, mode, reduce, gptr, gcols, gvals, tail_x, tail_mu, psub, mu, flags, gmap,
            mugrid, outs):
    """:func:`.step_kernel.finish` with the contact plant's step of each block first (``dest``:
    the output block ``out`` then the ``mu`` rows). Returns (episodes ended among the
    ``active``, in ``ended``; vehicles at a limit; vehicles in flight after the step)."""
    n = out.shape[1]
    B = step_kernel.BLOCK
    n_blocks = (n + B - 1) // B
    counts = np.zeros((n_blocks, 3), dtype=np.int64)
    if n <= B:  # one block: no threads to wake
        counts[0, 2] = _plant_block(0, n, src, dest, cp, h, u_scale, ptr, cols, vals, M, mode, reduce, gptr,
                                    gcols, gvals, tail_x, tail_mu, psub, mu, flags, gmap, mugrid, outs)
        counts[0, 0], counts[0, 1] = step_kernel._block(
            ip, fp, out, W, obs_rows, obs_low, obs_high, rec_rows, sq_rows, defl_rows, force_rows,
            vel_rows, first_tick, end_tick, active, quad, reward, term_pen, lift_pen, terminated,
            truncated, record, squares, fourth, max_abs, power, obs, ended, 0)
        return counts[0, 0], counts[0, 1], counts[0, 2]
    for c in prange(n_blocks):
        v0 = c * B
        counts[c, 2] = _plant_block(v0, min(n, v0 + B), src, dest, cp, h, u_scale, ptr, cols, vals, M, mode,
                                    reduce, gptr, gcols, gvals, tail_x, tail_mu, psub, mu, flags, gmap,
                                    mugrid, outs)
        counts[c, 0], counts[c, 1] = step_kernel._block(
            ip, fp, out, W, obs_rows, obs_low, obs_high, rec_rows, sq_rows, defl_rows, force_rows,
            vel_rows, first_tick, end_tick, active, quad, reward, term_pen, lift_pen, terminated,
            truncated, record, squares, fourth, max_abs, power, obs, ended, v0)
    n_ended, n_hit = step_kernel._compact(counts, ended)
    return n_ended, n_hit, counts[:, 2].sum()


if step_kernel.AVAILABLE:
    _restep = njit(cache=True)(_restep)
    _plant_block = njit(cache=True)(_plant_block)
    finish = njit(cache=True, parallel=True)(_finish)
else:
    finish = None
