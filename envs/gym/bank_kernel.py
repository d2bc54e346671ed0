"""Compiled row copy of the road bank reader (:meth:`.bank_reader.BankReader._copy`).

Every :data:`~.bank_reader.CHUNK` steps the reader copies, per vehicle, the bank points its
next steps read into a row per stream, and for a wheel between grid points (the half car's
rear wheel) interpolates them there, ``z0 (1 - t) + z1 t``. In numpy that is a pass per
stream over every vehicle's row, and the interpolation three more over a temporary (the
half car's read took 0.48-0.52 ms a step with the numpy copy, 0.20-0.36 ms compiled, 4096
vehicles, load ~3); compiled with numba it is one pass per vehicle, whose streams read the
same few cache lines of the bank. Same points and the same
operations in the same order, so equal to the numpy copy bit for bit (tested). Without numba
installed (``pip install suspension-gym[fast]``) the numpy copy runs.
"""

from __future__ import annotations

try:
    from numba import njit
except ImportError:  # the numpy copy runs instead
    njit = None

AVAILABLE = njit is not None
"""Whether numba is installed, so that :func:`copy_rows` is compiled."""


def _copy_rows(flat, k0, rows, first, keep, frac, exact, bufs):
    """For vehicle ``i = rows[b]`` and stream ``s``, from ``p = k0[b] + first[s, i]``:
    ``bufs[s, i, j] = flat[p + j]`` (an exact stream) or
    ``flat[p + j] keep[s, i] + flat[p + j + 1] frac[s, i]``."""
    n_streams, _, width = bufs.shape
    for b in range(rows.shape[0]):
        i = rows[b]
        for s in range(n_streams):
            p = k0[b] + first[s, i]
            if exact[s]:
                for j in range(width):
                    bufs[s, i, j] = flat[p + j]
            else:
                k = keep[s, i]
                t = frac[s, i]
                for j in range(width):
                    bufs[s, i, j] = flat[p + j] * k + flat[p + j + 1] * t


copy_rows = njit(cache=True)(_copy_rows) if AVAILABLE else None
