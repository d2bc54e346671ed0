"""The fast path with unilateral tyre contact: one exact lifted map per contact mode.

With ``tire_liftoff`` as the only nonlinear effect, contact and flight are each linear
(:mod:`suspension_gym.envs.sim.contact`), so :class:`ContactPlant` keeps, per contact mode,
the lifted map of :class:`~.plant.LinearPlant` (the mode with every tyre on the road *is*
LinearPlant's map) and, below the output block, rows of the tyres' switching function ``mu``
at every physics substep of the step. A step multiplies each vehicle's input by the map of
its mode (one product for the batch while every vehicle is on the road); a vehicle whose
``mu`` rows all agree with its mode is done, since its mode held over the whole step. Only a
vehicle in which some tyre's mode changes (or that ``mu`` disagrees with at a substep
boundary) is stepped again, from the start of the step, by
:meth:`~suspension_gym.envs.sim.contact.ContactModes.step`, which locates each change. With
numba the vector envs do all of this inside the compiled step (:mod:`.contact_step`, from
:meth:`ContactPlant.operands` and the kernel operands held here); :meth:`ContactPlant.step`
is the numpy path and the single env's.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..sim.contact import ContactModes
from ..sim.simulator import SimState
from . import contact_step, step_kernel
from .assembly import Assembly
from .layout import Layout
from .plant import LinearPlant, matmul_columns, road_reduction, sparse_rows, trailing_split


class ContactPlant:
    """Per-mode exact steps on two alternating feature-major buffers (as :class:`LinearPlant`).

    A buffer holds ``[road window, u, speed, 1]``, the output block, then the ``mu`` check
    rows; :attr:`out` is the current output block (n_out, N) and :attr:`mode` each
    vehicle's contact mode at the end of its last step (bit ``k`` set: tyre ``k`` in flight).
    """

    def __init__(self, asm: Assembly, layout: Layout, n: int, u_scale: float,
                 per_vehicle: bool = False, rates: tuple[int, ...] | None = None) -> None:
        if per_vehicle:
            raise ValueError("the contact plant has one vehicle model for the batch")
        modes: ContactModes = asm.contact
        self.modes = modes
        self.layout = layout
        self.u_scale = u_scale
        S = modes.substeps
        self.rates = rates or (1,) * layout.nr
        self._reduce = road_reduction(S, self.rates)
        self.nx, self.nw = layout.nx, self._reduce.shape[1]
        self.na = asm.model.n_actuators
        self.front = self.nw + self.na + 2
        self.nin = self.front + self.nx
        self.n_out = layout.n_out
        # The all-contact mode is LinearPlant's own map, over the linear part's simulator.
        linear = dataclasses.replace(asm, sim=asm.linear_sim, model=asm.linear_sim.model)
        contact = LinearPlant(linear, layout, 1, u_scale, rates=self.rates)
        maps = []
        for m in range(modes.n_modes):
            out, checks = self._mode_rows(m)
            maps.append(np.vstack([contact.M if m == 0 else out, checks]))
        self.M = np.ascontiguousarray(np.stack(maps))
        """(n_modes, n_out + n_checks, nin): per mode, the output block then ``mu`` rows."""
        self.n_checks = self.M.shape[1] - self.n_out
        self._points = self.n_checks // modes.n_tires
        # mu depends on the plant states, not the weighting filters after them: the check
        # rows of the batched product read the buffer rows up to the plant's last state.
        used = np.flatnonzero(np.any(self.M[:, self.n_out:] != 0, axis=(0, 1)))
        self._n_check_in = max(int(used.max()) + 1 if used.size else 0, self.front)
        self._M0 = np.ascontiguousarray(self.M[0, :self.n_out])
        self._C0 = np.ascontiguousarray(self.M[0, self.n_out:, :self._n_check_in])
        # A batch skips the zero block of the filter-state columns, as LinearPlant does.
        split = trailing_split(self._M0) if n > 64 else None
        self._split = None
        if split is not None:
            c, runs = split
            tails = [(r, np.ascontiguousarray(self._M0[r, c:]), np.empty((r.stop - r.start, n)))
                     for r in runs]
            self._split = (c, np.ascontiguousarray(self._M0[:, :c]), tails)
        self._bufs = [np.zeros((self.front + self.M.shape[1], n)) for _ in range(2)]
        for b in self._bufs:
            b[self.front - 1] = 1.0
        self._cur = 0
        self.mode = np.zeros(n, dtype=np.int64)
        self._n_flight = 0
        self.compiled = True
        """Where numba is installed, :meth:`step`'s mode test of a batch by the compiled
        :func:`.step_kernel.mode_check` (a vector env steps in :mod:`.contact_step` then)."""
        cp = np.zeros(contact_step.N_CPARAMS, dtype=np.int64)
        cp[[contact_step.C_NOUT, contact_step.C_FRONT, contact_step.C_NW, contact_step.C_NA]] = (
            self.n_out, self.front, self.nw, self.na)
        cp[[contact_step.C_NX, contact_step.C_NR, contact_step.C_POINTS]] = modes.nx, modes.nr, self._points
        cp[contact_step.C_GRID], cp[contact_step.C_DAMPED] = modes.grid, modes._damped
        self.kernel_constants = (cp, modes.h, float(u_scale), self.M)
        """The fused kernel's operands before :attr:`mode` (see :func:`.contact_step.finish`)."""
        self.kernel_maps = (np.ascontiguousarray(self._reduce), *sparse_rows(layout.G), modes.tail_x,
                            modes.tail_mu, modes.point_substep, modes.mu, modes.flags, modes.gmap,
                            modes.mugrid, modes.out)
        """Its operands after :attr:`mode`: the window's reduction, ``G`` in sparse rows, the
        modes' maps."""
        self._low, self._bad = np.empty(n), np.empty(n, dtype=np.int64)
        self._views()

    def _mode_rows(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        """Mode ``m``'s output rows and ``mu`` rows over ``[window, u, speed, 1, x]``."""
        modes, lay = self.modes, self.layout
        X, y, checks = modes.step_rows(m)
        nx, nr, na = self.nx, lay.nr, self.na
        nv = X.shape[1]
        road = slice(nx, nv - na - 1)
        last = np.zeros((nr, nv))
        last[:, road.stop - nr:road.stop] = np.eye(nr)
        speed = np.zeros((1, nv + 1))
        speed[0, nv] = 1.0
        one = np.zeros((1, nv + 1))
        one[0, nv - 1] = 1.0
        g = np.vstack([np.hstack([np.vstack([X, y, last]), np.zeros((nx + y.shape[0] + nr, 1))]), speed, one])

        def reorder(rows: np.ndarray) -> np.ndarray:
            """``[x, road samples, u, 1, speed]`` columns -> ``[window, u, speed, 1, x]``."""
            if rows.shape[1] == nv:
                rows = np.hstack([rows, np.zeros((rows.shape[0], 1))])
            return np.hstack([rows[:, road] @ self._reduce, rows[:, road.stop:road.stop + na] * self.u_scale,
                              rows[:, nv:nv + 1], rows[:, nv - 1:nv], rows[:, :nx]])

        return reorder(lay.G @ g), reorder(checks)

    def _views(self) -> None:
        """Each buffer's output block (:attr:`out` the current one) and, for one vehicle, its
        1-D views for matrix-vector steps."""
        self._outs = [b[self.front:self.front + self.n_out] for b in self._bufs]
        self.out = self._outs[self._cur]
        self._vec = None
        if self._bufs[0].shape[1] == 1:
            nw = self.nw
            self._vec = [(b[:self.nin, 0], b[self.front:, 0], b[nw:nw + self.na, 0],
                          b[self.front + self.n_out:, 0]) for b in self._bufs]

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        for key in ("out", "_outs", "_vec"):  # views of the buffers; a pickle would copy them apart
            del state[key]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._views()

    @property
    def window(self) -> np.ndarray:
        """(n_window, N) rows where the next step's road samples go (see ``RoadRing.read``)."""
        return self._bufs[self._cur][:self.nw]

    def operands(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Place ``u`` in the current buffer; return (the step's input rows, the rows it writes:
        the output block then the ``mu`` rows, the output block alone), for a step done in the
        compiled kernel (:func:`.contact_step.finish`), followed by :meth:`swap` and
        :meth:`flying`."""
        cur, nxt = self._bufs[self._cur], self._bufs[1 - self._cur]
        nw = self.nw
        cur[nw:nw + self.na] = u
        return cur[:self.nin], nxt[self.front:], self._outs[1 - self._cur]

    def flying(self, count: int) -> None:
        """Record that ``count`` vehicles are in flight after a step done elsewhere."""
        self._n_flight = count

    def step(self, u: np.ndarray) -> None:
        """Advance with the samples in :attr:`window` and ``u`` (n_act, N) in units of ``u_scale``."""
        cur, nxt = self._bufs[self._cur], self._bufs[1 - self._cur]
        if self._vec is not None:
            vin, _, act, _ = self._vec[self._cur]
            act[:] = u[:, 0]
            m = int(self.mode[0])
            self.M[m].dot(vin, out=self._vec[1 - self._cur][1])
            mu = self._vec[1 - self._cur][3].tolist()
            if m == 0:
                ok = min(mu) >= 0.0
            else:
                k, ok = self._points, True
                for t, flies in enumerate(self.modes.flags[m].tolist()):
                    seg = mu[t * k:(t + 1) * k]
                    if (max(seg) >= 0.0) if flies else (min(seg) < 0.0):
                        ok = False
                        break
            if not ok:
                self.fine(np.zeros(1, dtype=np.int64), cur, nxt)
        else:
            nw = self.nw
            cur[nw:nw + self.na] = u
            front = self.front
            out, check = nxt[front:front + self.n_out], nxt[front + self.n_out:]
            if cur.shape[1] <= 64:
                np.matmul(self._M0, cur[:self.nin], out=out)
                np.matmul(self._C0, cur[:self._n_check_in], out=check)
            else:
                if getattr(self, "_split", None) is not None:
                    c, head, tails = self._split
                    matmul_columns(head, cur[:c], out)
                    for rows, part, tmp in tails:
                        matmul_columns(part, cur[c:self.nin], tmp)
                        out[rows] += tmp
                else:
                    matmul_columns(self._M0, cur[:self.nin], out)
                matmul_columns(self._C0, cur[:self._n_check_in], check)
            if self._n_flight:
                flying = np.flatnonzero(self.mode)
                mode = self.mode[flying]
                for m in np.unique(mode):
                    cols = flying[mode == m]
                    nxt[front:, cols] = self.M[m] @ cur[:self.nin, cols]
            if self.compiled and step_kernel.AVAILABLE:  # the same test in one pass
                k = step_kernel.mode_check(check, self.mode, self.modes.flags, self._points, self._low,
                                           self._bad)
                bad = self._bad[:k].copy() if k else None
            else:
                low = check.min(axis=0) < 0.0  # a tyre off the road somewhere in the step
                if self._n_flight:
                    neg = (check[:, flying] < 0.0).reshape(self.modes.n_tires, self._points, -1)
                    want = self.modes.flags[mode].T[:, None, :]
                    low[flying] = (neg != want).any(axis=(0, 1))
                bad = np.flatnonzero(low) if low.any() else None
            if bad is not None and bad.size:
                self.fine(bad, cur, nxt)
        self.swap()

    def swap(self) -> None:
        """Make the buffer the last step wrote the current one."""
        self._cur = 1 - self._cur
        self.out = self._outs[self._cur]

    def fine(self, cols: np.ndarray, cur: np.ndarray, nxt: np.ndarray) -> None:
        """Vehicles ``cols`` again from the start of the step, each mode change located."""
        modes, lay, nx, nw, na = self.modes, self.layout, self.nx, self.nw, self.na
        front = self.front
        x0 = cur[front:front + nx, cols].T
        road = (self._reduce @ cur[:nw, cols]).T.reshape(cols.size, modes.substeps + 1, lay.nr)
        force = cur[nw:nw + na, cols].T * self.u_scale
        checks = nxt[front + self.n_out:, cols].T  # mu over the step in each one's mode
        x, y, flight = modes.step(x0, road, force, self.mode[cols], checks)
        g = np.vstack([x.T, y.T, road[:, -1].T, cur[front - 2:front, cols]])
        nxt[front:front + self.n_out, cols] = lay.G @ g
        self.mode[cols] = flight @ modes.bits
        self._n_flight = int(np.count_nonzero(self.mode))

    def set_rows(self, cols, state: SimState, speed: np.ndarray, block: np.ndarray,
                 asm: Assembly | None = None) -> None:
        if asm is not None:
            raise ValueError("the contact plant has one vehicle model for the batch")
        for b in self._bufs:
            b[self.front - 2, cols] = speed
        self.out[:, cols] = block
        self.mode[cols] = 0  # at rest in static equilibrium every tyre is on the road
        self._n_flight = int(np.count_nonzero(self.mode))
