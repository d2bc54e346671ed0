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
