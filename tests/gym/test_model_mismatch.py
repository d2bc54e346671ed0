"""A vehicle of another model than the env's is named as a model mismatch, not as an unknown
signal of the default observations."""

from __future__ import annotations

import gymnasium as gym
import pytest

import suspension_gym  # noqa: F401  (registers the ids)
from suspension_gym.envs.gym.half_car import HALF_CAR
from suspension_gym.envs.gym.quarter_car import IN_WHEEL, QUARTER_CAR


@pytest.mark.parametrize("env_id, vehicle", [
    ("suspension_gym/QuarterCar-v0", HALF_CAR.vehicle),
    ("suspension_gym/InWheelQuarterCar-v0", HALF_CAR.vehicle),
    ("suspension_gym/HalfCar-v0", QUARTER_CAR.vehicle),
])
def test_a_vehicle_with_other_wheels_is_a_model_mismatch(env_id, vehicle):
    with pytest.raises(ValueError, match=rf"vehicle '{vehicle}' is a .* model with \d wheel\(s\); this "
                                         r"environment simulates a .* use suspension_gym/"):
        gym.make(env_id, vehicle=vehicle)


def test_quarter_car_models_stay_interchangeable():
    env = gym.make("suspension_gym/QuarterCar-v0", vehicle=IN_WHEEL.vehicle)
    assert env.observation_space.shape == (4,)
