"""Gymnasium environments: ``suspension_gym/QuarterCar-v0``, ``InWheelQuarterCar-v0``, ``HalfCar-v0``.

Importing this package is light; the environment classes load on first use::

    import gymnasium as gym
    import suspension_gym  # registers the ids

    env = gym.make("suspension_gym/QuarterCar-v0")
    envs = gym.make_vec("suspension_gym/QuarterCar-v0", num_envs=1024)  # native batched env
"""

from __future__ import annotations

from ..._lazy import lazy_exports
from .registration import ENV_IDS, register_envs  # noqa: F401  (re-exported)

_EXPORTS = {
    "QuarterCarEnv": "quarter_car", "InWheelQuarterCarEnv": "quarter_car", "HalfCarEnv": "half_car",
    "SuspensionEnv": "base", "SuspensionVectorEnv": "vector", "QuarterCarVectorEnv": "vector",
    "InWheelQuarterCarVectorEnv": "vector", "HalfCarVectorEnv": "vector",
    "BatchedSuspension": "core", "RoadConfig": "config", "ActuatorConfig": "config",
    "RewardConfig": "config", "TerminationConfig": "config", "SB3VecEnv": "sb3",
    "run_env_benchmark": "bench", "Task": "task", "QuadraticObjective": "task", "LinearProblem": "task",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS, globals(), also=("ENV_IDS", "register_envs"))
