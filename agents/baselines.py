"""Full-state baseline policies: LQR (clipped) and the skyhook / groundhook / hybrid laws.

Both read the simulator state from the observation of an environment made with
``full_state=True`` (their :attr:`~.policy.Policy.env_kwargs`), i.e. they are ideal
full-state controllers wired to the plant (the LQR is the bound of the linear, unconstrained
problem without preview; where a limit binds it is clipped and no bound). The reward
does not depend on what is observed, so their scores compare directly with agents that
see only the default sensors.

Forces are mapped to the action space of the environment's actuator: divided by
``max_force`` and clipped for a force actuator ("clipped LQR" whenever the limit binds; the
policy counts the commands it clipped, :attr:`FullStatePolicy.clip_share`);
turned into the dissipative damping closest to the desired force for a semi-active damper
(:func:`~.classical.semi_active_damping`, the clipped-optimal semi-active law).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from . import envtools
from .classical import semi_active_damping
from .lqr import LQRDesign, design_lqr, road_velocity_intensity
from .policy import Policy

_LOWER_MASS = {"quarter_car": "wheel", "in_wheel_quarter_car": "arm", "half_car": "wheel"}
"""Mass below each strut whose absolute velocity the groundhook damps (per model)."""


class FullStatePolicy(Policy):
    """Base of the policies that need ``full_state=True``: binds indices and the actuator map."""

    env_kwargs: Mapping[str, Any] = {"full_state": True}

    def reset(self, env: Any, seed: int | None = None) -> None:
        self._x_idx, self._r_idx = envtools.state_indices(env)
        act = envtools.actuator_info(env)
        self._semi = act["type"] == "semi_active"
        self._max_force = act["max_force"]
        self._c_range = act["damping_range"]
        self.clip_count, self.act_count = 0, 0
        core = envtools.core_of(env)
        system = core.task.system
        corners = core.asm.corners
        # Deflection rate of each strut as a row of the system's output matrix (no feedthrough).
        self._vrel_rows = np.stack([system.C[system.outputs.index(f"susp_vel{c}")] for c in corners])
        lower = _LOWER_MASS.get(core.asm.model.name, "wheel")
        self._vlow_idx = np.array([system.states.index(f"{lower}{c}_rate") for c in corners])
        self._bind(env)

    def _bind(self, env: Any) -> None:
        """Subclass hook after the indices are known."""

    def _state(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        o = np.atleast_2d(np.asarray(obs, dtype=float))
        return o[:, self._x_idx], o[:, self._r_idx]

    def _to_action(self, force: np.ndarray, x: np.ndarray, lead: tuple[int, ...]) -> np.ndarray:
        """Desired force [N] (M, n_act) -> action in [-1, 1] of the env's actuator."""
        if self._semi:
            v_rel = x @ self._vrel_rows.T
            lo, hi = self._c_range[:, 0], self._c_range[:, 1]
            c = semi_active_damping(force, v_rel, lo, hi)
            a = 2.0 * (c - lo) / np.where(hi > lo, hi - lo, 1.0) - 1.0
        else:
            a = force / self._max_force
            # The env sees only in-range actions, so the policy counts its own clipping.
            self.clip_count += int(np.count_nonzero(np.abs(a) > 1.0))
            self.act_count += int(a.size)
        return np.clip(a, -1.0, 1.0).astype(np.float32).reshape(*lead, -1)

    @property
    def clip_share(self) -> float | None:
        """Share of the force commands since the last :meth:`reset` that this policy clipped to
        the force limit itself (the env's ``clipped_actions`` cannot see them); None before any
        action and for the semi-active actuator."""
        n = getattr(self, "act_count", 0)
        return None if n == 0 or self._semi else self.clip_count / n

    def velocities(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(body at the strut, lower mass, relative) velocities [m/s], each (M, n_corners)."""
        v_rel = x @ self._vrel_rows.T
        v_low = x[:, self._vlow_idx]
        return v_rel + v_low, v_low, v_rel


class LQRPolicy(FullStatePolicy):
    """Sampled-data LQR of the environment's quadratic objective (see :mod:`.lqr`): the optimum
    of the linear, unconstrained problem without road preview (full state, force unlimited);
    on an env with force or slew limits, nonlinear effects or a road preview it is a baseline,
    not a bound.

    The gain is designed on the first :meth:`reset` from that environment's own system and
    reward rows (and re-designed if the policy is reset on a differently configured env).
    ``road_class`` and ``speed`` only set the intensity of the predicted cost.
    """

    def __init__(self, name: str = "lqr", road_class: str = "C", speed: float = 20.0,
                 method: str = "discrete") -> None:
        self.name = name
        self.road_class = road_class
        self.speed = speed
        self.method = method
        self.design: LQRDesign | None = None
        self._key = None

    def _bind(self, env: Any) -> None:
        core = envtools.core_of(env)
        task = core.task
        objective = task.quadratic_objective()
        key = (id(task.system), tuple(objective.outputs.items()), tuple(objective.effort))
        if key == self._key:
            return
        from ..envs.roads import ISO8608_CLASSES

        q = road_velocity_intensity(ISO8608_CLASSES[self.road_class], self.speed)
        self.design = design_lqr(task.system, objective, q,
                                 dt=core.options.dt if self.method == "discrete" else None,
                                 method=self.method)
        self._key = key

    def force(self, obs: np.ndarray) -> np.ndarray:
        """Unclipped LQR force [N], (M, n_act)."""
        x, r = self._state(obs)
        return self.design.force(x, r)

    def act(self, obs: np.ndarray, info: Mapping[str, Any] | None = None) -> np.ndarray:
        obs = np.asarray(obs)
        x, r = self._state(obs)
        return self._to_action(self.design.force(x, r), x, obs.shape[:-1])


class HookPolicy(FullStatePolicy):
    """Hook law ``F = -c_sky v_body + c_ground v_lower - (c_strut - c_own) v_rel`` per strut.

    ``v_body`` is the body velocity at the strut, ``v_lower`` that of the mass under it,
    ``v_rel`` their difference (see :mod:`.classical`). ``c_ground = 0`` is skyhook,
    ``c_sky = 0`` groundhook. ``c_strut`` is the total relative damping wanted between body
    and wheel [N s/m]; the actuator adds the difference to the vehicle's own damper
    ``c_own`` (0 in the semi-active env, where the device is the damper). ``None`` keeps
    the vehicle's damper as it is (the textbook laws on top of a passive suspension).
    Gains in N s/m; tune them with :func:`~.tuning.tune_hook`.
    """

    def __init__(self, c_sky: float, c_ground: float = 0.0, c_strut: float | None = None,
                 name: str = "hybrid") -> None:
        if c_sky < 0 or c_ground < 0 or (c_strut is not None and c_strut < 0):
            raise ValueError("hook gains must be non-negative [N s/m]")
        self.c_sky = float(c_sky)
        self.c_ground = float(c_ground)
        self.c_strut = None if c_strut is None else float(c_strut)
        self.name = name

    def _bind(self, env: Any) -> None:
        from .passive import damping_fields

        params = envtools.core_of(env).asm.vehicle.params
        self._c_own = np.array([getattr(params, f) for f in damping_fields(params)])

    def act(self, obs: np.ndarray, info: Mapping[str, Any] | None = None) -> np.ndarray:
        obs = np.asarray(obs)
        x, _ = self._state(obs)
        v_body, v_low, v_rel = self.velocities(x)
        force = -self.c_sky * v_body + self.c_ground * v_low
        if self.c_strut is not None:
            force = force - (self.c_strut - self._c_own) * v_rel
        return self._to_action(force, x, obs.shape[:-1])

    def __repr__(self) -> str:
        strut = "own" if self.c_strut is None else f"{self.c_strut:.4g}"
        return (f"HookPolicy(name={self.name!r}, c_sky={self.c_sky:.4g}, c_ground={self.c_ground:.4g}, "
                f"c_strut={strut})")
