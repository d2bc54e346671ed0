"""Evaluation of policies on a scenario suite: same seeded roads for every policy.

For each scenario the environment is made with the scenario's road (ISO class, fixed speed,
fixed obstacles, no random obstacle), the suite's episode length and the reward normalisers
of the base environment (so a policy that changes the vehicle, like optimised passive
damping, is scored on the same scale). Each seed is one sub-environment of the native vector
env, reset with the seed ``SeedSequence([seed_base, scenario index, seed])``: a stream that
training and tuning never use.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from . import envtools
from .policy import Policy
from .rollout import RolloutResult, rollout
from .stats import mean_ci
from .suite import Scenario, Suite

METRIC_KEYS: dict[str, str] = {
    "a_w_rms": "a_w_rms", "vdv": "vdv", "mtvv": "mtvv", "tire_load_rms": "tire_load_ratio_rms",
    "max_travel": "max_travel", "force_rms": "actuator_rms_force", "energy": "actuator_energy",
}
"""Result metric -> environment episode-metric key."""
EXTRA_PREFIXES = ("a_w_rms_", "vdv_", "tire_load_ratio_rms_", "max_travel_")
"""Per-signal / per-corner environment metrics kept under their own names (half car)."""


def scenario_seeds(suite: Suite, scenario: Scenario) -> list[int]:
    """Reset seeds of a scenario's episodes (one per suite seed)."""
    return [int(np.random.SeedSequence([suite.seed_base, scenario.index, int(s)]).generate_state(1)[0])
            for s in suite.seeds]


def scenario_kwargs(suite: Suite, scenario: Scenario) -> dict[str, Any]:
    """Environment keywords of one scenario (road and episode length)."""
    road = dict(scenario.road)
    unknown = sorted(set(road) - {"iso_class", "obstacles"})
    if unknown:
        raise ValueError(f"scenario {scenario.name!r}: the env road supports iso_class and obstacles, "
                         f"got {unknown}")
    cls = road.get("iso_class")
    return {"road": {"iso_classes": (cls,) if cls else (), "speed": (scenario.speed, scenario.speed),
                     "obstacle_probability": 0.0, "obstacles": tuple(road.get("obstacles", ())),
                     "start": 0.0, "profile": None},
            "episode_length": suite.episode_length}


def _metrics(res: RolloutResult) -> dict[str, np.ndarray]:
    out = {"reward": res.reward}
    for key, env_key in METRIC_KEYS.items():
        out[key] = res.metrics.get(env_key, np.full(res.reward.shape, np.nan))
    for k, v in res.metrics.items():
        if k.startswith(EXTRA_PREFIXES):
            out[k] = v
    out["terminated"] = res.terminated.astype(float)
    return out


def evaluate(env_id: str, policies: Sequence[Policy], suite: Suite,
             env_kwargs: Mapping[str, Any] | None = None, record: bool = True,
             progress: bool = True) -> tuple[dict[str, Any], dict[str, Any]]:
    """Run every policy on every (scenario, seed) of ``suite``.

    Returns ``(results, traces)``: ``results`` is JSON-ready (see :mod:`.report`), with
    ``summary[policy][scenario][metric]`` = mean, std and 95 % interval over seeds and
    ``per_seed`` the raw values; ``traces[scenario][policy]`` holds the first seed's time
    histories (when ``record``) for the plots.
    """
    from tqdm.auto import tqdm

    names = [p.name for p in policies]
    if len(set(names)) != len(names):
        raise ValueError(f"policy names must be unique, got {names}")
    base = envtools.make_env(env_id, 1, **dict(env_kwargs or {}))
    refs = envtools.reward_refs(base)
    pinned = envtools.merge_kwargs(env_kwargs, {"reward": refs})
    summary: dict[str, dict] = {n: {} for n in names}
    per_seed: dict[str, dict] = {n: {} for n in names}
    traces: dict[str, dict] = {}
    t0 = time.time()
    bar = tqdm(total=len(policies) * len(suite.scenarios), desc="evaluate", disable=not progress, unit="run")
    for sc in suite.scenarios:
        seeds = scenario_seeds(suite, sc)
        for p in policies:
            bar.set_postfix_str(f"{sc.name} / {p.name}")
            # The scenario (road, length) and the reward scale win over what the policy asks for.
            full = envtools.merge_kwargs(pinned, p.env_kwargs, scenario_kwargs(suite, sc), {"reward": refs})
            res = rollout(env_id, p, seeds, full, record=record, merge_policy=False)
            m = _metrics(res)
            own = getattr(p, "clip_share", None)  # commands the policy clipped itself (env cannot see)
            if own is not None:
                m["own_clipped_share"] = np.full(len(seeds), float(own))
            summary[p.name][sc.name] = {k: mean_ci(v) for k, v in m.items()}
            per_seed[p.name][sc.name] = {k: np.asarray(v, dtype=float).tolist() for k, v in m.items()}
            if record:
                traces.setdefault(sc.name, {})[p.name] = {k: v[0] for k, v in res.traces.items()}
                traces[sc.name]["_dt"] = res.dt
            bar.update()
    bar.close()
    results = {
        "env_id": env_id, "suite": suite.name, "seeds": list(suite.seeds),
        "policies": names, "scenarios": [s.name for s in suite.scenarios],
        "scenario_info": {s.name: {"kind": s.kind, "speed": s.speed, "road": _plain(s.road),
                                   "reset_seeds": scenario_seeds(suite, s)} for s in suite.scenarios},
        "summary": summary, "per_seed": per_seed,
        "meta": {"env_kwargs": _plain(env_kwargs or {}), "reward_refs": refs,
                 "policy_details": {p.name: repr(p) for p in policies},
                 "wall_time_s": time.time() - t0, "episode_length_s": suite.episode_length},
    }
    return results, traces


def _plain(obj: Any) -> Any:
    """JSON-friendly copy of configuration values (dataclasses and objects as strings)."""
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_plain(v) for v in obj]
    if isinstance(obj, str | int | float | bool) or obj is None:
        return obj
    if isinstance(obj, np.generic):
        return obj.item()
    return repr(obj)


def damping_sweep(env_id: str, suite: Suite, scenarios: Sequence[str],
                  env_kwargs: Mapping[str, Any] | None = None, factors: Sequence[float] | None = None,
                  progress: bool = True) -> dict[str, dict[str, Any]]:
    """Passive trade-off curves: the vehicle's damping scaled by ``factors`` on each scenario.

    Simulated on the scenario's own seeded roads (the points of the evaluated policies are
    directly comparable), and for linear models also from the frequency response over the
    ISO 8608 band (the infinitely long road). Returns per scenario ``damping`` [N s/m, mean
    over struts], ``a_w_rms`` [m/s^2], ``tire_load_rms`` [-] (and ``frf_*``, and for linear
    models the LQR frontier ``frontier_*`` of :mod:`.frontier` scaled to the road).
    """
    from tqdm.auto import tqdm

    from ..envs.config import load_vehicle
    from .passive import damping_fields
    from .tuning import frf_target_cost

    factors = np.geomspace(0.1, 3.0, 17) if factors is None else np.asarray(factors, dtype=float)
    base_env = envtools.make_env(env_id, 1, **dict(env_kwargs or {}))
    core = envtools.core_of(base_env)
    refs = envtools.reward_refs(base_env)
    base = load_vehicle(core.options.vehicle)
    fields = damping_fields(base.params)
    nominal = np.array([getattr(base.params, f) for f in fields])
    linear = envtools.linear_design(core)
    out: dict[str, dict[str, Any]] = {}
    frontier = None
    bar = tqdm(total=len(scenarios) * len(factors), desc="damping sweep", disable=not progress, unit="run")
    for name in scenarios:
        sc = suite.scenario(name)
        seeds = scenario_seeds(suite, sc)
        kw = envtools.merge_kwargs(env_kwargs, scenario_kwargs(suite, sc),
                                   {"reward": refs, "actuator": "force"})
        rows = {"damping": [], "a_w_rms": [], "tire_load_rms": []}
        frf = {"frf_a_w_rms": [], "frf_tire_load_rms": []}
        use_frf = linear and bool(sc.road.get("iso_class")) and not sc.road.get("obstacles")
        if use_frf:
            sc_env = envtools.make_env(env_id, 1, **kw)
            comfort, holding = frf_target_cost(sc_env, "comfort"), frf_target_cost(sc_env, "road_holding")
        for f in factors:
            params = base.params.replace(**dict(zip(fields, (nominal * f).tolist())))
            res = rollout(env_id, _Zero(), seeds,
                          envtools.merge_kwargs(kw, {"vehicle": base.replace(params=params)}))
            rows["damping"].append(float(np.mean(nominal * f)))
            rows["a_w_rms"].append(float(np.nanmean(res.metrics["a_w_rms"])))
            rows["tire_load_rms"].append(float(np.nanmean(res.metrics["tire_load_ratio_rms"])))
            if use_frf:
                frf["frf_a_w_rms"].append(comfort(params))
                frf["frf_tire_load_rms"].append(holding(params))
            bar.update()
        out[name] = {**rows, **({k: v for k, v in frf.items() if v})}
        if use_frf:
            # The best controller without preview on this road (the frontier is computed once:
            # every RMS scales with the road intensity).
            if frontier is None:
                from .frontier import active_frontier

                frontier = active_frontier(env_id, env_kwargs)
            from .frontier import sweep_keys

            out[name].update(sweep_keys(frontier, sc.road["iso_class"], sc.speed))
    bar.close()
    return out


class _Zero(Policy):
    """Actuator off (the passive vehicle), sized from the env at reset."""

    name = "passive"

    def reset(self, env: Any, seed: int | None = None) -> None:
        self._n = envtools.core_of(env).na

    def act(self, obs: np.ndarray, info: Mapping[str, Any] | None = None) -> np.ndarray:
        return np.zeros((*np.asarray(obs).shape[:-1], self._n), dtype=np.float32)
