"""ProfileRoad interpolation, slope, sampling, composition and stacking invariants."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from suspension_gym.envs.roads import (
    CosineBump,
    ProfileRoad,
    ShiftedRoad,
    Step,
    SumRoad,
    iso8608_road,
    stack_profiles,
)

elevations = arrays(
    np.float64,
    st.integers(2, 60),
    elements=st.floats(-0.5, 0.5, allow_nan=False, allow_subnormal=False),
)
steps = st.floats(1e-3, 1.0)
origins = st.floats(-100.0, 100.0)


@settings(deadline=None)
@given(z=elevations, dx=steps, x0=origins)
def test_grid_points_reproduce_samples_and_segment_slopes(z, dx, x0) -> None:
    road = ProfileRoad(x0, dx, z)
    assert np.array_equal(road.elevation(road.x), road.z)
    # Right-continuous: at grid point i the slope is that of segment [i, i+1].
    assert np.allclose(road.slope(road.x[:-1]), np.diff(z) / dx, rtol=1e-12, atol=1e-12)
    assert road.slope(road.x[-1]) == 0.0


@settings(deadline=None)
@given(z=elevations, dx=steps, x0=origins, t=st.floats(0.0, 1.0 - 1e-9))
def test_interior_points_are_linear_and_slope_is_exact(z, dx, x0, t) -> None:
    # t stays clear of 1: points within a few ulps of a grid point snap onto it by design.
    road = ProfileRoad(x0, dx, z)
    i = np.arange(road.n - 1)
    x = x0 + dx * (i + t)
    expected = z[:-1] + t * (z[1:] - z[:-1])
    assert np.allclose(road.elevation(x), expected, atol=1e-12)
    # The slope integrates back to the elevation difference over each segment.
    assert np.allclose(road.slope(x) * dx, np.diff(z), atol=1e-12)
    assert np.allclose(road.elevation(x), np.interp(x, road.x, z), atol=1e-12)


@settings(deadline=None)
@given(z=elevations, dx=steps, x0=origins, far=st.floats(1e-6, 1e3))
def test_flat_continuation_outside_grid(z, dx, x0, far) -> None:
    road = ProfileRoad(x0, dx, z)
    assert road.elevation(x0 - far) == z[0]
    assert road.elevation(road.x_end + far) == z[-1]
    assert road.slope(x0 - far) == 0.0 and road.slope(road.x_end + far) == 0.0


@settings(deadline=None)
@given(z=elevations, dx=steps, x0=origins)
def test_sample_on_own_grid_round_trips(z, dx, x0) -> None:
    road = ProfileRoad(x0, dx, z)
    again = road.sample(road.x0, road.dx, road.n)
    assert np.array_equal(again.z, road.z)
    fine = road.sample(road.x0, dx / 4, 4 * (road.n - 1) + 1)
    assert np.allclose(fine.z[::4], road.z, atol=1e-12)


@settings(deadline=None)
@given(z=elevations, dx=steps, x0=origins, a=st.floats(-50, 150), b=st.floats(-50, 150))
def test_integral_is_exact_antiderivative(z, dx, x0, a, b) -> None:
    road = ProfileRoad(x0, dx, z)
    lo, hi = min(a, b), max(a, b)
    xs = np.union1d(np.clip(road.x, lo, hi), [lo, hi])
    trapz = np.trapezoid(road.elevation(xs), xs)
    assert road.integral(hi) - road.integral(lo) == pytest.approx(trapz, abs=1e-9)


def test_shapes_and_nan_propagate() -> None:
    road = ProfileRoad(0.0, 0.5, [0.0, 1.0, 0.0])
    x = np.array([[0.25, 0.75], [1.0, np.nan]])
    assert road.elevation(x).shape == (2, 2)
    assert np.isnan(road.elevation(x)[1, 1]) and np.isnan(road.slope(x)[1, 1])
    assert road.elevation(0.25).shape == ()
    assert road.elevation(0.25) == pytest.approx(0.5)


def test_profile_validation_and_read_only() -> None:
    road = ProfileRoad(0.0, 0.1, [0.0, 1.0])
    with pytest.raises(ValueError):
        road.z[0] = 1.0
    with pytest.raises(ValueError, match="dx"):
        ProfileRoad(0.0, 0.0, [0.0, 1.0])
    with pytest.raises(ValueError, match="at least 2"):
        ProfileRoad(0.0, 0.1, [0.0])
    with pytest.raises(ValueError, match="finite"):
        ProfileRoad(0.0, 0.1, [0.0, np.nan])
    assert road.extent == (0.0, 0.1) and road.length == pytest.approx(0.1)


def test_sum_and_shift_compose() -> None:
    base = iso8608_road("B", 50.0, np.random.default_rng(0))
    bump = CosineBump(height=0.05, length=0.5, position=30.0)
    total = base + bump + 0.01
    assert isinstance(total, SumRoad) and len(total.terms) == 2
    x = np.linspace(-5.0, 60.0, 2001)
    assert np.allclose(total.elevation(x), base.elevation(x) + bump.elevation(x) + 0.01)
    assert np.allclose(total.slope(x), base.slope(x) + bump.slope(x))
    assert total.extent == (0.0, 50.0)
    assert sum([bump, bump]).elevation(30.25) == pytest.approx(0.1)

    moved = bump.shifted(distance=5.0, elevation=-0.02)
    assert isinstance(moved, ShiftedRoad)
    assert moved.extent == (35.0, 35.5)
    assert moved.elevation(35.25) == pytest.approx(0.03)
    assert moved.slope(35.1) == pytest.approx(bump.slope(30.1))


def test_rear_wheel_sees_front_profile_one_wheelbase_later() -> None:
    road = Step(height=0.075, position=10.0)
    wheelbase, x_front = 2.5, np.linspace(0.0, 20.0, 401)
    rear = road.elevation(x_front - wheelbase)
    assert np.allclose(rear, road.shifted(wheelbase).elevation(x_front))


def test_stack_profiles_pads_like_flat_continuation() -> None:
    a = ProfileRoad(0.0, 0.1, [0.0, 1.0, 2.0])
    b = ProfileRoad(0.0, 0.1, [5.0, 4.0])
    stacked = stack_profiles([a, b])
    assert stacked.shape == (2, 3)
    assert np.array_equal(stacked[1], [5.0, 4.0, 4.0])
    assert np.array_equal(stacked[1], b.elevation(a.x))
    with pytest.raises(ValueError, match="x0"):
        stack_profiles([a, ProfileRoad(1.0, 0.1, [0.0, 1.0])])
