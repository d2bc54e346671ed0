"""Training hyperparameters: ``configs/agents/<algo>.yaml`` keyed by environment id.

The layout follows rl-baselines3-zoo's ``hyperparams/<algo>.yml``: one top-level key per
environment id (or per named experiment, see ``env`` below), holding the algorithm's
keyword arguments plus a few run-level keys (:data:`RUN_KEYS`). Unlike the zoo, values
are plain YAML (``policy_kwargs: {net_arch: [64, 64]}``, no Python strings to ``eval``)
and every key is checked: run-level keys against :data:`RUN_KEYS`, the rest against the
SB3 algorithm's constructor, so a typo fails before training starts.
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

ALGOS = ("sac", "td3", "ppo")
"""Algorithms with a shipped config."""

RUN_KEYS: dict[str, str] = {
    "env": "environment id, when the config key is an experiment name rather than an id",
    "n_timesteps": "total environment steps (all sub-environments together)",
    "n_envs": "sub-environments of the native vector env",
    "policy": "SB3 policy class name (default MlpPolicy)",
    "normalize": "VecNormalize: false, true, or a mapping of its keywords (norm_obs, norm_reward, ...)",
    "normalize_until": "steps after which the VecNormalize statistics stop updating (default: never)",
    "env_kwargs": "keywords of the task: the training env, the evaluations and the saved agent",
    "train_env_kwargs": "keywords added for the training env only (e.g. termination: {travel: penalize})",
    "eval_freq": "environment steps between evaluations against passive (0: off)",
    "eval_episodes": "episodes per periodic evaluation",
    "checkpoint_freq": "environment steps between checkpoints (0: only at the end)",
    "action_noise": "TD3/SAC: {type: normal|ornstein_uhlenbeck, sigma: float}",
    "action": "what the network output means: absolute (default), increment, lqr_residual, "
              "passive_residual, passive_mpc_residual, noisy_preview_residual or fused_preview_residual "
              "(agents.actions)",
    "critic_burn_in": "environment steps before the actor's weights start to learn (critic only until then)",
    "residual_scale": "residual actions: the network output times this is added to the base (default 1)",
    "observation": "what the network reads: raw (default) or fused_preview, the preview filtered over "
                   "the episode (agents.preview_fusion)",
}
"""Keys that configure the run rather than the algorithm."""


def algorithm_class(algo: str):
    """The Stable-Baselines3 class of ``algo`` (imports SB3)."""
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; valid: {', '.join(ALGOS)}")
    import stable_baselines3 as sb3

    return {"sac": sb3.SAC, "td3": sb3.TD3, "ppo": sb3.PPO}[algo]


def config_path(algo: str) -> Path:
    """Shipped config of ``algo`` (``configs/agents/<algo>.yaml``)."""
    from ..envs.config import config_dir

    return config_dir("agents") / f"{algo}.yaml"


def _read(path: str | os.PathLike) -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"hyperparameter file not found: {path}")
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping of environment ids to hyperparameters")
    return data


def validate(algo: str, section: Mapping[str, Any], origin: str = "<config>") -> dict[str, Any]:
    """Check every key of one section; returns a plain-dict copy.

    Raises ``ValueError`` listing the valid keys when one is unknown.
    """
    if not isinstance(section, Mapping):
        raise ValueError(f"{origin}: hyperparameters must be a mapping")
    cls = algorithm_class(algo)
    algo_keys = [p for p in inspect.signature(cls.__init__).parameters
                 if p not in ("self", "env", "policy", "verbose", "seed", "device", "_init_setup_model")]
    unknown = sorted(set(section) - set(RUN_KEYS) - set(algo_keys))
    if unknown:
        raise ValueError(f"{origin}: unknown key(s) {unknown}; run keys: {sorted(RUN_KEYS)}; "
                         f"{cls.__name__} keys: {sorted(algo_keys)}")
    if "normalize" in section and not isinstance(section["normalize"], bool | Mapping):
        raise ValueError(f"{origin}: normalize must be true/false or a mapping")
    from .actions import ACTION_MODES

    if section.get("action") not in (None, *ACTION_MODES):
        raise ValueError(f"{origin}: action must be one of {', '.join(ACTION_MODES)}, "
                         f"got {section['action']!r}")
    for key in ("n_timesteps", "n_envs"):
        value = section.get(key)
        if value is not None and not (isinstance(value, int) and not isinstance(value, bool) and value >= 1):
            raise ValueError(f"{origin}: {key} must be a positive integer, got {value!r}")
    for key in ("env_kwargs", "train_env_kwargs", "policy_kwargs"):
        if key in section and not isinstance(section[key], Mapping):
            raise ValueError(f"{origin}: {key} must be a mapping")
    return dict(section)


def available(algo: str, path: str | os.PathLike | None = None) -> list[str]:
    """Config keys (environment ids / experiment names) in a hyperparameter file."""
    return sorted(_read(path or config_path(algo)))


def load_hyperparams(algo: str, key: str, path: str | os.PathLike | None = None) -> dict[str, Any]:
    """Validated hyperparameters of ``key`` (an environment id or experiment name).

    ``path`` defaults to the shipped ``configs/agents/<algo>.yaml``. A key without an
    ``env`` entry is itself the environment id.
    """
    path = Path(path) if path is not None else config_path(algo)
    data = _read(path)
    if key not in data:
        raise ValueError(f"{path}: no hyperparameters for {key!r}; available: {sorted(data)}")
    section = validate(algo, data[key], f"{path}[{key}]")
    section.setdefault("env", key)
    return section
