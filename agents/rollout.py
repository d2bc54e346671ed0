"""Run a policy for one episode on each of a batch of seeded sub-environments.

The native vector environment runs all seeds of a scenario in one batch; each
sub-environment is stopped at its first termination or truncation (later steps of an
ended sub-environment, which the vector env auto-resets, are discarded). The reward is
the environment's; the metrics are the environment's ``episode_metrics`` plus MTVV, which
is computed with :func:`suspension_gym.envs.comfort.mtvv` from the recorded Wk-weighted
signal the environment reports in ``info``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import envtools
from .policy import Policy

TRACE_SIGNALS = ("tire_load_ratio", "susp_defl", "susp_vel", "actuator_force")
"""Recorded ``info`` signal prefixes (per corner) for time-history plots."""


@dataclass
class RolloutResult:
    """Per-seed results of one policy on one scenario."""

    reward: np.ndarray
    """(n_seeds,) episode reward [-]."""
    metrics: dict[str, np.ndarray]
    """Episode metrics by name, each (n_seeds,) (units in :mod:`envs.gym.metrics`)."""
    steps: np.ndarray
    """(n_seeds,) steps until the episode ended."""
    terminated: np.ndarray
    """(n_seeds,) bool: ended by termination rather than truncation."""
    dt: float
    traces: dict[str, np.ndarray] = field(default_factory=dict)
    """Time histories (n_seeds, T) by name when ``record=True``; NaN after an episode's end."""


def rollout(env_id: str, policy: Policy, seeds: Sequence[int], env_kwargs: Mapping[str, Any] | None = None,
            record: bool = False, env: Any | None = None, merge_policy: bool = True) -> RolloutResult:
    """One episode per seed of ``policy`` on ``env_id`` with ``env_kwargs`` + the policy's own.

    Parameters
    ----------
    seeds:
        One reset seed per sub-environment (the road realisation of each episode).
    record:
        Keep time histories of the comfort signals (raw and weighted), tyre-load ratio,
        deflection and actuator force, for plots.
    env:
        An already made vector env to reuse (its configuration must match). Otherwise the
        env is made with the held-out road bank where it reads one
        (:func:`~.envtools.held_out_roads`).
    merge_policy:
        Apply the policy's ``env_kwargs`` on top of ``env_kwargs`` (False: ``env_kwargs`` is
        already the complete configuration).
    """
    from ..envs.comfort import mtvv

    n = len(seeds)
    kwargs = envtools.merge_kwargs(env_kwargs, policy.env_kwargs if merge_policy else None)
    if env is None:
        env = envtools.make_env(env_id, n, **envtools.held_out_roads(env_id, kwargs))
    core = envtools.core_of(env)
    dt = core.options.dt
    steps_max = core.T
    obs, info = env.reset(seed=[int(s) for s in seeds])
    policy.reset(env)
    comfort_w = core.asm.comfort_outputs
    raw = [s[:-2] for s in comfort_w]
    names = list(core.layout.obs_names)
    raw_idx = {s: names.index(s) for s in raw if s in names}
    rec_names = [r for r in core.layout.rec_names if r in comfort_w or r.startswith(TRACE_SIGNALS)]
    signals = {s: np.full((n, steps_max), np.nan) for s in comfort_w}
    traces: dict[str, np.ndarray] = {}
    if record:
        traces = {s: np.full((n, steps_max), np.nan) for s in [*rec_names, *raw_idx]}
    reward = np.zeros(n)
    alive = np.ones(n, dtype=bool)
    steps = np.zeros(n, dtype=int)
    terminated = np.zeros(n, dtype=bool)
    metrics: dict[str, np.ndarray] = {}
    for k in range(steps_max):
        action = policy.act(obs, info)
        obs, r, term, trunc, info = env.step(action)
        reward[alive] += r[alive]
        steps[alive] += 1
        for s in comfort_w:
            signals[s][alive, k] = info[s][alive]
        if record:
            for s in rec_names:
                traces[s][alive, k] = info[s][alive]
            for s, j in raw_idx.items():
                traces[s][alive, k] = obs[alive, j]
        done = (term | trunc) & alive
        if done.any():
            em = info["episode_metrics"]
            for key, mask_key in ((k_, f"_{k_}") for k_ in list(em) if not k_.startswith("_")):
                arr = metrics.setdefault(key, np.full(n, np.nan))
                sel = done & em[mask_key]
                arr[sel] = em[key][sel]
            terminated[done] = term[done]
            alive &= ~done
        if not alive.any():
            break
    fs = 1.0 / dt
    per_signal = []
    for s in comfort_w:
        per_signal.append([float(mtvv(sig[~np.isnan(sig)], fs)) if np.sum(~np.isnan(sig)) > 1 / dt
                           else float("nan") for sig in signals[s]])
    metrics["mtvv"] = np.max(np.array(per_signal), axis=0)
    return RolloutResult(reward, metrics, steps, terminated, dt, traces)
