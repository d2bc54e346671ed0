"""Optimised passive suspension: the damping (optionally stiffness) that minimises a target.

Three targets, as in seed 003 section 3.2 (``003_16a51ce0f608854a.txt``, Figure 7):

* ``"comfort"`` - RMS ISO 2631 Wk-weighted body (seat) acceleration a_w [m/s^2],
* ``"road_holding"`` - RMS dynamic tyre-load ratio [-] (eq. 14; worst wheel of a half car),
* ``"reward"`` - the environment's quadratic objective (its mean per-step cost).

Linear models are scored from the frequency response (:func:`frf_rms`: the closed-form
RMS response to the scenario's road PSD, exactly what an infinitely long random road
gives); nonlinear ones by simulating seeded episodes through a user-supplied cost
function (common random numbers, so the search sees a smooth function). The search is a
log-spaced grid followed by a bounded Brent refinement (one parameter) or Nelder-Mead in
log space (several).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, is_dataclass

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from ..envs.physics.frf import random_road_rms
from ..envs.physics.params import strut_damping_fields
from ..envs.physics.statespace import StateSpace

TARGETS = ("comfort", "road_holding", "reward")
"""Names of the passive-optimisation targets."""


def damping_fields(params) -> tuple[str, ...]:
    """Damper coefficient fields [N s/m] of a parameter dataclass (one per strut;
    :func:`~suspension_gym.envs.physics.params.strut_damping_fields`)."""
    return strut_damping_fields(params)


def stiffness_fields(params) -> tuple[str, ...]:
    """Suspension spring stiffness fields [N/m] of a parameter dataclass (its
    ``spring_stiffness_fields``)."""
    return tuple(getattr(type(params), "spring_stiffness_fields", ()))


def frf_rms(system: StateSpace, outputs: Sequence[str], psd: Callable[[np.ndarray], np.ndarray],
            speed: float, road_offsets: Sequence[float] = (0.0,), n_min: float = 0.011,
            n_max: float = 2.83, n_points: int = 2000) -> dict[str, float]:
    """RMS of ``outputs`` of a linear ``system`` on a road of spatial PSD ``psd(n)`` [m^3].

    ``system`` is a simulator system (weighting filters included, so ``a_w`` is an ordinary
    output); ``road_offsets`` [m] place the wheels (rear wheel at minus the wheelbase).
    ``[n_min, n_max]`` [cycles/m] is the band of the generated roads (ISO 8608 generator
    default). Units are those of the outputs.
    """
    return random_road_rms(system, psd, speed, outputs=list(outputs), n_min=n_min, n_max=n_max,
                           n_points=n_points, road_offsets=tuple(road_offsets))


@dataclass(frozen=True)
class PassiveOptimum:
    """Result of :func:`optimise_passive`."""

    target: str
    values: Mapping[str, float]
    """Optimised fields, e.g. ``{"damping": 1234.0}`` [N s/m] (stiffness in N/m)."""
    cost: float
    """Target value at the optimum (units of the target)."""
    params: object
    """The parameter dataclass with the optimised values."""
    method: str
    """``"frf"`` or ``"simulation"``."""
    evaluations: int = 0
    grid: tuple[np.ndarray, np.ndarray] | None = field(default=None, compare=False)
    """(common scale factors, costs) of the initial sweep."""


def optimise_passive(params, cost: Callable[[object], float], target: str = "reward",
                     tune_stiffness: bool = False, bounds: tuple[float, float] = (0.05, 6.0),
                     n_grid: int = 25, method: str = "frf", xatol: float = 2e-3) -> PassiveOptimum:
    """Minimise ``cost(params)`` over the damping (and optionally stiffness) fields.

    Parameters
    ----------
    params:
        Vehicle parameter dataclass (``.replace`` is used to vary it).
    cost:
        Function of a parameter set returning the target value (lower is better).
    bounds:
        Search range as factors of the nominal values.
    n_grid:
        Points of the initial log-spaced sweep of a common factor on all fields.
    method:
        Label recorded in the result (``"frf"`` or ``"simulation"``).
    xatol:
        Tolerance on the log of the factors (2e-3 = 0.2 %).
    """
    if target not in TARGETS:
        raise ValueError(f"target must be one of {TARGETS}, got {target!r}")
    if not is_dataclass(params):
        raise ValueError("params must be a vehicle parameter dataclass")
    names = damping_fields(params) + (stiffness_fields(params) if tune_stiffness else ())
    nominal = np.array([getattr(params, n) for n in names], dtype=float)
    if np.any(nominal <= 0):
        # A zero nominal damper cannot be scaled; search around critical-ish values instead.
        nominal = np.where(nominal > 0, nominal, 1000.0)
    lo, hi = np.log(bounds[0]), np.log(bounds[1])
    count = [0]

    def f(log_factors: np.ndarray) -> float:
        count[0] += 1
        values = nominal * np.exp(np.clip(log_factors, lo, hi))
        return float(cost(params.replace(**dict(zip(names, values.tolist())))))

    grid = np.linspace(lo, hi, n_grid)
    costs = np.array([f(np.full(len(names), g)) for g in grid])
    best = int(np.argmin(costs))
    if len(names) == 1:
        a, b = grid[max(best - 1, 0)], grid[min(best + 1, n_grid - 1)]
        res = minimize_scalar(lambda z: f(np.array([z])), bounds=(a, b), method="bounded",
                              options={"xatol": xatol})
        x_opt, c_opt = np.array([res.x]), float(res.fun)
    else:
        res = minimize(f, np.full(len(names), grid[best]), method="Nelder-Mead",
                       options={"xatol": xatol, "fatol": 1e-9 * max(abs(costs[best]), 1e-30),
                                "maxiter": 400})
        x_opt, c_opt = res.x, float(res.fun)
    if costs[best] < c_opt:  # the grid point is kept if the refinement did not beat it
        x_opt, c_opt = np.full(len(names), grid[best]), float(costs[best])
    values = dict(zip(names, (nominal * np.exp(np.clip(x_opt, lo, hi))).tolist()))
    return PassiveOptimum(target=target, values=values, cost=c_opt, params=params.replace(**values),
                          method=method, evaluations=count[0], grid=(np.exp(grid), costs))


def frf_cost_function(system_of: Callable[[object], StateSpace], weights: Mapping[str, float],
                      psd: Callable[[np.ndarray], np.ndarray], speed: float,
                      road_offsets: Sequence[float] = (0.0,), aggregate: str = "sum",
                      **band) -> Callable[[object], float]:
    """``cost(params)`` from the frequency response, for :func:`optimise_passive`.

    ``system_of(params)`` builds the linear simulator system; ``weights`` maps outputs to
    weights. ``aggregate="sum"`` gives ``sum w_o rms_o^2`` (the mean per-step quadratic
    cost); ``"max"`` gives ``max w_o rms_o`` (e.g. the worst wheel's tyre-load ratio).
    """
    if aggregate not in ("sum", "max"):
        raise ValueError(f"aggregate must be 'sum' or 'max', got {aggregate!r}")

    def cost(params) -> float:
        rms = frf_rms(system_of(params), list(weights), psd, speed, road_offsets, **band)
        if aggregate == "max":
            return max(weights[k] * rms[k] for k in weights)
        return sum(weights[k] * rms[k] ** 2 for k in weights)

    return cost


def seed003_damping_study(weighting: str = "Wk_seed003") -> dict[str, float]:
    """Seed 003 section 3.2: optimal c4 of the S400 in-wheel car (mounts rigid) [N s/m].

    Class C road (shaping-filter PSD, lambda0 = 100 m) at 46.5 km/h, comfort = RMS of the
    paper's eq. 13 Wk approximation of the chassis acceleration, road holding = RMS of
    eq. 14. The paper reports 461 (comfort) and 2388 N s/m (road holding) from 10-s
    simulations; the frequency response gives the infinitely long road's optimum.
    """
    from ..envs.config import load_vehicle
    from ..envs.physics.models import build_model
    from ..envs.roads import shaping_filter_psd
    from ..envs.sim.weighting import weighting_filter

    wk = weighting_filter(weighting)
    params = load_vehicle("carsim_class_a_in_wheel_s400").params.replace(lower_mount=None, upper_mount=None)

    def system_of(p) -> StateSpace:
        return build_model(p).state_space().series_filter("body_acc", wk, "a_w")

    psd = lambda n: shaping_filter_psd(n, "C", 100.0)  # noqa: E731
    speed = 46.5 / 3.6
    out = {}
    for target, output in (("comfort", "a_w"), ("road_holding", "tire_load_ratio")):
        cost = frf_cost_function(system_of, {output: 1.0}, psd, speed, aggregate="max",
                                 n_min=1e-3, n_max=10.0)
        opt = optimise_passive(params, cost, target=target, bounds=(0.05, 4.0))
        out[f"{target}_damping"] = opt.values["damping"]
        out[f"{target}_rms"] = opt.cost
    return out
