"""Sampled-data H2 (LQR) preview control: the best controller that sees the road ``T`` ahead.

The plant is :func:`.lqr.augment` of the simulator's linear system (vehicle, Wk filter states,
road elevation under the wheel, rigid road offset projected out), with white road velocity
``r' = w``, ``E[w(t) w(t + tau)] = q delta(tau)`` (:func:`.lqr.road_velocity_intensity`).
At the start of control step ``j`` (time ``t_j``) the controller knows the state and the road
elevations ``r(t_j + k dt)``, ``k = 1..N``, ``N = T / dt`` (the env's ``preview_times``
observation ``(dt, 2 dt, ..., T)``, each relative to the road under the wheel).

Exact discretisation. The preview states are the road increments of the coming steps,
``d_k = r(t_j + k dt) - r(t_j + (k - 1) dt)``: a shift register, ``d_k <- d_{k+1}``, fed at
its far end by the increment ``e = integral of w`` over ``[t_j + N dt, t_j + (N + 1) dt]``
(variance ``q dt``, independent of the past). Within the step the road velocity is its mean
``d_1 / dt`` (known: previewed) plus a zero-mean remainder that integrates to zero over the
step (a Brownian bridge), uncorrelated with the mean and hence, being Gaussian, independent
of it and of every sample: the preview cannot see it. So one step is

    xi+ = Phi xi + Gamma_u u + (Gamma_w / dt) d_1 + n,   Cov(n) = Qd - Gamma_w q Gamma_w' / dt,

with ``Phi, Gamma_u, Gamma_w`` the zero-order-hold integrals (one block exponential) and
``Qd`` the full one-step noise covariance (Van Loan, as :mod:`.lqr`). The cost is the
env's quadratic objective on the outputs at the end of the step, as in :mod:`.lqr`; the
discrete Riccati equation gives the optimal gain over every causal policy with this
information, the discrete Lyapunov equation the stationary cost of any gain. ``N = 0`` is
exactly :func:`.lqr.design_lqr`.

Limits: one road input (quarter cars); the env's roads stop at 2.83 cycles/m while the
model's white velocity does not (the same ~3.5 % tyre-load offset as :mod:`.frontier`), and
between samples the env's road is smoother than the bridge (the simulated cost is a little
lower than the predicted one). Neither force limits nor transients are modelled.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import expm, solve_discrete_are, solve_discrete_lyapunov

from ..envs.physics.statespace import StateSpace
from . import envtools
from .baselines import FullStatePolicy
from .lqr import QuadraticObjective, _discretise, _intensity, augment, road_velocity_intensity

PREVIEW_HORIZON = 0.25
"""Default horizon [s] of the ``lqr-preview`` baseline: the gain saturates there (0.25 to
0.5 s improves the predicted cost by 0.2 % on ``QuarterCar-v0``)."""


def env_objective(env: Any) -> QuadraticObjective:
    """The env's quadratic objective (:meth:`~suspension_gym.envs.gym.task.Task.quadratic_objective`)."""
    return envtools.task_of(env).quadratic_objective()


def preview_steps(horizon: float, dt: float) -> int:
    """Number of preview samples ``N = horizon / dt`` (``horizon`` [s] a whole number of ``dt``)."""
    n = round(float(horizon) / dt)
    if not (horizon >= 0 and abs(n * dt - horizon) <= 1e-9 * max(1.0, horizon)):
        raise ValueError(f"the preview horizon must be a non-negative multiple of dt = {dt} s, "
                         f"got {horizon!r}")
    return int(n)


def preview_times(horizon: float, dt: float) -> tuple[float, ...]:
    """The env's ``preview_times`` [s] a horizon needs: ``(dt, 2 dt, ..., horizon)``."""
    return tuple(round(k * dt, 12) for k in range(1, preview_steps(horizon, dt) + 1))


class PreviewProblem:
    """The discretised preview problem of one (system, outputs, intensity, dt, N), reusable.

    ``outputs`` names the system outputs whose mean squares are reported and weighted (in
    that order); the state is ``X = [xi, d_1..d_N]`` (see the module docstring).
    """

    def __init__(self, system: StateSpace, outputs: Sequence[str], road_intensity: float, dt: float,
                 steps: int) -> None:
        aug = self.aug = augment(system)
        if aug.n_road != 1:
            raise ValueError(f"the preview design is for one road input, the system has {aug.n_road}")
        if not (isinstance(steps, int | np.integer) and steps >= 0):
            raise ValueError(f"preview steps must be a non-negative integer, got {steps!r}")
        missing = [o for o in outputs if o not in system.outputs]
        if missing:
            raise ValueError(f"outputs {missing} not in the system; have {system.outputs}")
        self.outputs, self.steps, self.dt = tuple(outputs), int(steps), float(dt)
        q = _intensity(road_intensity, 1)
        n, m, N = aug.A.shape[0], aug.n_act, int(steps)
        _, _, Qd = _discretise(aug, dt, q)
        blk = np.zeros((n + m + 1, n + m + 1))
        blk[:n, :n], blk[:n, n:n + m], blk[:n, n + m:] = aug.A * dt, aug.Bu * dt, aug.Bw * dt
        E = expm(blk)
        Phi, Gu, Gw = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
        self.Phi = np.zeros((n + N, n + N))
        self.Phi[:n, :n] = Phi
        self.Q = np.zeros_like(self.Phi)
        if N:
            self.Phi[:n, n] = Gw[:, 0] / dt
            self.Phi[n + np.arange(N - 1), n + 1 + np.arange(N - 1)] = 1.0
            res = Qd - Gw @ q @ Gw.T / dt
            self.Q[:n, :n] = 0.5 * (res + res.T)
            self.Q[-1, -1] = q[0, 0] * dt
        else:
            self.Q[:n, :n] = Qd
        self.Gamma = np.vstack([Gu, np.zeros((N, m))])
        rows = [system.outputs.index(o) for o in outputs]
        Ca = np.hstack([aug.C[rows], np.zeros((len(rows), N))])
        self.Mx = Ca @ self.Phi
        self.Du = Ca @ self.Gamma + aug.Du[rows]
        self._noise_ms = np.einsum("ij,jk,ik->i", Ca, self.Q, Ca)

    def _weights(self, objective: QuadraticObjective) -> tuple[np.ndarray, np.ndarray]:
        unknown = [o for o in objective.outputs if o not in self.outputs]
        if unknown:
            raise ValueError(f"objective outputs {unknown} are not among the problem's {self.outputs}")
        w = np.array([float(objective.outputs.get(o, 0.0)) for o in self.outputs])
        return w, np.diag(np.asarray(objective.effort, dtype=float))

    def stage_cost(self, objective: QuadraticObjective) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(Q, R, S)``: the expected cost of one step is ``X'QX + u'Ru + 2 X'Su`` + noise."""
        w, Ru = self._weights(objective)
        Mw = self.Mx.T * w
        return Mw @ self.Mx, (self.Du.T * w) @ self.Du + Ru, Mw @ self.Du

    def riccati(self, objective: QuadraticObjective) -> tuple[np.ndarray, np.ndarray]:
        """``(K, P)``: optimal gain ``u = -K X`` [N] (n_act, n_xi + N) and cost-to-go matrix
        ``P`` (``X'PX``) of ``objective`` (DARE)."""
        Q, R, S = self.stage_cost(objective)
        P = solve_discrete_are(self.Phi, self.Gamma, Q, R, s=S)
        K = np.linalg.solve(R + self.Gamma.T @ P @ self.Gamma, self.Gamma.T @ P @ self.Phi + S.T)
        return K, P

    def gain(self, objective: QuadraticObjective) -> np.ndarray:
        """Optimal gain ``u = -K X`` [N] (n_act, n_xi + N) for ``objective`` (DARE)."""
        return self.riccati(objective)[0]

    def state(self, x: np.ndarray, road: np.ndarray, preview: np.ndarray) -> np.ndarray:
        """``X`` (M, n_xi + N) from states (M, n_x), road (M, 1) [m] and relative previews
        (M, N) [m] (``p_k = r(t + k dt) - r(t)``)."""
        xi = np.concatenate([x, road], axis=1) @ self.aug.V
        d = np.diff(preview, axis=1, prepend=0.0) if preview.shape[1] else preview
        return np.concatenate([xi, d], axis=1)

    def mean_squares(self, gain: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """(stationary mean square of each output at the end of a step, of each command [N^2])
        under ``u = -gain X`` (None: passive). ``ValueError`` if the closed loop is unstable."""
        K = np.zeros((self.Gamma.shape[1], self.Phi.shape[0])) if gain is None else np.asarray(gain)
        Acl = self.Phi - self.Gamma @ K
        if np.max(np.abs(np.linalg.eigvals(Acl))) >= 1:
            raise ValueError("closed loop is unstable")
        S = solve_discrete_lyapunov(Acl, self.Q)
        M = self.Mx - self.Du @ K
        return np.einsum("ij,jk,ik->i", M, S, M) + self._noise_ms, np.einsum("ij,jk,ik->i", K, S, K)

    def cost(self, objective: QuadraticObjective, gain: np.ndarray | None) -> float:
        """Mean per-step cost of ``objective`` under ``u = -gain X``."""
        w, Ru = self._weights(objective)
        ms, mu = self.mean_squares(gain)
        return float(w @ ms + np.diag(Ru) @ mu)

    def env_gains(self, gain: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``gain`` in the env's coordinates: ``(K_state, K_preview)`` with ``u = -K_state [x, r]
        - K_preview p``, ``p_k = r(t + k dt) - r(t)`` [m] the relative previews."""
        n = self.aug.A.shape[0]
        Kxi, Kd = gain[:, :n], gain[:, n:]
        # sum_k Kd_k (p_k - p_{k-1}) = sum_k p_k (Kd_k - Kd_{k+1}), p_0 = 0, Kd_{N+1} = 0
        Kp = Kd - np.hstack([Kd[:, 1:], np.zeros((Kd.shape[0], 1))]) if Kd.size else Kd
        return Kxi @ self.aug.V.T, Kp


@dataclass(frozen=True, eq=False)
class PreviewDesign:
    """A preview gain in the env's coordinates and its predicted performance.

    ``u = -K_state [x, r] - K_preview p`` [N]: ``x`` the system states (plant, filters), ``r``
    the road under the wheel [m], ``p`` the env's ``preview_times`` observation (road at
    ``k dt`` ahead minus ``r`` [m], ``k = 1..steps``). ``expected_cost``: predicted mean
    per-step cost (negative reward) on a white-velocity road of the design intensity.
    """

    K_state: np.ndarray
    K_preview: np.ndarray
    dt: float
    steps: int
    expected_cost: float
    passive_cost: float

    @property
    def horizon(self) -> float:
        """Preview horizon [s]."""
        return self.steps * self.dt

    def force(self, x: np.ndarray, road: np.ndarray, preview: np.ndarray) -> np.ndarray:
        """Force command [N], (M, n_act), from states (M, n_x), road (M, 1) and previews (M, N)."""
        return -np.concatenate([x, road], axis=1) @ self.K_state.T - preview @ self.K_preview.T


def design_preview(system: StateSpace, objective: QuadraticObjective, road_intensity: float, dt: float,
                   horizon: float) -> PreviewDesign:
    """Optimal sampled-data preview controller for ``objective`` with ``horizon`` [s] of preview.

    ``road_intensity`` [m^2/s] scales the predicted costs only, not the gain.
    """
    if not dt > 0:
        raise ValueError(f"the control step dt must be positive, got {dt!r}")
    steps = preview_steps(horizon, dt)
    problem = PreviewProblem(system, list(objective.outputs), road_intensity, dt, steps)
    K = problem.gain(objective)
    try:
        passive = problem.cost(objective, None)
    except ValueError:
        passive = float("inf")
    Ks, Kp = problem.env_gains(K)
    return PreviewDesign(Ks, Kp, float(dt), steps, problem.cost(objective, K), passive)


def design_for_env(env: Any, horizon: float, road_class: str = "C", speed: float = 20.0) -> PreviewDesign:
    """:func:`design_preview` for an env's own system, objective and control step."""
    from ..envs.roads import ISO8608_CLASSES

    core = envtools.core_of(env)
    q = road_velocity_intensity(ISO8608_CLASSES[road_class], speed)
    task = envtools.task_of(env)
    return design_preview(task.system, task.quadratic_objective(), q, float(core.options.dt), horizon)


def preview_kwargs(horizon: float, dt: float = 0.01) -> Mapping[str, Any]:
    """Env keywords a preview controller of ``horizon`` [s] needs (full state, previews)."""
    return {"full_state": True, "preview_times": preview_times(horizon, dt)}


class LQRPreviewPolicy(FullStatePolicy):
    """Sampled-data preview LQR of the env's objective (:func:`design_preview`), clipped to the
    actuator's force limit like :class:`~.baselines.LQRPolicy`.

    Needs the full state and the previews ``preview_times = (dt, ..., horizon)`` (its
    :attr:`env_kwargs`, for control step ``dt`` [s]); the gain is designed on the first
    :meth:`reset` from that env's system and reward. ``road_class`` and ``speed`` only set the
    intensity of the predicted cost. Force actuator only.

    With ``compensate_latency`` (default) the controller knows its sensor's latency ``L dt``
    (the env's ``preview_sensor.latency``, a timestamp in a real system): the preview measured
    ``L`` steps ago holds the road from then, so ``p_{L+j} - p_L`` is the road ``j`` steps ahead
    of now, exactly, and the gain is designed for the ``horizon - L dt`` that remains. Height
    noise and distance errors are not compensated (unknown to the controller).
    """

    def __init__(self, horizon: float = PREVIEW_HORIZON, dt: float = 0.01, name: str = "lqr-preview",
                 road_class: str = "C", speed: float = 20.0, compensate_latency: bool = True) -> None:
        self.horizon, self.dt, self.name = float(horizon), float(dt), name
        self.road_class, self.speed = road_class, speed
        self.compensate_latency = bool(compensate_latency)
        self._lag = 0
        self.env_kwargs = preview_kwargs(horizon, dt)
        self.design: PreviewDesign | None = None
        self._key = None

    def _bind(self, env: Any) -> None:
        core = envtools.core_of(env)
        if self._semi:
            raise ValueError("lqr-preview is designed for the force actuator")
        times = preview_times(self.horizon, float(core.options.dt))
        names = list(core.layout.obs_names)
        missing = [f"preview_{t:g}s" for t in times if f"preview_{t:g}s" not in names]
        if missing:
            raise ValueError(f"lqr-preview needs the env keyword preview_times={times} (missing {missing})")
        self._p_idx = np.array([names.index(f"preview_{t:g}s") for t in times], dtype=int)
        dt = float(core.options.dt)
        lag = round(core.options.preview_sensor.latency / dt) if self.compensate_latency else 0
        if lag >= len(times):
            raise ValueError(f"the preview latency ({lag} steps) leaves nothing of the "
                             f"{self.horizon} s horizon")
        task = envtools.task_of(env)
        objective = task.quadratic_objective()
        key = (id(task.system), tuple(objective.outputs.items()), tuple(objective.effort), dt, lag)
        if key != self._key:
            self.design = design_for_env(env, (len(times) - lag) * dt, self.road_class, self.speed)
            self._key, self._lag = key, lag

    def force(self, obs: np.ndarray) -> np.ndarray:
        """Unclipped preview-LQR force [N], (M, n_act)."""
        o = np.atleast_2d(np.asarray(obs, dtype=float))
        x, r = self._state(o)
        p = o[:, self._p_idx]
        if self._lag:  # realign the delayed preview on the road under the wheel now
            p = p[:, self._lag:] - p[:, self._lag - 1:self._lag]
        return self.design.force(x, r, p)

    def act(self, obs: np.ndarray, info: Mapping[str, Any] | None = None) -> np.ndarray:
        obs = np.asarray(obs)
        x, _ = self._state(obs)
        return self._to_action(self.force(obs), x, obs.shape[:-1])
