"""How much of the LQR bound a memoryless policy on a given observation set can reach.

A learned agent without memory is a static map of its observations. For the linear model
the best *linear* such map (static output feedback) is found by minimising the exact
expected cost of :func:`~.lqr.expected_cost` over the gains; its share of the LQR's
improvement over passive tells whether an observation set can reach a target at all
(the quarter car's default sensors cannot give 90 %; adding body velocity, tyre deflection
and the Wk-weighted acceleration can).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.optimize import minimize

from ..envs.physics.statespace import StateSpace
from .lqr import QuadraticObjective, SampledProblem, design_lqr


def output_rows(system: StateSpace, names: Sequence[str]) -> np.ndarray:
    """Rows mapping ``[x, r]`` to the named outputs or states (actuator feedthrough dropped).

    Accelerations depend on the current force through ``D``; their row here is the
    state part only, which is what the force-independent information in them is.
    """
    roads = [i for i, n in enumerate(system.inputs) if not n.endswith(("_rate", "_command"))]
    n = system.A.shape[0]
    rows = []
    for name in names:
        row = np.zeros(n + len(roads))
        if name in system.outputs:
            i = system.outputs.index(name)
            row[:n] = system.C[i]
            row[n:] = system.D[i, roads]
        elif name in system.states:
            row[system.states.index(name)] = 1.0
        else:
            raise ValueError(f"{name!r} is neither an output nor a state of the system")
        rows.append(row)
    return np.array(rows)


def static_feedback_bound(system: StateSpace, objective: QuadraticObjective, observations: Sequence[str],
                          road_intensity: float, dt: float, restarts: int = 2,
                          maxiter: int | None = None) -> dict[str, float]:
    """Best linear static feedback ``u = -k C_y [x, r]`` on ``observations`` (one actuator).

    Returns ``{"passive": cost, "lqr": cost, "static": cost, "recovered": share}`` with
    per-step expected costs and the share ``(passive - static) / (passive - lqr)``.
    Nelder-Mead from the least-squares projection of the LQR gain and from zero.
    """
    lqr = design_lqr(system, objective, road_intensity, dt=dt)
    if lqr.K.shape[0] != 1:
        raise ValueError("static_feedback_bound handles one actuator")
    Cy = output_rows(system, observations)
    scale = np.maximum(np.abs(Cy).max(axis=1), 1e-12)
    Cy = Cy / scale[:, None]

    problem = SampledProblem(system, objective, road_intensity, dt)

    def cost(k: np.ndarray) -> float:
        try:
            return problem.cost((k @ Cy)[None])
        except ValueError:
            return 1e12

    opts = {"maxiter": maxiter or 4000 * len(observations), "xatol": 1e-6, "fatol": 1e-12}
    starts = [np.linalg.lstsq(Cy.T, lqr.K[0], rcond=None)[0], np.zeros(len(observations))]
    best = min((minimize(cost, k0, method="Nelder-Mead", options=opts) for k0 in starts),
               key=lambda r: r.fun)
    for _ in range(restarts):
        best = minimize(cost, best.x, method="Nelder-Mead", options=opts)
    gap = lqr.passive_cost - lqr.expected_cost
    return {"passive": lqr.passive_cost, "lqr": lqr.expected_cost, "static": float(best.fun),
            "recovered": float((lqr.passive_cost - best.fun) / gap) if gap > 0 else float("nan")}
