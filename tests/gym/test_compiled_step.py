"""The compiled batch step (numba, extra ``[fast]``) against the numpy step it replaces."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

from suspension_gym.envs.gym import compiled_step, contact_step, step_kernel
from suspension_gym.envs.gym.bank_reader import BankReader
from suspension_gym.envs.gym.contact_plant import ContactPlant

pytest.importorskip("numba")

ROUGH = {"iso_classes": "E", "speed": 30.0, "obstacle_probability": 1.0}
CASES = [
    ("suspension_gym/QuarterCar-v0", {"road_bank": {"length": 2000.0}}),
    ("suspension_gym/QuarterCar-v2", {"road": ROUGH}),  # tyres leave the road: per-mode maps, re-steps
    ("suspension_gym/HalfCar-v0", {}),  # the road ring, not the bank
    ("suspension_gym/HalfCar-v2", {"road": ROUGH}),
    ("suspension_gym/QuarterCar-v0", {"sensor_noise": {"body_acc": 0.1}, "sensor_delay": 0.02}),
    ("suspension_gym/QuarterCar-v0", {"actuator": "semi_active"}),
    # the fused contact step under a preview observation and a delayed, noisy sensor
    ("suspension_gym/QuarterCarPreview-v1", {"road": ROUGH, "sensor_noise": {"body_acc": 0.1},
                                             "sensor_delay": 0.02}),
]


def _pair(env_id, kwargs, n):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        envs = [gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                             termination={"travel_limit": 0.06}, episode_length=0.7, **kwargs)
                for _ in range(2)]
    envs[1].unwrapped.core.compiled = False
    if hasattr(envs[1].unwrapped.core.plant, "compiled"):  # the contact plant's mode test
        envs[1].unwrapped.core.plant.compiled = False
    return envs


def _close(a, b, path="", exact=False):
    """Equal structure; float values to 1e-12 of their scale (the products' rounding), or
    bit for bit (``exact``)."""
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            _close(a[k], b[k], f"{path}/{k}", exact)
        return
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind in "fc" and not exact:
        scale = max(float(np.max(np.abs(b), initial=0.0)), 1e-300)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * scale, err_msg=path)
    else:
        np.testing.assert_array_equal(a, b, err_msg=path)


@pytest.mark.parametrize("env_id, kwargs", CASES)
def test_compiled_step_equals_the_numpy_step(env_id, kwargs, monkeypatch):
    """Observations, rewards, flags, step and reset info and episode metrics of the compiled
    step equal the numpy step's to rounding, through clipped actions, travel limits,
    scattered autoresets and (on rough roads) tyres leaving the road."""
    n = 70  # more than one block of a few vehicles, less than BLOCK: partial blocks
    fast, ref = _pair(env_id, kwargs, n)
    core = fast.unwrapped.core
    assert isinstance(core._compiled, compiled_step.CompiledStep)
    calls = []
    contact = isinstance(core.plant, ContactPlant)
    kernel = contact_step if contact else step_kernel  # the contact plant's fused step
    finish = kernel.finish
    monkeypatch.setattr(kernel, "finish", lambda *a: calls.append(1) or finish(*a))
    rng = np.random.default_rng(5)
    fast.reset(seed=11)
    ref.reset(seed=11)
    ends, flying = 0, 0
    for k in range(160):
        if k % 40 == 0:
            held = rng.uniform(-1.0, 1.0, (n, core.na))
        action = held * (1.6 if k % 9 == 0 else 1.0)  # some steps clip
        a, b = fast.step(action), ref.step(action)
        np.testing.assert_array_equal(a[0], b[0])  # float32: the same after the cast
        for x, y in zip(a[1:], b[1:]):
            _close(x, y)
        ends += int(np.count_nonzero(a[2] | a[3]))
        flying += int(np.count_nonzero(getattr(core.plant, "mode", np.zeros(1))))
    assert len(calls) == 160
    assert ends > n
    if contact:
        assert flying > 0  # the re-step of a mode change ran


def test_compiled_step_same_step_autoreset():
    """SAME_STEP autoreset (final_obs / final_info) through the compiled step."""
    envs = _pair("suspension_gym/QuarterCar-v0", {"autoreset_mode": "same_step"}, 20)
    for e in envs:
        e.reset(seed=2)
    action = np.random.default_rng(0).uniform(-1, 1, (20, 1))
    ends = 0
    for _ in range(60):
        a, b = envs[0].step(action), envs[1].step(action)
        np.testing.assert_array_equal(a[0], b[0])
        _close(a[1], b[1])
        ia, ib = a[4], b[4]
        assert set(ia) == set(ib)
        if "final_obs" in ia:
            for i in np.flatnonzero(ia["_final_obs"]):
                np.testing.assert_array_equal(ia["final_obs"][i], ib["final_obs"][i])
            _close(ia["final_info"], ib["final_info"])
            ends += int(ia["_final_obs"].sum())
    assert ends > 0


@pytest.mark.parametrize("env_id, kwargs", [CASES[0], CASES[2], CASES[3]])
def test_blocks_and_threads(env_id, kwargs):
    """Over several blocks of vehicles (the kernels' parallel parts, a partial last block):
    the compiled step equals the numpy step to rounding, and on one thread it is the
    two-thread step bit for bit (a vehicle's numbers do not depend on the threads)."""
    numba = pytest.importorskip("numba")
    n = 2 * step_kernel.BLOCK + 77
    fast, ref = _pair(env_id, kwargs, n)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        one = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                           termination={"travel_limit": 0.06}, episode_length=0.7, **kwargs)
    threads = min(2, numba.config.NUMBA_NUM_THREADS)
    rng = np.random.default_rng(8)
    for e in (fast, ref, one):
        e.reset(seed=4)
    ends = 0
    before = numba.get_num_threads()
    try:
        for k in range(90):
            if k % 30 == 0:
                held = rng.uniform(-1.0, 1.0, (n, fast.unwrapped.core.na))
            numba.set_num_threads(threads)
            a, b = fast.step(held), ref.step(held)
            numba.set_num_threads(1)
            c = one.step(held)
            np.testing.assert_array_equal(a[0], b[0])
            for x, y in zip(a[1:], b[1:]):
                _close(x, y)
            for x, y in zip(a, c):
                _close(x, y, exact=True)
            ends += int(np.count_nonzero(a[2] | a[3]))
    finally:
        numba.set_num_threads(before)
    assert ends > n  # ends in every block, scattered resets, side-buffer reads


def test_in_range_refuses_nan_and_out_of_range():
    """The kernel's action check sends NaN, inf and |a| > 1 to the numpy check (clip or refuse)."""
    ok = np.zeros((5, 2))
    assert step_kernel.in_range(ok)
    for bad in (np.nan, np.inf, -1.0000001, 2.0):
        a = ok.copy()
        a[3, 1] = bad
        assert not step_kernel.in_range(a)


def test_bank_draw_is_the_scalar_draws(rng):
    """BankReader.draw's merged random(4) / random(k) calls are the scalar draws of the
    documented order bit for bit: class, speed, offset, whether an obstacle, its type, its
    parameters (``uniform(lo, hi)``) and position."""
    from suspension_gym.envs.gym.config import OBSTACLE_RANGES

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        env = gym.make_vec("suspension_gym/QuarterCar-v2", num_envs=2, road={"obstacle_probability": 0.5})
    reader: BankReader = env.unwrapped.core.ring
    roads = reader.roads
    cfg = roads.config
    seen = set()
    for seed in range(60):
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        draw = reader.draw(a)
        u = [b.random() for _ in range(3)]
        nc, ns = len(cfg.iso_classes), len(reader._speeds)
        c, s = min(int(u[0] * nc), nc - 1), min(int(u[1] * ns), ns - 1)
        assert draw.road_class == cfg.iso_classes[c] and draw.speed == reader._speeds[s]
        if b.random() < cfg.obstacle_probability:
            kind = cfg.obstacle_types[int(b.integers(len(cfg.obstacle_types)))]
            params = [(k, float(b.uniform(lo, hi))) for k, (lo, hi) in OBSTACLE_RANGES[kind].items()]
            distance = draw.speed * (roads.samples - roads.lookahead - 1) * roads.h
            params.append(("position", float(b.uniform(0.2, 0.8)) * distance))
            assert draw.obstacle == (kind, tuple(params))
            seen.add(kind)
        else:
            assert draw.obstacle is None
        assert a.random() == b.random()  # the streams go on alike
    assert seen == set(cfg.obstacle_types)


def test_mode_check_is_the_numpy_test(rng):
    """The compiled contact-mode test picks the vehicles the numpy test picks: in mode 0 any
    ``mu < 0``; in a flight mode any disagreement of ``mu < 0`` with the tyre's flag."""
    n_tires, points, n = 2, 5, 300
    flags = np.array([[bool(m >> t & 1) for t in range(n_tires)] for m in range(2 ** n_tires)])
    mode = rng.integers(0, 4, n)
    mode[rng.random(n) < 0.5] = 0
    check = rng.normal(0.5, 0.5, (n_tires * points, n))
    check[:, mode == 3] = -np.abs(check[:, mode == 3])  # most of these agree (both tyres fly)
    bad = np.empty(n, dtype=np.int64)
    k = step_kernel.mode_check(check, mode, flags, points, np.empty(n), bad)
    neg = (check < 0.0).reshape(n_tires, points, n)
    want = flags[mode].T[:, None, :]
    expect = np.flatnonzero(np.where(mode == 0, check.min(axis=0) < 0.0, (neg != want).any(axis=(0, 1))))
    np.testing.assert_array_equal(bad[:k], expect)
    assert 0 < k < n


def test_contact_step_pickled_in_flight():
    """A vector env on the fused contact step, pickled while tyres are in flight, goes on bit
    for bit as the original: the modes and the kernel's operands travel with the plant."""
    import pickle

    env, _ = _pair("suspension_gym/HalfCar-v2", {"road": ROUGH}, 40)
    env.reset(seed=3)
    rng = np.random.default_rng(1)
    plant = env.unwrapped.core.plant
    for _ in range(200):
        env.step(rng.uniform(-1.0, 1.0, (40, 2)))
        if np.count_nonzero(plant.mode):
            break
    assert np.count_nonzero(plant.mode)
    twin = pickle.loads(pickle.dumps(env))
    assert twin.unwrapped.core.plant.kernel_constants[3] is twin.unwrapped.core.plant.M
    for _ in range(40):
        action = rng.uniform(-1.0, 1.0, (40, 2))
        a, b = env.step(action), twin.step(action)
        for x, y in zip(a, b):
            _close(x, y, exact=True)
