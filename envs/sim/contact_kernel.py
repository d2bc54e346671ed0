"""Compiled re-step of the vehicles whose contact mode changes (:meth:`.contact.ContactModes.step`).

The numpy step advances the mode-changing vehicles of a batch together, but each pass over
them (a jump to the next change, a walk through its substep) is some twenty small array
operations, and a step needs two to four passes: about 1.8 ms a control step however few
vehicles change mode (60 of 4096 on ``QuarterCar-v1``'s default road), against 0.3 ms for
the exact product of the whole batch. Compiled with numba, the same walk vehicle by vehicle
costs microseconds. It takes the same maps and makes the same decisions in the same order
(mode from the sign of ``mu``, first check point and first grid time past a change), so it
agrees with the numpy step to rounding (tested). Without numba installed
(``pip install suspension-gym[fast]``) the numpy step runs.
"""

from __future__ import annotations

import numpy as np

try:
    from numba import njit
except ImportError:  # the numpy step runs instead
    njit = None

AVAILABLE = njit is not None
"""Whether numba is installed, so that :func:`step_vehicles` is compiled."""


def _matvec(A, v, out):
    """``out[:] = A @ v`` for a small C-contiguous ``A``."""
    for r in range(A.shape[0]):
        acc = 0.0
        for c in range(A.shape[1]):
            acc += A[r, c] * v[c]
        out[r] = acc


def _mode(mu, z):
    """The contact mode ``mu`` gives at ``z``: bit ``k`` set while tyre ``k`` is in flight."""
    m = 0
    for k in range(mu.shape[0]):
        acc = 0.0
        for c in range(mu.shape[1]):
            acc += mu[k, c] * z[c]
        if acc < 0.0:
            m |= 1 << k
    return m


def _point(z, x, r, r0, r1, h, tail, nx, nr):
    """``z = [x, r, (r1 - r0) / h, tail]`` (a point's state, road height, the substep's road
    rate, u and 1), in place: the walk allocates nothing."""
    for k in range(nx):
        z[k] = x[k]
    for k in range(nr):
        z[nx + k] = r[k]
        z[nx + nr + k] = (r1[k] - r0[k]) / h
    for k in range(tail.shape[0]):
        z[nx + 2 * nr + k] = tail[k]


def _substep(x, r0, r1, tail, changing, mu, flags, gmap, mugrid, F, h, nx, nr, z, buf, here):
    """:meth:`.contact.ContactModes._substep` for one vehicle; ``changing < 0``: not known.
    ``here``: work row (n_road), the road height at the vehicle's current time."""
    nt = mu.shape[0]
    here[:] = r0
    s = 0
    while True:
        _point(z, x, here, r0, r1, h, tail, nx, nr)
        rem = F - s
        if changing >= 0:
            m = changing
            changing = -1
        else:
            m = _mode(mu, z)
            _matvec(gmap[m * (F + 1) + rem], z, x)
            _point(buf, x, r1, r0, r1, h, tail, nx, nr)
            if _mode(mu, buf) == m:
                return x
        q = rem
        found = False
        for qq in range(1, rem + 1):
            for t in range(nt):
                acc = 0.0
                row = mugrid[m, qq * nt + t]
                for c in range(z.shape[0]):
                    acc += row[c] * z[c]
                if (acc < 0.0) != flags[m, t]:
                    found = True
                    break
            if found:
                q = qq
                break
        _matvec(gmap[m * (F + 1) + q], z, x)
        s += q
        for k in range(nr):  # as r0 + rate * (s * (h / F)), rate = (r1 - r0) / h
            here[k] = r0[k] + (r1[k] - r0[k]) / h * (s * (h / F))
        if s >= F:
            return x


def _walk(vv, road, m0, chk, use_checks, tail_x, tail_mu, psub, mu, flags, gmap, mugrid, F, h, damped,
          nx, nr, x_end, z, buf, xs, here):
    """One vehicle's end state into ``x_end`` (the loop of :meth:`.contact.ContactModes.step`):
    ``vv = [x, road samples, u, 1]`` (its ``x`` part is overwritten), ``road`` (S + 1, n_road);
    with ``use_checks``, ``m0`` is its mode at the start and ``chk`` holds ``mu`` at the check
    points of the whole step in that mode. ``z``, ``buf``, ``xs``, ``here``: work rows."""
    S = road.shape[0] - 1
    nt = mu.shape[0]
    P = psub.shape[0]
    tail = vv[nx + (S + 1) * nr:]  # u and 1: the walk writes only the state part of vv
    j = 0
    first = use_checks
    while True:
        if first:
            m = m0
            first = False
        else:
            _point(z, vv, road[j], road[j], road[j + 1], h, tail, nx, nr)
            m = _mode(mu, z)
            _matvec(tail_mu[m, j], vv, chk)
        hit = -1
        for p in range(P):
            if psub[p] < j:
                continue
            for t in range(nt):
                if (chk[t * P + p] < 0.0) != flags[m, t]:
                    hit = p
                    break
            if hit >= 0:
                break
        if hit < 0:
            _matvec(tail_x[m, j, S], vv, x_end)
            return
        sub = psub[hit]
        _matvec(tail_x[m, j, sub], vv, xs)
        x = _substep(xs, road[sub], road[sub + 1], tail, -1 if damped else m,
                     mu, flags, gmap, mugrid, F, h, nx, nr, z, buf, here)
        vv[:nx] = x
        j = sub + 1
        if j >= S:
            x_end[:] = x
            return


def _step_vehicles(v, road, mode0, checks, use_checks, tail_x, tail_mu, psub, mu, flags, gmap, mugrid,
                   F, h, damped, nx, nr):
    """End states (M, nx) of :meth:`.contact.ContactModes.step`, vehicle by vehicle."""
    M, nv = v.shape
    nt, nz = mu.shape
    x_end = np.empty((M, nx))
    vv = np.empty(nv)
    z = np.empty(nz)
    buf = np.empty(nz)
    chk = np.empty(nt * psub.shape[0])
    xs = np.empty(nx)
    here = np.empty(nr)
    for i in range(M):
        vv[:] = v[i]
        if use_checks:
            chk[:] = checks[i]
        _walk(vv, road[i], mode0[i], chk, use_checks, tail_x, tail_mu, psub, mu, flags, gmap, mugrid,
              F, h, damped, nx, nr, x_end[i], z, buf, xs, here)
    return x_end


if AVAILABLE:
    _matvec = njit(cache=True)(_matvec)
    _mode = njit(cache=True)(_mode)
    _point = njit(cache=True)(_point)
    _substep = njit(cache=True)(_substep)
    _walk = njit(cache=True)(_walk)
    step_vehicles = njit(cache=True)(_step_vehicles)
else:
    step_vehicles = None
