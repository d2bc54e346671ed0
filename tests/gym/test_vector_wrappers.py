"""The envs under Gymnasium's own vector envs and standard wrappers.

SyncVectorEnv and AsyncVectorEnv over ``gymnasium.make`` (wrappers included) must give the
same trajectories as each other and as the native vector env (sub-environment ``i`` seeded
``seed + i``), and the standard single and vector wrappers must run on them.
"""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import vector as vw

import suspension_gym  # noqa: F401  (registers the ids)

KW = {"episode_length": 0.2}  # 20 steps: every run below crosses episode boundaries


def _make(env_id, wrappers=()):
    def thunk():
        env = gym.make(env_id, **KW)
        for w in wrappers:
            env = w(env)
        return env
    return thunk


def _actions(space, steps, seed=1):
    space.seed(seed)
    return [space.sample() for _ in range(steps)]


def _roll(envs, actions, seed=5):
    obs, _ = envs.reset(seed=seed)
    out = [obs]
    rewards, ends = [], []
    for a in actions:
        obs, r, term, trunc, _ = envs.step(a)
        out.append(obs)
        rewards.append(r)
        ends.append(term | trunc)
    return np.array(out), np.array(rewards), np.array(ends)


@pytest.mark.parametrize("env_id", ["suspension_gym/QuarterCar-v0", "suspension_gym/HalfCar-v0"])
def test_sync_async_and_native_vector_envs_agree(env_id):
    n, steps = 3, 45
    sync = gym.vector.SyncVectorEnv([_make(env_id)] * n)
    asyn = gym.vector.AsyncVectorEnv([_make(env_id)] * n)
    native = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **KW)
    try:
        actions = _actions(sync.action_space, steps)
        a, b, c = _roll(sync, actions), _roll(asyn, actions), _roll(native, actions)
    finally:
        for e in (sync, asyn, native):
            e.close()
    assert a[2].sum() == 2 * n  # two episode ends per sub-env within 45 steps (NEXT_STEP autoreset)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)  # same process or not: same numbers
    for x, y in zip(a, c):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12 * max(1.0, float(np.abs(x).max())))


def test_standard_wrappers_inside_async_vector_env():
    env_id = "suspension_gym/QuarterCar-v0"
    # ClipAction last on the action side: it widens the action space to the whole real line.
    wrappers = (gym.wrappers.RecordEpisodeStatistics, lambda e: gym.wrappers.RescaleAction(e, -2.0, 2.0),
                gym.wrappers.ClipAction, gym.wrappers.NormalizeObservation,
                lambda e: gym.wrappers.TransformReward(e, lambda r: 0.01 * r))
    envs = gym.vector.AsyncVectorEnv([_make(env_id, wrappers)] * 2)
    try:
        envs.reset(seed=0)
        episodes = []
        wide = gym.vector.utils.batch_space(gym.spaces.Box(-3.0, 3.0, (1,), dtype=np.float32), 2)
        for a in _actions(wide, 25):
            obs, _, _, _, info = envs.step(a)
            if "episode" in info:
                episodes.append(info["episode"]["l"][info["_episode"]])
        assert np.isfinite(obs).all() and np.isinf(envs.single_action_space.high).all()
    finally:
        envs.close()
    assert np.concatenate(episodes).tolist() == [20, 20]


def test_standard_vector_wrappers_on_the_native_vector_env():
    envs = gym.make_vec("suspension_gym/HalfCar-v0", num_envs=4, vectorization_mode="vector_entry_point",
                        **KW)
    envs = vw.RecordEpisodeStatistics(vw.NormalizeObservation(vw.ClipAction(envs)))
    envs = vw.TransformReward(envs, lambda r: 0.01 * r)
    envs.reset(seed=0)
    lengths = []
    for a in _actions(envs.action_space, 22):
        obs, reward, _, _, info = envs.step(2.0 * a)  # clipped back into the action space
        if "episode" in info:
            lengths.extend(info["episode"]["l"][info["_episode"]].tolist())
    assert obs.shape == (4, *envs.single_observation_space.shape) and np.isfinite(reward).all()
    assert lengths == [20, 20, 20, 20]
    envs.close()
