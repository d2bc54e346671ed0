"""The single env's common-path step (``SingleStep``) is the batch's step, bit for bit."""

from __future__ import annotations

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

from suspension_gym.envs.gym.single_step import SingleStep

SHORT = {"episode_length": 0.5, "max_episode_steps": 50}
ROUGH = {"iso_classes": "E", "speed": 30.0, "obstacle_probability": 1.0}
"""Roads on which the tyres leave the road."""


def _pair(env_id: str, **kwargs):
    fast, general = gym.make(env_id, **SHORT, **kwargs), gym.make(env_id, **SHORT, **kwargs)
    general.unwrapped._fast = None  # the batch's step only
    return fast, general


def _same(a, b, where: str) -> None:
    if isinstance(a, dict):
        assert list(a) == list(b), where
        for k in a:
            _same(a[k], b[k], f"{where}/{k}")
        return
    if isinstance(a, tuple):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{where}[{k}]")
        return
    assert type(a) is type(b), f"{where}: {type(a)} != {type(b)}"
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, where
        assert np.array_equal(a, b, equal_nan=True), where
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


@pytest.mark.parametrize("env_id, kwargs", [
    ("suspension_gym/QuarterCar-v0", {}), ("suspension_gym/HalfCar-v0", {}),
    # roads read from the bank (chunk copies, obstacle patches)
    ("suspension_gym/HalfCar-v0", {"road_bank": {"length": 400.0}, "road": {"obstacle_probability": 1.0}}),
    # the contact plant: per-mode maps, mode changes located (tyres leave the rough road)
    ("suspension_gym/QuarterCar-v2", {"road": ROUGH}),
    ("suspension_gym/HalfCar-v2", {})])
def test_single_step_is_bit_identical_to_the_batch_step(env_id, kwargs):
    """Random actions (some clipped), held ones driving into the travel limits (penalties,
    terminations), time limits, resets: every returned value equal, not just close."""
    fast, general = _pair(env_id, termination={"travel_limit": 0.02}, **kwargs)
    assert fast.unwrapped._fast is not None
    rng = np.random.default_rng(0)
    na = fast.action_space.shape[0]
    ends = fast_steps = flying = 0
    _same(fast.reset(seed=3), general.reset(seed=3), "reset")
    for t in range(600):
        a = np.full(na, 0.9) if (t // 40) % 2 else rng.uniform(-1.2, 1.2, na)
        a = a.astype(np.float32)
        fast_steps += bool(np.all(np.abs(a) <= 1.0))
        ra, rb = fast.step(a), general.step(a)
        _same(ra, rb, f"step {t}")
        flying += int(np.count_nonzero(getattr(fast.unwrapped.core.plant, "mode", 0)))
        if ra[2] or ra[3]:
            ends += 1
            _same(fast.reset(), general.reset(), f"reset after step {t}")
    assert ends >= 5 and fast_steps >= 300  # both paths and episode ends exercised
    assert flying > 0 or kwargs.get("road") is not ROUGH  # on rough roads: steps in flight


def test_single_step_takes_other_action_types_and_refuses_bad_ones():
    fast, general = _pair("suspension_gym/QuarterCar-v0")
    fast.reset(seed=1)
    general.reset(seed=1)
    for a in ([0.5], np.array([0.25]), np.array([0.1], dtype=np.float16), (0.3,)):
        _same(fast.step(a), general.step(a), repr(a))
    with pytest.raises(ValueError, match="finite"):
        fast.step(np.array([np.nan], dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        fast.step(np.zeros(2, dtype=np.float32))
    a = np.array([0.2], dtype=np.float32)
    _same(fast.step(a), general.step(a), "after the refused actions")


def test_single_step_only_where_it_applies_and_rebuilt_on_copies():
    assert gym.make("suspension_gym/QuarterCar-v0", actuator="semi_active").unwrapped._fast is None
    assert gym.make("suspension_gym/QuarterCar-v0", sensor_delay=0.01).unwrapped._fast is None
    assert gym.make("suspension_gym/QuarterCar-v1", sensor_noise={"body_acc": 0.1}).unwrapped._fast is None
    assert isinstance(gym.make("suspension_gym/QuarterCar-v2").unwrapped._fast, SingleStep)  # contact plant
    env = gym.make("suspension_gym/QuarterCar-v0")
    env.reset(seed=2)
    env.step(np.array([0.3], dtype=np.float32))
    for make_copy in (lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy):
        twin = make_copy(env)
        fast = twin.unwrapped._fast
        assert isinstance(fast, SingleStep) and fast.core is twin.unwrapped.core
        a = np.array([-0.4], dtype=np.float32)
        _same(twin.step(a), env.step(a), "copy")
