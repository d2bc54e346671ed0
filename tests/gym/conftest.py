"""Shared helpers for the Gymnasium environment tests (short episodes keep the suite fast)."""

from __future__ import annotations

import numpy as np
import pytest

import suspension_gym  # noqa: F401  (registers the ids)


class Tracker:
    """Largest difference and magnitude per signal over a trajectory.

    :meth:`check` asserts ``max |a - b| <= tol * max(1, max |b|)`` per signal: equal to ``tol``
    relative to the signal's scale over the whole run (a signal that passes near zero is not
    held to 1e-12 of its smallest value).
    """

    def __init__(self) -> None:
        self.err: dict[str, float] = {}
        self.scale: dict[str, float] = {}

    def add(self, a, b, key: str) -> None:
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        assert a.shape == b.shape, f"{key}: shapes {a.shape} != {b.shape}"
        if b.size:
            self.err[key] = max(self.err.get(key, 0.0), float(np.max(np.abs(a - b))))
            self.scale[key] = max(self.scale.get(key, 1.0), float(np.max(np.abs(b))))

    def info(self, a: dict, b: dict, where: str = "") -> None:
        """Infos in the SyncVectorEnv layout: same keys and masks (exactly), values tracked."""
        assert set(a) == set(b), f"{where}: keys differ: {sorted(set(a) ^ set(b))}"
        for key in a:
            va, vb = a[key], b[key]
            if isinstance(va, dict):
                self.info(va, vb, f"{where}/{key}")
            elif key.startswith("_") or va.dtype == object or va.dtype == bool:
                assert np.array_equal(va, vb), f"{where}/{key}: {va} != {vb}"
            else:
                self.add(va, vb, key)

    def step_both(self, a_env, b_env, actions, tol: float = 1e-12) -> None:
        """Step two vector envs with the same actions: observations, rewards and infos tracked,
        termination and truncation flags equal, then :meth:`check`."""
        for t, a in enumerate(actions):
            ra, rb = a_env.step(a), b_env.step(a)
            self.add(ra[0], rb[0], "obs")
            self.add(ra[1], rb[1], "reward")
            assert np.array_equal(ra[2], rb[2]) and np.array_equal(ra[3], rb[3]), f"flags, step {t}"
            self.info(ra[4], rb[4], where=f"step {t}")
        self.check(tol)

    def check(self, tol: float = 1e-12) -> None:
        bad = {k: (e, self.scale[k]) for k, e in self.err.items() if e > tol * self.scale[k]}
        assert not bad, f"differences beyond {tol:g} x scale: {bad}"


def assert_close(a, b, tol: float = 1e-12, where: str = "") -> None:
    """``|a - b| <= tol * max(1, max |b|)``."""
    t = Tracker()
    t.add(a, b, where)
    t.check(tol)


@pytest.fixture
def tracker() -> Tracker:
    return Tracker()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture
def close():
    """:func:`assert_close`."""
    return assert_close
