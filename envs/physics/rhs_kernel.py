"""Compiled right-hand side of a :class:`~.network.VehicleModel` with its nonlinear effects.

Fixed-step RK4 of a nonlinear model (the diagnosis's replays, envs with end stops or friction)
calls :meth:`~.network.VehicleModel.rhs` on small batches some 10^4 times per simulated
minute; in numpy each call is ~25 array operations of ~2-4 us, about 0.1 ms whatever the batch.
With numba the same laws, vehicle by vehicle, cost a few microseconds. The kernel is a second
*evaluation* of the laws written in :meth:`~.network.VehicleModel._element_forces` and
``_evaluate`` (same operations, same order), not a second model: it reads the model's own
matrices, and a test holds it to the numpy path to rounding for every effect on every model
(``tests/physics/test_rhs_kernel.py``). Without numba (``pip install suspension-gym[fast]``)
the numpy path runs and gives the same numbers.
"""

from __future__ import annotations

import math

import numpy as np

try:
    from numba import njit
except ImportError:  # the numpy path runs instead
    njit = None

AVAILABLE = njit is not None
"""Whether numba is installed, so that :func:`rhs` is compiled."""

# Layout of the effect-parameter vector ``fx`` (flags are 0/1).
ASYM, C_REB, C_COMP, KNEE, VK, RATIO, FRIC, F_C, V_S, STOP, CLR, K_S, R_CLR, K_R, LIFT, CONTACT, K_C, EXPO, \
    C_C, RATE, MAX_RATE, TAU, M2 = range(23)
N_FX = 23


def effect_vector(model) -> np.ndarray:
    """The effect parameters of ``model`` in the kernel's layout (see the constants above)."""
    fx = model.effects
    v = np.zeros(N_FX)
    if fx.damper_asymmetry is not None:
        da = fx.damper_asymmetry
        v[[ASYM, C_REB, C_COMP]] = 1.0, da.rebound_damping, da.compression_damping
    if fx.damper_knee is not None:
        v[[KNEE, VK, RATIO]] = 1.0, fx.damper_knee.knee_velocity, fx.damper_knee.high_speed_ratio
    if fx.coulomb_friction is not None:
        v[[FRIC, F_C, V_S]] = 1.0, fx.coulomb_friction.friction_force, fx.coulomb_friction.smoothing_velocity
    if fx.bump_stop is not None:
        bs = fx.bump_stop
        v[[STOP, CLR, K_S, R_CLR, K_R]] = (1.0, bs.clearance, bs.stiffness, bs.rebound_clearance,
                                           bs.rebound_stiffness)
    if fx.tire_contact is not None:
        tc = fx.tire_contact
        v[[CONTACT, K_C, EXPO, C_C]] = 1.0, tc.stiffness, tc.exponent, tc.damping
    elif fx.tire_liftoff is not None:
        v[LIFT] = 1.0
    if model._has_lag:
        v[TAU] = fx.actuator_lag.time_constant
        v[M2] = fx.actuator_lag.second_order
        lim = fx.actuator_limits
        if lim is not None and np.isfinite(lim.max_rate):
            v[[RATE, MAX_RATE]] = 1.0, lim.max_rate
    return v


def model_arrays(model) -> tuple:
    """``model``'s matrices and effect parameters in :func:`rhs` order, made once per model."""
    cached = model.__dict__.get("_kernel_cache")
    if cached is None:
        delta0 = model.__dict__.get("_delta0")
        delta0 = np.zeros(model._tires.size) if delta0 is None else np.asarray(delta0, dtype=float)
        c = np.ascontiguousarray
        cached = (c(model.G), c(model.H), c(model.k), c(model.c), c(model.Gz), c(model.zk0), c(model.zk1),
                  c(model.zc1), c(model._Ga, dtype=float), c(model._minv), model._struts.astype(np.int64),
                  model._tires.astype(np.int64), c(model._static_load), delta0, effect_vector(model))
        object.__setattr__(model, "_kernel_cache", cached)
    return cached


def _rhs_row(x, r, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load, delta0, fx, out,
             d, dd, f, gen):
    """One vehicle's state derivative into ``out`` (1-D arrays; ``d``, ``dd``, ``f``, ``gen``
    scratch of the element and coordinate sizes), so that loops over time allocate nothing."""
    n = G.shape[1]
    ne, nz, na = G.shape[0], Gz.shape[0], Ga.shape[0]
    nr = H.shape[1]
    lag = fx[TAU] > 0.0
    for e in range(ne):
        a0 = 0.0
        a1 = 0.0
        for j in range(n):
            a0 += G[e, j] * x[j]
            a1 += G[e, j] * x[n + j]
        b0 = 0.0
        b1 = 0.0
        for i in range(nr):
            b0 += H[e, i] * r[i]
            b1 += H[e, i] * rd[i]
        d[e] = a0 + b0
        dd[e] = a1 + b1
        f[e] = d[e] * k[e]
        f[e] += dd[e] * c[e]
    for s in struts:
        ds, dds = d[s], dd[s]
        coef = c[s]
        if fx[ASYM] > 0.0:
            coef = fx[C_REB] if dds > 0 else fx[C_COMP]
            f[s] = ds * k[s] + coef * dds
        if fx[KNEE] > 0.0:
            excess = max(abs(dds) - fx[VK], 0.0)
            f[s] -= (1.0 - fx[RATIO]) * coef * math.copysign(excess, dds)
        if fx[FRIC] > 0.0:
            f[s] += fx[F_C] * math.tanh(dds / fx[V_S])
        if fx[STOP] > 0.0:
            f[s] += fx[K_S] * min(ds + fx[CLR], 0.0) + fx[K_R] * max(ds - fx[R_CLR], 0.0)
    for m in range(tires.shape[0]):
        t = tires[m]
        w = load[t]
        if fx[CONTACT] > 0.0:
            delta = delta0[m] - d[t]
            inside = 1.0 if delta > 0 else 0.0
            pen = delta if delta > 0 else 0.0
            fc = fx[K_C] * pen ** fx[EXPO] - fx[C_C] * dd[t] * inside
            f[t] = w - max(fc, 0.0)
        elif fx[LIFT] > 0.0:
            f[t] = min(f[t], w)
    for j in range(n):
        acc = 0.0
        for e in range(ne):
            acc += f[e] * G[e, j]
        gen[j] = -acc
    for z in range(nz):
        dz = 0.0
        for j in range(n):
            dz += Gz[z, j] * x[j]
        sz = x[2 * n + z]
        fz = zk0[z] * dz + zk1[z] * (dz - sz)
        for j in range(n):
            gen[j] -= fz * Gz[z, j]
        out[2 * n + z] = (zk1[z] / zc1[z]) * (dz - sz)
    for a in range(na):
        if lag:
            fa = x[2 * n + nz + a]
            if fx[M2] > 0.0:
                fdot = x[2 * n + nz + na + a]
                out[2 * n + nz + na + a] = (u[a] - fa - fx[TAU] * fdot) / (fx[M2] * fx[TAU] * fx[TAU])
            else:
                fdot = (u[a] - fa) / fx[TAU]
            if fx[RATE] > 0.0:
                fdot = min(max(fdot, -fx[MAX_RATE]), fx[MAX_RATE])
            out[2 * n + nz + a] = fdot
        else:
            fa = u[a]
        for j in range(n):
            gen[j] += fa * Ga[a, j]
    for j in range(n):
        out[j] = x[n + j]
        out[n + j] = gen[j] * minv[j]


def _rhs(x, r, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load, delta0, fx, out):
    ne, n = G.shape
    d = np.empty(ne)
    dd = np.empty(ne)
    f = np.empty(ne)
    gen = np.empty(n)
    for b in range(x.shape[0]):
        _rhs_row(x[b], r[b], rd[b], u[b], G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load,
                 delta0, fx, out[b], d, dd, f, gen)
    return out


if AVAILABLE:
    # numba resolves globals when it first compiles a caller: the compiled kernels below call
    # the compiled row function, not this Python one.
    _rhs_row = njit(cache=True, nogil=True, inline="always")(_rhs_row)
rhs = njit(cache=True, nogil=True)(_rhs) if AVAILABLE else _rhs
"""``rhs(x, r, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load, delta0,
fx, out)``: fills ``out`` (N, n_states) with the state derivative and returns it."""


def _rk4(x, road, seq, h, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load, delta0, fx):
    """Classical RK4 over the substeps of one control step (road linear inside a substep), as
    :meth:`~suspension_gym.envs.sim.simulator.Simulator._rk4` does it: ``road`` (N, S+1, n_road)
    at the substep boundaries, ``seq`` (N, S, n_act) the force of each substep."""
    n_b, ns = x.shape
    k1 = np.empty((n_b, ns))
    k2 = np.empty((n_b, ns))
    k3 = np.empty((n_b, ns))
    k4 = np.empty((n_b, ns))
    xt = np.empty((n_b, ns))
    x = x.copy()
    for j in range(seq.shape[1]):
        r0 = road[:, j]
        r1 = road[:, j + 1]
        rd = (r1 - r0) / h
        rm = 0.5 * (r0 + r1)
        u = seq[:, j]
        _rhs(x, r0, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load, delta0, fx, k1)
        xt[:] = x + 0.5 * h * k1
        _rhs(xt, rm, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load, delta0, fx, k2)
        xt[:] = x + 0.5 * h * k2
        _rhs(xt, rm, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load, delta0, fx, k3)
        xt[:] = x + h * k3
        _rhs(xt, r1, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load, delta0, fx, k4)
        x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def _trajectory(x0, f0, road, seq, rate_step, h, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load,
                delta0, fx):
    """RK4 over a whole log in one compiled loop (:meth:`.Simulator.trajectory`).

    ``road`` (N, T, n_road) at the control steps, linear inside each; ``seq`` (N, T-1, S, n_act)
    the per-substep force commands, slew-limited here by ``rate_step`` [N per substep] (``inf``:
    none) from the applied force ``f0``. Returns the states (N, T, n_states) and the force
    applied in each step's last substep (N, T-1, n_act). Vehicle by vehicle, with the
    arithmetic of :func:`_rk4` in the same order, into scratch allocated once: the row function
    is inlined because passing its two dozen arrays per call cost more than the laws.
    """
    n_b, n_t, nr = road.shape
    n_sub, na = seq.shape[2], seq.shape[3]
    ns = x0.shape[1]
    ne, n = G.shape
    xs = np.empty((n_b, n_t, ns))
    applied = np.empty((n_b, max(n_t - 1, 0), na))
    d, dd, f, gen = np.empty(ne), np.empty(ne), np.empty(ne), np.empty(n)
    scratch = np.empty((6, ns))
    k1, k2, k3, k4, xt, x = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4], scratch[5]
    seg = np.empty((n_sub + 1, nr))
    r0, r1, rd, rm = np.empty(nr), np.empty(nr), np.empty(nr), np.empty(nr)
    u = np.empty(na)
    limited = rate_step < np.inf
    frac = np.arange(n_sub + 1) / n_sub
    for b in range(n_b):
        x[:] = x0[b]
        xs[b, 0] = x
        prev = f0[b].copy()
        for t in range(n_t - 1):
            for j in range(n_sub + 1):
                for i in range(nr):
                    seg[j, i] = road[b, t, i] + frac[j] * (road[b, t + 1, i] - road[b, t, i])
            for j in range(n_sub):
                for i in range(nr):
                    r0[i] = seg[j, i]
                    r1[i] = seg[j + 1, i]
                    rd[i] = (r1[i] - r0[i]) / h
                    rm[i] = 0.5 * (r0[i] + r1[i])
                for a in range(na):
                    v = seq[b, t, j, a]
                    if limited:
                        v = prev[a] + min(max(v - prev[a], -rate_step), rate_step)
                        prev[a] = v
                    u[a] = v
                _rhs_row(x, r0, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load,
                         delta0, fx, k1, d, dd, f, gen)
                for i in range(ns):
                    xt[i] = x[i] + 0.5 * h * k1[i]
                _rhs_row(xt, rm, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load,
                         delta0, fx, k2, d, dd, f, gen)
                for i in range(ns):
                    xt[i] = x[i] + 0.5 * h * k2[i]
                _rhs_row(xt, rm, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load,
                         delta0, fx, k3, d, dd, f, gen)
                for i in range(ns):
                    xt[i] = x[i] + h * k3[i]
                _rhs_row(xt, r1, rd, u, G, H, k, c, Gz, zk0, zk1, zc1, Ga, minv, struts, tires, load,
                         delta0, fx, k4, d, dd, f, gen)
                for i in range(ns):
                    x[i] = x[i] + (h / 6.0) * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])
            xs[b, t + 1] = x
            applied[b, t] = u
    return xs, applied


if AVAILABLE:
    # numba resolves globals when it compiles: rebinding the name makes the compiled RK4 step
    # call the compiled right-hand side instead of the Python function (the trajectory kernel
    # calls the inlined row function directly).
    _rhs = rhs
    rk4 = njit(cache=True, nogil=True)(_rk4)
    """``rk4(x, road, seq, h, *model arrays)``: the state after the control step (compiled)."""
    trajectory = njit(cache=True, nogil=True)(_trajectory)
    """``trajectory(x0, f0, road, seq, rate_step, h, *model arrays)``: states and applied forces
    of a whole replay (compiled)."""
else:
    rk4 = None
    trajectory = None
