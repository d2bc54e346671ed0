"""The best memoryless linear controller on a noisy, late preview sensor (what a linear actor can do).

:mod:`.preview` designs the preview LQR for an ideal sensor. The env's ``preview_sensor``
adds white height noise ``sigma`` [m] to every preview element each step and delivers the
preview ``L = latency / dt`` steps late; read through such a sensor the ideal design feeds the
noise straight into the force. This module finds the gain of the policy class a linear SAC
actor on the full state and the previews has: ``u = -K_s [x, r] - K_p p_meas`` [N], with
``p_meas`` the env's preview observation (``preview_times = (dt, ..., N_obs dt)``, each
element the road ``k dt`` ahead of the wheel ``L`` steps ago minus the road under it then,
plus noise).

Exact model: the state of :class:`~.preview.PreviewProblem` (horizon ``N_obs - L`` steps)
extended by the ``L`` past road increments, so ``p_meas = M Z + n``, ``Cov(n) = sigma^2 I``;
the closed loop ``Z+ = (Phi - Gamma K M') Z - Gamma K_p n + w`` gives the stationary mean
squares by one discrete Lyapunov equation. The mean per-step cost of the env's objective is
minimised over ``(K_s, K_p)`` by L-BFGS from the latency-compensated preview LQR (which is in
the class: it reads ``p_{L+j} - p_L``). Without noise that start is already optimal (test).

The cost is linear in the road intensity ``q`` and in ``sigma^2``, so over the env's road
distribution (classes and speeds drawn uniformly) the optimum of the mean cost is the design
at the mean intensity: ``design_intensity``. The sensor's distance error is not modelled.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import solve_discrete_lyapunov
from scipy.optimize import minimize

from . import envtools
from .preview import LQRPreviewPolicy, PreviewDesign, PreviewProblem, env_objective


def design_intensity(env: Any) -> float:
    """Mean road-velocity intensity [m^2/s] over the env's classes and its uniform speed range."""
    from ..envs.roads import ISO8608_CLASSES
    from .lqr import road_velocity_intensity

    classes, (v_lo, v_hi) = envtools.road_distribution(env)
    if not classes:
        raise ValueError("the noisy-preview design needs an ISO 8608 road distribution")
    return float(np.mean([road_velocity_intensity(ISO8608_CLASSES[c], 0.5 * (v_lo + v_hi)) for c in classes]))


@dataclass(frozen=True, eq=False)
class NoisyPreviewDesign:
    """Gains in the env's coordinates (``force = -[x, r] K_state' - p_meas K_preview'`` [N]) and
    the predicted stationary RMS values of the design road: ``rms`` maps ``a_w_rms``,
    ``tire_load_rms``, ``travel_rms`` [m], ``force_rms`` [N]; ``cost``: mean per-step cost,
    ``start_cost``: that of the latency-compensated preview LQR on the same sensor."""

    K_state: np.ndarray
    K_preview: np.ndarray
    cost: float
    start_cost: float
    rms: Mapping[str, float]


class _Model:
    def __init__(self, env: Any, q: float) -> None:
        core = envtools.core_of(env)
        self.dt = float(core.options.dt)
        sensor = core.options.preview_sensor
        names = list(core.layout.obs_names)
        self.n_obs = sum(1 for nm in names if nm.startswith("preview_") and nm.endswith("s"))
        self.lag, self.sigma = round(sensor.latency / self.dt), float(sensor.height_noise)
        if self.n_obs <= self.lag:
            raise ValueError(f"{self.n_obs} preview elements leave nothing after a {self.lag}-step latency")
        task = envtools.task_of(env)
        self.objective = env_objective(env)
        corners = tuple(core.asm.corners)
        self.groups = {"a_w_rms": tuple(core.asm.comfort_outputs),
                       "tire_load_rms": tuple(f"tire_load_ratio{c}" for c in corners),
                       "travel_rms": tuple(f"susp_defl{c}" for c in corners),
                       "force_rms": tuple(f"actuator_force{c}" for c in corners)}
        outs = list(dict.fromkeys([*self.objective.outputs, *(o for g in self.groups.values() for o in g)]))
        self.outs = outs
        p = self.problem = PreviewProblem(task.system, outs, q, self.dt, self.n_obs - self.lag)
        n, N, L = p.aug.A.shape[0], p.steps, self.lag
        self.n, nz = n, n + N + L
        self.Phi = np.zeros((nz, nz))
        self.Phi[:n + N, :n + N] = p.Phi
        if L:
            self.Phi[n + N, n] = 1.0  # the increment just entering the past is d_1
            self.Phi[n + N + np.arange(1, L), n + N + np.arange(L - 1)] = 1.0
        self.Q = np.zeros((nz, nz))
        self.Q[:n + N, :n + N] = p.Q
        self.G = np.vstack([p.Gamma, np.zeros((L, p.Gamma.shape[1]))])
        self.Mx = np.hstack([p.Mx, np.zeros((len(outs), L))])

        def col(j: int) -> int:  # increment r(t + j dt) - r(t + (j - 1) dt); j <= 0: the past
            return n + j - 1 if j >= 1 else n + N - j
        self.M = np.zeros((self.n_obs, nz))
        for k in range(1, self.n_obs + 1):
            self.M[k - 1, [col(j) for j in range(1 - L, k - L + 1)]] = 1.0
        self.w = np.array([self.objective.outputs.get(o, 0.0) for o in outs])

    def mean_squares(self, theta: np.ndarray) -> np.ndarray | None:
        Ks, Kp = theta[:self.n], theta[self.n:]
        K = (np.concatenate([Ks, np.zeros(self.Phi.shape[0] - self.n)]) + Kp @ self.M)[None, :]
        Acl = self.Phi - self.G @ K
        if np.max(np.abs(np.linalg.eigvals(Acl))) >= 1.0:
            return None
        nv = self.sigma ** 2 * float(Kp @ Kp)  # variance of the force the noise makes [N^2]
        S = solve_discrete_lyapunov(Acl, self.Q + nv * self.G @ self.G.T)
        Mc = self.Mx - self.problem.Du @ K
        return (np.einsum("ij,jk,ik->i", Mc, S, Mc) + self.problem._noise_ms
                + nv * self.problem.Du[:, 0] ** 2)

    def start(self) -> np.ndarray:
        K = self.problem.gain(self.objective)[0]
        Kd = K[self.n:]
        rel = Kd - np.append(Kd[1:], 0.0)  # weights on r(t + j dt) - r(t), j = 1..N
        Kp = np.zeros(self.n_obs)
        Kp[self.lag:] = rel
        if self.lag:
            Kp[self.lag - 1] -= rel.sum()  # r(t) - r(t - L dt) = p_meas[L - 1]
        return np.concatenate([K[:self.n], Kp])


def design_noisy_preview(env: Any, road_intensity: float | None = None) -> NoisyPreviewDesign:
    """The cost-minimising memoryless linear gain for ``env``'s preview sensor and objective
    (force actuator, one road input); ``road_intensity`` [m^2/s] defaults to
    :func:`design_intensity` (the gain depends on it through the signal-to-noise ratio)."""
    model = _Model(env, design_intensity(env) if road_intensity is None else float(road_intensity))
    theta0 = model.start()
    scale = np.abs(theta0) + 1e-3 * np.abs(theta0).max()

    def cost(z: np.ndarray) -> float:
        ms = model.mean_squares(z * scale)
        return 1e9 if ms is None else float(model.w @ ms)

    start_cost = cost(theta0 / scale)
    res = minimize(cost, theta0 / scale, method="L-BFGS-B", options={"maxiter": 2000, "maxfun": 10 ** 6})
    theta = res.x * scale if res.fun < start_cost else theta0
    ms = dict(zip(model.outs, model.mean_squares(theta)))
    rms = {k: float(np.sqrt(np.mean([ms[o] for o in g]))) for k, g in model.groups.items()}
    K_state = theta[None, :model.n] @ model.problem.aug.V.T
    return NoisyPreviewDesign(K_state, theta[None, model.n:], min(res.fun, start_cost), start_cost, rms)


_DESIGNS: dict[tuple, NoisyPreviewDesign] = {}
_MAX_DESIGNS = 16


def _design_key(env: Any, q: float) -> tuple:
    """Everything :class:`_Model` reads from ``env``, hashable (the system's matrices as bytes)."""
    core, task = envtools.core_of(env), envtools.task_of(env)
    objective, system, sensor = env_objective(env), task.system, core.options.preview_sensor
    return (float(core.options.dt), float(sensor.height_noise), float(sensor.latency),
            tuple(core.layout.obs_names), tuple(objective.outputs.items()), tuple(objective.effort),
            system.states, system.inputs, system.outputs,
            *(np.ascontiguousarray(m, dtype=np.float64).tobytes()
              for m in (system.A, system.B, system.C, system.D)),
            tuple(core.asm.corners), tuple(core.asm.comfort_outputs), float(q))


def cached_noisy_preview(env: Any) -> NoisyPreviewDesign:
    """:func:`design_noisy_preview` at :func:`design_intensity`, designed once per configuration
    (an L-BFGS run of ~10 s: residual agents on this controller rebuild it at every reset)."""
    q = design_intensity(env)
    key = _design_key(env, q)
    if key not in _DESIGNS:
        if len(_DESIGNS) >= _MAX_DESIGNS:
            _DESIGNS.pop(next(iter(_DESIGNS)))
        _DESIGNS[key] = design_noisy_preview(env, q)
    return _DESIGNS[key]


class NoisyPreviewPolicy(LQRPreviewPolicy):
    """:func:`design_noisy_preview` of the env it is reset on, clipped like ``lqr-preview``:
    it reads the preview as the sensor delivers it (no realignment), ``horizon`` [s] being
    the env's ``preview_times`` span."""

    def __init__(self, horizon: float = 0.25, dt: float = 0.01, name: str = "noisy-preview") -> None:
        super().__init__(horizon, dt, name=name, compensate_latency=False)

    def _bind(self, env: Any) -> None:
        key = self._key
        super()._bind(env)
        if self._key != key or not hasattr(self, "noisy"):
            self.noisy = cached_noisy_preview(env)
            steps = self.noisy.K_preview.shape[1]
            self.design = PreviewDesign(self.noisy.K_state, self.noisy.K_preview, self.dt, steps,
                                        self.noisy.cost, float("nan"))
