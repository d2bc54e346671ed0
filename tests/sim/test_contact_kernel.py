"""The -v1 batch speed paths: the compiled re-step of mode-changing vehicles
(envs/sim/contact_kernel.py) equals the numpy step; the split all-contact product the full one."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

from suspension_gym.envs.sim import contact_kernel

needs_numba = pytest.mark.skipif(not contact_kernel.AVAILABLE, reason="numba is not installed")
ROUGH = {"road": {"iso_classes": "E", "speed": 30.0, "obstacle_probability": 1.0}}


def _vec(env_id: str, n: int, compiled: bool):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        env = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                           episode_length=0.5, max_episode_steps=50, **ROUGH)
    env.unwrapped.core.plant.modes.compiled = compiled
    return env


@needs_numba
@pytest.mark.parametrize("env_id", ["suspension_gym/QuarterCar-v1", "suspension_gym/HalfCar-v1"])
def test_batch_with_many_mode_changes_equals_the_numpy_restep(env_id):
    """A 256 batch on rough roads, compiled against numpy re-step: obs and rewards to 1e-12,
    with hundreds of vehicle-steps that change mode and steps that mix modes."""
    a, b = _vec(env_id, 256, True), _vec(env_id, 256, False)
    assert a.unwrapped.core.plant.modes is not b.unwrapped.core.plant.modes
    oa, ob = a.reset(seed=3)[0], b.reset(seed=3)[0]
    np.testing.assert_array_equal(oa, ob)
    gen = np.random.default_rng(0)
    changes = mixed = 0
    for _ in range(60):
        act = gen.uniform(-1, 1, (256, a.single_action_space.shape[0]))
        before = a.unwrapped.core.plant.mode.copy()
        ra, rb = a.step(act), b.step(act)
        np.testing.assert_allclose(ra[0], rb[0], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ra[1], rb[1], rtol=1e-12, atol=1e-12)
        mode = a.unwrapped.core.plant.mode
        np.testing.assert_array_equal(mode, b.unwrapped.core.plant.mode)
        changes += int(np.count_nonzero(mode != before))
        mixed += len(np.unique(mode)) > 1
    assert changes >= 200 and mixed >= 30


@needs_numba
def test_step_without_a_given_mode_equals_the_numpy_step():
    """``ContactModes.step`` from arbitrary states (mode found at the start): both paths agree."""
    env = _vec("suspension_gym/HalfCar-v1", 4, True)
    modes = env.unwrapped.core.plant.modes
    gen = np.random.default_rng(1)
    m = 400
    x = gen.normal(size=(m, modes.nx)) * 0.02
    road = np.cumsum(gen.normal(size=(m, modes.substeps + 1, modes.nr)) * 0.01, axis=1)
    force = gen.normal(size=(m, modes.na)) * 2000.0
    out_c = modes.step(x, road, force)
    modes.compiled = False
    out_n = modes.step(x, road, force)
    modes.compiled = True
    for c, n in zip(out_c, out_n):
        np.testing.assert_allclose(c, n, rtol=1e-12, atol=1e-12)
    assert out_c[2].any() and not out_c[2].all()


def test_split_product_of_the_contact_mode_equals_the_full_product():
    """HalfCar-v1 batches take the all-contact outputs without the filter-state zero block
    (as -v0): the same trajectories as the full product, to 1e-12, on rough roads."""
    a, b = _vec("suspension_gym/HalfCar-v1", 96, True), _vec("suspension_gym/HalfCar-v1", 96, True)
    assert a.unwrapped.core.plant._split is not None
    b.unwrapped.core.plant._split = None
    a.reset(seed=5)
    b.reset(seed=5)
    gen = np.random.default_rng(2)
    for _ in range(40):
        act = gen.uniform(-1, 1, (96, 2))
        ra, rb = a.step(act), b.step(act)
        np.testing.assert_allclose(ra[0], rb[0], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ra[1], rb[1], rtol=1e-12, atol=1e-12)
