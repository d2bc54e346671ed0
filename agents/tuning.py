"""Tuning of the classical baselines on an environment's own scenario.

* :func:`optimise_env_passive` - optimised passive damping (seed 003 section 3.2's method
  applied to the env): from the frequency response of the env's linear system averaged over
  its road distribution (ISO classes x speeds) when the model is linear, else by simulating
  seeded episodes;
* :func:`tune_hook` - skyhook / groundhook / hybrid gains maximising the mean episode reward.

Tuning episodes use the environment's *training* road distribution with their own seeds
(:data:`TUNING_SEED`), never the evaluation suite's roads. Every tuned policy's env pins the
reward normalisers to those of the env it is compared in, so scores stay comparable when
the vehicle's damper changes.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.optimize import minimize

from . import envtools
from .baselines import HookPolicy
from .passive import PassiveOptimum, frf_rms, optimise_passive
from .policy import ConstantPolicy, Policy
from .rollout import rollout

TUNING_SEED = 7_000_000
"""First reset seed of tuning episodes (evaluation suites and training use other streams)."""
SPEED_POINTS = 5
"""Speeds (Gauss-Legendre nodes of the speed range) of the frequency-domain average."""


def _base_env(env_id: str, env_kwargs: Mapping[str, Any] | None):
    return envtools.make_env(env_id, 1, **dict(env_kwargs or {}))


def pinned_kwargs(env: Any, env_kwargs: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """``env_kwargs`` with the reward normalisers fixed to those ``env`` resolved."""
    return envtools.merge_kwargs(env_kwargs, {"reward": envtools.reward_refs(env)})


def frf_target_cost(env: Any, target: str):
    """``cost(params)`` of ``target`` from the env's linear system, averaged over its roads.

    ``"reward"``: mean per-step quadratic cost; ``"comfort"``: RMS a_w [m/s^2] (RMS over the
    comfort signals); ``"road_holding"``: RMS dynamic tyre-load ratio (RMS over tyres).
    Classes weigh equally; speeds by Gauss-Legendre quadrature over the uniform range.
    """
    from ..envs.roads import iso8608_psd

    core = envtools.core_of(env)
    asm = core.asm
    classes, (v_lo, v_hi) = envtools.road_distribution(env)
    if not classes:
        raise ValueError("the frequency-domain cost needs an ISO 8608 road distribution")
    nodes, wts = np.polynomial.legendre.leggauss(SPEED_POINTS)
    speeds = 0.5 * (v_hi - v_lo) * nodes + 0.5 * (v_hi + v_lo) if v_hi > v_lo else np.array([v_lo])
    wts = 0.5 * wts if v_hi > v_lo else np.array([1.0])
    obj = envtools.objective_of(env)
    if target == "reward":
        weights = dict(obj.outputs)
    elif target == "comfort":
        weights = {s: 1.0 / len(asm.comfort_outputs) for s in asm.comfort_outputs}
    else:
        weights = {f"tire_load_ratio{c}": 1.0 / len(asm.corners) for c in asm.corners}
    offsets = asm.model.road_offsets

    def cost(params) -> float:
        system = envtools.system_of(env, params)
        total = 0.0
        for cls in classes:
            psd = lambda n, c=cls: iso8608_psd(n, c)  # noqa: E731
            for v, w in zip(speeds, wts):
                rms = frf_rms(system, list(weights), psd, float(v), offsets, n_points=400)
                total += w / len(classes) * sum(weights[k] * rms[k] ** 2 for k in weights)
        return total if target == "reward" else float(np.sqrt(total))

    return cost


def _rollout_target(env_id: str, env_kwargs: dict[str, Any], target: str, seeds) -> float:
    res = rollout(env_id, ConstantPolicy(0.0, name="passive"), seeds, env_kwargs)
    if target == "reward":
        return float(-np.mean(res.reward))
    key = "a_w_rms" if target == "comfort" else "tire_load_ratio_rms"
    return float(np.sqrt(np.mean(res.metrics[key] ** 2)))


def optimise_env_passive(env_id: str, env_kwargs: Mapping[str, Any] | None = None, target: str = "reward",
                         method: str = "auto", n_episodes: int = 8,
                         tune_stiffness: bool = False) -> tuple[PassiveOptimum, Policy]:
    """Optimised passive suspension of an env and the policy that drives it.

    Returns the optimum and a passive (zero-action) policy whose ``env_kwargs`` carry the
    vehicle with the optimised damping and the base env's reward normalisers.
    ``method="auto"`` uses the frequency response for linear models, simulation otherwise.
    """
    env = _base_env(env_id, env_kwargs)
    from ..envs.config import load_vehicle

    core = envtools.core_of(env)
    # The vehicle as configured (its own YAML effects kept); the env adds the `effects` keyword.
    base = load_vehicle(core.options.vehicle)
    if core.options.actuator.type != "force":
        raise ValueError("optimised passive damping is defined for the force-actuator env")
    linear = envtools.linear_design(core)
    method = ("frf" if linear else "simulation") if method == "auto" else method
    pinned = pinned_kwargs(env, env_kwargs)
    if method == "frf":
        cost = frf_target_cost(env, target)
    else:
        seeds = list(range(TUNING_SEED, TUNING_SEED + n_episodes))

        def cost(params) -> float:
            kw = envtools.merge_kwargs(pinned, {"vehicle": base.replace(params=params)})
            return _rollout_target(env_id, kw, target, seeds)

    opt = optimise_passive(core.asm.vehicle.params, cost, target=target, method=method,
                           tune_stiffness=tune_stiffness, n_grid=25 if method == "frf" else 9)
    vehicle = base.replace(params=opt.params)
    name = {"reward": "optimised-passive", "comfort": "optimised-passive-comfort",
            "road_holding": "optimised-passive-road-holding"}[target]
    policy = ConstantPolicy(0.0, name=name)
    policy.env_kwargs = envtools.merge_kwargs(pinned, {"vehicle": vehicle})
    return opt, policy


def tune_hook(env_id: str, law: str = "skyhook", env_kwargs: Mapping[str, Any] | None = None,
              n_episodes: int = 16, tune_strut: bool = True) -> HookPolicy:
    """Hook-law gains [N s/m] that maximise the mean episode reward on tuning roads.

    ``law``: ``"skyhook"`` (c_sky), ``"groundhook"`` (c_ground) or ``"hybrid"`` (both); with
    ``tune_strut`` also the total strut damping ``c_strut`` (the actuator then also trims the
    passive damper, as an active skyhook implementation would). A coarse log-spaced grid,
    then Nelder-Mead in log space, all on the same seeded episodes (common random numbers).
    """
    from .passive import damping_fields

    if law not in ("skyhook", "groundhook", "hybrid"):
        raise ValueError(f"law must be skyhook, groundhook or hybrid, got {law!r}")
    env = _base_env(env_id, env_kwargs)
    pinned = pinned_kwargs(env, env_kwargs)
    nominal = envtools.core_of(env).asm.nominal.params
    c_nom = float(np.mean([getattr(nominal, f) for f in damping_fields(nominal)])) or 1000.0
    seeds = list(range(TUNING_SEED, TUNING_SEED + n_episodes))
    venv = envtools.make_env(env_id, n_episodes, **envtools.merge_kwargs(pinned, {"full_state": True}))
    cache: dict[tuple, float] = {}
    hooks = {"skyhook": (0,), "groundhook": (1,), "hybrid": (0, 1)}[law]

    def policy_of(z: np.ndarray) -> HookPolicy:
        z = np.clip(z, np.log(1.0), np.log(1e5))
        g = [0.0, 0.0]
        for k, i in enumerate(hooks):
            g[i] = float(np.exp(z[k]))
        strut = float(np.exp(z[len(hooks)])) if tune_strut else None
        return HookPolicy(g[0], g[1], strut, name=law)

    def f(z: np.ndarray) -> float:
        key = tuple(np.round(z, 6))
        if key not in cache:
            res = rollout(env_id, policy_of(z), seeds, pinned, env=venv)
            cache[key] = float(-np.mean(res.reward))
        return cache[key]

    axes = [np.log(np.geomspace(100.0, 2e4, 5))] * len(hooks)
    if tune_strut:
        axes.append(np.log(c_nom * np.geomspace(0.1, 2.0, 4)))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))
    best = min(grid, key=f)
    res = minimize(f, best, method="Nelder-Mead",
                   options={"xatol": 0.02, "fatol": 1e-6, "maxiter": 40 * len(axes)})
    z = res.x if res.fun < f(best) else best
    policy = policy_of(z)
    policy.env_kwargs = envtools.merge_kwargs(pinned, {"full_state": True})
    return policy
