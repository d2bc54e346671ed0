"""The native batched environments: one :class:`BatchedSuspension` of ``num_envs`` vehicles.

``gymnasium.make_vec(id, num_envs=N)`` returns these (``vector_entry_point``). They follow
:class:`gymnasium.vector.SyncVectorEnv` over the single environment exactly: sub-environment
``i`` seeded ``seed + i`` (Gymnasium's convention, each with its own generator) produces the
same observations, rewards, flags and info values as the single environment with that seed,
``info`` uses the ``key`` / ``_key`` mask layout, and autoreset is ``NEXT_STEP`` by default
(``SAME_STEP`` on request, with ``final_obs`` / ``final_info``, as used by the SB3 adapter).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .action_space import ActionBox
from .base import CoreDescription, check_render_mode, spaces_of
from .config import EnvDefaults, parse_options
from .core import BatchedSuspension, StepResult
from .episode_roads import EpisodeRoad
from .half_car import HALF_CAR, HALF_CAR_V1, HALF_CAR_V2
from .quarter_car import (
    IN_WHEEL,
    IN_WHEEL_V1,
    QUARTER_CAR,
    QUARTER_CAR_PREVIEW,
    QUARTER_CAR_PREVIEW_V1,
    QUARTER_CAR_V1,
    QUARTER_CAR_V2,
)
from .task import TERMS


class SuspensionVectorEnv(CoreDescription, VectorEnv):
    """Native vector version of a suspension environment (see module docstring).

    Keywords are those of the single environment plus ``num_envs``, ``max_episode_steps``
    (passed by ``make_vec``; sets ``episode_length = max_episode_steps * dt`` unless
    ``episode_length`` is given) and ``autoreset_mode`` (``"next_step"`` or ``"same_step"``).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 100,
                                          "autoreset_mode": AutoresetMode.NEXT_STEP}
    defaults: ClassVar[EnvDefaults]

    def __init__(self, num_envs: int = 1, render_mode: str | None = None,
                 max_episode_steps: int | None = None,
                 autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP, **kwargs: Any) -> None:
        check_render_mode(render_mode)
        modes = {"next_step": AutoresetMode.NEXT_STEP, "same_step": AutoresetMode.SAME_STEP,
                 AutoresetMode.NEXT_STEP.value: AutoresetMode.NEXT_STEP,
                 AutoresetMode.SAME_STEP.value: AutoresetMode.SAME_STEP}
        key = autoreset_mode.value if isinstance(autoreset_mode, AutoresetMode) else autoreset_mode
        mode = modes.get(key)
        if mode is None:
            raise ValueError(f"autoreset_mode must be 'next_step' or 'same_step', got {autoreset_mode!r}")
        if max_episode_steps is not None and "episode_length" not in kwargs:
            if not (isinstance(max_episode_steps, int) and max_episode_steps >= 1):
                raise ValueError(f"max_episode_steps must be a positive integer, got {max_episode_steps!r}")
            kwargs["episode_length"] = max_episode_steps * kwargs.get("dt", 0.01)
        options = parse_options(self.defaults, kwargs)
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.autoreset_mode = mode
        self.core = BatchedSuspension(self.defaults, options, num_envs, render=render_mode is not None)
        self.single_action_space, self.single_observation_space = spaces_of(self.core)
        self.action_space = ActionBox.like(batch_space(self.single_action_space, num_envs))
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / options.dt),
                         "autoreset_mode": mode}
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._started = False
        self._all = np.ones(num_envs, dtype=bool)
        self._all.setflags(write=False)
        self._renderer = None
        # The step info's keys and their mask keys, and the output rows of its signals.
        names = [*(f"reward_{k}" for k in TERMS), "reward_liftoff", "reward_termination", "action_clipped",
                 *self.core.layout.rec_names]
        self._info_keys = [(k, f"_{k}") for k in names]
        self._rec_rows = np.array(self.core.layout.rec_rows, dtype=np.intp)

    def episode_road(self, i: int) -> EpisodeRoad:
        """Sub-environment ``i``'s current episode road, rebuilt with the roads module."""
        return self.core.episode_road(i)

    # --- reset ---------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed if isinstance(seed, int) else None)
        n = self.num_envs
        if seed is None or isinstance(seed, int):
            seeds = [None if seed is None else seed + i for i in range(n)]
        else:
            seeds = list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed must be an int, None or a list of {n} seeds, got {len(seeds)}")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}; valid: ['reset_mask']")
        if mask is None:
            mask = self._all
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (n,)
                  and mask.any()):
            raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},) with a True value")
        elif not self._started and not mask.all():
            raise ValueError("the first reset must reset every sub-environment")
        rows = np.flatnonzero(mask)
        for i in rows:
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
        obs, info = self.core.reset(rows, self._rngs_of(rows), self.core.tick)
        if not self._started:
            self._obs = np.zeros((n, self.core.n_obs), dtype=np.float32)
            self._started = True
        self._obs[rows] = obs
        self._autoreset[rows] = False
        return self._obs.copy(), _rows_info(info, rows, n)

    # --- step ----------------------------------------------------------------------------
    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, self.core.na):
            raise ValueError(f"actions must have shape {(self.num_envs, self.core.na)}, got {a.shape}")
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            pending = self._autoreset
            stepped = ~pending if pending.any() else self._all
            res = self.core.step(a, active=stepped)
            # Like SyncVectorEnv: no step keys when every sub-environment was reset instead.
            infos = self._step_info(res, stepped) if stepped.any() else {}
            terminated, truncated = res.terminated.copy(), res.truncated.copy()
            if pending.any():
                rows = np.flatnonzero(pending)
                obs, rinfo = self.core.reset(rows, self._rngs_of(rows), self.core.tick)
                res.obs[rows] = obs
                res.reward[rows] = 0.0
                terminated[rows] = False
                truncated[rows] = False
                infos.update(_rows_info(rinfo, rows, self.num_envs))
            self._autoreset = terminated | truncated
        else:
            res = self.core.step(a)
            terminated, truncated = res.terminated.copy(), res.truncated.copy()
            done = terminated | truncated
            infos = self._step_info(res, ~done if done.any() else self._all) if not done.all() else {}
            if done.any():
                rows = np.flatnonzero(done)
                final_obs = np.full(self.num_envs, None, dtype=object)
                for i in rows:
                    final_obs[i] = res.obs[i].copy()
                infos["final_obs"], infos["_final_obs"] = final_obs, done.copy()
                infos["final_info"], infos["_final_info"] = self._step_info(res, done), done.copy()
                obs, rinfo = self.core.reset(rows, self._rngs_of(rows), self.core.tick)
                res.obs[rows] = obs
                infos.update(_rows_info(rinfo, rows, self.num_envs))
        self._obs = res.obs  # fresh every step; reset() returns a copy of it
        return res.obs, res.reward.copy(), terminated, truncated, infos

    def _rngs_of(self, rows: np.ndarray) -> list[np.random.Generator]:
        """The generators of vehicles ``rows``, the list indexed with Python ints (4 vs 7 us
        for the ~90 half cars a held action resets each step)."""
        rngs = self._rngs
        return [rngs[i] for i in rows.tolist()]

    def _step_info(self, res: StepResult, mask: np.ndarray) -> dict[str, Any]:
        """Step info in SyncVectorEnv layout, present for the vehicles in ``mask``."""
        partial = mask is not self._all
        mask = mask.copy() if partial else mask
        info: dict[str, Any] = {}
        out = self.core.plant.out
        # Fresh 2-D arrays whose rows become the info values (one copy each, not one per key).
        n_terms = len(TERMS)
        terms = np.empty((n_terms + 2, self.num_envs))
        np.negative(res.quad[:n_terms], out=terms[:n_terms])
        pen = res.penalties
        terms[n_terms:] = (pen["liftoff"], pen["termination"]) if pen else 0.0
        signals = out.take(self._rec_rows, axis=0)
        clipped = np.array(res.clipped)
        if partial:  # as SyncVectorEnv: 0 where absent (a few vehicles: by index, not by mask)
            absent = np.flatnonzero(~mask)
            terms[:, absent] = 0.0
            signals[:, absent] = 0.0
            clipped[absent] = 0
        for (key, mask_key), v in zip(self._info_keys, [*terms, clipped, *signals]):
            info[key], info[mask_key] = v, mask
        if res.metrics is not None:
            ended = np.zeros(self.num_envs, dtype=bool)
            ended[res.ended] = True
            ended &= mask
            if ended.any():
                metrics: dict[str, Any] = {}
                # One 2-D scatter; the values are its rows (views), not one array per key.
                full = np.zeros((len(res.metrics), self.num_envs))
                full[:, res.ended] = np.array(list(res.metrics.values()))
                for k, row in zip(res.metrics, full):
                    metrics[k], metrics[f"_{k}"] = row, ended
                info["episode_metrics"], info["_episode_metrics"] = metrics, ended
        return info

    def render(self):
        if self.render_mode is None:
            return None
        from .render import SideView

        if self._renderer is None:
            self._renderer = SideView(self.core)
        return tuple(self._renderer.frame(i) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state


def _rows_info(info: dict[str, list], rows: np.ndarray, n: int) -> dict[str, Any]:
    """Reset info lists of vehicles ``rows`` in the SyncVectorEnv layout."""
    out: dict[str, Any] = {}
    mask = np.zeros(n, dtype=bool)
    mask[rows] = True
    for key, values in info.items():
        if isinstance(values[0], str):
            arr = np.empty(n, dtype=object)  # None-filled, without np.full's Python fill
        else:
            arr = np.zeros(n)
        arr[rows] = values
        out[key], out[f"_{key}"] = arr, mask
    return out


class QuarterCarVectorEnv(SuspensionVectorEnv):
    """Native vector ``QuarterCar-v0`` (see :class:`~suspension_gym.envs.gym.quarter_car.QuarterCarEnv`)."""

    defaults = QUARTER_CAR


class InWheelQuarterCarVectorEnv(SuspensionVectorEnv):
    """Native vector ``InWheelQuarterCar-v0`` (see ``InWheelQuarterCarEnv``)."""

    defaults = IN_WHEEL


class HalfCarVectorEnv(SuspensionVectorEnv):
    """Native vector ``HalfCar-v0`` (see :class:`~suspension_gym.envs.gym.half_car.HalfCarEnv`)."""

    defaults = HALF_CAR


class QuarterCarPreviewVectorEnv(SuspensionVectorEnv):
    """Native vector ``QuarterCarPreview-v0`` (see ``QuarterCarPreviewEnv``)."""

    defaults = QUARTER_CAR_PREVIEW


class QuarterCarV1VectorEnv(SuspensionVectorEnv):
    """Native vector ``QuarterCar-v1`` (see ``QuarterCarV1Env``)."""

    defaults = QUARTER_CAR_V1


class InWheelQuarterCarV1VectorEnv(SuspensionVectorEnv):
    """Native vector ``InWheelQuarterCar-v1`` (see ``InWheelQuarterCarV1Env``)."""

    defaults = IN_WHEEL_V1


class HalfCarV1VectorEnv(SuspensionVectorEnv):
    """Native vector ``HalfCar-v1`` (see ``HalfCarV1Env``)."""

    defaults = HALF_CAR_V1


class QuarterCarPreviewV1VectorEnv(SuspensionVectorEnv):
    """Native vector ``QuarterCarPreview-v1`` (see ``QuarterCarPreviewV1Env``)."""

    defaults = QUARTER_CAR_PREVIEW_V1


class QuarterCarV2VectorEnv(SuspensionVectorEnv):
    """Native vector ``QuarterCar-v2`` (see ``QuarterCarV2Env``)."""

    defaults = QUARTER_CAR_V2


class HalfCarV2VectorEnv(SuspensionVectorEnv):
    """Native vector ``HalfCar-v2`` (see ``HalfCarV2Env``)."""

    defaults = HALF_CAR_V2
