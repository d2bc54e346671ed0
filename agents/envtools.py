"""What the baselines read from an environment: its linear system, objective and state layout.

Controllers designed here (LQR, tuned hooks, optimised passive damping) must solve *the
environment's* problem, so everything is taken from a constructed environment rather than
rebuilt: its task (:class:`~suspension_gym.envs.gym.task.Task`: the simulator's linear
system with the ISO 2631 weighting-filter states, the reward's quadratic objective term by
term, the normalising references) and the observation names of ``full_state=True``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..envs.gym.task import QUADRATIC_TERMS, QuadraticObjective  # noqa: F401  (re-exported)

MERGED = ("reward", "termination", "actuator", "road")
"""Option groups whose fields merge (a dataclass value is turned into its fields)."""


def make_env(env_id: str, num_envs: int | None = None, **kwargs: Any):
    """``gymnasium.make_vec`` (native vector env) or ``gymnasium.make`` when ``num_envs`` is None.

    An unregistered id is a ``ValueError`` naming the registered ones.
    """
    import gymnasium as gym

    import suspension_gym  # registers the ids

    try:
        if num_envs is None:
            return gym.make(env_id, **kwargs)
        return gym.make_vec(env_id, num_envs=num_envs, **kwargs)
    except gym.error.UnregisteredEnv as exc:  # the commands report ValueErrors as usage errors
        raise ValueError(f"unknown environment id {env_id!r}; suspension_gym registers "
                         f"{list(suspension_gym.ENV_IDS)}") from exc


def held_out_roads(env_id: str, kwargs: Mapping[str, Any] | None) -> dict[str, Any]:
    """``kwargs`` for held-out evaluation on ``env_id``: where the env reads its roads from a
    road bank (``road_bank``, on by default in the -v2 ids), the held-out bank instead
    (:func:`~suspension_gym.envs.gym.road_bank.held_out`: another seed), so that evaluation
    never drives the roads of training. Otherwise ``kwargs`` unchanged."""
    from ..envs.gym.road_bank import RoadBankConfig, held_out

    kwargs = dict(kwargs or {})
    if "road_bank" in kwargs:
        bank = kwargs["road_bank"]
    else:
        bank = _registered_options(env_id).get("road_bank")
    if bank is None:
        return kwargs
    if not isinstance(bank, RoadBankConfig):
        bank = RoadBankConfig(**dict(bank))
    return {**kwargs, "road_bank": held_out(bank)}


def _registered_options(env_id: str) -> Mapping[str, Any]:
    """Default keywords of a registered suspension env (``{}`` for any other id)."""
    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    import suspension_gym  # noqa: F401  (registers the ids)

    try:
        entry = gym.spec(env_id).entry_point
    except gym.error.Error:
        return {}
    defaults = getattr(load_env_creator(entry) if isinstance(entry, str) else entry, "defaults", None)
    return dict(getattr(defaults, "options", {}) or {})


def core_of(env: Any):
    """The batched core of a single, wrapped or vector suspension environment."""
    for candidate in (env, getattr(env, "unwrapped", None)):
        core = getattr(candidate, "core", None)
        if core is not None:
            return core
    raise ValueError(f"{type(env).__name__} is not a suspension_gym environment")


def linear_design(env: Any) -> bool:
    """Whether the env's linear system (:func:`system_of`) is its dynamics, so that designs on
    it (frequency responses, the LQR, the frontier) are exact: the vehicle has no nonlinear
    effect, or its only one is the tyre lift-off of the -v1 ids, under which the linear system
    is exact while every tyre is on the road (unilateral contact, rare on the default roads)."""
    core = env if hasattr(env, "asm") else core_of(env)  # an env or its core
    return core.asm.nominal.build().is_linear or core.asm.contact is not None


def task_of(env: Any):
    """The env's :class:`~suspension_gym.envs.gym.task.Task` (reward, scales, termination)."""
    return core_of(env).task


def system_of(env: Any, params=None):
    """The simulator's linear system (plant then weighting filters), or that of the env's
    vehicle with parameters ``params`` (:meth:`~suspension_gym.envs.gym.task.Task.linear_system`)."""
    return task_of(env).linear_system(params)


def reward_refs(env: Any) -> dict[str, float]:
    """The normalisers the env resolved: ``{"comfort_ref": m/s^2, "road_holding_ref": -}``."""
    task = task_of(env)
    return {"comfort_ref": float(task.comfort_ref), "road_holding_ref": float(task.road_holding_ref)}


def objective_of(env: Any) -> QuadraticObjective:
    """The quadratic part of the env's per-step cost (minus the reward) as output weights
    (:meth:`~suspension_gym.envs.gym.task.Task.quadratic_objective`)."""
    return task_of(env).quadratic_objective()


def state_indices(env: Any) -> tuple[np.ndarray, np.ndarray]:
    """Observation indices of the simulator states and of the road under each wheel.

    Needs an environment made with ``full_state=True``; raises ``ValueError`` otherwise.
    """
    core = core_of(env)
    names = list(core.layout.obs_names)
    states = core.task.system.states
    missing = [s for s in states if f"x_{s}" not in names]
    if missing:
        raise ValueError("this policy needs the environment's full state: make it with full_state=True")
    x_idx = np.array([names.index(f"x_{s}") for s in states])
    r_idx = np.array([names.index(r) for r in core.asm.model.road_inputs])
    return x_idx, r_idx


def actuator_info(env: Any) -> dict[str, Any]:
    """``{"type": "force"|"semi_active", "max_force": N, "damping_range": (n_act, 2) N s/m}``."""
    core = core_of(env)
    act = core.options.actuator
    rng = core.asm.damping_range
    return {"type": act.type, "max_force": float(act.max_force),
            "damping_range": None if rng is None else np.array(rng, dtype=float)}


def road_distribution(env: Any) -> tuple[tuple[str, ...], tuple[float, float]]:
    """(ISO classes, speed range [m/s]) the env draws its training episodes from."""
    road = core_of(env).options.road
    return tuple(road.iso_classes), tuple(road.speed)


def merge_kwargs(*parts: Mapping[str, Any] | None) -> dict[str, Any]:
    """Merge env keyword mappings left to right; nested mappings (``reward``...) merge too."""
    out: dict[str, Any] = {}
    for part in parts:
        for key, value in (part or {}).items():
            if dataclasses.is_dataclass(value) and not isinstance(value, type) and key in MERGED:
                value = {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
            if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
                out[key] = {**out[key], **value}
            else:
                out[key] = value
    return out
