"""``preview_times``: the road a fixed time ahead, at each episode's own speed."""

import numpy as np
import pytest

from suspension_gym.envs.gym.quarter_car import QuarterCarEnv


def test_preview_times_are_the_road_speed_times_t_ahead():
    env = QuarterCarEnv(preview=(1.0,), preview_times=(0.01, 0.25), road={"obstacle_probability": 1.0})
    assert env.observation_names[-3:] == ("preview_1m", "preview_0.01s", "preview_0.25s")
    for seed in (5, 6):  # two episodes, two speeds
        obs, _ = env.reset(seed=seed)
        ep = env.episode_road()
        for k in range(40):
            x = ep.start + ep.speed * k * env.options.dt
            ahead = np.array([x + 1.0, x + ep.speed * 0.01, x + ep.speed * 0.25])
            expect = ep.road.elevation(ahead) - ep.road.elevation(np.array([x]))
            np.testing.assert_allclose(obs[-3:], expect, atol=1e-6)
            obs, *_ = env.step(env.action_space.sample())


@pytest.mark.parametrize("bad", [(0.0,), (-0.1,), (6.0,), (float("nan"),)])
def test_bad_preview_times(bad):
    with pytest.raises(ValueError, match="preview_times"):
        QuarterCarEnv(preview_times=bad)
