"""The one policy interface shared by every baseline and learned agent.

A :class:`Policy` maps an observation (and the environment's ``info``) to an action in the
environment's ``Box(-1, 1)`` action space. It works on single environments (observation
shape ``(n_obs,)``) and on the native vector environment (``(num_envs, n_obs)``): the
leading axes of the action follow those of the observation.

Two hooks let baselines that are not pure observation maps use the same interface:

* :attr:`Policy.env_kwargs` - keyword overrides the policy needs when its environment is
  made (optimised passive damping changes the vehicle's damper, a semi-active law selects
  the semi-active actuator); :func:`~suspension_gym.agents.evaluation.evaluate` honours them.
* :meth:`Policy.reset` - called with the (unwrapped) environment after every
  ``env.reset``; full-state baselines (LQR, skyhook) bind to the environment's simulator
  there, like a controller wired to the plant's own sensors.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np


class Policy:
    """Base class: subclasses implement :meth:`act`.

    Attributes
    ----------
    name:
        Short label used in tables and plots.
    env_kwargs:
        Environment keyword overrides this policy requires (empty for most).
    """

    name: str = "policy"
    env_kwargs: Mapping[str, Any] = {}

    def reset(self, env: Any, seed: int | None = None) -> None:
        """Start of an episode (or of a batch of episodes on a vector env); optional."""

    def act(self, obs: np.ndarray, info: Mapping[str, Any] | None = None) -> np.ndarray:
        """Action in ``[-1, 1]`` for observation ``obs`` (same leading shape)."""
        raise NotImplementedError

    def __call__(self, obs: np.ndarray, info: Mapping[str, Any] | None = None) -> np.ndarray:
        return self.act(obs, info)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r})"


class ConstantPolicy(Policy):
    """Always the same action; ``ConstantPolicy(0.0)`` is the passive vehicle (actuator off)."""

    def __init__(self, value: float = 0.0, n_actions: int | None = None, name: str = "constant") -> None:
        self.value = float(value)
        self.n_actions = n_actions
        self.name = name

    def reset(self, env: Any, seed: int | None = None) -> None:
        self.n_actions = int(np.prod(env.single_action_space.shape if hasattr(
            env, "single_action_space") else env.action_space.shape))

    def act(self, obs: np.ndarray, info: Mapping[str, Any] | None = None) -> np.ndarray:
        if self.n_actions is None:
            raise RuntimeError("call reset(env) before act() so the action size is known")
        obs = np.asarray(obs)
        lead = obs.shape[:-1]
        return np.full((*lead, self.n_actions), self.value, dtype=np.float32)


def passive_policy() -> ConstantPolicy:
    """The vehicle's own spring and damper with the actuator off (zero force command)."""
    return ConstantPolicy(0.0, name="passive")
