"""Trained Stable-Baselines3 agents behind the common :class:`~.policy.Policy` interface.

A run directory (written by ``suspension-gym train``) holds ``model.zip``,
``vecnormalize.pkl`` (observation statistics, when normalisation was on) and
``config.json`` (algorithm, environment id and keywords). :func:`load_agent` turns it into
a policy in one call; ``agent.model`` is the plain SB3 model for use in other RL code and
:meth:`SB3Policy.normalize` applies the saved observation statistics.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .policy import Policy

MODEL_FILE = "model.zip"
NORMALIZE_FILE = "vecnormalize.pkl"
"""SB3's pickled VecNormalize (needed to resume training)."""
STATS_FILE = "obs_stats.json"
"""The same observation statistics as plain JSON (what evaluation and shipped models use)."""
CONFIG_FILE = "config.json"


class SB3Policy(Policy):
    """Deterministic action of an SB3 model, with frozen VecNormalize observation statistics.

    Parameters
    ----------
    model:
        A trained SB3 algorithm (SAC, TD3, PPO...).
    obs_mean, obs_var:
        Observation running mean / variance of the training VecNormalize (None = raw obs).
    clip_obs, epsilon:
        VecNormalize's clipping and variance floor.
    env_kwargs:
        Environment keywords the agent was trained with (observation set, effects...).
    action_mode:
        What the network output means (:mod:`.actions`): ``"absolute"`` env actions or
        ``"increment"`` s of the delivered actuator force, converted at each :meth:`act`.
    residual_scale:
        Residual modes: the network output times this is added to the base action.
    observation:
        What the network reads (:mod:`.preview_fusion`): ``"raw"`` env observations or
        ``"fused_preview"``, the preview filtered over the episode. The filter is stateful:
        an episode starts at :meth:`reset` (every row of a vector env together, as in
        :func:`~.rollout.rollout`) and every :meth:`act` after it is its next step.
    """

    def __init__(self, model: Any, obs_mean: np.ndarray | None = None, obs_var: np.ndarray | None = None,
                 clip_obs: float = 10.0, epsilon: float = 1e-8, env_kwargs: Mapping[str, Any] | None = None,
                 name: str = "agent", env_id: str | None = None, action_mode: str | None = None,
                 residual_scale: float | None = None, observation: str | None = None) -> None:
        from .actions import check_mode
        from .preview_fusion import check_observation

        self.model = model
        self.action_mode = check_mode(action_mode)
        self.observation = check_observation(observation)
        self._fusion = None
        self._fresh: bool | None = None  # None: never reset
        self.residual_scale = residual_scale
        self._transform = None
        self.obs_mean = None if obs_mean is None else np.asarray(obs_mean, dtype=np.float64)
        self.obs_var = None if obs_var is None else np.asarray(obs_var, dtype=np.float64)
        self.clip_obs = float(clip_obs)
        self.epsilon = float(epsilon)
        self.env_kwargs = dict(env_kwargs or {})
        self.name = name
        self.env_id = env_id

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """Observation as the network saw it in training."""
        obs = np.asarray(obs, dtype=np.float64)
        if self.obs_mean is None:
            return obs.astype(np.float32)
        z = (obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)

    def reset(self, env: Any, seed: int | None = None) -> None:
        space = getattr(env, "single_observation_space", None) or env.observation_space
        expected = self.model.observation_space.shape
        if space.shape != expected:
            raise ValueError(f"agent {self.name!r} expects observations of shape {expected}, the env gives "
                             f"{space.shape}: evaluate it with the env keywords it was trained with "
                             f"({self.env_kwargs})")
        from .actions import action_transform
        from .preview_fusion import observation_filter

        self._transform = action_transform(self.action_mode, env, self.residual_scale)
        self._fusion = observation_filter(self.observation, env)
        self._fresh = True

    def act(self, obs: np.ndarray, info: Mapping[str, Any] | None = None) -> np.ndarray:
        if self._fusion is not None:  # the observation the network (and a residual's base) saw
            shape = np.shape(obs)
            obs = (self._fusion.reset(obs) if self._fresh else self._fusion(obs)).reshape(shape)
            self._fresh = False
        elif self.observation != "raw" and self._fresh is None:
            raise RuntimeError(f"agent {self.name!r} ({self.observation} observations) "
                               "needs reset(env) first")
        action, _ = self.model.predict(self.normalize(obs), deterministic=True)
        action = np.asarray(action, dtype=np.float32)
        if self._transform is not None:
            return self._transform(action, obs)
        if self.action_mode != "absolute":
            raise RuntimeError(f"agent {self.name!r} ({self.action_mode} actions) needs reset(env) first")
        return action


def _algo_of(name: str):
    from .hyperparams import algorithm_class

    return algorithm_class(name.lower())


def load_agent(path: str | os.PathLike, name: str | None = None, checkpoint: str | None = None) -> SB3Policy:
    """Load a trained agent from a run directory (or its ``model.zip``) in one call.

    ``checkpoint`` selects a file under ``checkpoints/`` instead of the final model.
    Raises ``FileNotFoundError`` when the directory holds no model.
    """
    path = Path(path)
    run = path.parent if path.suffix == ".zip" else path
    cfg_file = run / CONFIG_FILE
    if not cfg_file.is_file():
        raise FileNotFoundError(f"{run} is not a run directory (no {CONFIG_FILE})")
    cfg = json.loads(cfg_file.read_text())
    model_file = path if path.suffix == ".zip" else run / MODEL_FILE
    if checkpoint is not None:
        model_file = run / "checkpoints" / checkpoint
    if not model_file.is_file():
        raise FileNotFoundError(f"no trained model at {model_file}")
    model = _algo_of(cfg["algo"]).load(str(model_file), device="cpu")
    mean = var = None
    clip, eps = 10.0, 1e-8
    if (run / STATS_FILE).is_file():
        stats = json.loads((run / STATS_FILE).read_text())
    elif (run / NORMALIZE_FILE).is_file():
        stats = _read_normalize(run / NORMALIZE_FILE)
    else:
        stats = None
    if stats is not None:
        mean, var, clip, eps = stats["mean"], stats["var"], stats["clip_obs"], stats["epsilon"]
    env_kwargs = cfg.get("env_kwargs", {})
    if cfg.get("base_damper"):  # passive_residual: the agent's car has the optimised damper
        from .actions import passive_base_kwargs
        from .envtools import merge_kwargs

        env_kwargs = merge_kwargs(env_kwargs, passive_base_kwargs(cfg["base_damper"]))
    return SB3Policy(model, mean, var, clip, eps, env_kwargs=env_kwargs,
                     name=name or cfg.get("name") or run.name, env_id=cfg.get("env_id"),
                     action_mode=(cfg.get("hyperparams") or {}).get("action"),
                     residual_scale=(cfg.get("hyperparams") or {}).get("residual_scale"),
                     observation=(cfg.get("hyperparams") or {}).get("observation"))


def normalize_stats(vec_normalize: Any) -> dict[str, Any] | None:
    """JSON-ready observation statistics of a VecNormalize (None when obs are not normalised)."""
    if vec_normalize is None or not vec_normalize.norm_obs:
        return None
    rms = vec_normalize.obs_rms
    return {"mean": np.asarray(rms.mean).tolist(), "var": np.asarray(rms.var).tolist(),
            "count": float(rms.count), "clip_obs": float(vec_normalize.clip_obs),
            "epsilon": float(vec_normalize.epsilon)}


def _read_normalize(path: Path) -> dict[str, Any] | None:
    """Observation statistics of a saved VecNormalize pickle (an SB3 file, trusted like the run)."""
    import pickle

    with open(path, "rb") as fh:
        return normalize_stats(pickle.load(fh))
