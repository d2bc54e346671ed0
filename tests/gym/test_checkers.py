"""Gymnasium's and Stable-Baselines3's environment checkers pass without a warning."""

from __future__ import annotations

import warnings

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from suspension_gym.envs.gym.registration import ENV_IDS

QC, HC = "suspension_gym/QuarterCar-v0", "suspension_gym/HalfCar-v0"
OUT_OF_DATE = r".*is out of date.*"
"""Gymnasium's DeprecationWarning on making a -v0 id now that -v1 exists (expected)."""
VARIANTS = [
    *((env_id, {}) for env_id in ENV_IDS),
    (QC, {"actuator": "semi_active"}),
    (QC, {"preview": (0.5, 1.0, 2.0)}),
    (QC, {"full_state": True}),
    (HC, {"actuator": "semi_active", "preview": (1.0,), "full_state": True}),
    (QC, {"actuator": "lagged", "sensor_noise": {"body_acc": 0.05}, "sensor_delay": 0.02}),
    (QC, {"effects": {"bump_stop": {"clearance": 0.05, "stiffness": 1e5}, "tire_liftoff": {}}}),
    (HC, {"domain_randomization": {"body_mass": (400.0, 500.0)}, "vehicle": "ford_ka_ice_half_car"}),
    ("suspension_gym/QuarterCar-v1", {"road": {"iso_classes": "E", "speed": 30.0}}),  # the tyre lifts off
    ("suspension_gym/HalfCar-v1", {"actuator": "semi_active", "effects": {"bump_stop": {"clearance": 0.05,
                                                                                        "stiffness": 1e5}}}),
]


@pytest.mark.parametrize("env_id, kwargs", VARIANTS)
def test_checkers_pass_without_warnings(env_id, kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any checker warning fails the test
        warnings.filterwarnings("ignore", OUT_OF_DATE, DeprecationWarning)
        check_env(gym.make(env_id, **kwargs).unwrapped)
        sb3_check_env(gym.make(env_id, **kwargs).unwrapped)


def test_render_check_passes():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", OUT_OF_DATE, DeprecationWarning)
        check_env(gym.make(QC, render_mode="rgb_array").unwrapped, skip_render_check=False)
