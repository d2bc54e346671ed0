"""The Stable-Baselines3 adapter: DummyVecEnv semantics, SB3 wrappers, a tiny training run."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.utils import check_for_correct_spaces
from stable_baselines3.common.vec_env import DummyVecEnv, VecCheckNan, VecMonitor, VecNormalize

from suspension_gym.envs.gym.sb3 import SB3VecEnv

QC, HC = "suspension_gym/QuarterCar-v0", "suspension_gym/HalfCar-v0"
KW = {"episode_length": 0.3, "termination": {"travel_limit": 0.02}}


def test_matches_dummy_vec_env_of_single_envs(close):
    """Terminal observations, TimeLimit.truncated and the reset timing are SB3's own."""
    n = 3
    ours = SB3VecEnv(QC, num_envs=n, **KW)
    ref = DummyVecEnv([lambda: gym.make(QC, max_episode_steps=30, **KW) for _ in range(n)])
    check_for_correct_spaces(ours, ref.observation_space, ref.action_space)
    ours.seed(7)
    ref.seed(7)
    close(ours.reset(), ref.reset())
    rng = np.random.default_rng(1)
    seen = {"terminated": False, "truncated": False}
    for _ in range(120):
        a = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        (o1, r1, d1, i1), (o2, r2, d2, i2) = ours.step(a), ref.step(a)
        close(o1, o2)
        close(r1, r2)
        assert r1.dtype == r2.dtype == np.float32 and np.array_equal(d1, d2)
        for i in range(n):
            assert set(i1[i]) == set(i2[i])
            assert i1[i]["TimeLimit.truncated"] == i2[i]["TimeLimit.truncated"]
            if d1[i]:
                close(i1[i]["terminal_observation"], i2[i]["terminal_observation"])
                seen["truncated" if i1[i]["TimeLimit.truncated"] else "terminated"] = True
                assert i1[i]["episode_metrics"] == pytest.approx(i2[i]["episode_metrics"], rel=1e-9)
    assert all(seen.values())


def test_attribute_access_and_sb3_wrappers():
    venv = SB3VecEnv(HC, num_envs=2, step_info=False, episode_length=0.2)
    assert venv.get_attr("observation_names")[0][0] == "seat_acc_front"
    assert venv.env_is_wrapped(gym.Wrapper) == [False, False]
    wrapped = VecNormalize(VecMonitor(VecCheckNan(venv, raise_exception=True)))
    wrapped.reset()
    (road,) = venv.env_method("episode_road", 1, indices=[1])
    assert road.speed == venv.env.episode_road(1).speed
    infos = []
    for _ in range(25):
        *_, dones, info = wrapped.step(np.zeros((2, 2), dtype=np.float32))
        infos += [i for i, d in zip(info, dones) if d]
    assert len(infos) == 2 and all("episode" in i and "terminal_observation" in i for i in infos)
    with pytest.raises(ValueError, match="not been reset"):
        env = gym.make_vec(QC, num_envs=1)
        env.reset()
        SB3VecEnv(env)


@pytest.mark.parametrize("algo", [PPO, SAC])
def test_sb3_trains_on_the_native_env(algo):
    torch.set_num_threads(1)
    venv = SB3VecEnv(QC, num_envs=4 if algo is PPO else 2)
    kwargs = {"n_steps": 50, "batch_size": 50, "n_epochs": 1} if algo is PPO else {
        "learning_starts": 100, "batch_size": 32, "buffer_size": 1000}
    model = algo("MlpPolicy", venv, policy_kwargs={"net_arch": [16, 16]}, seed=0, device="cpu", **kwargs)
    model.learn(200)
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (venv.num_envs, 1) and np.all(np.abs(action) <= 1.0)
