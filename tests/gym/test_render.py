"""rgb_array side view."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from suspension_gym.envs.gym.quarter_car import QuarterCarEnv

QC, HC = "suspension_gym/QuarterCar-v0", "suspension_gym/HalfCar-v0"


@pytest.mark.parametrize("env_id", [QC, HC])
def test_frames_have_the_right_shape_and_move(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (320, 480, 3) and first.dtype == np.uint8
    for _ in range(20):
        env.step(env.action_space.sample())
    second = env.render()
    assert second.shape == first.shape
    assert np.mean(np.any(first != second, axis=-1)) > 0.005  # road, body and wheels moved
    env.close()


def test_vector_env_renders_every_sub_env_and_no_mode_renders_nothing():
    envs = gym.make_vec(QC, num_envs=2, render_mode="rgb_array")
    envs.reset(seed=1)
    frames = envs.render()
    assert len(frames) == 2 and all(f.shape == (320, 480, 3) for f in frames)
    assert not np.array_equal(frames[0], frames[1])  # different roads and speeds
    assert gym.make_vec(QC, num_envs=1).render() is None
    with pytest.raises(ValueError, match="render_mode"):
        QuarterCarEnv(render_mode="ansi")
