"""Compiled row copy and read of the road bank reader (:class:`.bank_reader.BankReader`).

Every :data:`~.bank_reader.CHUNK` steps the reader copies, per vehicle, the bank points its
next steps read into a row per stream, and for a wheel between grid points (the half car's
rear wheel) interpolates them there, ``z0 (1 - t) + z1 t``. In numpy that is a pass per
stream over every vehicle's row, and the interpolation three more over a temporary (the
half car's read took 0.48-0.52 ms a step with the numpy copy, 0.20-0.36 ms compiled, 4096
vehicles, load ~3); compiled with numba it is one pass per group of vehicles, whose streams read
the same few cache lines of the bank. Same points and the same
operations in the same order, so equal to the numpy copy bit for bit (tested). Each step's
read of the rows (row copies of the time-major buffer) and the obstacle patches of the vehicles that reach
theirs are compiled too (0.08-0.2 ms a step of fancy indexing in numpy where a tenth of the
vehicles have an obstacle placed), equal to the numpy read bit for bit. The chunk's copy,
the step's read and the side buffer's read run on numba's threads, over parts of the
vehicles (half car, 4096 vehicles, one thread -> two: the copy 3.3 -> 1.5 ms a chunk, the side read
0.12 -> 0.07 ms a step); each sample is written once, by the same operations. Without numba
installed (``pip install suspension-gym[fast]``) the numpy copy runs.
"""

from __future__ import annotations

import numpy as np

try:
    from numba import njit, prange
except ImportError:  # the numpy copy runs instead
    njit, prange = None, range

AVAILABLE = njit is not None
"""Whether numba is installed, so that :func:`copy_rows` is compiled."""

if AVAILABLE:
    import llvmlite.binding
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    # LLVM names the intrinsic by its pointer type: opaque pointers from LLVM 17 on (the older
    # name compiles there too, upgraded by LLVM; checked with LLVM 22).
    _PREFETCH = "llvm.prefetch.p0" if llvmlite.binding.llvm_version_info[0] >= 17 else "llvm.prefetch.p0i8"

    @intrinsic
    def prefetch(typingctx, array, index):
        """Ask the cache for the line of ``array[index]`` (1-D), to read soon: no effect on
        the results, and no fault past the end."""
        def codegen(context, builder, signature, args):
            aryty = signature.args[0]
            ary = context.make_array(aryty)(context, builder, args[0])
            ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]])
            i8p, i32 = ir.IntType(8).as_pointer(), ir.IntType(32)
            fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
            fn = cgutils.get_or_insert_function(builder.module, fnty, _PREFETCH)
            builder.call(fn, [builder.bitcast(ptr, i8p), ir.Constant(i32, 0), ir.Constant(i32, 3),
                              ir.Constant(i32, 1)])  # read, keep in all levels, data
            return context.get_dummy_value()

        return types.void(array, index), codegen
else:
    def prefetch(array, index):
        """No-op without numba (the kernels are not compiled then)."""

_LINE = 8
"""Doubles per cache line."""


GROUP = 8
"""Vehicles copied side by side: their runs of bank points are read together, so that the
memory fetches of one vehicle's run overlap those of the others (one run at a time waited on
each vehicle's first cache lines: 1.4 ms a chunk of 4096 quarter cars, 0.5-0.7 ms in groups
of 64 on an idle machine), and the next group's runs are prefetched meanwhile. With the
prefetch a small group is best (one process, load ~2.8, chunk of 4096 vehicles: quarter car
1.8-2.4 ms in groups of 64 without it, 1.0-1.1 with it in groups of 4, 0.74-1.14 in groups
of 8, 1.3-1.9 in groups of 64; half car 4.5-5.4, 3.5-4.4, 2.4-3.1, 4.5; a reset's 84 half
cars into the side buffer 51-88 us without, 31-54 us prefetched 8 ahead)."""


SEGMENTS = 8
"""Parts the compiled copy and read split the vehicles into, shared out over numba's threads
(a vehicle's samples do not depend on them)."""

SERIAL = 512
"""Up to this many vehicles a copy or read runs on the calling thread alone: waking the
others costs more than they save (a single env's chunk copy, a small vector env's read)."""


def _copy_rows(flat, k0, rows, first, keep, frac, exact, bufs):
    """For vehicle ``i = rows[b]`` and stream ``s``, from ``p = k0[b] + first[s, i]``:
    ``bufs[s, j, i] = flat[p + j]`` (an exact stream) or
    ``flat[p + j] keep[s, i] + flat[p + j + 1] frac[s, i]``, in groups of :data:`GROUP`
    vehicles, the :data:`SEGMENTS` parts of ``rows`` in parallel."""
    m = rows.shape[0]
    if m <= SERIAL:
        _copy_part(flat, k0, rows, first, keep, frac, exact, bufs, 0, m)
        return
    part = -(-m // (SEGMENTS * GROUP)) * GROUP
    for seg in prange(SEGMENTS):
        lo = seg * part
        if lo < m:
            _copy_part(flat, k0, rows, first, keep, frac, exact, bufs, lo, min(m, lo + part))


def _copy_part(flat, k0, rows, first, keep, frac, exact, bufs, lo, m):
    """:func:`_copy_rows` of ``rows[lo:m]``."""
    n_streams, width, _ = bufs.shape
    p = np.empty(GROUP, dtype=np.int64)
    kk, tt = np.empty(GROUP), np.empty(GROUP)
    for b0 in range(lo, m, GROUP):
        g = min(GROUP, m - b0)
        for b in range(b0 + GROUP, min(b0 + 2 * GROUP, m)):  # the next group's runs, meanwhile
            i = rows[b]
            for s in range(n_streams):
                q = k0[b] + first[s, i]
                for j in range(0, width + _LINE, _LINE):
                    prefetch(flat, q + j)
        for s in range(n_streams):
            for b in range(g):
                i = rows[b0 + b]
                p[b] = k0[b0 + b] + first[s, i]
                kk[b], tt[b] = keep[s, i], frac[s, i]
            dest = bufs[s]
            if exact[s]:
                for j in range(width):
                    row = dest[j]
                    for b in range(g):
                        row[rows[b0 + b]] = flat[p[b] + j]
            else:
                for j in range(width):
                    row = dest[j]
                    for b in range(g):
                        q = p[b] + j
                        row[rows[b0 + b]] = flat[q] * kk[b] + flat[q + 1] * tt[b]


def _read_rows(bufs, k, plan, dest):
    """A step's samples from the row buffers: for each stream ``(start, step, s, p)`` of
    ``plan``, ``dest[start + j step] = bufs[s, k + j]`` for ``j < p`` (rows over the vehicles;
    the :data:`SEGMENTS` parts of them in parallel)."""
    n = dest.shape[1]
    if n <= SERIAL:
        _read_part(bufs, k, plan, dest, 0, n)
        return
    part = -(-n // (SEGMENTS * _LINE)) * _LINE
    for seg in prange(SEGMENTS):
        lo = seg * part
        _read_part(bufs, k, plan, dest, lo, min(n, lo + part))


def _read_part(bufs, k, plan, dest, lo, hi):
    """:func:`_read_rows` of the vehicles ``lo`` to ``hi``."""
    for q in range(plan.shape[0]):
        start, step, s, p = plan[q, 0], plan[q, 1], plan[q, 2], plan[q, 3]
        for j in range(p):
            src, row = bufs[s, k + j], dest[start + j * step]
            for i in range(lo, hi):
                row[i] = src[i]


def _copy_side(flat, k0, rows, first, keep, frac, exact, side, slot0):
    """:func:`_copy_rows` of a reset's vehicles ``rows`` into the vehicle-major side buffer,
    ``side[s, slot0 + b, j]``: a vehicle's samples are a run of a few cache lines there, where
    a column of the time-major buffer is a cache line per sample."""
    n_streams, _, width = side.shape
    for b in range(min(rows.shape[0], GROUP)):  # the first runs, then each one a group ahead
        for s in range(n_streams):
            q = k0[b] + first[s, rows[b]]
            for j in range(0, width + _LINE, _LINE):
                prefetch(flat, q + j)
    for b in range(rows.shape[0]):
        i, m = rows[b], slot0 + b
        if b + GROUP < rows.shape[0]:
            for s in range(n_streams):
                q = k0[b + GROUP] + first[s, rows[b + GROUP]]
                for j in range(0, width + _LINE, _LINE):
                    prefetch(flat, q + j)
        for s in range(n_streams):
            p = k0[b] + first[s, i]
            row = side[s, m]
            if exact[s]:
                for j in range(width):
                    row[j] = flat[p + j]
            else:
                kk, tt = keep[s, i], frac[s, i]
                for j in range(width):
                    q = p + j
                    row[j] = flat[q] * kk + flat[q + 1] * tt


def _read_side(side, k, plan, fresh, count, dest, last):
    """Overwrite the columns of the vehicles reset during the chunk, ``fresh[m]`` for
    ``m < count`` in the order of their resets, with their samples in the side buffer (as
    :func:`_read_rows`), in parallel: a vehicle reset twice has two slots, and only the later
    one (found first, into the work row ``last``) is its own."""
    if count <= SERIAL // 8:  # in order: the later slot writes last
        for m in range(count):
            _read_slot(side, k, plan, fresh, m, dest)
        return
    for m in range(count):
        last[fresh[m]] = m
    for m in prange(count):
        if last[fresh[m]] == m:
            _read_slot(side, k, plan, fresh, m, dest)


def _read_slot(side, k, plan, fresh, m, dest):
    """:func:`_read_side` of slot ``m``."""
    i = fresh[m]
    for q in range(plan.shape[0]):
        start, step, s, p = plan[q, 0], plan[q, 1], plan[q, 2], plan[q, 3]
        row = side[s, m]
        for j in range(p):
            dest[start + j * step, i] = row[k + j]


def _unready(on, off, ready, tick, todo):
    """Vehicles whose obstacle a window reaches at ``tick`` and whose patch is not made yet,
    into ``todo``; returns their number."""
    m = 0
    for i in range(on.size):
        if on[i] <= tick and off[i] >= tick and not ready[i]:
            todo[m] = i
            m += 1
    return m


def _add_patches(dest, tick, on, off, t0, steps, w0, g0, patch, whole, frac, exact):
    """Add to one channel's rows ``dest`` (w, n) the obstacle patches of the vehicles whose
    windows reach them at ``tick``, as :meth:`.bank_reader.BankReader._add_obstacles` does:
    patch column ``clip(local + whole, 0, last)`` (``whole`` (w, 1) for an exact channel), or
    for a fractional one ``p0 (1 - t) + p1 t`` of that column and the next."""
    last = patch.shape[1] - 1
    shared = whole.shape[1] == 1
    for i in range(on.size):
        if not (on[i] <= tick and off[i] >= tick):
            continue
        local = min(tick - t0[i], steps) * w0 - g0[i] + 1
        for j in range(dest.shape[0]):
            a = local + (whole[j, 0] if shared else whole[j, i])
            j0 = min(max(a, 0), last)
            if exact:
                dest[j, i] += patch[i, j0]
            else:
                t = frac[j, i]
                j1 = min(max(a + 1, 0), last)
                dest[j, i] += patch[i, j0] * (1.0 - t) + patch[i, j1] * t


_PCG64 = np.random.PCG64  # the bit generator of Gymnasium's seeding (seeding.np_random)
_uniform_fill = None


def uniforms(rngs: list, k: int) -> np.ndarray | None:
    """``rng.random(k)`` of every generator of ``rngs``, as rows (M, k), in one compiled pass:
    the same numbers (PCG64's own ``next_double``, which ``Generator.random`` calls), and each
    generator's state advanced as that call advances it; None where numba is missing or a
    generator is not PCG64 (the caller draws in Python). A call from Python costs about 1.4 us
    a generator (load ~3), this about 0.2 us; compiled at the first call (about 0.6 s: a
    function pointer is a constant of the code, which numba does not cache)."""
    if not AVAILABLE:
        return None
    addrs = np.empty(len(rngs), dtype=np.uint64)
    for j, rng in enumerate(rngs):
        bits = rng.bit_generator
        if type(bits) is not _PCG64:
            return None
        addrs[j] = bits.ctypes.state_address
    return uniforms_at(addrs, k)


def uniforms_at(addrs: np.ndarray, k: int) -> np.ndarray:
    """:func:`uniforms` of the PCG64 states at addresses ``addrs`` (uint64, ``ctypes.state_address``;
    the caller keeps their generators alive)."""
    global _uniform_fill
    if _uniform_fill is None:
        next_double = _PCG64().ctypes.next_double  # one C function for every PCG64

        def fill(addrs, out):
            for i in range(out.shape[0]):
                for j in range(out.shape[1]):
                    out[i, j] = next_double(addrs[i])

        _uniform_fill = njit(fill)
    out = np.empty((addrs.size, k))
    _uniform_fill(addrs, out)
    return out


if AVAILABLE:
    _copy_part = njit(cache=True)(_copy_part)
    _read_part = njit(cache=True)(_read_part)
    _read_slot = njit(cache=True)(_read_slot)
    copy_rows = njit(cache=True, parallel=True)(_copy_rows)
    read_rows = njit(cache=True, parallel=True)(_read_rows)
    copy_side = njit(cache=True)(_copy_side)
    read_side = njit(cache=True, parallel=True)(_read_side)
    unready = njit(cache=True)(_unready)
    add_patches = njit(cache=True)(_add_patches)
else:
    copy_rows = read_rows = copy_side = read_side = unready = add_patches = None
