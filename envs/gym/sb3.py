"""Stable-Baselines3 ``VecEnv`` over the native batched environment.

SB3 resets a sub-environment in the step that ends its episode, returns the first
observation of the next one and puts the last one in ``info["terminal_observation"]``, with
``info["TimeLimit.truncated"]`` telling a time limit from a termination. The adapter runs the
native environment in Gymnasium's ``SAME_STEP`` autoreset mode, which has exactly that
timing, and converts the batched info into SB3's list of dicts. Requires the ``train`` extra.

    >>> from suspension_gym.envs.gym.sb3 import SB3VecEnv   # doctest: +SKIP
    >>> venv = SB3VecEnv("suspension_gym/QuarterCar-v0", num_envs=16)  # doctest: +SKIP
    >>> stable_baselines3.SAC("MlpPolicy", venv).learn(10_000)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from .vector import SuspensionVectorEnv


class SB3VecEnv(VecEnv):
    """SB3 view of a :class:`SuspensionVectorEnv` (an env id plus keywords, or an instance).

    ``step_info=True`` copies the named reward terms and raw signals into every sub-env's
    info dict each step; ``False`` keeps only what SB3 needs (faster for many envs).
    """

    def __init__(self, env: str | SuspensionVectorEnv, num_envs: int | None = None,
                 step_info: bool = True, **kwargs: Any) -> None:
        if isinstance(env, str):
            env = gym.make_vec(env, num_envs=num_envs or 1, vectorization_mode="vector_entry_point",
                               autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
        elif kwargs or num_envs not in (None, env.num_envs):
            raise ValueError("keywords and num_envs apply only when SB3VecEnv creates the env from an id")
        if not isinstance(env, SuspensionVectorEnv):
            raise ValueError(f"SB3VecEnv needs a suspension_gym native vector env, got {type(env).__name__}")
        if env._started:
            raise ValueError("pass a vector env that has not been reset yet")
        env.autoreset_mode = AutoresetMode.SAME_STEP
        env.metadata = {**env.metadata, "autoreset_mode": AutoresetMode.SAME_STEP}
        self.env = env
        self.step_info = step_info
        self.render_mode = env.render_mode
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        self._actions: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        obs, info = self.env.reset(seed=seeds)
        self.reset_infos = _split(info, self.num_envs)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        obs, reward, terminated, truncated, info = self.env.step(self._actions)
        dones = terminated | truncated
        n = self.num_envs
        infos: list[dict[str, Any]] = _split(info, n) if self.step_info else [{} for _ in range(n)]
        for d in infos:  # as DummyVecEnv: present on every step
            d["TimeLimit.truncated"] = False
        if dones.any():
            final_info = _split(info.get("final_info", {}), n)
            for i in np.flatnonzero(dones):
                infos[i] = {**final_info[i]} if self.step_info else {
                    k: v for k, v in final_info[i].items() if k == "episode_metrics"}
                infos[i]["terminal_observation"] = info["final_obs"][i]
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            self.reset_infos = [dict() for _ in range(n)]
        return obs, reward.astype(np.float32), dones, infos

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """Attributes are shared by the batch: the same value for every index."""
        return [getattr(self.env, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        if len(list(self._get_indices(indices))) != self.num_envs:
            raise ValueError("attributes are shared by the batch: set them for all indices")
        setattr(self.env, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None,
                   **method_kwargs) -> list[Any]:
        result = getattr(self.env, method_name)(*method_args, **method_kwargs)
        return [result] * len(list(self._get_indices(indices)))

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False] * len(list(self._get_indices(indices)))

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            return [None] * self.num_envs
        return list(self.env.render())


def _split(info: dict[str, Any], n: int) -> list[dict[str, Any]]:
    """SyncVectorEnv-layout info (``key`` / ``_key`` masks) to one dict per sub-environment."""
    out: list[dict[str, Any]] = [{} for _ in range(n)]
    for key, value in info.items():
        if key.startswith("_") or key in ("final_obs", "final_info"):
            continue
        mask = info.get(f"_{key}")
        if isinstance(value, dict):
            for i, sub in enumerate(_split(value, n)):
                if mask is not None and mask[i]:
                    out[i][key] = sub
            continue
        items = value.tolist() if isinstance(value, np.ndarray) else list(value)
        for i in np.flatnonzero(mask) if mask is not None else range(n):
            out[i][key] = items[i]
    return out
