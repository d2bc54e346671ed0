"""LQR for the environments' quadratic objective: the optimum of the linear, unconstrained
problem without road preview (full state, unlimited force), the bound a learned agent is
measured against there (with preview: :mod:`.preview`; with limits: :mod:`.mpc`).

The objective (:class:`~suspension_gym.envs.gym.task.QuadraticObjective`) and the plant come
from the environment's task (``env.unwrapped.task.problem``). The plant is the simulator's
own linear system (vehicle states followed by the ISO 2631 weighting-filter states,
:attr:`Simulator.system`, inputs ``[road..., road_rate..., actuator_command...]``), never a
second model. It is augmented with one state per road
input, the elevation under that wheel ``r`` [m], driven by white road velocity
``r' = w``: an ISO 8608 road ``Gd(n) = Gd(n0) (n / n0)^-2`` seen at speed ``v`` has the
one-sided temporal elevation PSD ``Gd(n0) n0^2 v / f^2``, so its velocity is white with
one-sided PSD ``4 pi^2 Gd(n0) n0^2 v`` [(m/s)^2/Hz], i.e. ``E[w(t) w(t+tau)] = q delta(tau)``
with ``q = 2 pi^2 Gd(n0) n0^2 v`` [m^2/s]
(:func:`~suspension_gym.envs.roads.iso8608.road_velocity_intensity`).

Raising every wheel and the road by the same constant changes no force, so the augmented
system has one uncontrollable, cost-free integrator per road input (the static offsets
``x_s = -A^-1 B_r e_j``). They are projected out before the Riccati equation is solved,
which also makes the gain invariant to road height: the feedback only sees deflections.

Two designs:

* ``"discrete"`` (default): the exact sampled-data problem of an environment with control
  step ``dt``: force held over the step, cost evaluated on the outputs at the end of each
  step (the reward's sampling), noise covariance of one step from Van Loan's formula;
  solved with :func:`scipy.linalg.solve_discrete_are`. For a linear model with full-state
  feedback and no preview this is the optimum of the environment's expected reward.
* ``"continuous"``: :func:`scipy.linalg.solve_continuous_are` on ``z = C x + D u``; the
  limit of the discrete design for ``dt -> 0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import (
    expm,
    null_space,
    solve_continuous_are,
    solve_continuous_lyapunov,
    solve_discrete_are,
    solve_discrete_lyapunov,
)

from ..envs.gym.task import QuadraticObjective
from ..envs.physics.statespace import StateSpace
from ..envs.roads.iso8608 import ISO8608_N0, road_velocity_intensity

__all__ = ["ISO8608_N0", "Augmented", "LQRDesign", "QuadraticObjective", "SampledProblem", "augment",
           "design_lqr", "expected_cost", "road_velocity_intensity"]

@dataclass(frozen=True, eq=False)
class Augmented:
    """Plant + filters + road states, rigid road-offset directions projected out.

    ``x_full = [x, r]`` (system states then road elevations); reduced coordinates
    ``xi = V.T @ x_full``. ``A, Bu, Bw`` act on ``xi``; ``C, Du`` give all system outputs.
    """

    A: np.ndarray
    Bu: np.ndarray
    Bw: np.ndarray
    C: np.ndarray
    Du: np.ndarray
    V: np.ndarray
    n_road: int
    n_act: int


def augment(system: StateSpace) -> Augmented:
    """Augment ``system`` with road-elevation states and remove the rigid offsets."""
    ins = system.inputs
    roads = [i for i, n in enumerate(ins) if not n.endswith(("_rate", "_command"))]
    rates = [ins.index(f"{ins[i]}_rate") for i in roads]
    acts = [i for i, n in enumerate(ins) if n.endswith("_command")]
    n, nr = system.A.shape[0], len(roads)
    A = np.zeros((n + nr, n + nr))
    A[:n, :n] = system.A
    A[:n, n:] = system.B[:, roads]
    Bu = np.vstack([system.B[:, acts], np.zeros((nr, len(acts)))])
    Bw = np.vstack([system.B[:, rates], np.eye(nr)])
    C = np.hstack([system.C, system.D[:, roads]])
    Du = system.D[:, acts]
    # Static offsets: x_s = -A^-1 B_r e_j with the road raised by e_j.
    x_static = -np.linalg.solve(system.A, system.B[:, roads])
    Vn = np.vstack([x_static, np.eye(nr)])
    V = null_space(Vn.T)
    return Augmented(V.T @ A @ V, V.T @ Bu, V.T @ Bw, C @ V, Du, V, nr, len(acts))


def _intensity(q, n_road: int) -> np.ndarray:
    q = np.broadcast_to(np.asarray(q, dtype=float), (n_road,))
    if not np.all(q >= 0):
        raise ValueError(f"road intensities must be non-negative, got {q}")
    return np.diag(q)


def _discretise(aug: Augmented, dt: float, q: np.ndarray):
    """ZOH ``(Phi, Gamma)`` and the one-step noise covariance ``Qd`` (Van Loan)."""
    n, m = aug.A.shape[0], aug.n_act
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = aug.A * dt, aug.Bu * dt
    E = expm(M)
    Phi, Gamma = E[:n, :n], E[:n, n:]
    G = np.zeros((2 * n, 2 * n))
    G[:n, :n], G[:n, n:], G[n:, n:] = -aug.A * dt, aug.Bw @ q @ aug.Bw.T * dt, aug.A.T * dt
    F = expm(G)
    Qd = Phi @ F[:n, n:]
    return Phi, Gamma, 0.5 * (Qd + Qd.T)


@dataclass(frozen=True, eq=False)
class LQRDesign:
    """A full-state gain ``u = -K [x, r]`` [N] and its predicted performance.

    ``K`` has shape (n_act, n_states + n_road): system states (plant then filters) and the
    road elevation under each wheel [m]. ``expected_cost`` is the predicted mean per-step
    cost (negative reward) on a white-velocity road of the design intensity; ``passive_cost``
    the same for ``u = 0`` (infinite when that system is not asymptotically stable).
    """

    K: np.ndarray
    dt: float | None
    method: str
    expected_cost: float
    passive_cost: float
    poles: np.ndarray
    """Closed-loop eigenvalues (z-plane for discrete, s-plane [1/s] for continuous)."""

    def force(self, x: np.ndarray, road: np.ndarray) -> np.ndarray:
        """Force command [N], (N, n_act), from states (N, n_states) and road (N, n_road) [m]."""
        return -np.concatenate([x, road], axis=1) @ self.K.T


class SampledProblem:
    """The discretised, augmented problem of one (system, objective, intensity, dt), reusable.

    :meth:`cost` evaluates a gain without re-discretising, for searches over many gains.
    """

    def __init__(self, system: StateSpace, objective: QuadraticObjective, road_intensity, dt: float) -> None:
        self.aug = augment(system)
        rows, self.W, self.Ru = objective.matrices(system)
        self.C, self.D = self.aug.C[rows], self.aug.Du[rows]
        q = _intensity(road_intensity, self.aug.n_road)
        self.Phi, self.Gamma, self.Qd = _discretise(self.aug, dt, q)
        self._noise = float(np.trace(self.W @ self.C @ self.Qd @ self.C.T))

    def _closed_loop(self, gain: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(Kxi, S, M)``: reduced gain, stationary state covariance at the start of a step and
        the map ``y = M xi`` of the objective outputs at its end (before the step's own noise)."""
        aug = self.aug
        Kxi = np.zeros((aug.n_act, aug.A.shape[0])) if gain is None else np.asarray(gain) @ aug.V
        Acl = self.Phi - self.Gamma @ Kxi
        if np.max(np.abs(np.linalg.eigvals(Acl))) >= 1:
            raise ValueError("closed loop is unstable")
        S = solve_discrete_lyapunov(Acl, self.Qd)
        return Kxi, S, self.C @ self.Phi - (self.C @ self.Gamma + self.D) @ Kxi

    def cost(self, gain: np.ndarray | None) -> float:
        """Mean per-step cost of ``u = -gain [x, r]``; ``ValueError`` if unstable."""
        Kxi, S, M = self._closed_loop(gain)
        return float(np.trace(self.W @ M @ S @ M.T) + self._noise + np.trace(self.Ru @ Kxi @ S @ Kxi.T))

    def output_mean_squares(self, gain: np.ndarray | None) -> np.ndarray:
        """Stationary mean square of each objective output under ``u = -gain [x, r]`` (unweighted).

        Outputs are sampled at the end of a ZOH step, ``y = C (Phi x + Gamma u + w) + D u``,
        so the step's own noise ``C Qd C^T`` adds to the propagated covariance. Units: those
        of the outputs, squared. ``ValueError`` if the closed loop is unstable.
        """
        _, S, M = self._closed_loop(gain)
        return np.einsum("ij,jk,ik->i", M, S, M) + np.einsum("ij,jk,ik->i", self.C, self.Qd, self.C)


def expected_cost(system: StateSpace, objective: QuadraticObjective, road_intensity,
                  dt: float | None = None, gain: np.ndarray | None = None) -> float:
    """Mean per-step cost of ``u = -gain [x, r]`` (``None``: passive) on a white-velocity road.

    With ``dt`` the outputs are sampled at the end of each ZOH step (the environment's
    reward); without, the continuous stationary expectation. Raises ``ValueError`` if the
    closed loop is unstable.
    """
    if dt is not None:
        return SampledProblem(system, objective, road_intensity, dt).cost(gain)
    aug = augment(system)
    rows, W, Ru = objective.matrices(system)
    q = _intensity(road_intensity, aug.n_road)
    Kxi = np.zeros((aug.n_act, aug.A.shape[0])) if gain is None else np.asarray(gain) @ aug.V
    C, D = aug.C[rows], aug.Du[rows]
    Acl = aug.A - aug.Bu @ Kxi
    if np.max(np.linalg.eigvals(Acl).real) >= 0:
        raise ValueError("closed loop is unstable")
    S = solve_continuous_lyapunov(Acl, -aug.Bw @ q @ aug.Bw.T)
    M = C - D @ Kxi
    return float(np.trace(W @ M @ S @ M.T) + np.trace(Ru @ Kxi @ S @ Kxi.T))


def design_lqr(system: StateSpace, objective: QuadraticObjective, road_intensity=1.0,
               dt: float | None = None, method: str = "discrete") -> LQRDesign:
    """Optimal full-state gain for ``objective`` on ``system`` (see the module docstring).

    Parameters
    ----------
    system:
        The simulator's linear system (``Simulator(...).system``), weighting filters included.
    objective:
        Output and effort weights of the per-step cost.
    road_intensity:
        White road-velocity intensity ``q`` [m^2/s] per road input (scalar or one per input);
        it scales the predicted cost only, not the gain.
    dt:
        Control step [s]; required for ``method="discrete"``.
    method:
        ``"discrete"`` (sampled-data optimum) or ``"continuous"``.
    """
    if method not in ("discrete", "continuous"):
        raise ValueError(f"method must be 'discrete' or 'continuous', got {method!r}")
    if method == "discrete" and not (dt is not None and dt > 0):
        raise ValueError("the discrete design needs the control step dt [s] > 0")
    aug = augment(system)
    rows, W, Ru = objective.matrices(system)
    C, D = aug.C[rows], aug.Du[rows]
    if method == "continuous":
        Q, R, N = C.T @ W @ C, D.T @ W @ D + Ru, C.T @ W @ D
        P = solve_continuous_are(aug.A, aug.Bu, Q, R, s=N)
        Kxi = np.linalg.solve(R, aug.Bu.T @ P + N.T)
        poles = np.linalg.eigvals(aug.A - aug.Bu @ Kxi)
        step = None
    else:
        Phi, Gamma, _ = _discretise(aug, dt, _intensity(road_intensity, aug.n_road))
        Cz, Dz = C @ Phi, C @ Gamma + D
        Q, R, N = Cz.T @ W @ Cz, Dz.T @ W @ Dz + Ru, Cz.T @ W @ Dz
        P = solve_discrete_are(Phi, Gamma, Q, R, s=N)
        Kxi = np.linalg.solve(R + Gamma.T @ P @ Gamma, Gamma.T @ P @ Phi + N.T)
        poles = np.linalg.eigvals(Phi - Gamma @ Kxi)
        step = dt
    K = Kxi @ aug.V.T
    try:
        passive = expected_cost(system, objective, road_intensity, step, None)
    except ValueError:  # e.g. the semi-active plant, whose damper is the actuator
        passive = float("inf")
    return LQRDesign(K=K, dt=step, method=method,
                     expected_cost=expected_cost(system, objective, road_intensity, step, K),
                     passive_cost=passive, poles=poles)
