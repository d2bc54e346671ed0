"""The suspension environments in RLlib (``pip install 'suspension-gym[scale]'``).

RLlib builds its environments in worker processes from names registered with
:func:`ray.tune.register_env`; a worker has not imported ``suspension_gym``, so Gymnasium's
own registry does not know the ids there. :func:`register_rllib_envs` registers every id
under its Gymnasium name with a picklable creator that imports the package and calls
:func:`gymnasium.make` with RLlib's ``env_config`` as the environment keywords::

    from ray.rllib.algorithms.ppo import PPOConfig
    from suspension_gym.envs.gym.rllib import register_rllib_envs

    register_rllib_envs()
    config = PPOConfig().environment("suspension_gym/QuarterCar-v0",
                                     env_config={"episode_length": 2.0})
    algo = config.build_algo()
    algo.train()
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .registration import ENV_IDS


class EnvCreator:
    """``creator(env_config) -> gymnasium.make(env_id, **env_config)``; picklable."""

    def __init__(self, env_id: str) -> None:
        self.env_id = env_id

    def __call__(self, env_config: Mapping[str, Any] | None = None):
        import gymnasium as gym

        import suspension_gym  # noqa: F401  (registers the ids in this process)

        # RLlib's EnvContext is a dict carrying worker_index/vector_index attributes; only
        # its items are environment keywords.
        return gym.make(self.env_id, **dict(env_config or {}))

    def __repr__(self) -> str:
        return f"EnvCreator({self.env_id!r})"


def register_rllib_envs(env_ids: tuple[str, ...] = ENV_IDS) -> tuple[str, ...]:
    """Register ``env_ids`` (default: all) with ``ray.tune.register_env``; returns them."""
    from ray.tune.registry import register_env

    for env_id in env_ids:
        register_env(env_id, EnvCreator(env_id))
    return tuple(env_ids)
