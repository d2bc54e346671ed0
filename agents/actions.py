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

``passive_residual``: the car's strut damper is the task's reward-optimised passive damper
(:func:`~.tuning.optimise_env_passive`, the strongest simple comparator of a task with force
and slew limits) and the output is the actuator command on top of it. The network's output
layer starts at zero (:func:`zero_residual`), so the untrained agent *is* that passive car and
training only adds what the actuator can do within its limits (residual policy learning:
Silver et al. 2018, Johannink et al. 2019). The damper is a choice of hardware made once for
the run (:func:`passive_base`, recorded in the run's ``config.json`` as ``base_damper``); the
reward normalisers stay those of the task, so its scores compare with the others directly.
``passive_mpc_residual``: the same car, the output added to the action of the constrained
MPC (:mod:`.mpc`: force, slew and travel limits, 0.2 s horizon) of that car, the strongest
classical controller of the limits task; the untrained agent *is* that MPC. Both need the
full state and the delivered force (``actuator_force``) in the observation.

``noisy_preview_residual``: the output is added to the action of ``noisy-preview``
(:class:`~.preview_noise.NoisyPreviewPolicy`), the best memoryless linear controller on the
preview task's noisy, late sensor, designed on the env the head is built for. The output
layer starts at zero, so the untrained agent *is* that controller. It needs the full state
and the previews ``(dt, ..., T)`` in the observation (the preview task's defaults: 0.25 s).

``fused_preview_residual``: the output is added to the action of ``fused-preview``
(:class:`~.preview_fusion.FusedPreviewPolicy`): the ideal-sensor preview LQR of the whole
preview span applied to the observation the head is given, which must be the fused preview
(``observation: fused_preview``: filtered and realigned on the wheel now, :mod:`.preview_fusion`).
The output layer starts at zero, so the untrained agent *is* that controller.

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

ACTION_MODES = ("absolute", "increment", "lqr_residual", "passive_residual", "passive_mpc_residual",
                "noisy_preview_residual", "fused_preview_residual")
PASSIVE_BASE_MODES = ("passive_residual", "passive_mpc_residual")
"""Modes whose car carries the task's optimised passive damper (:func:`passive_base`)."""
ZERO_START_MODES = (*PASSIVE_BASE_MODES, "noisy_preview_residual", "fused_preview_residual")
"""Modes whose network output layer starts at zero (:func:`zero_residual`): the untrained agent
is its base."""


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


class _PolicyResidual:
    """``env action = clip(base(obs) + scale * a, -1, 1)`` for a classical ``base`` policy
    (``base.act`` on the observation this head is given: raw, or fused for the fused head)."""

    base: Any
    scale: float

    def __call__(self, action: np.ndarray, obs: np.ndarray) -> np.ndarray:
        base = self.base.act(np.asarray(obs, dtype=np.float64))
        return np.clip(base + self.scale * np.asarray(action, dtype=np.float64), -1.0, 1.0).astype(np.float32)


class LQRResidualAction(_PolicyResidual):
    """``env action = clip(lqr(obs) + scale * a, -1, 1)``, the env's own clipped LQR (:mod:`.baselines`)."""

    def __init__(self, env: Any, scale: float = 1.0) -> None:
        from .baselines import LQRPolicy

        self.base = LQRPolicy(name="lqr-base")
        self.base.reset(env)
        self.scale = float(scale)


class PassiveResidualAction:
    """``env action = clip(scale * a, -1, 1)``: the passive part is the env's (optimised) damper itself."""

    def __init__(self, scale: float = 1.0) -> None:
        self.scale = float(scale)

    def __call__(self, action: np.ndarray, raw_obs: np.ndarray) -> np.ndarray:
        return np.clip(self.scale * np.asarray(action, dtype=np.float64), -1.0, 1.0).astype(np.float32)


class MPCResidualAction(_PolicyResidual):
    """``env action = clip(mpc(obs) + scale * a, -1, 1)`` with the env's constrained MPC (:mod:`.mpc`)."""

    def __init__(self, env: Any, scale: float = 1.0) -> None:
        from .mpc import MPCPolicy

        dt = float(envtools.core_of(env).options.dt)
        self.base = MPCPolicy(horizon=max(1, round(0.2 / dt)), dt=dt, name="mpc-base")
        self.base.reset(env)
        self.scale = float(scale)


class NoisyPreviewResidualAction(_PolicyResidual):
    """``env action = clip(noisy_preview(obs) + scale * a, -1, 1)`` (:mod:`.preview_noise`)."""

    def __init__(self, env: Any, scale: float = 1.0) -> None:
        from .preview_noise import NoisyPreviewPolicy

        options = envtools.core_of(env).options
        if not options.preview_times:
            raise ValueError("action: noisy_preview_residual needs the previews in the observation "
                             "(preview_times: (dt, ..., T))")
        self.base = NoisyPreviewPolicy(max(options.preview_times), float(options.dt),
                                       name="noisy-preview-base")
        self.base.reset(env)
        self.scale = float(scale)


class FusedPreviewResidualAction(_PolicyResidual):
    """``env action = clip(lqr_preview(fused obs) + scale * a, -1, 1)`` (:mod:`.preview_fusion`)."""

    def __init__(self, env: Any, scale: float = 1.0) -> None:
        from .preview import LQRPreviewPolicy

        options = envtools.core_of(env).options
        if not options.preview_times:
            raise ValueError("action: fused_preview_residual needs the previews in the observation "
                             "(preview_times: (dt, ..., T))")
        # The fused preview is realigned already: no latency compensation on top of it.
        self.base = LQRPreviewPolicy(max(options.preview_times), float(options.dt),
                                     name="fused-preview-base", compensate_latency=False)
        self.base.reset(env)
        self.scale = float(scale)


def passive_base(env_id: str, env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """The ``passive_residual`` base of a task: its reward-optimised passive damper, JSON-ready.

    ``{"vehicle": name, "damping": {field: N s/m}, "reward": {normaliser: value}}``: the
    task's vehicle (a shipped name), the optimised damping fields and the task's own reward
    normalisers (pinned, so a changed damper does not rescale the reward). Observation
    keywords of ``env_kwargs`` are ignored. Simulates the tuning episodes of
    :func:`~.tuning.optimise_env_passive` (about a hundred episodes for a nonlinear task).
    """
    from .catalog import task_kwargs
    from .tuning import optimise_env_passive

    kw = task_kwargs(env_kwargs)
    vehicle = envtools.core_of(envtools.make_env(env_id, 1, **kw)).options.vehicle
    if not isinstance(vehicle, str):
        raise ValueError("action: passive_residual needs the vehicle as a shipped name or YAML path, "
                         f"got {type(vehicle).__name__}")
    opt, policy = optimise_env_passive(env_id, kw, "reward")
    refs = {k: float(v) for k, v in policy.env_kwargs["reward"].items()}
    return {"vehicle": vehicle, "damping": {k: float(v) for k, v in opt.values.items()}, "reward": refs}


def passive_base_kwargs(base: dict[str, Any]) -> dict[str, Any]:
    """Env keywords of a :func:`passive_base` record: the vehicle with that damper, the normalisers."""
    from ..envs.config import load_vehicle

    vehicle = load_vehicle(base["vehicle"])
    vehicle = vehicle.replace(params=vehicle.params.replace(**base["damping"]))
    return {"vehicle": vehicle, "reward": dict(base["reward"])}


def zero_residual(model: Any) -> None:
    """Zero the output layer of an SB3 SAC/TD3 actor: its deterministic action is 0 everywhere.

    The hidden layers keep their random initialisation, so the output layer's gradient is not
    zero and the residual learns from the first update.
    """
    import torch

    actors = [model.actor] + ([model.actor_target] if hasattr(model, "actor_target") else [])
    with torch.no_grad():
        for actor in actors:
            linear = [m for m in actor.mu.modules() if isinstance(m, torch.nn.Linear)]
            if not linear:
                raise ValueError(f"{type(model).__name__} has no linear output layer to zero")
            linear[-1].weight.zero_()
            linear[-1].bias.zero_()


def check_mode(mode: str | None) -> str:
    """The action mode, validated (``None`` = ``"absolute"``)."""
    mode = mode or "absolute"
    if mode not in ACTION_MODES:
        raise ValueError(f"action must be one of {ACTION_MODES}, got {mode!r}")
    return mode


def action_transform(mode: str | None, env: Any, residual_scale: float | None = None) -> Any:
    """The transform of ``mode`` for ``env`` (single, vector or SB3-adapted); None = identity.

    ``residual_scale`` (residual modes; default 1): the network output in [-1, 1] times this
    is the action added to the base, so a small scale bounds what the residual can change.
    """
    if check_mode(mode) == "absolute":
        return None
    scale = 1.0 if residual_scale is None else float(residual_scale)
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"residual_scale must be a positive number, got {residual_scale!r}")
    if mode == "passive_residual":
        return PassiveResidualAction(scale)
    env = _suspension_env(env)
    core = envtools.core_of(env)
    if mode in ("lqr_residual", "passive_mpc_residual", "noisy_preview_residual", "fused_preview_residual"):
        if not core.options.full_state:
            raise ValueError(f"action: {mode} needs the full state in the observation "
                             "(full_state: true)")
        head = {"lqr_residual": LQRResidualAction, "passive_mpc_residual": MPCResidualAction,
                "noisy_preview_residual": NoisyPreviewResidualAction,
                "fused_preview_residual": FusedPreviewResidualAction}[mode]
        return head(env, scale)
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


def wrap_vec_env(venv: Any, transform: Any) -> Any:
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
