"""The compiled reset on the road bank (numba, extra ``[fast]``) against the numpy reset, bit for bit."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

from suspension_gym.envs.gym.bank_reset import BankReset

pytest.importorskip("numba")

ROUGH = {"iso_classes": ("D", "E"), "speed": (15.0, 30.0), "obstacle_probability": 0.5}
CASES = [
    ("suspension_gym/QuarterCar-v0", {"road_bank": {"length": 2000.0}, "road": ROUGH}),
    ("suspension_gym/HalfCar-v0", {"road_bank": {"length": 2000.0}, "road": ROUGH}),  # rear wheel off grid
    ("suspension_gym/QuarterCar-v2", {"road": ROUGH}),  # the contact plant
    ("suspension_gym/HalfCar-v2", {"road": {**ROUGH, "obstacle_probability": 0.0}}),
    ("suspension_gym/QuarterCar-v2", {"road": ROUGH, "sensor_delay": 0.02}),
    ("suspension_gym/QuarterCar-v2", {"road": {**ROUGH, "obstacle_types": ("pothole",)}}),  # no type draw
    ("suspension_gym/HalfCar-v2", {"road": ROUGH, "python_obstacles": True}),
]


def _pair(env_id, kwargs, n):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        envs = [gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                             termination={"travel_limit": 0.05}, episode_length=0.6, **kwargs)
                for _ in range(2)]
    assert isinstance(envs[0].unwrapped.core._reset_compiled, BankReset)
    envs[1].unwrapped.core._reset_compiled = None  # the numpy reset
    return envs


def _state(core):
    """The arrays a reset writes: the reader's windows and obstacles, the plant, the counters."""
    ring, plant = core.ring, core.plant
    arrays = [ring.t0, ring.base, ring._a, ring._keep, ring._frac, ring.on, ring.off, ring.g0, ring.g1,
              ring._shape, ring._ready, *(a for _, a, f in ring.channels if f is not None),
              *(f for _, _, f in ring.channels if f is not None), plant.out, *plant._bufs,
              core.first_tick, core.end_tick, core.clipped, core.sums.squares, core.sums.fourth,
              core.sums.max_abs, core.sums.power, getattr(plant, "mode", np.zeros(1))]
    return arrays, (core._next_end, ring._obstacles, ring._n_fresh)


def _equal(a, b, path=""):
    if isinstance(a, tuple):
        assert len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b)):
            _equal(x, y, f"{path}[{k}]")
    elif isinstance(a, dict):
        assert list(a) == list(b), path
        for k in a:
            _equal(a[k], b[k], f"{path}/{k}")
    elif isinstance(a, np.ndarray) and a.dtype == object:
        assert a.tolist() == b.tolist(), path
    else:
        np.testing.assert_array_equal(a, b, err_msg=path)


@pytest.mark.parametrize("env_id, kwargs", CASES)
def test_compiled_reset_is_the_numpy_reset(env_id, kwargs):
    """Scattered autoresets (held actions into the travel limit) and partial resets through the
    compiled kernels: observations, rewards, flags, infos and every array a reset writes equal
    the numpy reset's bit for bit, obstacles and time limits
    included."""
    n = 40
    kwargs = dict(kwargs)
    python_obstacles = kwargs.pop("python_obstacles", False)
    fast, ref = _pair(env_id, kwargs, n)
    cf, cr = fast.unwrapped.core, ref.unwrapped.core
    if python_obstacles:  # the obstacles of other parameter sets: drawn in Python
        cf._reset_compiled.obstacles_compiled = False
    calls = []
    reset = cf._reset_compiled.reset
    cf._reset_compiled.reset = lambda *a: calls.append(len(a[0])) or reset(*a)
    _equal(*(e.reset(seed=3) for e in (fast, ref)))
    rng = np.random.default_rng(0)
    ends = 0
    for k in range(150):
        if k % 30 == 0:
            held = rng.uniform(-1.0, 1.0, (n, cf.na))
        a, b = fast.step(held), ref.step(held)
        _equal(a, b)
        ends += int(np.count_nonzero(a[2] | a[3]))
        if k == 70:  # a partial reset with a list of seeds
            mask = np.arange(n) % 3 == 0
            seeds = [int(s) if m else None for s, m in zip(rng.integers(0, 1000, n), mask)]
            _equal(*(e.reset(seed=seeds, options={"reset_mask": mask}) for e in (fast, ref)))
    (xs, ks), (ys, ls) = _state(cf), _state(cr)
    for x, y in zip(xs, ys):
        np.testing.assert_array_equal(x, y)
    assert ks == ls
    assert ends > 2 * n and len(calls) > 20 and min(calls) < 5
    assert [d for d in cf.draws] == [d for d in cr.draws]
    states = [[r.bit_generator.state for r in e.unwrapped._rngs] for e in (fast, ref)]
    assert states[0] == states[1]  # each generator left where the numpy draws leave it


def test_other_bit_generators_reset_in_numpy():
    """A generator other than PCG64 (the kernels call PCG64's own draws): the numpy reset."""
    env = gym.make_vec("suspension_gym/QuarterCar-v2", num_envs=3)
    core = env.unwrapped.core
    env.reset(seed=0)
    rngs = [np.random.Generator(np.random.Philox(s)) for s in range(3)]
    assert core._reset_compiled.reset(np.arange(3), rngs, core.tick, None) is None
    obs, info = core.reset(np.arange(3), rngs, core.tick)
    assert obs.shape == (3, core.n_obs) and len(info["speed"]) == 3


_ENDING = {"termination": {"travel_limit": 0.03}, "episode_length": 0.4}
"""Short episodes that held actions end early: resets every few steps."""
_HELD = np.where(np.arange(8)[:, None] % 2, 1.0, -1.0)


def _ending_env():
    """Eight QuarterCar-v2 vehicles that have reset through the kernels (addresses cached)."""
    env = gym.make_vec("suspension_gym/QuarterCar-v2", num_envs=8, **_ENDING)
    env.reset(seed=2)
    for _ in range(30):
        env.step(_HELD)
    assert any(b is not None for b in env.unwrapped.core._reset_compiled._bits)
    return env


def _steps_equal(env, other, steps=60):
    """Both envs stepped with the held actions give equal results; more than 8 episodes end."""
    ends = 0
    for _ in range(steps):
        a, b = env.step(_HELD), other.step(_HELD)
        _equal(a, b)
        ends += int(np.count_nonzero(a[2] | a[3]))
    assert ends > 8


def test_pickled_env_draws_from_its_own_generators():
    """A clone (pickle) resets through the kernels with its own generators: the cached state
    addresses are not carried over (they would draw from the original's)."""
    import pickle

    env = _ending_env()
    _steps_equal(env, pickle.loads(pickle.dumps(env)))


def test_reseeded_env_draws_from_its_new_generators():
    """After ``reset(seed=...)`` the vehicles have new generators: the cached state addresses
    of the old ones are not used (the episodes equal a fresh env's on the new seed)."""
    env = _ending_env()
    fresh = gym.make_vec("suspension_gym/QuarterCar-v2", num_envs=8, **_ENDING)
    _equal(env.reset(seed=3), fresh.reset(seed=3))
    _steps_equal(env, fresh)
