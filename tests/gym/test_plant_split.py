"""The batched lifted step without the zero block of the filter-state columns."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from suspension_gym.envs.gym.plant import trailing_split

HC = "suspension_gym/HalfCar-v0"


def test_trailing_split_finds_the_zero_block_and_only_where_it_pays(rng):
    M = rng.normal(size=(12, 10))
    M[:, 6:] = 0.0
    M[2:5, 6:] = rng.normal(size=(3, 4))
    M[9, 7] = 1.0
    c, runs = trailing_split(M)
    assert c == 6 and runs == [slice(2, 5), slice(9, 10)]
    v = rng.normal(size=(10, 7))
    split = M[:, :c] @ v[:c]
    for r in runs:
        split[r] += M[r, c:] @ v[c:]
    np.testing.assert_allclose(split, M @ v, rtol=1e-14, atol=1e-14)
    assert trailing_split(rng.normal(size=(12, 10))) is None  # dense: nothing to skip
    M[:, 6:] = 0.0
    M[:, 9] = 1.0  # a dense last column: skipping it saves too little
    assert trailing_split(M) is None


def test_split_batch_equals_the_single_envs(tracker, rng):
    """A batch large enough to take the split step (the half car's filter states) matches the
    single envs seeded alike, autoresets included."""
    n = 72
    kw = {"episode_length": 0.3, "max_episode_steps": 30}
    native = gym.make_vec(HC, num_envs=n, **kw)
    assert native.unwrapped.core.plant._split is not None
    sync = gym.make_vec(HC, num_envs=n, vectorization_mode="sync", **kw)
    tracker.add(native.reset(seed=4)[0], sync.reset(seed=4)[0], "reset obs")
    tracker.step_both(native, sync, rng.uniform(-1, 1, (70, n, 2)))


def test_one_blas_call_equals_the_column_blocks(monkeypatch):
    """With BLAS on one thread the product is one call: the column blocks' results exactly
    (the maps of the quarter and half car, 4096 vehicles), and only then."""
    from suspension_gym.envs.gym import plant

    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    monkeypatch.delenv("GOTO_NUM_THREADS", raising=False)
    assert plant._blas_threads_env() == "1"
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "2")  # OpenBLAS's own variable first
    assert plant._blas_threads_env() == "2"
    rng = np.random.default_rng(3)
    calls = []
    matmul = np.matmul
    monkeypatch.setattr(plant.np, "matmul", lambda *a, **k: calls.append(1) or matmul(*a, **k))
    for env_id in ("suspension_gym/QuarterCar-v0", HC):
        M = gym.make_vec(env_id, num_envs=2).unwrapped.core.plant.M
        x = rng.normal(size=(M.shape[1], 4096))
        got = {}
        for one in (True, False):
            monkeypatch.setattr(plant, "_ONE_THREAD", one)
            calls.clear()
            got[one] = plant.matmul_columns(M, x, np.empty((M.shape[0], 4096)))
            assert (len(calls) == 1) == one
        np.testing.assert_array_equal(got[True], got[False])
