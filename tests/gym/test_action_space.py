"""The action spaces sample exactly as ``gymnasium.spaces.Box`` does, only faster."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.spaces import Box

from suspension_gym.envs.gym.action_space import ActionBox


@pytest.mark.parametrize("make", [
    lambda: gym.make("suspension_gym/HalfCar-v0").action_space,
    lambda: gym.make_vec("suspension_gym/QuarterCar-v0", num_envs=5).action_space,
    lambda: ActionBox(np.array([-1.0, 0.0], dtype=np.float32), np.array([2.0, 3.0], dtype=np.float32),
                      dtype=np.float32),
])
def test_samples_are_box_samples_bit_for_bit(make):
    space = make()
    assert isinstance(space, ActionBox) and isinstance(space, Box)
    ref = Box(space.low, space.high, dtype=space.dtype)
    assert space == ref
    space.seed(11)
    ref.seed(11)
    for _ in range(20):
        a, b = space.sample(), ref.sample()
        assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
        assert space.contains(a)
    clone = pickle.loads(pickle.dumps(space))
    assert clone.sample().tobytes() == space.sample().tobytes()


def test_action_box_refuses_unbounded_or_integer_boxes():
    with pytest.raises(ValueError, match="bounded"):
        ActionBox(-np.inf, 1.0, shape=(1,), dtype=np.float32)
    with pytest.raises(ValueError, match="float"):
        ActionBox(0, 3, shape=(1,), dtype=np.int64)
    with pytest.raises(gym.error.Error):
        ActionBox(-1.0, 1.0, shape=(1,)).sample(mask=np.ones(1))


def test_an_unseeded_action_box_seeds_itself_on_the_first_sample():
    space = ActionBox(-1.0, 1.0, shape=(3,), dtype=np.float32)
    assert space._np_random is None
    a = space.sample()
    assert space._np_random is not None and space.contains(a) and a.dtype == np.float32
    assert not np.array_equal(a, space.sample())  # the same generator goes on
