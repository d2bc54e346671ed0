"""Exact discretisation of linear models over a control step made of physics substeps.

Within each substep of length ``h`` the road elevation is linear in time (first-order
hold between the samples at the substep boundaries, so the road rate is the constant
slope) and the actuator command is constant (zero-order hold). Both hold exactly when the
road is piecewise linear between those samples, which is how the package represents
roads. Chaining ``S`` substeps gives one *lifted* affine map per control step::

    x[k+1] = Phi x[k] + R @ r_samples + U @ u_samples

with ``r_samples`` the ``S+1`` road samples of the step and ``u_samples`` the ``S`` commands,
so a batched environment needs one matrix product per step regardless of ``S``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm


def foh_substep(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(Phi, Gamma0, Gamma1)`` for one step of length ``h``.

    ``x(h) = Phi x(0) + Gamma0 w(0) + Gamma1 (w(h) - w(0))`` for ``w`` linear on ``[0, h]``;
    ``Gamma0`` alone is the zero-order-hold input matrix. Computed from one block matrix
    exponential (Van Loan), which is exact up to rounding even for stiff modes.
    """
    n, m = B.shape
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n] = A * h
    M[:n, n:n + m] = B * h
    M[n:n + m, n + m:] = np.eye(m)
    E = expm(M)
    return E[:n, :n], E[:n, n:n + m], E[:n, n + m:]


@dataclass(frozen=True, eq=False)
class LiftedStep:
    """One control step of ``substeps`` exact substeps (see module docstring).

    ``Phi`` (n, n), ``R`` (n, (S+1)*n_road) acting on road samples ordered
    ``[r_0 (all inputs), r_1, ..., r_S]``, ``U`` (n, S*n_act) on the per-substep commands.
    """

    Phi: np.ndarray
    R: np.ndarray
    U: np.ndarray
    h: float
    substeps: int


def lift(A: np.ndarray, B: np.ndarray, n_road: int, n_act: int, h: float,
         substeps: int) -> LiftedStep:
    """Build the lifted control-step map for inputs ``[r, r_rate, u]`` (sizes n_road, n_road, n_act)."""
    n = A.shape[0]
    Phi, G0, G1 = foh_substep(A, B, h)
    Br = slice(0, n_road)
    Brd = slice(n_road, 2 * n_road)
    Bu = slice(2 * n_road, 2 * n_road + n_act)
    # Road r: FOH ramp from r_j to r_{j+1}; its rate (r_{j+1}-r_j)/h is held constant.
    to_rj = G0[:, Br] - G1[:, Br] - G0[:, Brd] / h
    to_rj1 = G1[:, Br] + G0[:, Brd] / h
    to_u = G0[:, Bu]
    S = substeps
    R = np.zeros((n, (S + 1) * n_road))
    U = np.zeros((n, S * n_act))
    Phi_total = np.eye(n)
    # Walk backwards: the input of substep j is propagated by Phi^(S-1-j).
    P = np.eye(n)
    for j in range(S - 1, -1, -1):
        R[:, j * n_road:(j + 1) * n_road] += P @ to_rj
        R[:, (j + 1) * n_road:(j + 2) * n_road] += P @ to_rj1
        U[:, j * n_act:(j + 1) * n_act] = P @ to_u
        P = P @ Phi
    Phi_total = P
    return LiftedStep(Phi_total, R, U, h, S)
