"""Baselines in the environment: the LQR objective is the env's reward, LQR beats passive."""

import numpy as np
import pytest

from suspension_gym.agents import envtools
from suspension_gym.agents.baselines import HookPolicy, LQRPolicy
from suspension_gym.agents.lqr import road_velocity_intensity
from suspension_gym.agents.policy import passive_policy
from suspension_gym.agents.rollout import rollout

ENV = "suspension_gym/QuarterCar-v0"
STATIONARY = {"road": {"iso_classes": ["C"], "speed": 20.0, "obstacle_probability": 0.0}}
SEEDS = [11, 12, 13, 14]


def test_objective_reproduces_the_quadratic_reward_terms():
    env = envtools.make_env(ENV, 3, full_state=True, observations=["actuator_force", "tire_load_ratio",
                                                                    "body_acc_w"])
    obj = envtools.objective_of(env)
    names = list(env.observation_names)
    obs, _ = env.reset(seed=[1, 2, 3])
    rng = np.random.default_rng(0)
    for _ in range(50):
        obs, _, _, _, info = env.step(rng.uniform(-1, 1, size=(3, 1)))
        cost = sum(w * obs[:, names.index(o)].astype(float) ** 2 for o, w in obj.outputs.items())
        terms = -(info["reward_comfort"] + info["reward_road_holding"] + info["reward_effort"])
        np.testing.assert_allclose(cost, terms, rtol=1e-5)


def test_lqr_beats_passive_and_matches_its_prediction():
    lqr = LQRPolicy(road_class="C", speed=20.0)
    res_lqr = rollout(ENV, lqr, SEEDS, STATIONARY)
    res_pas = rollout(ENV, passive_policy(), SEEDS, STATIONARY)
    steps = res_lqr.steps.mean()
    assert not res_lqr.terminated.any()
    assert res_lqr.reward.mean() > res_pas.reward.mean() + 0.1 * abs(res_pas.reward.mean())
    # Predicted mean per-step cost (white road velocity of class C at 20 m/s) vs simulated.
    assert -res_lqr.reward.mean() / steps == pytest.approx(lqr.design.expected_cost, rel=0.12)
    assert -res_pas.reward.mean() / steps == pytest.approx(lqr.design.passive_cost, rel=0.12)
    assert lqr.design.expected_cost < lqr.design.passive_cost
    q = road_velocity_intensity(256e-6, 20.0)
    assert q == pytest.approx(2 * np.pi ** 2 * 256e-6 * 0.01 * 20.0)


def test_zero_hook_gains_are_the_passive_vehicle():
    hook = HookPolicy(0.0, 0.0, None)
    a = rollout(ENV, hook, SEEDS[:2], STATIONARY)
    b = rollout(ENV, passive_policy(), SEEDS[:2], STATIONARY)
    np.testing.assert_allclose(a.reward, b.reward, rtol=1e-12)


def test_semi_active_lqr_only_dissipates():
    kw = {**STATIONARY, "actuator": "semi_active"}
    res = rollout(ENV, LQRPolicy(), SEEDS[:2], kw, record=True)
    # The env's damper force uses the deflection rate at the start of the step (previous sample).
    power = res.traces["actuator_force"][:, 1:] * res.traces["susp_vel"][:, :-1]
    assert np.nanmax(power) <= 1e-9
    assert np.nanmax(np.abs(res.traces["actuator_force"])) > 10.0


def test_full_state_policies_need_the_full_state():
    env = envtools.make_env(ENV, 1)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="full_state"):
        LQRPolicy().reset(env)
