"""Comfort / road-holding frontiers of preview controllers, free and under RMS limits.

The preview counterpart of :mod:`.frontier`: the same passive curve, objective scaling and
gain tables, with the LQR replaced by the exact sampled-data preview design of
:mod:`.preview` (road ``T`` ahead of the tyre, samples every control step). For a linear
plant driven by Gaussian noise the preview LQR minimises the weighted sum over every policy
with that information, and the set of achievable mean squares is convex, so the weight
sweep traces the Pareto frontier of every controller with ``T`` of preview (``T = 0``: the
no-preview frontier of :mod:`.frontier`, exactly).

:func:`constrained_gain` adds limits on the RMS suspension travel [m] and the RMS force [N]:
``min a_w^2`` subject to ``tyre^2 <= tyre_ref^2``, ``travel^2 <= s^2``, ``force^2 <= F^2``
is a convex problem over the achievable mean squares whose Lagrangian, for fixed
multipliers, is again an LQR problem; the dual (concave, gradient = the constraint slacks)
is maximised with L-BFGS-B over the multipliers, and the primal optimum is the LQR of the
optimal multipliers (strong duality; the reported slacks show which limits bind).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy.optimize import minimize

from . import envtools
from .frontier import DEFAULT_RATIOS, _scaled_objective, _setup, gains_table, passive_curve
from .lqr import QuadraticObjective
from .preview import PreviewProblem, env_objective, preview_steps

TRAVEL_LIMIT = 0.018
"""Default RMS suspension-travel limit [m] of :func:`constrained_gain`."""
FORCE_LIMIT = 500.0
"""Default RMS actuator-force limit [N] of :func:`constrained_gain`."""


def _problem(setup, horizon: float) -> tuple[PreviewProblem, list[str]]:
    outs = list(dict.fromkeys([*setup.measured, *setup.objective.outputs]))
    system = envtools.system_of(setup.env)
    return PreviewProblem(system, outs, setup.q, setup.dt, preview_steps(horizon, setup.dt)), outs


def _rms(setup, ms: Mapping[str, float], objective: QuadraticObjective) -> dict[str, float]:
    def mean(names):
        return float(np.sqrt(np.mean([ms[o] for o in names])))
    return {"a_w_rms": mean(setup.comfort), "tire_load_rms": mean(setup.tyres),
            "travel_rms": mean(setup.travel), "force_rms": mean(setup.forces),
            "reward_cost": float(sum(w * ms[o] for o, w in objective.outputs.items()))}


def preview_frontier(env_id: str, horizon: float, env_kwargs: Mapping[str, Any] | None = None,
                     ratios: Sequence[float] | None = None, effort_scale: float = 1.0) -> dict[str, Any]:
    """Preview-LQR designs along the comfort / road-holding trade-off (``horizon`` [s]).

    Same keys as :func:`.frontier.active_frontier` (``ratio``, ``a_w_rms`` [m/s^2],
    ``tire_load_rms`` [-], ``travel_rms`` [m], ``force_rms`` [N], ``reward_cost``,
    ``env_point``: the preview LQR of the env's own reward) plus ``horizon`` [s].
    """
    setup = _setup(env_id, env_kwargs)
    problem, outs = _problem(setup, horizon)
    objective = env_objective(setup.env)

    def point(obj: QuadraticObjective) -> dict[str, float]:
        ms, _ = problem.mean_squares(problem.gain(obj))
        return _rms(setup, dict(zip(outs, ms)), objective)

    ratios = DEFAULT_RATIOS if ratios is None else np.asarray(ratios, dtype=float)
    points = [{"ratio": float(r), **point(_scaled_objective(setup, float(r), effort_scale))} for r in ratios]
    out: dict[str, Any] = {key: [p[key] for p in points] for key in points[0]}
    out.update(horizon=float(horizon), effort_scale=float(effort_scale), q=setup.q, dt=setup.dt,
               env_point=point(objective))
    return out


def constrained_gain(env_id: str, horizon: float, reference: Mapping[str, float],
                     travel_rms: float = TRAVEL_LIMIT, force_rms: float = FORCE_LIMIT,
                     env_kwargs: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Smallest a_w at ``tyre <= reference["tire_load_rms"]``, RMS travel <= ``travel_rms`` [m]
    and RMS force <= ``force_rms`` [N] with ``horizon`` [s] of preview (see the module docstring).

    The env's effort weight stays in the objective (it changes nothing once the force limit
    binds). Returns the RMS values of the optimum, ``gain`` (a_w relative to
    ``reference["a_w_rms"]`` minus 1), the ``multipliers`` and ``slack`` (1 - value / limit
    of each mean square: 0 where a limit binds).
    """
    if not (travel_rms > 0 and force_rms > 0):
        raise ValueError(f"travel_rms and force_rms must be positive, got {travel_rms!r}, {force_rms!r}")
    setup = _setup(env_id, env_kwargs)
    problem, outs = _problem(setup, horizon)
    objective = env_objective(setup.env)
    a0 = float(reference["a_w_rms"]) ** 2
    limits = {**{o: float(reference["tire_load_rms"]) ** 2 for o in setup.tyres},
              **{o: travel_rms ** 2 for o in setup.travel}, **{o: force_rms ** 2 for o in setup.forces}}
    groups = [setup.tyres, setup.travel, setup.forces]
    effort = {o: w for o, w in objective.outputs.items() if o in setup.forces}

    def solve(mu: np.ndarray):
        w = {o: 1.0 / (a0 * len(setup.comfort)) for o in setup.comfort}
        for m, names in zip(mu, groups):
            for o in names:
                w[o] = w.get(o, 0.0) + m / (len(names) * limits[o])
        for o, e in effort.items():
            w[o] = w.get(o, 0.0) + e
        ms = dict(zip(outs, problem.mean_squares(problem.gain(QuadraticObjective(w, [0.0])))[0]))
        slack = np.array([np.mean([1.0 - ms[o] / limits[o] for o in names]) for names in groups])
        value = (np.mean([ms[o] for o in setup.comfort]) / a0 + sum(e * ms[o] for o, e in effort.items())
                 - mu @ slack)
        return value, slack, ms

    def dual(mu: np.ndarray) -> tuple[float, np.ndarray]:
        value, slack, _ = solve(mu)
        return -value, slack  # d(-value)/d mu = slack (envelope theorem)

    res = minimize(dual, np.ones(3), jac=True, method="L-BFGS-B",
                   bounds=[(0.0, None)] * 3, options={"ftol": 1e-12, "gtol": 1e-9, "maxiter": 500})
    _, slack, ms = solve(res.x)
    out = _rms(setup, ms, objective)
    out.update(horizon=float(horizon), gain=out["a_w_rms"] / float(reference["a_w_rms"]) - 1.0,
               multipliers=dict(zip(("tyre", "travel", "force"), res.x.tolist())),
               slack=dict(zip(("tyre", "travel", "force"), slack.tolist())),
               limits={"tire_load_rms": float(reference["tire_load_rms"]), "travel_rms": travel_rms,
                       "force_rms": force_rms})
    return out


def preview_report(env_id: str, horizons: Sequence[float], env_kwargs: Mapping[str, Any] | None = None,
                   curve: Mapping[str, Any] | None = None, travel_rms: float = TRAVEL_LIMIT,
                   force_rms: float = FORCE_LIMIT) -> dict[str, Any]:
    """Per horizon (0 included): the frontier at the env's effort weight, its gains table and
    the constrained gain against the reward-optimal passive damper."""
    curve = passive_curve(env_id, env_kwargs) if curve is None else curve
    ref = curve["optima"]["reward"]
    out: dict[str, Any] = {"travel_limit": travel_rms, "force_limit": force_rms, "horizons": {}}
    for T in sorted({0.0, *(float(h) for h in horizons)}):
        front = preview_frontier(env_id, T, env_kwargs)
        out["horizons"][f"{T:g}"] = {
            "frontier": front, "gains": gains_table(curve, front),
            "constrained": constrained_gain(env_id, T, ref, travel_rms, force_rms, env_kwargs)}
    return out


def format_preview_table(report: Mapping[str, Any]) -> str:
    """a_w change at no worse tyre load than the reward-optimal passive damper, per horizon."""
    lines = ["", "Preview (road T ahead, samples every dt): best a_w change at no worse tyre load than the "
             "reward-optimal passive damper",
             f"{'T [s]':>6s} {'free':>8s} {'limits':>8s}  (limits: RMS travel <= "
             f"{1e3 * report['travel_limit']:.0f} mm, RMS force <= {report['force_limit']:.0f} N)"]
    for T, h in report["horizons"].items():
        c = h["constrained"]
        binding = ", ".join(k for k, s in c["slack"].items() if s < 1e-3) or "none"
        lines.append(f"{T:>6s} {100 * h['gains']['reward_optimal_passive']['gain']:7.1f}% "
                     f"{100 * c['gain']:7.1f}%  (travel {1e3 * c['travel_rms']:.1f} mm, force "
                     f"{c['force_rms']:.0f} N, tyre {c['tire_load_rms']:.4f}; binding: {binding})")
    return "\n".join(lines)
