"""Episode metrics at every episode end, whoever truncates the episode (issue: an outer
``TimeLimit`` used to end episodes without ``info["episode_metrics"]``)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import RecordEpisodeStatistics, TimeLimit

from suspension_gym.envs.gym.quarter_car import QuarterCarEnv

QC = "suspension_gym/QuarterCar-v0"


def run_episode(env, seed: int) -> tuple[int, bool, bool, dict]:
    env.reset(seed=seed)
    steps = 0
    while True:
        _, _, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
        steps += 1
        if terminated or truncated:
            return steps, terminated, truncated, info


def metrics_after(steps: int, seed: int) -> dict[str, float]:
    """The metrics of the first ``steps`` steps of an unlimited env seeded alike (on demand)."""
    env = gym.make(QC, max_episode_steps=-1)
    env.reset(seed=seed)
    for _ in range(steps):
        *_, info = env.step(np.zeros(1, dtype=np.float32))
        assert "episode_metrics" not in info
    return env.unwrapped.episode_metrics()


def test_make_with_a_shorter_limit_delivers_the_metrics_of_every_episode():
    env = gym.make(QC, max_episode_steps=50)
    for seed in (0, 1):
        steps, terminated, truncated, info = run_episode(env, seed)
        assert (steps, terminated, truncated) == (50, False, True)
        assert info["episode_metrics"] == metrics_after(50, seed)
        assert info["episode_metrics"]["episode_steps"] == 50


def test_hand_made_and_nested_limits_the_smallest_wins():
    env = RecordEpisodeStatistics(TimeLimit(TimeLimit(QuarterCarEnv(), 40), 25))
    steps, _, truncated, info = run_episode(env, 3)
    assert (steps, truncated) == (25, True)
    assert info["episode_metrics"]["episode_steps"] == 25
    assert info["episode"]["l"] == 25


def test_a_longer_outer_limit_leaves_the_env_horizon():
    env = gym.make(QC, episode_length=0.2, max_episode_steps=100)
    steps, _, truncated, info = run_episode(env, 0)
    assert (steps, truncated) == (20, True)
    assert info["episode_metrics"]["episode_steps"] == 20


def test_sync_vector_env_of_limited_envs_reports_the_metrics():
    envs = gym.make_vec(QC, num_envs=2, vectorization_mode="sync", max_episode_steps=12)
    envs.reset(seed=0)
    for _ in range(12):
        *_, truncated, info = envs.step(np.zeros((2, 1), dtype=np.float32))
    assert truncated.all()
    assert info["_episode_metrics"].all()
    assert np.all(info["episode_metrics"]["episode_steps"] == 12)


def test_on_demand_metrics_for_other_truncations_and_their_errors():
    env = QuarterCarEnv()
    with pytest.raises(ValueError, match="reset"):
        env.episode_metrics()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="step"):
        env.episode_metrics()
    for _ in range(7):
        env.step(np.zeros(1))
    assert env.episode_metrics()["episode_steps"] == 7
