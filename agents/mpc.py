"""Constrained model-predictive control: the preview LQR's problem with force, slew-rate and
travel limits, solved as a dense QP every control step (DAQP, a dual active-set solver).

Prediction model: the exact sampled-data model of :class:`~.preview.PreviewProblem` (plant,
Wk filters, road under the wheel, and ``N`` previewed road increments; ``N = 0`` without
preview), the road beyond the preview at its mean (no change), the force held over the step.
Over ``H`` steps the controller minimises the env's quadratic objective on the predicted
end-of-step outputs plus the preview LQR's cost-to-go ``X_H' P X_H`` as terminal cost, so
with no constraint active its first move *is* the LQR's (``-K X``, for any ``H``: the
principle of optimality) and constraints are what it adds:

* force ``|u_k| <= F_max`` [N] (the env's ``actuator_limits.max_force`` and its action scale);
* slew rate ``|u_k - u_{k-1}| <= R dt`` [N], ``u_{-1}`` the force delivered at the end of the
  last step (the ``actuator_force`` observation);
* suspension travel ``lo <= d_{k+1} <= hi`` [m] (the bump-stop clearances, else the travel
  limits), softened by one slack variable with a linear and a quadratic penalty so the QP
  is always feasible (an obstacle may make the hard limit unreachable).

The decision variables are the ``H`` force moves in units of ``F_max`` (so the QP is well
scaled). Limits of the model: the env's actuator reaches a new command at its slew rate within
the step instead of at once, and the bump stop and tyre lift-off are outside the linear model;
both only matter where the constraints bind. A QP that DAQP cannot solve falls back to the
clipped LQR action (counted in :attr:`MPCPolicy.fallbacks`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import envtools
from .baselines import FullStatePolicy
from .lqr import road_velocity_intensity
from .preview import PreviewProblem, preview_steps, preview_times

TRAVEL_OUTPUT = "susp_defl"
SLACK_PENALTY = (100.0, 100.0)
"""(linear, quadratic) penalty of the travel slack, per unit of the travel limit: violating the
limit by its whole size costs as much as 200 steps of the passive car's reward."""
OBSERVATIONS = ("body_acc", "wheel_acc", "susp_defl", "susp_vel", "actuator_force")
"""The sensors the MPC policy asks for: the defaults plus the delivered force (slew limit)."""


def _daqp():
    try:
        import daqp
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise ImportError("the MPC baseline needs the QP solver DAQP: "
                          "pip install 'suspension-gym[mpc]'") from exc
    return daqp


class MPCController:
    """Condensed QP of one (problem, objective, horizon, limits); :meth:`solve` per state.

    ``max_force`` [N], ``max_rate`` [N/s], ``travel`` ``(lo, hi)`` [m] of ``travel_output``
    (``None``/``inf``: no such constraint). ``problem`` must include ``travel_output`` among
    its outputs when ``travel`` is given.
    """

    def __init__(self, problem: PreviewProblem, objective, horizon: int, max_force: float = math.inf,
                 max_rate: float = math.inf, travel: tuple[float, float] | None = None,
                 travel_output: str = TRAVEL_OUTPUT) -> None:
        if not (isinstance(horizon, int) and horizon >= 1):
            raise ValueError(f"the MPC horizon must be a positive number of steps, got {horizon!r}")
        if not (max_force > 0 and max_rate > 0):
            raise ValueError(f"max_force and max_rate must be positive, got {max_force!r}, {max_rate!r}")
        if travel is not None and not (travel[0] < 0 < travel[1]):
            raise ValueError(f"travel limits must be (lo < 0 < hi) [m], got {travel!r}")
        self.problem, self.horizon = problem, horizon
        self.max_force, self.max_rate, self.travel = float(max_force), float(max_rate), travel
        self.K, P = problem.riccati(objective)
        w = np.array([float(objective.outputs.get(o, 0.0)) for o in problem.outputs])
        Ru = np.diag(np.asarray(objective.effort, dtype=float))
        A, B, Mx, Du = problem.Phi, problem.Gamma, problem.Mx, problem.Du
        n, m, H = A.shape[0], B.shape[1], horizon
        powers = [np.eye(n)]
        for _ in range(H):
            powers.append(A @ powers[-1])
        # y_{k+1} = Psi_k X0 + sum_j Theta_kj u_j;  X_H = A^H X0 + G U
        Psi = np.stack([Mx @ powers[k] for k in range(H)])  # (H, ny, n)
        Theta = np.zeros((H, Mx.shape[0], H, m))
        for k in range(H):
            Theta[k, :, k] = Du
            for j in range(k):
                Theta[k, :, j] = Mx @ powers[k - 1 - j] @ B
        Theta = Theta.reshape(H, Mx.shape[0], H * m)
        G = np.hstack([powers[H - 1 - j] @ B for j in range(H)])
        hess = np.einsum("kyi,y,kyj->ij", Theta, w, Theta) + np.kron(np.eye(H), Ru) + G.T @ P @ G
        lin = np.einsum("kyi,y,kyj->ij", Theta, w, Psi) + G.T @ P @ powers[H]
        self.scale = self.max_force if math.isfinite(self.max_force) else 1000.0
        s = self.scale
        self._H = 2.0 * s * s * hess
        self._F = 2.0 * s * lin  # f = F @ X0, in units of the scaled moves
        self._m = m
        nu = H * m
        self._n_slack = int(travel is not None)
        nz = self._nz = nu + self._n_slack
        self._nu = nu
        rows = []
        self._rate = math.isfinite(self.max_rate)
        if self._rate:  # u_k - u_{k-1}, the first against the delivered force
            rows.append(np.pad(np.eye(nu) - np.eye(nu, k=-m), ((0, 0), (0, self._n_slack))))
        if travel is not None:  # soft: d - e <= hi and -d - e <= -lo
            t = problem.outputs.index(travel_output)
            self._Ps = Psi[:, t, :]  # (H, n): the free response of the travel
            Ts = self._Ts_raw = Theta[:, t, :] * s  # travel per scaled move
            self._slack_unit = max(-travel[0], travel[1])  # e is in units of the limit
            e = np.full((H, 1), -self._slack_unit)
            rows += [np.hstack([Ts, e]), np.hstack([-Ts, e])]
            self._H = np.pad(self._H, ((0, 1), (0, 1)))
            self._H[-1, -1] = 2.0 * SLACK_PENALTY[1]
        self._A = np.vstack(rows) if rows else np.zeros((0, nz))

    def _bounds(self, X0: np.ndarray, f_prev: float) -> tuple[np.ndarray, np.ndarray]:
        """(upper, lower): simple bounds of the variables, then the rows of ``_A``."""
        s, big = self.scale, 1e30
        fm = self.max_force / s if math.isfinite(self.max_force) else big
        hi, lo = [np.full(self._nu, fm)], [np.full(self._nu, -fm)]
        if self._n_slack:
            hi.append([big])
            lo.append([0.0])
        if self._rate:
            step = np.full(self._nu, self.max_rate * self.problem.dt / s)
            shift = np.zeros(self._nu)
            shift[:self._m] = f_prev / s
            hi.append(shift + step)
            lo.append(shift - step)
        if self._n_slack:
            free = self._Ps @ X0
            hi += [self.travel[1] - free, free - self.travel[0]]
            lo += [np.full(2 * free.size, -big)]
        return np.concatenate(hi), np.concatenate(lo)

    def plan(self, X0: np.ndarray, f_prev: float = 0.0) -> dict[str, Any]:
        """The QP's solution from state ``X0`` and the last delivered force ``f_prev`` [N]:
        ``moves`` (H, n_act) [N], the predicted ``travel`` (H,) [m] (with travel limits), the
        travel ``slack`` [m] and DAQP's exit ``flag`` (1: optimal; <= 0: failed, and the moves
        are the clipped LQR action held)."""
        f = self._F @ X0
        if self._A.shape[0] == 0 and not math.isfinite(self.max_force):
            z, flag = -np.linalg.solve(self._H, f), 1
        else:
            if self._n_slack:
                f = np.append(f, SLACK_PENALTY[0])
            hi, lo = self._bounds(X0, f_prev)
            z, _, flag, _ = _daqp().solve(self._H, f, self._A, hi, lo, np.zeros(hi.size, dtype=np.int32))
            z = np.asarray(z)
        if flag <= 0:
            u = np.clip(-self.K @ X0, -self.max_force, self.max_force) / self.scale
            z = np.concatenate([np.tile(u, self.horizon), np.zeros(self._n_slack)])
        out = {"moves": z[:self._nu].reshape(self.horizon, self._m) * self.scale, "flag": int(flag)}
        if self._n_slack:
            out["travel"] = self._Ps @ X0 + self._Ts_raw @ z[:self._nu]
            out["slack"] = float(z[-1]) * self._slack_unit
        return out

    def solve(self, X0: np.ndarray, f_prev: float = 0.0) -> tuple[np.ndarray, int]:
        """First force move [N] (n_act,) and DAQP's exit flag (see :meth:`plan`)."""
        p = self.plan(X0, f_prev)
        return p["moves"][0], p["flag"]

def env_limits(env: Any) -> dict[str, Any]:
    """The limits an env's actuator and suspension impose: ``max_force`` [N] (the smaller of
    the action scale and ``actuator_limits.max_force``), ``max_rate`` [N/s] and ``travel``
    ``(lo, hi)`` [m] of the deflection (bump-stop clearances, else the task's travel limits)."""
    core = envtools.core_of(env)
    effects = core.asm.model.effects
    lim = effects.actuator_limits
    max_force = float(core.options.actuator.max_force)
    max_rate = math.inf
    if lim is not None:
        max_force, max_rate = min(max_force, lim.max_force), float(lim.max_rate)
    bump = effects.bump_stop
    if bump is not None:
        travel = (-float(bump.clearance), float(bump.rebound_clearance))
    else:
        comp, reb = envtools.task_of(env).travel_limits
        travel = (-float(comp), float(reb))
    return {"max_force": max_force, "max_rate": max_rate, "travel": travel}


class MPCPolicy(FullStatePolicy):
    """Constrained MPC of the env's objective (:class:`MPCController`), ``horizon`` steps,
    with ``preview`` [s] of road preview (0: none).

    Reads the full state, the delivered force (``actuator_force``) and, with preview, the
    ``preview_times`` observation (its :attr:`env_kwargs`, for control step ``dt`` [s]).
    The limits are the env's own (:func:`env_limits`) unless given. Force actuator only.
    """

    def __init__(self, horizon: int = 20, preview: float = 0.0, dt: float = 0.01, name: str | None = None,
                 limits: Mapping[str, Any] | None = None, road_class: str = "C", speed: float = 20.0) -> None:
        self.horizon, self.preview, self.dt = int(horizon), float(preview), float(dt)
        self.name = name or ("mpc-preview" if preview > 0 else "mpc")
        self.limits = dict(limits) if limits is not None else None
        self.road_class, self.speed = road_class, speed
        self.env_kwargs = {"full_state": True, "observations": OBSERVATIONS,
                           **({"preview_times": preview_times(preview, dt)} if preview > 0 else {})}
        self.controller: MPCController | None = None
        self.fallbacks = 0
        """QPs DAQP did not solve (the clipped LQR acted instead)."""
        self._key = None

    def _bind(self, env: Any) -> None:
        from ..envs.roads import ISO8608_CLASSES

        core = envtools.core_of(env)
        if self._semi:
            raise ValueError("the MPC baseline is designed for the force actuator")
        dt = float(core.options.dt)
        times = preview_times(self.preview, dt) if self.preview > 0 else ()
        names = list(core.layout.obs_names)
        missing = [n for n in ("actuator_force", *(f"preview_{t:g}s" for t in times)) if n not in names]
        if missing:
            raise ValueError(f"the MPC policy needs the observations {missing} (its env_kwargs)")
        self._f_idx = names.index("actuator_force")
        self._p_idx = np.array([names.index(f"preview_{t:g}s") for t in times], dtype=int)
        task = envtools.task_of(env)
        objective = task.quadratic_objective()
        key = (id(task.system), tuple(objective.outputs.items()), tuple(objective.effort), dt)
        if key == self._key:
            return
        limits = self.limits or env_limits(env)
        q = road_velocity_intensity(ISO8608_CLASSES[self.road_class], self.speed)
        outputs = list(dict.fromkeys([*objective.outputs, TRAVEL_OUTPUT]))
        problem = PreviewProblem(task.system, outputs, q, dt, preview_steps(self.preview, dt))
        self.controller = MPCController(problem, objective, self.horizon, limits["max_force"],
                                        limits["max_rate"], limits.get("travel"))
        self._key = key

    def force(self, obs: np.ndarray) -> np.ndarray:
        """MPC force move [N], (M, n_act)."""
        o = np.atleast_2d(np.asarray(obs, dtype=float))
        x, r = self._state(o)
        X = self.controller.problem.state(x, r, o[:, self._p_idx])
        out = np.empty((o.shape[0], self.controller._m))
        for i in range(o.shape[0]):
            out[i], flag = self.controller.solve(X[i], float(o[i, self._f_idx]))
            self.fallbacks += flag <= 0
        return out

    def act(self, obs: np.ndarray, info: Mapping[str, Any] | None = None) -> np.ndarray:
        obs = np.asarray(obs)
        x, _ = self._state(obs)
        return self._to_action(self.force(obs), x, obs.shape[:-1])
