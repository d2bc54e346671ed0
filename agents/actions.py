"""What a learned agent's network output means as an environment action.

``absolute`` (default): the output is the env action itself, a force command in units of the
env's action scale. ``increment``: the output ``a`` in [-1, 1] is a change of the delivered
actuator force within what the slew limit allows in one control step,

    command = F_delivered + a * max_rate * dt,    env action = command / action scale

(clipped to [-1, 1]). Why: with a rate-limited actuator (``actuator_limits.max_rate``) every
absolute command farther than ``max_rate * dt`` from the delivered force has the same effect,
so the critic's Q(o, a) is flat in most of the action space. The actor's gradient vanishes
there, and SAC's entropy bonus, free of cost in a flat region, pushes the policy into it: in
this project's runs (QuarterCar-v0, 20-100 kN/s) SAC learned some 10 % over passive in 20k
steps and then lost it again. With increments every output is reachable and has its own
effect. The delivered force must be observed (the ``actuator_force`` observation).

``lqr_residual``: the output is added to the clipped LQR's action (residual policy learning,
Johannink et al. 2019): the untrained agent *is* the LQR, and training only has to learn
what the LQR gets wrong where it is not optimal (limits, bump stops, lift-off). It needs the
full state in the observation (``full_state: true``), which the LQR feeds back.

The transform belongs to the agent (its action head), not to the environment: baselines keep
driving the env with absolute commands, and a saved agent applies it by itself at
evaluation (:class:`~.learned.SB3Policy`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import envtools

ACTION_MODES = ("absolute", "increment", "lqr_residual")


@dataclass(frozen=True, eq=False)
class IncrementalAction:
    """``env action = clip((obs[force_index] + a * window) / scale, -1, 1)``.

    ``force_index``: observation indices of the delivered actuator forces [N], one per
    actuator; ``window``: the largest force change in one control step [N]; ``scale``: the
    force of env action 1 [N].
    """

    force_index: np.ndarray
    window: float
    scale: float

    def __call__(self, action: np.ndarray, raw_obs: np.ndarray) -> np.ndarray:
        """Env actions (..., n_act) from network outputs and the raw (unnormalised) observations."""
        force = np.asarray(raw_obs, dtype=np.float64)[..., self.force_index]
        command = force + np.asarray(action, dtype=np.float64) * self.window
        return np.clip(command / self.scale, -1.0, 1.0).astype(np.float32)


class LQRResidualAction:
    """``env action = clip(lqr(obs) + a, -1, 1)`` with the env's own clipped LQR (:mod:`.baselines`)."""

    def __init__(self, env: Any) -> None:
        from .baselines import LQRPolicy

        self.lqr = LQRPolicy(name="lqr-base")
        self.lqr.reset(env)

    def __call__(self, action: np.ndarray, raw_obs: np.ndarray) -> np.ndarray:
        base = self.lqr.act(np.asarray(raw_obs, dtype=np.float64))
        return np.clip(base + np.asarray(action, dtype=np.float64), -1.0, 1.0).astype(np.float32)


def check_mode(mode: str | None) -> str:
    """The action mode, validated (``None`` = ``"absolute"``)."""
    mode = mode or "absolute"
    if mode not in ACTION_MODES:
        raise ValueError(f"action must be one of {ACTION_MODES}, got {mode!r}")
    return mode


def action_transform(mode: str | None, env: Any) -> IncrementalAction | LQRResidualAction | None:
    """The transform of ``mode`` for ``env`` (single, vector or SB3-adapted); None = identity."""
    if check_mode(mode) == "absolute":
        return None
    env = _suspension_env(env)
    core = envtools.core_of(env)
    if mode == "lqr_residual":
        if not core.options.full_state:
            raise ValueError("action: lqr_residual needs the full state in the observation "
                             "(full_state: true)")
        return LQRResidualAction(env)
    names = list(core.layout.obs_names)
    index = np.array([i for i, n in enumerate(names) if n.startswith("actuator_force")], dtype=int)
    if index.size != core.na:
        raise ValueError("action: increment needs the delivered force of every actuator in the "
                         f"observation (add 'actuator_force' to observations); have {names}")
    lim = core.asm.model.effects.actuator_limits
    rate = lim.max_rate if lim is not None else math.inf
    if not math.isfinite(rate):
        raise ValueError("action: increment needs a rate-limited actuator (effects.actuator_limits.max_rate)")
    info = envtools.actuator_info(env)
    if info["type"] != "force":
        raise ValueError("action: increment is for force actuators")
    return IncrementalAction(index, float(rate * core.options.dt), float(info["max_force"]))


def _suspension_env(env: Any) -> Any:
    """The suspension env inside SB3 VecEnv wrappers (``.venv``) and the SB3 adapter (``.env``)."""
    for _ in range(8):
        try:
            envtools.core_of(env)
            return env
        except ValueError:
            inner = getattr(env, "venv", None) or getattr(env, "env", None)
            if inner is None:
                break
            env = inner
    raise ValueError(f"{type(env).__name__} does not wrap a suspension_gym environment")


def wrap_vec_env(venv: Any, transform: IncrementalAction | LQRResidualAction | None) -> Any:
    """An SB3 VecEnv whose ``step`` takes network outputs (``venv`` itself for the identity)."""
    if transform is None:
        return venv
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class _IncrementalVecEnv(VecEnvWrapper):
        def reset(self):
            self._obs = self.venv.reset()
            return self._obs

        def step_async(self, actions):
            self.venv.step_async(transform(actions, self._obs))

        def step_wait(self):
            obs, rewards, dones, infos = self.venv.step_wait()
            self._obs = obs  # after an autoreset: the new episode's first observation
            return obs, rewards, dones, infos

    return _IncrementalVecEnv(venv)
