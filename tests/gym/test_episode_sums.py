"""A batch's running episode sums give the metrics the records give (comfort module)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from .conftest import Tracker

QC, HC = "suspension_gym/QuarterCar-v0", "suspension_gym/HalfCar-v0"


@pytest.mark.parametrize(("env_id", "kw"), [
    (HC, {}),  # two comfort signals, two corners
    (QC, {"domain_randomization": {"sprung_mass": (150.0, 400.0)}}),  # own static loads
    ("suspension_gym/HalfCar-v2", {"road_bank": {"length": 400.0}}),  # bank roads, contact physics
])
def test_running_sums_equal_the_records_metrics_at_scattered_ends(env_id, kw):
    n = 12
    env = gym.make_vec(env_id, num_envs=n, episode_length=0.6, max_episode_steps=60, **kw)
    core = env.unwrapped.core
    assert core.sums is not None
    env.reset(seed=2)
    rng = np.random.default_rng(0)
    held = rng.choice([-1.0, 1.0], size=(n, core.na))  # biased policies: early, scattered ends
    tracker, ends, lengths = Tracker(), 0, set()
    for t in range(150):
        action = held if t % 3 else rng.uniform(-1, 1, (n, core.na))
        ended_before = core.tick
        res = core.step(action)
        if res.ended is not None:
            idx = res.ended
            expect = core.records.metrics(idx, core.first_tick[idx], core.tick, core.asm,
                                          core.static_loads, core.dt, core.clipped)
            assert list(res.metrics) == list(expect)
            for key in expect:
                tracker.add(res.metrics[key], expect[key], key)
            ends += idx.size
            lengths.update((ended_before + 1 - core.first_tick[idx]).tolist())
            core.reset(idx, [np.random.default_rng(int(i) + 100 * t) for i in idx], core.tick)
    assert ends >= n and len(lengths) >= 3, (ends, lengths)
    tracker.check(1e-12)


def test_mid_episode_metrics_of_a_batch_equal_the_records():
    env = gym.make_vec(HC, num_envs=3)
    core = env.unwrapped.core
    env.reset(seed=1)
    for _ in range(37):
        env.step(np.full((3, core.na), 0.3))
    tracker = Tracker()
    for i in range(3):
        got = core.episode_metrics(i)
        idx = np.array([i])
        expect = core.records.metrics(idx, core.first_tick[idx], core.tick, core.asm,
                                      core.static_loads, core.dt, core.clipped)
        for key, v in expect.items():
            tracker.add(got[key], v[0], key)
        assert got["episode_steps"] == 37
    tracker.check(1e-12)


@pytest.mark.parametrize("env_id", [QC, HC])  # one comfort signal and corner; two of each
def test_compiled_metrics_are_the_numpy_metrics_bit_for_bit(env_id):
    """The one-pass metrics from the sums (numba) equal the numpy ones exactly, key order
    included, at scattered ends of episodes of different lengths with clipped actions."""
    pytest.importorskip("numba")
    n = 16
    env = gym.make_vec(env_id, num_envs=n, episode_length=0.6, max_episode_steps=60,
                       road_bank={"length": 400.0})
    core = env.unwrapped.core
    sums = core.sums
    env.reset(seed=5)
    rng = np.random.default_rng(1)
    held = rng.choice([-1.3, 1.0], size=(n, core.na))
    compared = 0
    for t in range(120):
        env.step(held if t % 4 else rng.uniform(-1.5, 1.5, (n, core.na)))
        idx = np.flatnonzero(rng.random(n) < 0.3)
        if idx.size and core.tick > int(core.first_tick[idx].max()):
            args = (idx, core.tick - core.first_tick[idx], core.static_loads[:, idx], core.dt,
                    core.clipped[idx])
            got = sums.metrics(*args)
            expect = sums._numpy_metrics(*args)
            assert list(got) == list(expect)
            for key in expect:
                np.testing.assert_array_equal(got[key], expect[key], err_msg=key)
            compared += idx.size
    assert compared > 100 and core.clipped.max() > 0
    sums.compiled = False
    assert sums.metrics(*args).keys() == expect.keys()
