"""Registration on import, make / make_vec in every mode, a fresh interpreter."""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest

import suspension_gym
from suspension_gym.envs.gym.registration import ENV_IDS, MAX_EPISODE_STEPS, register_envs
from suspension_gym.envs.gym.vector import SuspensionVectorEnv

ALL_IDS = ENV_IDS
QC = "suspension_gym/QuarterCar-v0"


def test_ids_are_registered_with_string_entry_points():
    assert set(ENV_IDS) == set(suspension_gym.ENV_IDS) == {
        *(f"suspension_gym/{n}-v{v}"
          for n in ("QuarterCar", "InWheelQuarterCar", "HalfCar", "QuarterCarPreview") for v in (0, 1)),
        "suspension_gym/QuarterCar-v2", "suspension_gym/HalfCar-v2"}
    for env_id in ENV_IDS:
        spec = gym.spec(env_id)
        assert isinstance(spec.entry_point, str) and spec.entry_point.startswith("suspension_gym.envs.gym.")
        assert isinstance(spec.vector_entry_point, str)
        assert spec.max_episode_steps == MAX_EPISODE_STEPS


def test_double_registration_is_a_no_op():
    before = dict(gym.registry)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # gymnasium warns when an id is overridden
        assert register_envs() == ENV_IDS
        register_envs()
    assert gym.registry.keys() == before.keys()


def test_make_in_a_fresh_interpreter():
    code = (
        "import sys, gymnasium as gym\n"
        "assert 'suspension_gym' not in sys.modules\n"
        "env = gym.make('suspension_gym:suspension_gym/QuarterCar-v0')\n"
        "obs, _ = env.reset(seed=0)\n"
        "obs, r, te, tr, info = env.step(env.action_space.sample())\n"
        "print(type(env.unwrapped).__name__, obs.shape, type(te).__name__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["QuarterCarEnv", "(4,)", "bool"]


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_make_vec_returns_the_native_env(env_id):
    envs = gym.make_vec(env_id, num_envs=3)
    assert isinstance(envs, SuspensionVectorEnv)
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert envs.core.T == MAX_EPISODE_STEPS  # max_episode_steps from the spec sets the length
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (3, *envs.single_observation_space.shape)
    obs, reward, terminated, _, _ = envs.step(envs.action_space.sample())
    assert obs.dtype == np.float32 and reward.shape == (3,) and terminated.dtype == bool


def test_sync_vectorization_still_works():
    envs = gym.make_vec(QC, num_envs=2, vectorization_mode="sync")
    assert isinstance(envs, gym.vector.SyncVectorEnv)
    envs.reset(seed=1)
    obs, *_ = envs.step(envs.action_space.sample())
    assert obs.shape == (2, 4)


def test_vector_max_episode_steps_sets_the_length():
    envs = gym.make_vec(QC, num_envs=2, max_episode_steps=7)
    envs.reset(seed=0)
    for _ in range(6):
        _, _, _, truncated, _ = envs.step(np.zeros((2, 1)))
        assert not truncated.any()
    assert envs.step(np.zeros((2, 1)))[3].all()
