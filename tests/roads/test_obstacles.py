"""Obstacle geometry against the papers' definitions, validation and slope consistency."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from suspension_gym.envs.roads import (
    SEED000_SPEED,
    SEED001_SPEED,
    CosineBump,
    CosineDepression,
    HalfSineBump,
    Pothole,
    RectangularObstacle,
    Step,
    TriangularObstacle,
    seed000_rectangular,
    seed000_triangular,
    seed001_cosine_depression,
    seed001_speed_bump,
    seed001_step_down,
    seed001_step_up,
)

ALL = [
    Step(height=0.05, position=1.0),
    Step(height=-0.05, position=1.0, ramp=0.2),
    CosineDepression(depth=0.075, wavelength=3.0, position=1.0),
    HalfSineBump(height=0.1, length=5.0, position=1.0),
    TriangularObstacle(height=0.044, length=0.085, position=1.0),
    TriangularObstacle(height=0.02, length=1.0, position=1.0, apex_fraction=0.3),
    RectangularObstacle(height=0.044, length=0.2, position=1.0),
    CosineBump(height=0.05, length=0.5, position=1.0),
    Pothole(depth=0.04, length=0.6, position=1.0),
]


def _dense(road, pad: float = 1.0, n: int = 200_001) -> np.ndarray:
    start, end = road.extent
    return np.linspace(start - pad, end + pad, n)


@pytest.mark.parametrize("road", ALL, ids=lambda r: type(r).__name__)
def test_flat_outside_extent(road) -> None:
    start, end = road.extent
    before = np.linspace(start - 10.0, start, 100, endpoint=False)
    after = np.linspace(end, end + 10.0, 100)
    assert np.all(road.elevation(before) == 0.0)
    final = road.height if isinstance(road, Step) else 0.0
    assert np.all(road.elevation(after) == final)
    assert np.all(road.slope(before) == 0.0) and np.all(road.slope(after) == 0.0)
    assert road.length == pytest.approx(end - start)


@pytest.mark.parametrize("road", ALL, ids=lambda r: type(r).__name__)
def test_slope_integrates_to_elevation(road) -> None:
    x = _dense(road)
    z, s = road.elevation(x), road.slope(x)
    # Cumulative trapezoid of the slope reproduces the (continuous) profile.
    rebuilt = np.concatenate(([0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(x))))
    assert np.max(np.abs(rebuilt - z)) < 1e-3 * max(np.max(np.abs(z)), 1e-9) + 1e-6


@settings(deadline=None)
@given(
    index=st.integers(0, len(ALL) - 1),
    frac=st.floats(-0.2, 1.2),
)
def test_slope_matches_central_difference(index, frac) -> None:
    road = ALL[index]
    start, end = road.extent
    x = start + frac * (end - start)
    h = 1e-7 * (end - start)
    kinks = np.array([start, end, start + 0.5 * (end - start)])
    if isinstance(road, RectangularObstacle):
        kinks = np.append(kinks, [start + road.ramp, end - road.ramp])
    if isinstance(road, TriangularObstacle):
        kinks = np.append(kinks, start + road.apex_fraction * road.length)
    if np.min(np.abs(kinks - x)) < 10 * h:
        return
    numeric = (road.elevation(x + h) - road.elevation(x - h)) / (2 * h)
    assert road.slope(x) == pytest.approx(numeric, rel=1e-5, abs=1e-6)


def test_seed001_cases() -> None:
    up, down = seed001_step_up(), seed001_step_down()
    assert up.elevation(1.0) == 0.075 and down.elevation(1.0) == -0.075
    assert up.elevation(-1e-9) == 0.0 and up.ramp == 0.01

    dep = seed001_cosine_depression(position=2.0)
    x = _dense(dep, pad=0.0)
    z = dep.elevation(x)
    assert dep.extent == (2.0, 8.0)  # two periods of 3 m
    assert z.min() == pytest.approx(-0.075) and z.max() == pytest.approx(0.0, abs=1e-15)
    assert dep.elevation([3.5, 6.5]) == pytest.approx([-0.075, -0.075])  # dip centres
    assert dep.elevation([2.0, 5.0]) == pytest.approx([0.0, 0.0], abs=1e-15)
    # Eq 13 in time at 60 km/h: h/2 (cos(ω t) - 1), ω = 2π V / λ.
    t = np.linspace(0.0, 2 * 3.0 / SEED001_SPEED, 101)
    omega = 2 * np.pi * SEED001_SPEED / 3.0
    assert np.allclose(dep.elevation(2.0 + SEED001_SPEED * t), 0.0375 * (np.cos(omega * t) - 1))

    bump = seed001_speed_bump()
    assert bump.extent == (0.0, 5.0)
    assert bump.elevation(2.5) == pytest.approx(0.1)
    t = np.linspace(0.0, 5.0 / SEED001_SPEED, 101)
    expected = 0.1 * np.sin(np.pi * SEED001_SPEED / 5.0 * t)  # second eq 15, d = 0
    assert np.allclose(bump.elevation(SEED001_SPEED * t), expected, atol=1e-15)


def test_seed000_cases() -> None:
    tri = seed000_triangular(position=1.0)
    assert tri.extent == pytest.approx((1.0, 1.085))
    assert tri.elevation(1.0425) == pytest.approx(0.044)
    assert tri.elevation(_dense(tri)).max() == pytest.approx(0.044, rel=1e-4)
    rect = seed000_rectangular(position=1.0)
    assert rect.extent == pytest.approx((1.0, 1.2))
    top = np.linspace(1.0 + rect.ramp, 1.2 - rect.ramp, 50, endpoint=False)
    assert np.allclose(rect.elevation(top), 0.044)
    sharp = seed000_rectangular(ramp=0.0)
    assert sharp.elevation(0.0) == 0.044 and sharp.elevation(0.2) == 0.0
    assert np.all(sharp.slope(np.linspace(-1, 1, 101)) == 0.0)
    assert 3.0 < SEED000_SPEED < 3.4


def test_bump_and_pothole_peaks() -> None:
    bump = CosineBump(height=0.05, length=0.5, position=30.0)
    assert bump.elevation(30.25) == pytest.approx(0.05)
    pot = Pothole(depth=0.03, length=0.4, position=0.0)
    assert isinstance(pot, CosineBump) and pot.elevation(0.2) == pytest.approx(-0.03)
    # Area of a raised cosine is height * length / 2.
    x = _dense(bump, pad=0.0)
    assert np.trapezoid(bump.elevation(x), x) == pytest.approx(0.05 * 0.5 / 2, rel=1e-6)


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: Step(height=0.0), "Step.height"),
        (lambda: Step(height=0.1, ramp=-0.01), "Step.ramp"),
        (lambda: CosineDepression(depth=-0.1, wavelength=3.0), "CosineDepression.depth"),
        (lambda: CosineDepression(depth=0.1, wavelength=0.0), "CosineDepression.wavelength"),
        (lambda: CosineDepression(0.1, 3.0, periods=0), "CosineDepression.periods"),
        (lambda: HalfSineBump(height=0.1, length=-5.0), "HalfSineBump.length"),
        (lambda: HalfSineBump(height=float("nan"), length=5.0), "HalfSineBump.height"),
        (lambda: TriangularObstacle(height=0.0, length=0.1), "TriangularObstacle.height"),
        (lambda: TriangularObstacle(0.1, 0.1, apex_fraction=1.0), "apex_fraction"),
        (lambda: RectangularObstacle(height=0.044, length=-0.2), "RectangularObstacle.length"),
        (lambda: RectangularObstacle(0.044, 0.2, ramp=0.15), "RectangularObstacle.ramp"),
        (lambda: CosineBump(height=0.0, length=0.5), "CosineBump.height"),
        (lambda: CosineBump(height=0.1, length=0.0), "CosineBump.length"),
        (lambda: CosineBump(height=0.1, length=0.5, position=float("inf")), "position"),
        (lambda: Pothole(depth=-0.1, length=0.5), "Pothole.depth"),
    ],
)
def test_invalid_parameters_name_the_field(make, field) -> None:
    with pytest.raises(ValueError, match=field):
        make()


def test_obstacles_are_frozen_and_hashable() -> None:
    bump = CosineBump(height=0.05, length=0.5)
    with pytest.raises(AttributeError):
        bump.height = 0.1  # type: ignore[misc]
    assert bump == CosineBump(0.05, 0.5) and len({bump, CosineBump(0.05, 0.5)}) == 1
