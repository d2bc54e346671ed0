"""Unilateral tyre contact (``tire_liftoff``) as a piecewise-linear system with exact maps.

A tyre of the ``tire_liftoff`` effect pushes on the road with the linear tyre law and carries
no force once that law would pull. In each *contact mode* (every tyre on the road or in
flight) the vehicle is therefore linear, and affine in its inputs
(:meth:`~suspension_gym.envs.physics.network.VehicleModel.contact_mode_space`), so each mode
has an exact discrete map like the linear model's (:mod:`.discretize`). Tyre ``k`` is in
flight while its switching function

    mu_k = 1 + tire_load_ratio_k of the linear law  (the total tyre force / static load)

is negative; ``mu_k`` is affine in the state and the road, the same in every mode.

:class:`ContactModes` holds, for every mode, the system with the weighting filters in series,
the exact map over ``q / grid`` of a physics substep for ``q = 0 .. grid`` and ``mu`` on that
time grid. :meth:`ContactModes.step` advances a batch of vehicles by one control step: substep
by substep in the mode of each vehicle, and where a tyre's ``mu`` changes sign within a
substep, it finds the first grid time past the change, switches the mode there and goes on,
so every mode change is located to within ``h / grid`` (about 8 us at the defaults) and the
trajectory between changes is exact. A contact (or flight) that begins and ends within one
physics substep (1 ms) is not seen. :meth:`ContactModes.step_rows` gives the lifted map of a
whole control step in one mode and ``mu`` at the substep boundaries, which is what the
environments' fast path evaluates (:mod:`suspension_gym.envs.gym.contact_plant`).
"""

from __future__ import annotations

import numpy as np

from ..physics.network import VehicleModel
from ..physics.statespace import StateSpace
from . import contact_kernel
from .discretize import foh_substep

GRID = 128
"""Time grid per physics substep on which mode changes are located."""


def _apply(stack: np.ndarray, keys: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``out[a] = stack[keys[a]] @ z[a]``: one product when every key is the same."""
    first = keys[0]
    if (keys == first).all():
        return z @ stack[first].T
    return np.matmul(stack[keys], z[:, :, None])[:, :, 0]


class ContactModes:
    """Exact maps of every contact mode of ``model`` and the mode-locating step.

    Parameters
    ----------
    model:
        The vehicle; its ``tire_liftoff`` law is what the modes describe (any other nonlinear
        effect is not represented: the environments use this only when lift-off is the sole one).
    dt, substeps:
        Control step [s] and physics substeps per control step.
    weightings:
        ``{name: (output, filter)}`` as for :class:`~.simulator.Simulator`, carried as states.
    grid:
        Time points per substep on which a mode change is located.
    """

    def __init__(self, model: VehicleModel, dt: float, substeps: int,
                 weightings: dict[str, tuple[str, StateSpace]] | None = None, grid: int = GRID) -> None:
        if not (isinstance(grid, int) and grid >= 1):
            raise ValueError(f"grid must be a positive integer, got {grid!r}")
        self.model = model
        self.n_tires = nt = model.static_tire_loads.size
        self.n_modes = 2 ** nt
        self.substeps, self.grid = int(substeps), grid
        self.h = dt / self.substeps
        self.flags = np.array([[bool(m >> t & 1) for t in range(nt)] for m in range(self.n_modes)])
        """(n_modes, n_tires): which tyres are in flight in mode ``m``."""
        self.bits = 1 << np.arange(nt)
        systems = []
        for fl in self.flags:
            ss = model.contact_mode_space(fl)
            for name, (output, filt) in (weightings or {}).items():
                ss = ss.series_filter(output, filt, name)
            systems.append(ss)
        self.systems: tuple[StateSpace, ...] = tuple(systems)
        """Per mode: ``x' = A x + B [r, r_rate, u, 1]``, ``y = C x + D [r, r_rate, u, 1]``."""
        self.nx = systems[0].A.shape[0]
        self.nr, self.na = model.n_road, model.n_actuators
        contact = systems[0]
        rows = [contact.outputs.index(n) for n in model.tire_ratio_outputs]
        mu = np.hstack([contact.C[rows], contact.D[rows]])
        mu[:, -1] += 1.0
        self.mu = mu
        """(n_tires, nz): ``mu`` as rows over ``z = [x, r, r_rate, u, 1]``."""
        self.nz = mu.shape[1]
        self.out = np.stack([np.hstack([ss.C, ss.D]) for ss in systems])
        """(n_modes, n_outputs, nz): the outputs over ``z`` per mode."""
        self._steps = np.arange(grid + 1)
        self.compiled = True
        """Re-step with the compiled kernel (:mod:`.contact_kernel`) where numba is installed."""
        self._grid_maps()
        self._tail_maps()

    # --- the maps -----------------------------------------------------------------------
    def _grid_maps(self) -> None:
        """``gmap[m * (grid + 1) + q]``: state ``q h / grid`` after a point inside a substep,
        over ``z`` at that point (the road there, the substep's road rate, u, 1); ``mugrid[m]``:
        ``mu`` at those times, rows ``q * n_tires + k``."""
        nx, nr, F, nz = self.nx, self.nr, self.grid, self.nz
        delta = self.h / F
        rd = slice(nx + nr, nx + 2 * nr)
        gmap = np.zeros((self.n_modes, F + 1, nx, nz))
        mugrid = np.zeros((self.n_modes, F + 1, self.n_tires, nz))
        # z at grid time q over z at the start: the road height moves on at the substep's rate.
        base = np.eye(nz)[nx:]
        ramp = np.zeros((nz - nx, nz))
        ramp[:nr, rd] = np.eye(nr)
        q = np.arange(F + 1)
        mu_x, mu_w = self.mu[:, :nx], self.mu[:, nx:]
        for m, ss in enumerate(self.systems):
            Phi, G0, G1 = foh_substep(ss.A, ss.B, delta)
            # The input over a grid interval: road r(t_q) + rate * t, u and 1 held (FOH).
            k0 = G0 @ base + delta * (G1[:, :nr] @ base[nr:2 * nr])
            k1 = G0 @ ramp
            X = np.zeros((nx, nz))
            X[:, :nx] = np.eye(nx)
            for j in range(F + 1):
                gmap[m, j] = X
                X = Phi @ X + k0 + (j * delta) * k1
            mugrid[m] = (np.einsum("kx,qxz->qkz", mu_x, gmap[m])
                         + (mu_w @ base)[None] + (q * delta)[:, None, None] * (mu_w @ ramp)[None])
        self.gmap = gmap.reshape(-1, nx, nz)
        self.mugrid = mugrid.reshape(self.n_modes, -1, nz)

    def _tail_maps(self) -> None:
        """Per mode and start boundary ``j``: the state at every later boundary and ``mu`` at
        every check point of the rest of the step, over ``v = [x_j, road samples, u, 1]``.

        Check points are ``(boundary, substep whose road rate applies)``: the end of every
        substep when no tyre has damping (``mu`` then depends on the state and the road
        height only), else also the start of every substep (the rate changes there).
        """
        nx, nr, S, h = self.nx, self.nr, self.substeps, self.h
        nv = nx + (S + 1) * nr + self.na + 1
        eye = np.eye(nv)
        E_r = [eye[nx + j * nr:nx + (j + 1) * nr] for j in range(S + 1)]
        E_w = eye[nx + (S + 1) * nr:]  # u then 1
        self._damped = damped = bool(np.any(self.mu[:, nx + nr:nx + 2 * nr] != 0))
        points = [(j, j - 1) for j in range(1, S + 1)]
        if damped:
            points = sorted(points + [(j, j) for j in range(S)], key=lambda p: (p[0], -p[1]))
        self.points = points
        """The check points ``(boundary, rate substep)`` in time order."""
        self.point_substep = np.array([k for _, k in points])
        """The substep in which a mode change seen at each check point happened."""
        self.point_valid = np.array([[k >= j for _, k in points] for j in range(S)])
        """(S, n_points): the points after start boundary ``j``."""

        def inputs(j: int, k: int) -> np.ndarray:
            """``[r, r_rate, u, 1]`` at boundary ``j`` with substep ``k``'s road rate."""
            return np.vstack([E_r[j], (E_r[k + 1] - E_r[k]) / h, E_w])

        tail_x = np.zeros((self.n_modes, S, S + 1, nx, nv))
        tail_mu = np.zeros((self.n_modes, S, self.n_tires, len(points), nv))
        mu_x, mu_w = self.mu[:, :nx], self.mu[:, nx:]
        for m, ss in enumerate(self.systems):
            Phi, G0, G1 = foh_substep(ss.A, ss.B, h)
            for j0 in range(S):
                X = {j0: eye[:nx]}
                for j in range(j0, S):
                    X[j + 1] = Phi @ X[j] + G0 @ inputs(j, j) + G1[:, :nr] @ (E_r[j + 1] - E_r[j])
                for k, Xk in X.items():
                    tail_x[m, j0, k] = Xk
                for p, (j, k) in enumerate(points):
                    if k >= j0:
                        tail_mu[m, j0, :, p] = mu_x @ X[j] + mu_w @ inputs(j, k)
        self.tail_x = tail_x
        self.tail_mu = tail_mu.reshape(self.n_modes, S, -1, nv)
        self._inputs_end = inputs(S, S - 1)

    def step_rows(self, mode: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One whole control step in mode ``mode`` over ``v = [x, road samples, u, 1]``
        (road samples sample-major, ``(S + 1) n_road``): ``(X_end, y_end, checks)``, with
        ``checks`` the ``mu`` rows of every tyre at the check points (tyre-major, see
        :attr:`points`)."""
        ss, S = self.systems[mode], self.substeps
        X = self.tail_x[mode, 0, S]
        return X, ss.C @ X + ss.D @ self._inputs_end, self.tail_mu[mode, 0]

    # --- the step -----------------------------------------------------------------------
    def mu_of(self, z: np.ndarray) -> np.ndarray:
        """``mu`` (M, n_tires) at points ``z`` (M, nz)."""
        return z @ self.mu.T

    def step(self, x: np.ndarray, road: np.ndarray, force: np.ndarray, mode: np.ndarray | None = None,
             checks: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance vehicles by one control step; returns ``(x, y, flight)`` at its end.

        ``x`` (M, nx) states, ``road`` (M, S + 1, n_road) road heights [m] at the substep
        boundaries (linear in between), ``force`` (M, n_act) actuator force [N] held over the
        step. ``y`` (M, n_outputs) are the outputs at the end of the step and ``flight`` (M,
        n_tires) the tyres off the road there. The mode at any time is the one ``mu`` says
        there, so no mode is carried between steps.

        Each vehicle jumps with its mode's exact map from a substep boundary to the start of
        the substep in which ``mu`` first disagrees with that mode, walks that substep
        (:meth:`_substep`) and goes on from its end, so the cost grows with the number of
        mode changes, not of substeps. ``mode`` (M,) and ``checks`` (M, n_tires * n_points):
        the mode at the start and ``mu`` at the check points of the whole step in that mode
        (:meth:`step_rows`), when the caller has them already.
        """
        S, h, nt = self.substeps, self.h, self.n_tires
        m_all = x.shape[0]
        # v = [x, road samples, u, 1]; tail = [u, 1] is a view of its last columns.
        v = np.empty((m_all, self.tail_x.shape[-1]))
        nrs = v.shape[1] - self.na - 1
        v[:, :self.nx] = x
        v[:, self.nx:nrs] = road.reshape(m_all, -1)
        v[:, nrs:-1] = force
        v[:, -1] = 1.0
        tail = v[:, nrs:]
        if self.compiled and contact_kernel.AVAILABLE:
            use = checks is not None
            x_end = contact_kernel.step_vehicles(
                v, np.ascontiguousarray(road, dtype=float),
                np.ascontiguousarray(mode if use else np.zeros(m_all), dtype=np.int64),
                np.ascontiguousarray(checks if use else np.zeros((m_all, 1)), dtype=float), use,
                self.tail_x, self.tail_mu, self.point_substep, self.mu, self.flags, self.gmap, self.mugrid,
                self.grid, h, self._damped, self.nx, self.nr)
            return self._end(x_end, road, tail)
        at = np.zeros(m_all, dtype=np.int64)  # the boundary each vehicle stands at
        xb = np.array(x, dtype=float)
        x_end = np.empty_like(xb)
        rows = np.arange(m_all)
        act = rows
        while act.size:
            j = at[act]
            if checks is not None:  # at the start of the step, in the given mode
                vv, m, fl = v, mode, self.flags[mode]
                changed = ((checks.reshape(m_all, nt, -1) < 0.0) != fl[:, :, None]).any(axis=1)
                checks = None
            else:
                vv = v[act]
                vv[:, :self.nx] = xb[act]
                r0 = road[act, j]
                z = np.concatenate((xb[act], r0, (road[act, j + 1] - r0) / h, tail[act]), axis=1)
                fl = self.mu_of(z) < 0.0
                m = fl @ self.bits
                mus = np.matmul(self.tail_mu[m, j], vv[:, :, None])[:, :, 0].reshape(act.size, nt, -1)
                changed = ((mus < 0.0) != fl[:, :, None]).any(axis=1) & self.point_valid[j]
            has = changed.any(axis=1)
            if not has.all():
                fin = ~has
                x_end[act[fin]] = np.matmul(self.tail_x[m[fin], j[fin], S], vv[fin][:, :, None])[:, :, 0]
            if not has.any():
                break
            b = act[has]
            sub = self.point_substep[changed[has].argmax(axis=1)]
            xs = np.matmul(self.tail_x[m[has], j[has], sub], vv[has][:, :, None])[:, :, 0]
            # Without tyre damping a change is seen at a substep's end only: it lies inside.
            xb[b] = self._substep(xs, road[b, sub], road[b, sub + 1], tail[b],
                                  None if self._damped else m[has])
            at[b] = sub + 1
            done = at[b] >= S
            x_end[b[done]] = xb[b[done]]
            act = b[~done]
        return self._end(x_end, road, tail)

    def _end(self, x_end: np.ndarray, road: np.ndarray, tail: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(x, y, flight)`` at the end of the step from the end states."""
        r_end = road[:, -1]
        z = np.concatenate((x_end, r_end, (r_end - road[:, -2]) / self.h, tail), axis=1)
        fl = self.mu_of(z) < 0.0
        y = _apply(self.out, fl @ self.bits, z)
        return x_end, y, fl

    def _substep(self, x: np.ndarray, r0: np.ndarray, r1: np.ndarray, tail: np.ndarray,
                 changing: np.ndarray | None = None) -> np.ndarray:
        """States at the end of one substep from ``x`` at its start (road ``r0`` to ``r1``,
        ``tail = [u, 1]``): in the mode ``mu`` gives, to the first grid time past each change.

        ``changing``: the vehicles' modes at the start when each is known to change mode
        within the substep (the search for the change then starts at once)."""
        F, h = self.grid, self.h
        x = np.array(x)
        rate = (r1 - r0) / h
        here = np.array(r0)  # road height at each vehicle's current time
        s = np.zeros(x.shape[0], dtype=np.int64)  # grid points of the substep done
        steps = self._steps
        act = np.arange(x.shape[0])
        while act.size:
            z = np.concatenate((x[act], here[act], rate[act], tail[act]), axis=1)
            rem = F - s[act]
            if changing is not None:
                m, fl, changing = changing, self.flags[changing], None
                bad = np.ones(act.size, dtype=bool)
            else:
                fl = self.mu_of(z) < 0.0
                m = fl @ self.bits
                xe = _apply(self.gmap, m * (F + 1) + rem, z)
                ze = np.concatenate((xe, r1[act], rate[act], z[:, -tail.shape[1]:]), axis=1)
                ok = ((self.mu_of(ze) < 0.0) == fl).all(axis=1)
                x[act] = xe
                if ok.all():
                    break
                bad = ~ok
            idx, zb, mb, flb, remb = act[bad], z[bad], m[bad], fl[bad], rem[bad]
            q = remb.copy()
            for mode in (mb[:1] if (mb == mb[0]).all() else np.unique(mb)):
                sel = mb == mode
                g = (zb[sel] @ self.mugrid[mode].T).reshape(-1, F + 1, self.n_tires)
                changed = ((g < 0.0) != flb[sel][:, None, :]).any(axis=2)
                changed[:, 0] = False
                if s[idx[sel]].any():  # the grid past the substep's end
                    changed &= steps[None, :] <= remb[sel][:, None]
                q[sel] = np.where(changed.any(axis=1), changed.argmax(axis=1), remb[sel])
            # To the first grid time past the change; the next pass takes the new mode.
            x[idx] = _apply(self.gmap, mb * (F + 1) + q, zb)
            s[idx] += q
            here[idx] = r0[idx] + rate[idx] * (s[idx] * (h / F))[:, None]
            act = idx[s[idx] < F]
        return x
