"""Lumped mechanical networks: the one place where vertical dynamics are written.

A model is a set of generalised coordinates ``q`` (heave of bodies, pitch), a diagonal mass
matrix, two-terminal force elements whose deflection is linear in ``q`` and the road
inputs ``r`` (``d = G q + H r``), Zener rubber mounts (an element with one internal
first-order state) and force actuators acting across the suspension struts.

The batched right-hand side :meth:`VehicleModel.rhs` evaluates everything, including the
nonlinear effects. The linear state-space matrices are obtained by evaluating that same
function with the effects off on unit vectors, so the linear and nonlinear paths cannot
drift apart.

State layout: ``x = [q, q_dot, s, f]`` with ``s`` the Zener branch deflections and ``f`` the
actuator forces when an actuator lag is present. Inputs: road elevations ``r`` [m], road
elevation rates ``r_dot`` [m/s] (they only enter through tyre damping) and actuator force
commands ``u`` [N], positive pushing body and wheel apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import rhs_kernel
from .effects import Effects
from .params import GRAVITY
from .statespace import StateSpace

OUTPUT_KINDS = ("acc", "vel", "disp", "defl", "defl_rate", "tire_force", "tire_load_ratio",
                "actuator_force")


@dataclass
class NetworkBuilder:
    """Mutable helper to assemble a :class:`VehicleModel`."""

    name: str
    road_inputs: tuple[str, ...]
    road_offsets: tuple[float, ...] = (0.0,)
    coords: list[str] = field(default_factory=list)
    masses: list[float] = field(default_factory=list)
    translational: list[bool] = field(default_factory=list)
    elements: list[dict] = field(default_factory=list)
    zeners: list[dict] = field(default_factory=list)
    actuators: list[dict] = field(default_factory=list)
    outputs: list[tuple[str, str, object]] = field(default_factory=list)

    def coord(self, name: str, mass: float, translational: bool = True) -> int:
        self.coords.append(name)
        self.masses.append(float(mass))
        self.translational.append(translational)
        return len(self.coords) - 1

    def vec(self, terms: dict[int, float]) -> np.ndarray:
        v = np.zeros(len(self.coords))
        for i, w in terms.items():
            v[i] += w
        return v

    def element(self, name: str, role: str, terms: dict[int, float], stiffness: float,
                damping: float, road: dict[int, float] | None = None) -> int:
        self.elements.append(dict(name=name, role=role, terms=terms, road=road or {},
                                  k=float(stiffness), c=float(damping)))
        return len(self.elements) - 1

    def zener(self, name: str, terms: dict[int, float], mount) -> None:
        self.zeners.append(dict(name=name, terms=terms, k0=mount.static_stiffness,
                                k1=mount.branch_stiffness, c1=mount.branch_damping))

    def actuator(self, name: str, strut: int) -> None:
        self.actuators.append(dict(name=name, strut=strut))

    def output(self, name: str, kind: str, ref: object) -> None:
        if kind not in OUTPUT_KINDS:
            raise ValueError(f"unknown output kind {kind!r}")
        self.outputs.append((name, kind, ref))

    def build(self, effects: Effects) -> VehicleModel:
        n = len(self.coords)

        def row(terms: dict[int, float], size: int) -> np.ndarray:
            v = np.zeros(size)
            for i, w in terms.items():
                v[i] += w
            return v

        G = np.array([row(e["terms"], n) for e in self.elements]).reshape(-1, n)
        H = np.array([row(e["road"], len(self.road_inputs)) for e in self.elements])
        Gz = np.array([row(z["terms"], n) for z in self.zeners]).reshape(-1, n)
        outputs = []
        for name, kind, ref in self.outputs:
            if isinstance(ref, dict):
                ref = row(ref, n)
            outputs.append((name, kind, ref))
        return VehicleModel(
            name=self.name,
            coords=tuple(self.coords),
            mass=np.array(self.masses),
            translational=np.array(self.translational),
            element_names=tuple(e["name"] for e in self.elements),
            roles=tuple(e["role"] for e in self.elements),
            G=G, H=H.reshape(len(self.elements), len(self.road_inputs)),
            k=np.array([e["k"] for e in self.elements]),
            c=np.array([e["c"] for e in self.elements]),
            zener_names=tuple(z["name"] for z in self.zeners),
            Gz=Gz,
            zk0=np.array([z["k0"] for z in self.zeners]),
            zk1=np.array([z["k1"] for z in self.zeners]),
            zc1=np.array([z["c1"] for z in self.zeners]),
            actuator_names=tuple(a["name"] for a in self.actuators),
            actuator_struts=tuple(a["strut"] for a in self.actuators),
            road_inputs=self.road_inputs,
            road_offsets=tuple(float(o) for o in self.road_offsets),
            output_defs=tuple(outputs),
            effects=effects,
        )


@dataclass(frozen=True, eq=False)
class VehicleModel:
    """An assembled vehicle: use :meth:`rhs`, :meth:`outputs` and :meth:`state_space`."""

    name: str
    coords: tuple[str, ...]
    mass: np.ndarray
    translational: np.ndarray
    element_names: tuple[str, ...]
    roles: tuple[str, ...]
    G: np.ndarray
    H: np.ndarray
    k: np.ndarray
    c: np.ndarray
    zener_names: tuple[str, ...]
    Gz: np.ndarray
    zk0: np.ndarray
    zk1: np.ndarray
    zc1: np.ndarray
    actuator_names: tuple[str, ...]
    actuator_struts: tuple[int, ...]
    road_inputs: tuple[str, ...]
    road_offsets: tuple[float, ...]
    """Longitudinal position of each road input relative to the front axle [m] (<= 0)."""
    output_defs: tuple[tuple[str, str, object], ...]
    effects: Effects

    def __post_init__(self) -> None:
        n = len(self.coords)
        struts = np.array([r == "strut" for r in self.roles])
        tires = np.array([r == "tire" for r in self.roles])
        Ga = self.G[list(self.actuator_struts)] if self.actuator_struts else np.zeros((0, n))
        lag = self.effects.actuator_lag
        has_lag = lag is not None and lag.time_constant > 0
        lag_order = lag.order if lag is not None else 0
        put = object.__setattr__
        put(self, "_struts", np.flatnonzero(struts))
        put(self, "_tires", np.flatnonzero(tires))
        # Views instead of copies in the force laws (the RK4 replays call them ~10^6 times).
        put(self, "_strut_cols", _columns(self._struts))
        put(self, "_tire_cols", _columns(self._tires))
        put(self, "_Ga", Ga)
        put(self, "_minv", 1.0 / self.mass)
        put(self, "_has_lag", has_lag)
        put(self, "_lag_order", lag_order)
        # Static equilibrium under gravity sets the element preloads (tension positive):
        # nonlinear laws such as lift-off need the absolute force, not just the dynamic part.
        K = (self.G.T * self.k) @ self.G + (self.Gz.T * self.zk0) @ self.Gz
        f_grav = -self.mass * GRAVITY * self.translational
        q_static = np.linalg.solve(K, f_grav)
        put(self, "static_displacement", q_static)
        put(self, "preload", self.k * (self.G @ q_static))
        put(self, "zener_preload", self.zk0 * (self.Gz @ q_static))
        put(self, "_static_load", -self.preload)  # compression of each element [N]
        tc = self.effects.tire_contact
        if tc is not None:
            w = self._static_load[self._tires]
            put(self, "_delta0", (w / tc.stiffness) ** (1.0 / tc.exponent))

    # --- sizes and names -------------------------------------------------------------
    @property
    def n_coords(self) -> int:
        return len(self.coords)

    @property
    def n_states(self) -> int:
        return 2 * self.n_coords + len(self.zener_names) + self._lag_order * len(self.actuator_names)

    @property
    def n_road(self) -> int:
        return len(self.road_inputs)

    @property
    def n_actuators(self) -> int:
        return len(self.actuator_names)

    @property
    def state_names(self) -> tuple[str, ...]:
        names = [*self.coords, *(f"{c}_rate" for c in self.coords)]
        names += [f"{z}_branch_deflection" for z in self.zener_names]
        if self._has_lag:
            names += [f"{a}_force" for a in self.actuator_names]
        if self._lag_order == 2:
            names += [f"{a}_force_rate" for a in self.actuator_names]
        return tuple(names)

    @property
    def input_names(self) -> tuple[str, ...]:
        return (*self.road_inputs, *(f"{r}_rate" for r in self.road_inputs),
                *(f"{a}_command" for a in self.actuator_names))

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(name for name, _, _ in self.output_defs)

    @property
    def static_tire_loads(self) -> np.ndarray:
        """Static load of each tyre [N]."""
        return self._static_load[self._tires]

    @property
    def is_linear(self) -> bool:
        """True when :meth:`state_space` describes the dynamics exactly."""
        return not self.effects.nonlinear

    def output_index(self, name: str) -> int:
        try:
            return self.output_names.index(name)
        except ValueError:
            raise ValueError(
                f"model {self.name!r} has no output {name!r}; outputs: {', '.join(self.output_names)}"
            ) from None

    # --- dynamics --------------------------------------------------------------------
    def _element_forces(self, d: np.ndarray, dd: np.ndarray, linear: bool,
                        flight: np.ndarray | None = None) -> np.ndarray:
        """Dynamic (preload removed) tension force of every element, shape (N, n_elements).

        ``flight`` (with ``linear``): tyres off the road, whose total force is zero (dynamic
        force = static load); the other elements follow their linear law."""
        f = d * self.k
        f += dd * self.c
        if linear:
            if flight is not None:
                t = self._tires[flight]
                f[:, t] = self._static_load[t]
            return f
        fx = self.effects
        s = self._strut_cols
        if self._struts.size:
            ds, dds = d[:, s], dd[:, s]
            coef = self.c[s]
            if fx.damper_asymmetry is not None:
                da = fx.damper_asymmetry
                coef = np.where(dds > 0, da.rebound_damping, da.compression_damping)
                f[:, s] = ds * self.k[s] + coef * dds
            if fx.damper_knee is not None:
                kn = fx.damper_knee
                excess = np.maximum(np.abs(dds) - kn.knee_velocity, 0.0)
                f[:, s] -= (1.0 - kn.high_speed_ratio) * coef * np.copysign(excess, dds)
            if fx.coulomb_friction is not None:
                cf = fx.coulomb_friction
                f[:, s] += cf.friction_force * np.tanh(dds / cf.smoothing_velocity)
            if fx.bump_stop is not None:
                bs = fx.bump_stop
                f[:, s] += (bs.stiffness * np.minimum(ds + bs.clearance, 0.0)
                            + bs.rebound_stiffness * np.maximum(ds - bs.rebound_clearance, 0.0))
        t = self._tire_cols
        if self._tires.size:
            w = self._static_load[t]
            if fx.tire_contact is not None:
                tc = fx.tire_contact
                delta = self._delta0 - d[:, t]
                inside = delta > 0
                pen = np.where(inside, delta, 0.0)
                fc = tc.stiffness * pen ** tc.exponent - tc.damping * dd[:, t] * inside
                f[:, t] = w - np.maximum(fc, 0.0)
            elif fx.tire_liftoff is not None:
                f[:, t] = np.minimum(f[:, t], w)
        return f

    def _evaluate(self, x, r, rd, u, linear, flight=None):
        n, nz = self.n_coords, len(self.zener_names)
        q, v = x[:, :n], x[:, n:2 * n]
        d = q @ self.G.T + r @ self.H.T
        dd = v @ self.G.T + rd @ self.H.T
        f = self._element_forces(d, dd, linear, flight)
        gen = -(f @ self.G)
        xdot_parts = [v, None]
        if nz:
            s = x[:, 2 * n:2 * n + nz]
            dz = q @ self.Gz.T
            fz = self.zk0 * dz + self.zk1 * (dz - s)
            gen -= fz @ self.Gz
            sdot = (self.zk1 / self.zc1) * (dz - s)
        if self.n_actuators:
            if self._has_lag:
                na = self.n_actuators
                fa = x[:, 2 * n + nz:2 * n + nz + na]
                lag = self.effects.actuator_lag
                tau = lag.time_constant
                if self._lag_order == 2:
                    fdot = x[:, 2 * n + nz + na:]
                    fddot = (u - fa - tau * fdot) / (lag.second_order * tau * tau)
                else:
                    fdot = (u - fa) / tau
                lim = self.effects.actuator_limits
                if not linear and lim is not None and np.isfinite(lim.max_rate):
                    fdot = np.clip(fdot, -lim.max_rate, lim.max_rate)
            else:
                fa = u
            gen += fa @ self._Ga
        acc = gen * self._minv
        xdot_parts[1] = acc
        if nz:
            xdot_parts.append(sdot)
        if self.n_actuators and self._has_lag:
            xdot_parts.append(fdot)
            if self._lag_order == 2:
                xdot_parts.append(fddot)
        return np.concatenate(xdot_parts, axis=1), acc, q, v, d, dd, f, fa if self.n_actuators else None

    def rhs(self, x: np.ndarray, r: np.ndarray, r_dot: np.ndarray, u: np.ndarray | None = None,
            linear: bool = False) -> np.ndarray:
        """State derivative, batched: x (N, n_states), r and r_dot (N, n_road), u (N, n_act).

        With numba installed the nonlinear laws run compiled (:mod:`.rhs_kernel`, the same
        numbers to rounding); the linear path (``linear=True``) and outputs stay in numpy."""
        u = self._u(x, u)
        if not linear and rhs_kernel.AVAILABLE:
            arrays = [np.asarray(a, dtype=float) for a in (x, r, r_dot, u)]
            out = np.empty((x.shape[0], self.n_states))
            return rhs_kernel.rhs(*arrays, *rhs_kernel.model_arrays(self), out)
        return self._evaluate(x, r, r_dot, u, linear)[0]

    def outputs(self, x: np.ndarray, r: np.ndarray, r_dot: np.ndarray,
                u: np.ndarray | None = None, linear: bool = False) -> np.ndarray:
        """All named outputs (:attr:`output_names`), shape (N, n_outputs), SI units."""
        return self.rhs_and_outputs(x, r, r_dot, u, linear)[1]

    def rhs_and_outputs(self, x: np.ndarray, r: np.ndarray, r_dot: np.ndarray,
                        u: np.ndarray | None = None, linear: bool = False, select=None,
                        flight: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(rhs, outputs)`` from one evaluation of the element forces.

        ``select``: indices of the outputs to compute (default all), in that order;
        ``flight`` (bool per tyre, with ``linear``): those tyres off the road (see
        :meth:`contact_mode_space`).
        """
        u = self._u(x, u)
        xdot, acc, q, v, d, dd, f, fa = self._evaluate(x, r, r_dot, u, linear, flight)
        defs = self.output_defs if select is None else [self.output_defs[i] for i in select]
        cols = []
        for _, kind, ref in defs:
            if kind == "acc":
                cols.append(acc @ ref)
            elif kind == "vel":
                cols.append(v @ ref)
            elif kind == "disp":
                cols.append(q @ ref)
            elif kind == "defl":
                cols.append(d[:, ref])
            elif kind == "defl_rate":
                cols.append(dd[:, ref])
            elif kind == "tire_force":
                cols.append(-f[:, ref])
            elif kind == "tire_load_ratio":
                cols.append(-f[:, ref] / self._static_load[ref])
            elif kind == "actuator_force":
                cols.append(fa[:, ref])
        return xdot, np.stack(cols, axis=1)

    def _u(self, x: np.ndarray, u: np.ndarray | None) -> np.ndarray:
        if u is None:
            return np.zeros((x.shape[0], self.n_actuators))
        return u

    def state_space(self) -> StateSpace:
        """Continuous linear model ``x' = A x + B [r, r_dot, u]``, ``y = C x + D [..]``.

        Exact for the linear part; nonlinear effects are ignored (switched to their linear
        nominal law). Inputs and outputs are named.
        """
        nx, nr, na = self.n_states, self.n_road, self.n_actuators
        ni = 2 * nr + na
        basis_x = np.eye(nx)
        zeros_r, zeros_u = np.zeros((nx, nr)), np.zeros((nx, na))
        A = self.rhs(basis_x, zeros_r, zeros_r, zeros_u, linear=True).T
        C = self.outputs(basis_x, zeros_r, zeros_r, zeros_u, linear=True).T
        eye_i = np.eye(ni)
        xi = np.zeros((ni, nx))
        r, rd, u = eye_i[:, :nr], eye_i[:, nr:2 * nr], eye_i[:, 2 * nr:]
        B = self.rhs(xi, r, rd, u, linear=True).T
        D = self.outputs(xi, r, rd, u, linear=True).T
        return StateSpace(A, B, C, D, self.state_names, self.input_names, self.output_names)

    @property
    def tire_ratio_outputs(self) -> tuple[str, ...]:
        """The ``tire_load_ratio`` output of each tyre, in tyre order (the order of
        :attr:`static_tire_loads` and of the ``flight`` flags of :meth:`contact_mode_space`)."""
        by_element = {ref: name for name, kind, ref in self.output_defs if kind == "tire_load_ratio"}
        return tuple(by_element[int(t)] for t in self._tires)

    def contact_mode_space(self, flight) -> StateSpace:
        """The affine dynamics of one contact mode of unilateral tyres (``tire_liftoff``).

        ``flight``: one bool per tyre (:attr:`tire_ratio_outputs` order); a tyre in flight
        carries no force (its dynamic force is minus its static load), the others follow the
        linear tyre law, and every other element its linear law. With the ``tire_liftoff``
        effect the dynamics are exactly this system while the tyres stay in their mode.
        Inputs ``[r..., r_rate..., u..., one]``: the last, a constant 1, carries the gravity
        load that a tyre in flight no longer balances (its columns of ``B`` and ``D``).
        """
        flight = np.asarray(flight, dtype=bool)
        if flight.shape != (self._tires.size,):
            raise ValueError(f"flight needs one flag per tyre ({self._tires.size}), got {flight.tolist()}")
        nx, nr, na = self.n_states, self.n_road, self.n_actuators
        ni = 2 * nr + na
        zero_x, zero_r, zero_u = np.zeros((1, nx)), np.zeros((1, nr)), np.zeros((1, na))
        xd0, y0 = self.rhs_and_outputs(zero_x, zero_r, zero_r, zero_u, linear=True, flight=flight)
        basis = np.eye(nx)
        zr, zu = np.zeros((nx, nr)), np.zeros((nx, na))
        xd, y = self.rhs_and_outputs(basis, zr, zr, zu, linear=True, flight=flight)
        A, C = (xd - xd0).T, (y - y0).T
        eye_i = np.eye(ni)
        xd, y = self.rhs_and_outputs(np.zeros((ni, nx)), eye_i[:, :nr], eye_i[:, nr:2 * nr],
                                     eye_i[:, 2 * nr:], linear=True, flight=flight)
        B = np.hstack([(xd - xd0).T, xd0.T])
        D = np.hstack([(y - y0).T, y0.T])
        return StateSpace(A, B, C, D, self.state_names, (*self.input_names, "one"), self.output_names)


def _columns(index: np.ndarray) -> slice | np.ndarray:
    """``index`` as a slice when it is a contiguous run (indexing then gives views), else itself."""
    if index.size and np.array_equal(index, np.arange(index[0], index[0] + index.size)):
        return slice(int(index[0]), int(index[0]) + index.size)
    return index
