"""Contact-patch averaging: mean preservation, step smoothing, attenuation."""

from __future__ import annotations

import numpy as np
import pytest

from suspension_gym.envs.roads import (
    CosineBump,
    ProfileRoad,
    Step,
    contact_patch_average,
    iso8608_road,
    seed000_rectangular,
)


def test_preserves_mean_of_random_road() -> None:
    road = iso8608_road("D", 200.0, np.random.default_rng(4))
    env = road.enveloped(0.2)
    assert env.dx == road.dx and env.x0 < road.x0 and env.x_end > road.x_end
    # Both are flat outside env's grid, so their integrals over it must agree.
    lo, hi = env.extent
    assert env.integral(hi) - env.integral(lo) == pytest.approx(
        road.integral(hi) - road.integral(lo), abs=1e-6
    )
    assert env.z.mean() == pytest.approx(road.elevation(env.x).mean(), abs=1e-5)
    assert env.z.std() < road.z.std()


def test_preserves_bump_area_and_lowers_short_obstacles() -> None:
    bump = CosineBump(height=0.05, length=0.3, position=2.0)
    env = bump.enveloped(0.2)
    assert np.trapezoid(env.z, env.x) == pytest.approx(0.05 * 0.3 / 2, rel=1e-4)
    assert env.z.max() < 0.05
    rect = seed000_rectangular().enveloped(0.2)
    assert np.trapezoid(rect.z, rect.x) == pytest.approx(0.044 * (0.2 - 0.01), rel=1e-4)


def test_smooths_a_step_into_a_contact_length_ramp() -> None:
    step = Step(height=0.075, position=5.0, ramp=0.01)
    env = step.enveloped(0.2)
    x = env.x
    assert np.all(np.diff(env.z) >= -1e-15)  # still monotone
    assert env.slope(x).max() == pytest.approx(0.075 / 0.2, rel=1e-6)
    assert np.allclose(env.elevation(x[x <= 4.9]), 0.0)
    assert np.allclose(env.elevation(x[x >= 5.11]), 0.075)
    assert env.elevation(5.005) == pytest.approx(0.0375)  # centred window


def test_profile_average_is_exact_for_linear_pieces() -> None:
    road = ProfileRoad(0.0, 1.0, [0.0, 1.0, 0.0])
    env = contact_patch_average(road, 1.0)
    # Window [0.5, 1.5] around the apex: mean of a tent over it is 0.75.
    assert env.elevation(1.0) == pytest.approx(0.75)
    assert env.elevation(0.0) == pytest.approx((0.0 * 0.5 + 0.5 * 0.25) / 1.0)


def test_attenuates_harmonic_like_a_sinc() -> None:
    n, lc = 2.0, 0.2
    # Fine grid: linear interpolation and peak picking on it cost < 0.1 % of gain.
    x = np.arange(0.0, 50.0 + 1e-9, 0.001)
    road = ProfileRoad(0.0, 0.001, np.sin(2 * np.pi * n * x))
    env = road.enveloped(lc)
    mid = (env.x > 10) & (env.x < 40)
    gain = np.abs(env.z[mid]).max()
    assert gain == pytest.approx(np.sinc(n * lc), rel=1e-3)


def test_argument_checks() -> None:
    with pytest.raises(ValueError, match="contact_length"):
        Step(0.1).enveloped(0.0)
    with pytest.raises(ValueError, match="dx"):
        Step(0.1).enveloped(0.2, dx=-1.0)
