"""Preview LQR: reduction to the LQR, the issue's reference gains and the simulated cost."""

import numpy as np
import pytest

from suspension_gym.agents import envtools
from suspension_gym.agents.baselines import LQRPolicy
from suspension_gym.agents.catalog import make_policy
from suspension_gym.agents.frontier import gains_table, passive_curve
from suspension_gym.agents.lqr import design_lqr, road_velocity_intensity
from suspension_gym.agents.preview import LQRPreviewPolicy, design_for_env, design_preview, env_objective
from suspension_gym.agents.preview_frontier import constrained_gain, preview_frontier
from suspension_gym.agents.rollout import rollout
from suspension_gym.envs.roads.base import ProfileRoad

ENV = "suspension_gym/QuarterCar-v0"
SPEED = 20.0
Q_C = road_velocity_intensity(256e-6, SPEED)


@pytest.fixture(scope="module")
def env():
    return envtools.make_env(ENV, 1)


def test_no_preview_is_the_lqr(env):
    system, objective = envtools.system_of(env), env_objective(env)
    lqr = design_lqr(system, objective, Q_C, 0.01)
    d = design_preview(system, objective, Q_C, 0.01, 0.0)
    assert d.K_preview.shape == (1, 0)
    np.testing.assert_allclose(d.K_state, lqr.K, rtol=1e-9, atol=1e-9 * np.abs(lqr.K).max())
    assert d.expected_cost == pytest.approx(lqr.expected_cost, rel=1e-9)
    assert d.passive_cost == pytest.approx(lqr.passive_cost, rel=1e-9)


def test_cost_falls_with_the_horizon_and_saturates(env):
    costs = [design_for_env(env, T).expected_cost for T in (0.0, 0.01, 0.05, 0.1, 0.25, 0.4)]
    assert all(np.diff(costs) < 0)
    assert costs[2] < 0.55 * costs[0]  # 0.05 s halves the cost of the LQR
    assert costs[-1] > 0.99 * costs[-2]  # nothing left to gain beyond ~0.25 s


def test_horizon_must_be_whole_steps(env):
    with pytest.raises(ValueError, match="multiple of dt"):
        design_for_env(env, 0.015)


@pytest.fixture(scope="module")
def curve():
    return passive_curve(ENV, factors=np.geomspace(0.1, 5.0, 13))


@pytest.mark.parametrize("horizon,free,limited", [(0.05, 0.38, 0.28), (0.1, 0.47, 0.36), (0.25, 0.53, 0.39)])
def test_issue_reference_gains(curve, horizon, free, limited):
    """The independent computation of issue 12 (largest a_w cut at no worse tyre load than the
    reward-optimal damper; with RMS travel <= 18 mm and RMS force <= 500 N), within 2 points."""
    ref = curve["optima"]["reward"]
    front = preview_frontier(ENV, horizon, ratios=np.geomspace(1e-2, 1e2, 41))
    assert -gains_table(curve, front)["reward_optimal_passive"]["gain"] == pytest.approx(free, abs=0.02)
    c = constrained_gain(ENV, horizon, ref)
    assert -c["gain"] == pytest.approx(limited, abs=0.02)
    assert c["tire_load_rms"] <= ref["tire_load_rms"] * (1 + 1e-3)
    assert c["travel_rms"] <= 0.018 * (1 + 1e-3) and c["force_rms"] <= 500.0 * (1 + 1e-3)
    assert c["slack"]["force"] < 1e-3  # the force limit is what binds


def _brownian_road(seed: int, length: float) -> ProfileRoad:
    """The design model's road: white road velocity of intensity Q_C (ISO C at 20 m/s),
    linear between grid points one physics step (1 ms) apart."""
    dx = SPEED * 1e-3
    n = int((length * SPEED + 50.0) / dx)
    steps = np.random.default_rng(seed).normal(0.0, np.sqrt(Q_C / SPEED * dx), n)
    return ProfileRoad(x0=0.0, dx=dx, z=np.concatenate([[0.0], np.cumsum(steps)]))


def test_simulated_cost_matches_the_analytic_one():
    """The preview LQR in the env, reading its ``preview_times`` observation, on roads drawn
    from the design model (white road velocity): the mean per-step cost (minus the reward)
    matches the Lyapunov prediction. Two 40-s roads; per road the sampling error of a mean
    square is ~3 %, shared by the controllers on the same road, so the ratio to the LQR is
    tighter. (On the env's own ISO roads, which stop at 2.83 cycles/m, the simulated costs
    are 6 % (LQR) and 9-10 % (preview) below the white-velocity predictions.)"""
    policies = [LQRPolicy(), LQRPreviewPolicy(0.05), LQRPreviewPolicy(0.25)]
    ratios = []
    for seed in (0, 1):
        kw = {"road": {"profile": _brownian_road(seed, 40.0), "speed": (SPEED, SPEED)},
              "episode_length": 40.0, "termination": {"travel": "penalize", "liftoff_penalty": 0.0}}
        row = []
        for pol in policies:
            r = rollout(ENV, pol, [0], kw)
            assert r.steps[0] == 4000 and r.metrics["clipped_actions"][0] == 0
            row.append(-r.reward[0] / r.steps[0] / pol.design.expected_cost)
        ratios.append(row)
    sim_over_analytic = np.mean(ratios, axis=0)
    np.testing.assert_allclose(sim_over_analytic, 1.0, atol=0.05)
    np.testing.assert_allclose(sim_over_analytic[1:] / sim_over_analytic[0], 1.0, atol=0.025)


def test_policy_needs_the_preview_observation():
    pol = LQRPreviewPolicy(0.05)
    env = envtools.make_env(ENV, 1, full_state=True, preview_times=(0.01, 0.02))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="preview_times"):
        pol.reset(env)


def test_catalog_name():
    (pol,) = make_policy("lqr-preview", ENV, {"dt": 0.02})
    assert isinstance(pol, LQRPreviewPolicy)
    assert pol.env_kwargs["preview_times"][:2] == (0.02, 0.04)


def test_latency_compensation_recovers_the_ideal_preview():
    """A 30 ms old preview, realigned on the road under the wheel now, is as good as the ideal
    sensor's (0.22 s of it remain); read as if it were current it is worse than no preview."""
    env_id = "suspension_gym/QuarterCarPreview-v0"
    seeds = [8_000_000 + k for k in range(4)]
    base = {"road": {"obstacle_probability": 0.0, "iso_classes": ["C"]}, "episode_length": 4.0}

    def reward(policy, sensor):
        return rollout(env_id, policy, seeds, {**base, "preview_sensor": sensor}).reward

    ideal = reward(LQRPreviewPolicy(), {})
    late = {"latency": 0.03}
    compensated = reward(LQRPreviewPolicy(), late)
    naive = reward(LQRPreviewPolicy(compensate_latency=False), late)
    lqr = reward(LQRPolicy(), {})
    assert np.mean(compensated) == pytest.approx(np.mean(ideal), rel=0.02)
    assert np.mean(naive) < np.mean(lqr) < np.mean(compensated)


def test_frontier_cli_rejects_a_horizon_off_the_step_grid():
    import subprocess
    import sys

    cmd = [sys.executable, "-m", "suspension_gym.agents.cli", "frontier", "--preview", "0.015"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "multiple of dt" in out.stderr
