"""The two ways a batch of vehicles is advanced by one control step.

Both fill the same output block (:mod:`.layout`) from the same :class:`Simulator`:

* :class:`LinearPlant` - models without nonlinear effects, delays or slew limits: the
  simulator's exact lifted map composed with the output layout, one matrix product per
  step for the whole batch (``out = M @ [x, road window, u, speed, 1]``).
* :class:`SimulatorPlant` - anything else: :meth:`Simulator.step` (RK4 with the effects,
  the delay line, rate limits) followed by ``out = G @ g``.

With domain randomisation each vehicle has its own simulator, and the linear path stacks
the per-vehicle maps.
"""

from __future__ import annotations

import os

import numpy as np

from ..sim.simulator import SimState, Simulator
from .assembly import Assembly
from .layout import Layout, fast_map

# OpenBLAS runs a product on all cores once m * n * k exceeds 65536 * 4; on a loaded 2-core
# machine its spinning threads made a (30 x 26) @ (26 x 4096) product take 2-20 ms instead of
# 0.1-0.3 ms. Feature-major products are therefore split into column blocks under that size
# (the resets' equilibrium products too: OpenBLAS's threads, left spinning after a product of
# the first reset's 4096 vehicles, held up the compiled step's own threads, 5-16 ms steps).
_BLAS_SINGLE_THREAD = 65536 * 4


def _blas_threads_env() -> str | None:
    """The thread count OpenBLAS takes from the environment at start (None: not set)."""
    for name in ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS"):
        value = os.environ.get(name)
        if value:
            return value.strip()
    return None


_ONE_THREAD = _blas_threads_env() == "1"
"""BLAS runs on one thread (``OMP_NUM_THREADS=1``, ...): a product is then one call, not
column blocks (10-15 % faster at N=4096: 178 vs 202 us for the quarter car, 529 vs 617 us
for the half car's leading block; the same results, tested)."""


def matmul_columns(A: np.ndarray, B: np.ndarray, out: np.ndarray) -> np.ndarray:
    """``out[:] = A @ B`` in column blocks small enough for single-threaded BLAS (one call
    where BLAS has one thread)."""
    n = B.shape[1]
    if n <= 64 or _ONE_THREAD:
        return np.matmul(A, B, out=out)
    step = max(64, (_BLAS_SINGLE_THREAD // max(1, A.shape[0] * A.shape[1])) // 64 * 64)
    if n <= step:
        return np.matmul(A, B, out=out)
    for i in range(0, n, step):
        np.matmul(A, B[:, i:i + step], out=out[:, i:i + step])
    return out


def sparse_rows(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``M`` in compressed sparse rows: (row starts, columns, values), zeros left out."""
    rows, cols = np.nonzero(M)
    ptr = np.zeros(M.shape[0] + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=M.shape[0]), out=ptr[1:])
    return ptr, cols.astype(np.int64), np.ascontiguousarray(M[rows, cols], dtype=float)


def trailing_split(M: np.ndarray) -> tuple[int, list[slice]] | None:
    """``(c, runs)`` such that ``M[:, c:]`` is zero outside the row runs ``runs``, where that
    saves at least a sixth of a product's multiplications, else None.

    The lifted map's last columns are the comfort filters' states, which only the filters
    and the weighted accelerations read: ``M @ v`` is then ``M[:, :c] @ v[:c]`` plus
    ``M[runs, c:] @ v[c:]`` on those rows.
    """
    rows, cols = M.shape
    best, full = None, rows * cols
    for c in range(1, cols):
        hit = np.flatnonzero(np.any(M[:, c:] != 0.0, axis=1))
        cost = rows * c + hit.size * (cols - c)
        if best is None or cost < best[0]:
            best = (cost, c, hit)
    if best is None or best[0] > full * 5 // 6:
        return None
    _, c, hit = best
    runs, start = [], None
    for k, r in enumerate(hit):
        if start is None:
            start = r
        if k + 1 == hit.size or hit[k + 1] != r + 1:
            runs.append(slice(int(start), int(r) + 1))
            start = None
    return c, runs


def initial_block(sim: Simulator, layout: Layout, r0: np.ndarray, speed: np.ndarray
                  ) -> tuple[SimState, np.ndarray]:
    """Equilibrium state over road heights ``r0`` (M, n_road) and its output block (n_out, M)."""
    state = sim.equilibrium_state(r0)
    m, na = r0.shape[0], sim.model.n_actuators
    y = sim.outputs(state.x, r0, np.zeros_like(r0), np.zeros((m, na)))
    g = np.vstack([state.x.T, y.T, r0.T, speed[None, :], np.ones((1, m))])
    return state, layout.G @ g


def road_reduction(substeps: int, rates: tuple[int, ...]) -> np.ndarray:
    """Map from stored road samples to the ``(S + 1) n_road`` window of the lifted step.

    Channel ``c`` stores a sample every ``rates[c]`` physics steps and the road is linear
    in between, so full-rate sample ``j = q a + b`` is ``(1 - b/q) s_a + (b/q) s_{a+1}``.
    Rows: the lifted map's sample-major order; columns: channel 0's samples, channel 1's, ...
    """
    nr, S = len(rates), substeps
    sizes = [S // q + 1 for q in rates]
    P = np.zeros(((S + 1) * nr, sum(sizes)))
    start = 0
    for c, q in enumerate(rates):
        for j in range(S + 1):
            a, b = divmod(j, q)
            P[j * nr + c, start + a] += 1.0 - b / q
            if b:
                P[j * nr + c, start + a + 1] += b / q
        start += sizes[c]
    return P


def equilibrium_map(sim: Simulator, layout: Layout) -> np.ndarray:
    """``E`` with ``block = E @ [r0; speed; 1]`` for linear dynamics (see :func:`initial_block`).

    The equilibrium and its outputs are affine in the road heights and the speed, so the map
    comes from the simulator's own equilibrium once instead of a linear solve per reset.
    """
    nr = layout.nr
    zero = np.zeros((1, nr))
    base = initial_block(sim, layout, zero, np.zeros(1))[1]
    unit = [initial_block(sim, layout, np.eye(nr)[k:k + 1], np.zeros(1))[1] - base for k in range(nr)]
    speed = initial_block(sim, layout, zero, np.ones(1))[1] - base
    return np.hstack([*unit, speed, base])


class LinearPlant:
    """Exact linear step on two alternating feature-major buffers.

    A buffer holds ``[road window, u, speed, 1]`` rows and then the output block, whose first
    rows are the state: the input of a step is a buffer's leading ``nin`` rows (with the
    state from the previous step in place) and its output goes to the other buffer, so no
    state is copied back. :attr:`out` is always the current output block (n_out, N).
    """

    def __init__(self, asm: Assembly, layout: Layout, n: int, u_scale: float,
                 per_vehicle: bool = False, rates: tuple[int, ...] | None = None) -> None:
        self.layout = layout
        self.u_scale = u_scale
        S = asm.sim.substeps
        self.rates = rates or (1,) * layout.nr
        self._reduce = road_reduction(S, self.rates)
        self._sizes = [S // q + 1 for q in self.rates]
        self.nx, self.nw = layout.nx, sum(self._sizes)
        self.na = asm.model.n_actuators
        self.front = self.nw + self.na + 2
        self.nin = self.front + self.nx
        M = self._map(asm)
        self.M = np.repeat(M[None], n, axis=0) if per_vehicle else M
        # A batch skips the zero block of the filter-state columns (see trailing_split).
        split = trailing_split(M) if n > 64 and not per_vehicle else None
        self._split = None
        if split is not None:
            c, runs = split
            tails = [(r, np.ascontiguousarray(M[r, c:]), np.empty((r.stop - r.start, n))) for r in runs]
            self._split = (c, np.ascontiguousarray(M[:, :c]), tails)
        self._bufs = [np.zeros((self.front + layout.n_out, n)) for _ in range(2)]
        for b in self._bufs:
            b[self.front - 1] = 1.0
        self._cur = 0
        self.out = self._bufs[0][self.front:]
        self._vec = self._vector_views()

    def _vector_views(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]] | None:
        """One vehicle, one map: per buffer the 1-D (input, output, actuator) views, so a step
        is a matrix-vector product (``M.dot`` into a view takes 0.6 us, ``matmul`` 1.4 us)."""
        if self._bufs[0].shape[1] != 1 or self.M.ndim != 2:
            return None
        nw = self.nw
        return [(b[:self.nin, 0], b[self.front:, 0], b[nw:nw + self.na, 0]) for b in self._bufs]

    def _map(self, asm: Assembly) -> np.ndarray:
        """:func:`fast_map` with columns reordered to ``[window, u, speed, 1, x]``."""
        M = fast_map(asm, self.layout, self.u_scale)
        nx, nw_full = self.nx, self._reduce.shape[0]
        road = M[:, nx:nx + nw_full] @ self._reduce
        return np.ascontiguousarray(np.concatenate([road, M[:, nx + nw_full:], M[:, :nx]], axis=1))

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["out"]  # a view of the current buffer; a pickle would copy it apart
        del state["_vec"]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.out = self._bufs[self._cur][self.front:]
        self._vec = self._vector_views()

    @property
    def window(self) -> np.ndarray:
        """(n_window, N) rows where the next step's road samples go (see ``RoadRing.read``)."""
        return self._bufs[self._cur][:self.nw]

    def step(self, u: np.ndarray) -> None:
        """Advance with the samples in :attr:`window` and ``u`` (n_act, N) in units of ``u_scale``."""
        if self._vec is not None:
            vin, _, act = self._vec[self._cur]
            act[:] = u[:, 0]
            self.M.dot(vin, out=self._vec[1 - self._cur][1])
            self._cur = 1 - self._cur
            self.out = self._bufs[self._cur][self.front:]
            return
        src, out = self.operands(u)
        if self._split is not None:
            c, head, tails = self._split
            matmul_columns(head, src[:c], out)
            for rows, block, tmp in tails:
                matmul_columns(block, src[c:], tmp)
                out[rows] += tmp
        elif self.M.ndim == 2:
            if src.shape[1] <= 64:
                np.matmul(self.M, src, out=out)
            else:
                matmul_columns(self.M, src, out)
        else:
            out[:] = np.matmul(self.M, src.T[:, :, None])[:, :, 0].T
        self.swap()

    def operands(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Place ``u`` in the current buffer; return (the step's input rows, the output block
        it writes), for :meth:`step` or a step done elsewhere (the compiled kernel), followed
        by :meth:`swap`."""
        cur = self._bufs[self._cur]
        nw = self.nw
        cur[nw:nw + self.na] = u
        return cur[:self.nin], self._bufs[1 - self._cur][self.front:]

    def swap(self) -> None:
        """Make the buffer the last step wrote the current one."""
        self._cur = 1 - self._cur
        self.out = self._bufs[self._cur][self.front:]

    def set_rows(self, cols, state: SimState, speed: np.ndarray, block: np.ndarray,
                 asm: Assembly | None = None) -> None:
        for b in self._bufs:
            b[self.front - 2, cols] = speed
        self.out[:, cols] = block
        if asm is not None:
            self.M[cols] = self._map(asm)


class SimulatorPlant:
    """:meth:`Simulator.step` on the batch (or per vehicle), then the output layout."""

    def __init__(self, asm: Assembly, layout: Layout, n: int, u_scale: float,
                 per_vehicle: bool = False, rates: tuple[int, ...] | None = None) -> None:
        if rates is not None and any(q != 1 for q in rates):
            raise ValueError("the simulator path needs the road at every physics step")
        self.layout = layout
        self.u_scale = u_scale
        self.sims: list[Simulator] | None = [asm.sim] * n if per_vehicle else None
        self.sim = asm.sim
        self.state = asm.sim.initial_state(n)
        self.window = np.zeros(((asm.sim.substeps + 1) * layout.nr, n))
        """Road samples of the next step, channel by channel (see ``RoadRing.read``)."""
        self.g = np.zeros((layout.n_g, n))
        self.g[-1] = 1.0
        self.out = np.zeros((layout.n_out, n))

    def step(self, u: np.ndarray) -> None:
        """Advance with the samples in :attr:`window` and ``u`` (n_act, N) in units of ``u_scale``."""
        lay = self.layout
        road = self.window.reshape(lay.nr, -1, self.window.shape[1]).transpose(2, 1, 0)  # (N, S+1, nr)
        force = (u * self.u_scale).T
        if self.sims is None:
            y = self.sim.step(self.state, road, force)
        else:
            y = np.empty((road.shape[0], lay.ny))
            for i, sim in enumerate(self.sims):
                one = self.state.take(slice(i, i + 1))
                y[i] = sim.step(one, road[i:i + 1], force[i:i + 1])[0]
                self.state.put(slice(i, i + 1), one)
        g = self.g
        g[:lay.nx] = self.state.x.T
        g[lay.nx:lay.nx + lay.ny] = y.T
        g[lay.nx + lay.ny:lay.nx + lay.ny + lay.nr] = road[:, -1].T
        matmul_columns(lay.G, g, self.out)

    def set_rows(self, cols, state: SimState, speed: np.ndarray, block: np.ndarray,
                 asm: Assembly | None = None) -> None:
        self.state.put(cols, state)
        self.g[-2, cols] = speed
        self.out[:, cols] = block
        if asm is not None:
            for i in np.atleast_1d(np.arange(len(self.sims))[cols]):
                self.sims[i] = asm.sim
