"""Batched, fixed-step simulator shared by every environment, benchmark and reproduction.

One :class:`Simulator` advances ``N`` vehicles by one *control step* ``dt`` made of
``substeps`` physics steps ``h = dt / substeps``. Linear models (with any weighting filters
carried as states) use the exact lifted map of :mod:`.discretize`; models with nonlinear
effects use classical RK4 on the same right-hand side, with the step chosen from the
fastest mode. Actuator force saturation, transport delay and (without a lag state) slew
limiting are applied to the command sequence before it reaches the plant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..physics import rhs_kernel
from ..physics.network import VehicleModel
from ..physics.statespace import StateSpace
from .discretize import lift

MAX_EXACT_SUBSTEP = 1e-3
"""Longest physics step of the exact path [s]: the road is sampled at least this often."""
RK4_STABILITY = 0.25
"""RK4 step times the fastest eigenvalue magnitude; 0.25 keeps errors ~1e-5 per cycle."""


@dataclass
class SimState:
    """Batched simulator state (plain arrays, so it pickles and copies cheaply)."""

    x: np.ndarray
    """Plant states then weighting-filter states, (N, n_states)."""
    commands: np.ndarray
    """Past force commands for the transport delay, (N, n_history, n_act) [N]."""
    force: np.ndarray
    """Last force applied to the plant, (N, n_act) [N]."""

    def copy(self) -> SimState:
        return SimState(self.x.copy(), self.commands.copy(), self.force.copy())

    def take(self, index) -> SimState:
        return SimState(self.x[index], self.commands[index], self.force[index])

    def put(self, index, other: SimState) -> None:
        self.x[index] = other.x
        self.commands[index] = other.commands
        self.force[index] = other.force


class Simulator:
    """Fixed-step simulator of a :class:`VehicleModel`.

    Parameters
    ----------
    model:
        The vehicle (with its effects).
    dt:
        Control / output time step [s].
    substeps:
        Physics steps per control step; default from :data:`MAX_EXACT_SUBSTEP` (linear) or
        from the fastest mode (RK4).
    weightings:
        ``{name: (output, filter)}``: SISO filters (e.g. ISO 2631 Wk as a
        :class:`StateSpace`) driven by a model output; ``name`` becomes an extra output.
    method:
        ``"auto"`` (exact if the model is linear), ``"exact"`` or ``"rk4"``.
    """

    def __init__(self, model: VehicleModel, dt: float, substeps: int | None = None,
                 weightings: dict[str, tuple[str, StateSpace]] | None = None,
                 method: str = "auto") -> None:
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"dt must be a positive time step in seconds, got {dt!r}")
        if method not in ("auto", "exact", "rk4"):
            raise ValueError(f"method must be 'auto', 'exact' or 'rk4', got {method!r}")
        if method == "exact" and not model.is_linear:
            raise ValueError(f"model has nonlinear effects {model.effects.active}; use method='rk4'")
        self.model = model
        self.dt = float(dt)
        self.method = "exact" if method == "auto" and model.is_linear else (
            "rk4" if method == "auto" else method)
        self.weightings = dict(weightings or {})
        ss = model.state_space()
        for name, (output, filt) in self.weightings.items():
            ss = ss.series_filter(output, filt, name)
        self.system = ss
        self._filters = [(model.output_index(o), f) for o, f in self.weightings.values()]
        self._filter_inputs = [i for i, _ in self._filters]
        if substeps is None:
            h_max = MAX_EXACT_SUBSTEP
            if self.method == "rk4":
                h_max = min(h_max, RK4_STABILITY / _fastest_rate(model, ss.A))
            substeps = max(1, math.ceil(self.dt / h_max - 1e-9))
        if int(substeps) != substeps or substeps < 1:
            raise ValueError(f"substeps must be a positive integer, got {substeps!r}")
        self.substeps = int(substeps)
        self.h = self.dt / self.substeps
        nr, na = model.n_road, model.n_actuators
        if self.method == "exact":
            self.lifted = lift(ss.A, ss.B, nr, na, self.h, self.substeps)
            # Transposed once so the hot path is x @ M (row-major batches).
            self._PhiT = np.ascontiguousarray(self.lifted.Phi.T)
            self._RT = np.ascontiguousarray(self.lifted.R.T)
            self._UT = np.ascontiguousarray(self.lifted.U.T)
        self._CT = np.ascontiguousarray(ss.C.T)
        self._DT = np.ascontiguousarray(ss.D.T)
        lag = model.effects.actuator_lag
        delay = lag.delay if lag is not None else 0.0
        self.delay_substeps = round(delay / self.h)
        # Command applied at substep j of step k was issued at step k + offset[j].
        self._offsets = np.floor((np.arange(self.substeps) - self.delay_substeps)
                                 / self.substeps).astype(int)
        self.n_history = int(-self._offsets.min()) if self.substeps else 0
        lim = model.effects.actuator_limits
        self._max_force = lim.max_force if lim is not None else math.inf
        self._max_rate = lim.max_rate if lim is not None else math.inf
        self._discrete_rate = math.isfinite(self._max_rate) and not (
            lag is not None and lag.time_constant > 0)

    # --- what the environments and the diagnosis read -----------------------------------
    @property
    def PhiT(self) -> np.ndarray:
        """``lifted.Phi.T`` (n_states, n_states): state transition of one control step,
        transposed for row-major batches ``x_next = x @ PhiT + ...`` (exact path only)."""
        return self._exact("_PhiT")

    @property
    def RT(self) -> np.ndarray:
        """``lifted.R.T`` ((S + 1) n_road, n_states): effect of the road samples of the step
        (sample-major, ``road.reshape(N, -1)``) on the next state (exact path only)."""
        return self._exact("_RT")

    @property
    def UT(self) -> np.ndarray:
        """``lifted.U.T`` (S n_act, n_states): effect of the per-substep forces [N]
        (``seq.reshape(N, -1)``) on the next state (exact path only)."""
        return self._exact("_UT")

    @property
    def CT(self) -> np.ndarray:
        """``system.C.T``: outputs ``y = x @ CT + [r, r', force] @ DT``."""
        return self._CT

    @property
    def DT(self) -> np.ndarray:
        """``system.D.T``: feedthrough of road [m], road rate [m/s] and force [N] to the outputs."""
        return self._DT

    def _exact(self, name: str) -> np.ndarray:
        if self.method != "exact":
            raise ValueError(f"the lifted map exists on the exact path only (method is {self.method!r})")
        return getattr(self, name)

    @property
    def max_force(self) -> float:
        """Force saturation of the commands [N] (``actuator_limits``); ``inf`` when unlimited."""
        return self._max_force

    @property
    def max_rate(self) -> float:
        """Slew-rate limit of the force [N/s] (``actuator_limits``); ``inf`` when unlimited."""
        return self._max_rate

    @property
    def rate_limits_commands(self) -> bool:
        """True when the slew limit is applied to the per-substep command sequence (a finite
        ``max_rate`` without an ``actuator_lag`` state, which otherwise limits it itself)."""
        return self._discrete_rate

    # --- sizes -------------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return self.system.A.shape[0]

    @property
    def output_names(self) -> tuple[str, ...]:
        return self.system.outputs

    def output_index(self, name: str) -> int:
        if name not in self.system.outputs:
            raise ValueError(f"no output {name!r}; outputs: {', '.join(self.system.outputs)}")
        return self.system.outputs.index(name)

    def initial_state(self, n: int, x0: np.ndarray | None = None) -> SimState:
        """Vehicles at rest in static equilibrium (or at plant states ``x0``, (n, n_plant))."""
        x = np.zeros((n, self.n_states))
        if x0 is not None:
            x0 = np.asarray(x0, dtype=float)
            x[:, :x0.shape[-1]] = x0
        na = self.model.n_actuators
        return SimState(x, np.zeros((n, self.n_history, na)), np.zeros((n, na)))

    def equilibrium_state(self, road: np.ndarray) -> SimState:
        """Vehicles at rest in static equilibrium over road elevations ``road`` (N, n_road).

        Exact for the linear dynamics; for nonlinear models it is exact whenever the road
        heights shift the whole vehicle rigidly (equal heights under every wheel).
        """
        road = np.atleast_2d(np.asarray(road, dtype=float))
        state = self.initial_state(road.shape[0])
        if np.any(road != 0):
            ss = self.model.state_space()
            nr = self.model.n_road
            x_static = -np.linalg.solve(ss.A, ss.B[:, :nr] @ road.T).T
            state.x[:, :x_static.shape[1]] = x_static
        return state

    # --- stepping ----------------------------------------------------------------------
    def _command_sequence(self, state: SimState, command: np.ndarray) -> np.ndarray:
        """Per-substep forces into the plant (N, S, n_act); updates the delay history."""
        command = np.clip(command, -self._max_force, self._max_force)
        if self.n_history:
            stacked = np.concatenate([state.commands, command[:, None, :]], axis=1)
            seq = stacked[:, self.n_history + self._offsets]
            state.commands = stacked[:, 1:]
        else:
            seq = np.broadcast_to(command[:, None, :], (command.shape[0], self.substeps,
                                                        command.shape[1]))
        if self._discrete_rate:
            seq = np.array(seq)
            step = self._max_rate * self.h
            prev = state.force
            for j in range(self.substeps):
                prev = prev + np.clip(seq[:, j] - prev, -step, step)
                seq[:, j] = prev
        state.force = np.array(seq[:, -1])
        return seq

    def step(self, state: SimState, road: np.ndarray, command: np.ndarray | None = None
             ) -> np.ndarray:
        """Advance ``state`` in place by one control step and return the outputs at its end.

        ``road``: (N, S+1, n_road) elevations [m] at the substep boundaries (sample 0 is the
        start of the step); ``command``: (N, n_act) force command [N], held over the step.
        Returns (N, n_outputs) in :attr:`output_names` order.
        """
        n = state.x.shape[0]
        na = self.model.n_actuators
        if command is None:
            command = np.zeros((n, na))
        seq = self._command_sequence(state, command)
        rate_last = (road[:, -1] - road[:, -2]) / self.h
        if self.method == "exact":
            x = state.x @ self._PhiT
            x += road.reshape(n, -1) @ self._RT
            if na:
                x += seq.reshape(n, -1) @ self._UT
            state.x = x
            u_in = np.concatenate([road[:, -1], rate_last, seq[:, -1]], axis=1)
            return x @ self._CT + u_in @ self._DT
        state.x = self._rk4(state.x, road, seq)
        return self.outputs(state.x, road[:, -1], rate_last, seq[:, -1])

    def trajectory(self, state: SimState, road: np.ndarray, commands: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``state`` in place over ``T - 1`` control steps in one call.

        ``road``: (N, T, n_road) elevations [m] at the control steps, linear inside each step
        (as a log's samples); ``commands``: (N, T-1, n_act) force commands [N], each held over its
        step. Returns the states (N, T, n_states), index 0 the start, and the force [N] applied
        in the last substep of each step (N, T-1, n_act). Same as ``T - 1`` calls of
        :meth:`step`; with numba (``[fast]``) the RK4 path runs as one compiled loop, which
        makes a long replay cheaper than any batch of short ones.
        """
        road, commands = np.asarray(road, dtype=float), np.asarray(commands, dtype=float)
        nr, na = self.model.n_road, self.model.n_actuators
        if road.ndim != 3 or road.shape[2] != nr:
            raise ValueError(f"road must be (N, T, {nr}) elevations in m, got shape {road.shape}")
        n, n_t = road.shape[:2]
        want = (n, max(n_t - 1, 0), na)
        if commands.shape != want:
            raise ValueError(f"commands must be (N, T-1, n_act) = {want} in N, got shape {commands.shape}")
        if not (self.method == "rk4" and rhs_kernel.AVAILABLE and not self._filters):
            frac = np.arange(self.substeps + 1) / self.substeps
            xs = np.empty((n, n_t, self.n_states))
            applied = np.empty((n, max(n_t - 1, 0), self.model.n_actuators))
            xs[:, 0] = state.x
            for t in range(n_t - 1):
                seg = road[:, t, None] + frac[None, :, None] * (road[:, t + 1] - road[:, t])[:, None]
                self.step(state, seg, commands[:, t])
                xs[:, t + 1], applied[:, t] = state.x, state.force
            return xs, applied
        cmd = np.clip(commands, -self._max_force, self._max_force)
        if self.n_history:
            stacked = np.concatenate([state.commands, cmd], axis=1)
            seq = stacked[:, self.n_history + np.arange(n_t - 1)[:, None] + self._offsets[None, :]]
            state.commands = stacked[:, n_t - 1:]
        else:
            seq = np.broadcast_to(cmd[:, :, None, :], (*cmd.shape[:2], self.substeps, cmd.shape[2]))
        rate_step = self._max_rate * self.h if self._discrete_rate else math.inf
        f = np.ascontiguousarray
        xs, applied = rhs_kernel.trajectory(
            f(state.x, dtype=float), f(state.force, dtype=float), f(road, dtype=float), f(seq, dtype=float),
            float(rate_step), float(self.h), *rhs_kernel.model_arrays(self.model))
        if n_t > 1:
            state.x, state.force = xs[:, -1].copy(), applied[:, -1].copy()
        return xs, applied

    def outputs(self, x: np.ndarray, r: np.ndarray, r_dot: np.ndarray, force: np.ndarray
                ) -> np.ndarray:
        """Outputs (plant then weighted) at states ``x`` with road ``r``, ``r_dot`` and force."""
        if self.method == "exact":
            return x @ self._CT + np.concatenate([r, r_dot, force], axis=1) @ self._DT
        nxp = self.model.n_states
        y = self.model.outputs(x[:, :nxp], r, r_dot, force)
        extra = []
        off = nxp
        for idx, f in self._filters:
            nf = f.A.shape[0]
            z = x[:, off:off + nf]
            extra.append(z @ f.C.T + y[:, idx:idx + 1] @ f.D.T)
            off += nf
        return np.concatenate([y, *extra], axis=1) if extra else y

    def _deriv(self, x, r, rd, u):
        nxp = self.model.n_states
        if not self._filters:
            return self.model.rhs(x, r, rd, u)
        xdot, y = self.model.rhs_and_outputs(x[:, :nxp], r, rd, u, select=self._filter_inputs)
        parts = [xdot]
        off = nxp
        for j, (_, f) in enumerate(self._filters):
            nf = f.A.shape[0]
            z = x[:, off:off + nf]
            parts.append(z @ f.A.T + y[:, j:j + 1] @ f.B.T)
            off += nf
        return np.concatenate(parts, axis=1)

    def _rk4(self, x, road, seq):
        h = self.h
        if rhs_kernel.AVAILABLE and not self._filters:
            f = np.asarray
            return rhs_kernel.rk4(f(x, dtype=float), f(road, dtype=float), f(seq, dtype=float), float(h),
                                  *rhs_kernel.model_arrays(self.model))
        for j in range(self.substeps):
            r0, r1 = road[:, j], road[:, j + 1]
            rd = (r1 - r0) / h
            rm = 0.5 * (r0 + r1)
            u = seq[:, j]
            k1 = self._deriv(x, r0, rd, u)
            k2 = self._deriv(x + 0.5 * h * k1, rm, rd, u)
            k3 = self._deriv(x + 0.5 * h * k2, rm, rd, u)
            k4 = self._deriv(x + h * k3, r1, rd, u)
            x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        return x


def _fastest_rate(model: VehicleModel, A: np.ndarray) -> float:
    """Upper estimate of the fastest eigenvalue magnitude [1/s], nonlinear stiffening included."""
    rate = float(np.max(np.abs(np.linalg.eigvals(A)))) if A.size else 1.0
    fx = model.effects
    m_min = float(np.min(model.mass[model.translational])) if model.translational.any() else 1.0
    extra_k, extra_c = 0.0, 0.0
    if fx.bump_stop is not None:
        extra_k += fx.bump_stop.max_stiffness
    if fx.tire_contact is not None:
        tc = fx.tire_contact
        w = float(np.max(model.static_tire_loads))
        # Contact stiffens with penetration; allow for three times the static load.
        delta = (3 * w / tc.stiffness) ** (1 / tc.exponent)
        extra_k += tc.exponent * tc.stiffness * delta ** (tc.exponent - 1)
        extra_c += tc.damping
    if fx.damper_asymmetry is not None:
        extra_c += max(fx.damper_asymmetry.rebound_damping, fx.damper_asymmetry.compression_damping)
    if fx.damper_knee is not None and fx.damper_knee.high_speed_ratio > 1:
        c_side = float(np.max(model.c)) if model.c.size else 0.0
        if fx.damper_asymmetry is not None:
            c_side = max(c_side, fx.damper_asymmetry.rebound_damping, fx.damper_asymmetry.compression_damping)
        extra_c += (fx.damper_knee.high_speed_ratio - 1.0) * c_side
    if fx.coulomb_friction is not None:
        extra_c += fx.coulomb_friction.friction_force / fx.coulomb_friction.smoothing_velocity
    k_max = float(np.max(model.k)) + extra_k if model.k.size else extra_k
    c_max = float(np.max(model.c)) + extra_c if model.c.size else extra_c
    return max(rate, math.sqrt(2 * k_max / m_min), 2 * c_max / m_min)
