"""Incremental action head for rate-limited actuators (agents.actions)."""

import numpy as np
import pytest

from suspension_gym.agents.actions import IncrementalAction, action_transform, check_mode, wrap_vec_env
from suspension_gym.agents.envtools import make_env

ENV = "suspension_gym/QuarterCar-v0"
LIMITS = {"effects": {"actuator_limits": {"max_force": 1000.0, "max_rate": 20000.0}},
          "observations": ["body_acc", "susp_defl", "actuator_force"]}


def test_increment_is_relative_to_the_delivered_force():
    t = IncrementalAction(np.array([2]), window=200.0, scale=1500.0)
    obs = np.array([[0.0, 0.0, 300.0], [0.0, 0.0, -1450.0]])
    a = t(np.array([[0.5], [-1.0]]), obs)
    assert a.dtype == np.float32
    np.testing.assert_allclose(a[:, 0], [(300.0 + 100.0) / 1500.0, -1.0], rtol=1e-6)


def test_transform_needs_the_force_observation_and_a_rate_limit():
    assert action_transform("absolute", make_env(ENV, 2, **LIMITS)) is None
    with pytest.raises(ValueError, match="actuator_force"):
        action_transform("increment", make_env(ENV, 2, effects=LIMITS["effects"]))
    with pytest.raises(ValueError, match="max_rate"):
        action_transform("increment", make_env(ENV, 2, observations=["actuator_force"]))
    with pytest.raises(ValueError, match="absolute"):
        check_mode("relative")
    t = action_transform("increment", make_env(ENV, 2, **LIMITS))
    assert t.window == pytest.approx(20000.0 * 0.01) and t.scale == pytest.approx(1500.0)


def test_full_increments_ramp_the_delivered_force_at_the_slew_rate():
    pytest.importorskip("stable_baselines3")
    from suspension_gym.envs.gym.sb3 import SB3VecEnv

    inner = SB3VecEnv(ENV, num_envs=3, step_info=False, **LIMITS)
    venv = wrap_vec_env(inner, action_transform("increment", inner))
    venv.seed(0)
    obs = venv.reset()
    k = list(inner.env.observation_names).index("actuator_force")
    forces = []
    for _ in range(7):
        venv.step_async(np.ones((3, 1), dtype=np.float32))
        obs, *_ = venv.step_wait()
        forces.append(obs[:, k].copy())
    # +200 N per 10 ms step (20 kN/s) up to the 1000 N limit, in every sub-environment.
    expected = np.minimum(200.0 * np.arange(1, 8), 1000.0)
    np.testing.assert_allclose(np.array(forces), np.repeat(expected[:, None], 3, axis=1), atol=1e-3)


def test_lqr_residual_head_is_the_clipped_lqr_at_zero_output():
    from suspension_gym.agents.baselines import LQRPolicy

    with pytest.raises(ValueError, match="full_state"):
        action_transform("lqr_residual", make_env(ENV, 2, **LIMITS))
    env = make_env(ENV, 3, **LIMITS, full_state=True)
    obs, _ = env.reset(seed=1)
    for _ in range(30):
        obs, *_ = env.step(np.zeros((3, 1), dtype=np.float32))
    head = action_transform("lqr_residual", env)
    lqr = LQRPolicy()
    lqr.reset(env)
    np.testing.assert_allclose(head(np.zeros((3, 1)), obs), lqr.act(obs))
    shifted = head(np.full((3, 1), 0.25), obs)
    np.testing.assert_allclose(shifted, np.clip(lqr.act(obs) + 0.25, -1, 1), rtol=1e-6)


def _limits_hp(**extra):
    from suspension_gym.agents.training import resolve_config

    hp = resolve_config("sac", ENV, key="QuarterCar-v0-limits", overrides={"n_timesteps": 200, "n_envs": 2})
    # One-second episodes keep the damper's optimisation (~90 simulated episodes) fast.
    hp["env_kwargs"] = {**hp["env_kwargs"], "episode_length": 1.0}
    hp.update({"action": "passive_residual", "eval_freq": 0, "learning_starts": 100,
               "buffer_size": 1000, "batch_size": 32, **extra})
    return hp


def test_passive_residual_at_zero_output_is_the_optimised_passive_damper(tmp_path):
    pytest.importorskip("stable_baselines3")
    from suspension_gym.agents.catalog import task_kwargs
    from suspension_gym.agents.learned import load_agent
    from suspension_gym.agents.rollout import rollout
    from suspension_gym.agents.training import Trainer
    from suspension_gym.agents.tuning import optimise_env_passive

    hp = _limits_hp()
    task = task_kwargs(hp["env_kwargs"])
    opt, damper = optimise_env_passive(ENV, task, "reward")
    trainer = Trainer("sac", hp, tmp_path / "run", progress=False)
    trainer.setup()
    assert trainer.base_damper["damping"] == {"damping": pytest.approx(opt.values["damping"], rel=1e-12)}
    trainer.save()
    trainer.write_config()
    agent = load_agent(tmp_path / "run")
    seeds = [8_000_000, 8_000_001]
    ref = rollout(ENV, damper, seeds, task)
    for policy in (trainer.policy(), agent):
        got = rollout(ENV, policy, seeds, task)
        np.testing.assert_array_equal(got.reward, ref.reward)
        np.testing.assert_array_equal(got.metrics["a_w_rms"], ref.metrics["a_w_rms"])
    # The same agent on the task's own (nominal) damper is a different car.
    nominal = rollout(ENV, damper.__class__(0.0), seeds, task)
    assert not np.allclose(nominal.reward, ref.reward)


def test_zero_residual_zeroes_the_deterministic_action_only():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import SAC, TD3

    from suspension_gym.agents.actions import zero_residual
    from suspension_gym.envs.gym.sb3 import SB3VecEnv

    venv = SB3VecEnv(ENV, num_envs=2, step_info=False, **LIMITS)
    obs = venv.reset()
    for cls in (SAC, TD3):
        model = cls("MlpPolicy", venv, seed=0, policy_kwargs={"net_arch": [8]}, device="cpu")
        assert np.any(model.predict(obs, deterministic=True)[0] != 0)
        zero_residual(model)
        np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], 0.0)
        if cls is TD3:
            np.testing.assert_array_equal(model.actor_target(model.policy.obs_to_tensor(obs)[0])
                                          .detach().numpy(), 0.0)
        else:  # the stochastic policy still explores
            assert np.any(model.predict(obs, deterministic=False)[0] != 0)


def test_passive_mpc_residual_at_zero_output_is_the_mpc_on_the_optimised_damper(tmp_path):
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("daqp")
    from suspension_gym.agents.catalog import task_kwargs
    from suspension_gym.agents.learned import load_agent
    from suspension_gym.agents.mpc import MPCPolicy
    from suspension_gym.agents.rollout import rollout
    from suspension_gym.agents.training import Trainer

    hp = _limits_hp(action="passive_mpc_residual")
    task = task_kwargs(hp["env_kwargs"])
    trainer = Trainer("sac", hp, tmp_path / "run", progress=False)
    trainer.base_damper = {"vehicle": "carsim_class_a_quarter_car", "damping": {"damping": 1350.0},
                           "reward": {"comfort_ref": 2.6, "road_holding_ref": 0.38}}
    trainer.setup()
    trainer.save()
    trainer.write_config()
    agent = load_agent(tmp_path / "run")
    mpc = MPCPolicy()
    mpc.env_kwargs = {**mpc.env_kwargs, **trainer.agent_kwargs}
    seeds = [8_000_000]
    ref = rollout(ENV, mpc, seeds, task)
    got = rollout(ENV, agent, seeds, task)
    np.testing.assert_array_equal(got.reward, ref.reward)
    # The MPC on the task's own damper is another controller.
    assert rollout(ENV, MPCPolicy(), seeds, task).reward[0] != ref.reward[0]


PREVIEW = {"full_state": True, "preview_times": tuple(round(0.01 * k, 2) for k in range(1, 7)),
           "preview_sensor": {"height_noise": 0.002, "latency": 0.02}}


def test_noisy_preview_residual_head_is_noisy_preview_at_zero_output():
    from suspension_gym.agents.preview import LQRPreviewPolicy
    from suspension_gym.agents.preview_noise import NoisyPreviewPolicy

    with pytest.raises(ValueError, match="full_state"):
        action_transform("noisy_preview_residual", make_env(ENV, 2, preview_times=PREVIEW["preview_times"]))
    with pytest.raises(ValueError, match="preview_times"):
        action_transform("noisy_preview_residual", make_env(ENV, 2, full_state=True))
    env = make_env(ENV, 3, **PREVIEW)
    obs, _ = env.reset(seed=1)
    for _ in range(30):
        obs, *_ = env.step(np.zeros((3, 1), dtype=np.float32))
    head = action_transform("noisy_preview_residual", env, residual_scale=0.2)
    base = NoisyPreviewPolicy(horizon=0.06)
    base.reset(env)
    np.testing.assert_array_equal(head(np.zeros((3, 1)), obs), base.act(obs))
    np.testing.assert_allclose(head(np.full((3, 1), 0.25), obs), np.clip(base.act(obs) + 0.05, -1, 1),
                               rtol=1e-6)
    # The base is the sensor-aware gain over the env's whole preview span, not the ideal design.
    ideal = LQRPreviewPolicy(horizon=0.06)
    ideal.reset(env)
    assert not np.allclose(base.act(obs), ideal.act(obs), rtol=1e-3)


def test_noisy_preview_residual_agent_is_its_base_in_training_and_after_loading(tmp_path):
    pytest.importorskip("stable_baselines3")
    from suspension_gym.agents.catalog import task_kwargs
    from suspension_gym.agents.learned import load_agent
    from suspension_gym.agents.preview_noise import NoisyPreviewPolicy
    from suspension_gym.agents.rollout import rollout
    from suspension_gym.agents.training import Trainer, resolve_config

    hp = resolve_config("sac", "suspension_gym/QuarterCarPreview-v0",
                        key="QuarterCarPreview-v0-comfort-residual",
                        overrides={"n_timesteps": 200, "n_envs": 2})
    assert hp["action"] == "noisy_preview_residual"
    # The shipped entry's reward on a short preview and one-second episodes (a fast design).
    hp["env_kwargs"] = {**hp["env_kwargs"], **PREVIEW, "episode_length": 1.0}
    hp.update({"eval_freq": 0, "checkpoint_freq": 0, "learning_starts": 100, "buffer_size": 1000,
               "batch_size": 32})
    trainer = Trainer("sac", hp, tmp_path / "run", progress=False)
    trainer.setup()
    # Zero output on the training env's own (normalised) observations: the agent acts as its base.
    np.testing.assert_array_equal(trainer.model.predict(trainer.venv.reset(), deterministic=True)[0], 0.0)
    trainer.save()
    trainer.write_config()
    agent = load_agent(tmp_path / "run")
    assert agent.action_mode == "noisy_preview_residual" and agent.residual_scale == hp["residual_scale"]
    task = task_kwargs(hp["env_kwargs"])
    seeds = [8_000_000, 8_000_001]
    base = NoisyPreviewPolicy(horizon=0.06)
    base.env_kwargs = {**base.env_kwargs, **trainer.agent_kwargs}  # the agent's observation set
    ref = rollout("suspension_gym/QuarterCarPreview-v0", base, seeds, task)
    for policy in (trainer.policy(), agent):
        got = rollout("suspension_gym/QuarterCarPreview-v0", policy, seeds, task)
        np.testing.assert_array_equal(got.reward, ref.reward)
        np.testing.assert_array_equal(got.metrics["a_w_rms"], ref.metrics["a_w_rms"])
