"""``SuspensionEnv``: the single Gymnasium environment, a :class:`BatchedSuspension` of one."""

from __future__ import annotations

import sys
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded
from gymnasium.wrappers import TimeLimit

from .action_space import ActionBox
from .config import EnvDefaults, parse_options
from .core import BatchedSuspension, StepResult
from .episode_roads import EpisodeRoad
from .single_step import SingleStep, info_dict

_ROW0 = np.zeros(1, dtype=np.int64)
_MAX_FRAMES = 16


def outer_time_limit(env: gym.Env) -> int | None:
    """The smallest step limit of the :class:`gymnasium.wrappers.TimeLimit` wrappers (the one
    ``gymnasium.make`` adds, or the user's) whose ``reset`` is calling ``env.reset``, else None.

    A wrapper's limit is invisible to the env it wraps: ``gymnasium.make`` consumes
    ``max_episode_steps`` and gives the env no reference to the wrapper. The wrapper chain's
    ``reset`` calls are on the call stack, though, so the env finds its limit there, once per
    episode, and ends the episode at that step itself, with its metrics.
    """
    frame = sys._getframe(1)
    limit = None
    for _ in range(_MAX_FRAMES):
        frame = frame.f_back
        if frame is None:
            break
        owner = frame.f_locals.get("self")
        if owner is None:
            continue  # a helper function of the chain (e.g. Gymnasium's passive checker)
        if not isinstance(owner, gym.Env) or owner.unwrapped is not env:
            break  # left the wrapper chain
        if isinstance(owner, TimeLimit):
            steps = owner._max_episode_steps
            limit = steps if limit is None else min(limit, steps)
    return limit


def check_render_mode(render_mode: str | None) -> None:
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")


def spaces_of(core: BatchedSuspension) -> tuple[spaces.Box, spaces.Box]:
    """(action space, observation space) of one vehicle."""
    lay = core.layout
    action = ActionBox(-1.0, 1.0, shape=(core.na,), dtype=np.float32)
    observation = spaces.Box(lay.obs_low, lay.obs_high, dtype=np.float32)
    return action, observation


class CoreDescription:
    """What the single and the vector environments say about their :attr:`core`."""

    core: BatchedSuspension

    @property
    def observation_names(self) -> tuple[str, ...]:
        """Name of every observation element."""
        return self.core.layout.obs_names

    @property
    def observation_units(self) -> tuple[str, ...]:
        """SI unit of every observation element (``"speed"`` is m/s, non-negative)."""
        return self.core.layout.obs_units

    @property
    def options(self):
        """The validated keywords (:class:`~suspension_gym.envs.gym.config.EnvOptions`)."""
        return self.core.options

    @property
    def task(self):
        """Reward terms, their scales and the termination rules (:class:`~.task.Task`); its
        :meth:`~.task.Task.quadratic_objective` and :attr:`~.task.Task.problem` are the
        objective and the linear system that model-based controllers design for."""
        return self.core.task


class SuspensionEnv(CoreDescription, gym.Env[np.ndarray, np.ndarray]):
    """Base of the suspension environments; see the registered subclasses for documentation."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 100}
    defaults: ClassVar[EnvDefaults]

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        check_render_mode(render_mode)
        options = parse_options(self.defaults, kwargs)
        self.render_mode = render_mode
        self.core = BatchedSuspension(self.defaults, options, 1, render=render_mode is not None)
        self.action_space, self.observation_space = spaces_of(self.core)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / options.dt)}
        self._shape = (self.core.na,)
        self._shape2 = (1, self.core.na)
        self._ended = True
        self._renderer = None
        lay = self.core.layout
        self._rec_rows = np.array(lay.rec_rows)
        self._info_keys = ("reward_comfort", "reward_road_holding", "reward_effort", "reward_travel",
                           "reward_liftoff", "reward_termination", "action_clipped", *lay.rec_names)
        self._fast = SingleStep(self.core) if SingleStep.applies(self.core) else None

    # --- description ---------------------------------------------------------------------
    def episode_road(self) -> EpisodeRoad:
        """This episode's road, start and speed, rebuilt with the roads module."""
        return self.core.episode_road(0)

    def episode_metrics(self) -> dict[str, float]:
        """The ``info["episode_metrics"]`` of this episode over the steps taken so far: for an
        episode ended by a wrapper the env cannot see (not a ``TimeLimit``), or mid-episode."""
        return self.core.episode_metrics(0)

    # --- Gymnasium API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"reset options are not supported, got {sorted(options)}; valid: []")
        obs, info = self.core.reset(_ROW0, [self.np_random], self.core.tick, outer_time_limit(self))
        self._ended = False
        return obs[0], {k: v[0] for k, v in info.items()}

    def step(self, action):
        if self._ended:
            raise ResetNeeded("the episode has ended (or never started): call reset() first")
        if (self._fast is not None and type(action) is np.ndarray and action.dtype.kind == "f"
                and action.shape == self._shape):
            res = self._fast.step(action)
            if res is not None:  # else an action to clip or refuse: the general step below
                obs, reward, terminated, truncated, values, metrics = res
                self._ended = terminated or truncated
                return obs, reward, terminated, truncated, info_dict(self._info_keys, values, metrics)
        a = np.array(action, dtype=np.float64, ndmin=2)
        if a.shape != self._shape2:
            raise ValueError(f"action must have shape {self._shape}, got {np.shape(action)}")
        res = self.core.step(a)
        terminated, truncated = bool(res.terminated[0]), bool(res.truncated[0])
        self._ended = terminated or truncated
        return res.obs[0], float(res.reward[0]), terminated, truncated, self._info(res)

    def _info(self, res: StepResult) -> dict[str, Any]:
        q = res.quad[:4, 0].tolist()
        pen = res.penalties
        values = [-q[0], -q[1], -q[2], -q[3],
                  float(pen["liftoff"][0]) if pen else 0.0, float(pen["termination"][0]) if pen else 0.0,
                  int(res.clipped[0]), *self.core.plant.out.take(self._rec_rows).tolist()]
        info: dict[str, Any] = dict(zip(self._info_keys, values))
        if res.metrics is not None:
            info["episode_metrics"] = {k: float(v[0]) for k, v in res.metrics.items()}
        return info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        from .render import SideView

        if self._renderer is None:
            self._renderer = SideView(self.core)
        return self._renderer.frame(0)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None  # matplotlib figures do not pickle; redrawn on demand
        state["_fast"] = None  # views of the core's buffers: rebuilt on the copy
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._fast = SingleStep(self.core) if SingleStep.applies(self.core) else None
