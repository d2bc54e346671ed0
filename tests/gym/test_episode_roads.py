"""Road ring and per-episode road sampling."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from suspension_gym.envs.gym.config import RoadConfig
from suspension_gym.envs.gym.episode_roads import GRID, EpisodeRoads, _evaluate, _phasors, _uniform
from suspension_gym.envs.gym.plant import road_reduction
from suspension_gym.envs.gym.road_ring import RoadRing
from suspension_gym.envs.roads import CosineBump, Step, iso8608_road

H = 1e-3


@settings(max_examples=40, deadline=None)
@given(half=st.integers(1, 3), steps=st.integers(1, 6), lookahead=st.integers(0, 6),
       starts=st.lists(st.integers(0, 40), min_size=1, max_size=6))
def test_every_window_of_an_episode_is_its_samples(half, steps, lookahead, starts):
    """Whatever the start ticks and wrap-arounds, step k reads its samples (+ look-ahead)."""
    S = GRID * half
    J = steps * S + 1 + lookahead
    ring = RoadRing(2, S, J, lookahead, (GRID, 1))
    for n, tick0 in enumerate(sorted(starts)):
        col = n % 2
        for channel, q in enumerate(ring.rates):
            data = np.arange((J - 1) // q + 1, dtype=float)[None, :] + 1000.0 * (n + 1) + 0.5 * channel
            ring.write(channel, slice(col, col + 1), tick0, data)
            for k in range(steps):
                dest = np.zeros((sum(S // r + 1 for r in ring.rates), 2))
                ring.read(tick0 + k, dest)
                first = sum(S // r + 1 for r in ring.rates[:channel])
                window = dest[first:first + S // q + 1, col]
                assert np.array_equal(window, data[0, k * S // q:(k + 1) * S // q + 1])
                c = ring.column(tick0 + k, channel)
                ahead = ring.row(channel, col)[c:c + S // q + 1 + lookahead // q]
                assert np.array_equal(ahead, data[0, k * S // q:(k + 1) * S // q + 1 + lookahead // q])


@settings(max_examples=25, deadline=None)
@given(n=st.sampled_from([1, 5, 16, 20, 33]), data=st.data())
def test_ring_blocks_hold_every_vehicle(n, data):
    """Step-slot storage: runs of vehicles, partial and scattered writes all read back."""
    S, J = 4, 9
    ring = RoadRing(n, S, J, 0, (1,))
    expect = np.zeros((n, J))
    for _ in range(data.draw(st.integers(1, 4))):
        lo = data.draw(st.integers(0, n - 1))
        hi = data.draw(st.integers(lo + 1, n))
        values = np.arange((hi - lo) * J, dtype=float).reshape(hi - lo, J) + data.draw(st.floats(0, 100))
        cols = slice(lo, hi) if data.draw(st.booleans()) else np.arange(lo, hi)
        ring.write(0, cols, 3, values)
        expect[lo:hi] = values
    for k in range(2):
        dest = np.zeros((S + 1, n))
        ring.read(3 + k, dest)
        np.testing.assert_array_equal(dest, expect[:, k * S:(k + 1) * S + 1].T)


def test_road_reduction_interpolates_linearly():
    P = road_reduction(4, (2, 1))
    front = np.array([1.0, 3.0, 7.0])  # samples at physics steps 0, 2, 4
    rear = np.arange(5.0)
    full = P @ np.concatenate([front, rear])
    np.testing.assert_allclose(full[0::2], [1, 2, 3, 5, 7])
    np.testing.assert_allclose(full[1::2], rear)


def test_iso_road_equals_the_roads_module():
    """The batched generator realises iso8608_road for the same generator state."""
    cfg = RoadConfig(iso_classes=("C",), speed=(10.0, 30.0), obstacle_probability=0.0)
    roads = EpisodeRoads(cfg, (0.0, -2.0), H, 10, 100, front_rate=GRID)
    draws, phases = zip(*(roads.draw(np.random.default_rng(s)) for s in range(5)))
    z = roads.profiles(list(draws), list(phases))
    for i, d in enumerate(draws):
        ref = np.random.Generator(np.random.PCG64())
        ref.bit_generator.state = d.rng_state
        dx = GRID * d.speed * H
        direct = iso8608_road("C", (roads.n_pts - 1) * dx, ref, dx=dx)
        assert direct.z.size == roads.n_pts
        np.testing.assert_allclose(z[i, :roads.n_pts], direct.z, rtol=0, atol=1e-12 * np.abs(direct.z).max())
        np.testing.assert_allclose(roads.episode_road(d).road.z, direct.z, rtol=0, atol=1e-15)
    assert 0.003 < np.std(z[:, :roads.n_pts]) < 0.03  # class C magnitudes


def test_ring_holds_the_episode_road_at_every_wheel():
    cfg = RoadConfig(iso_classes=("B",), speed=(10.0, 30.0), obstacle_probability=1.0)
    roads = EpisodeRoads(cfg, (0.0, -2.42), H, 10, 50, front_rate=GRID)
    ring = RoadRing(3, 10, roads.samples, roads.lookahead, roads.rates)
    draws, phases = zip(*(roads.draw(np.random.default_rng(s)) for s in range(3)))
    r0 = roads.fill(ring, np.arange(3), 7, list(draws), list(phases))
    for i, d in enumerate(draws):
        ep = roads.episode_road(d)
        for k, (off, q) in enumerate(zip(roads.offsets, roads.rates)):
            j = np.arange(0, roads.samples, q)
            stored = ring.row(k, i)[(ring.column(7, k) + j // q) % (ring.L // q)]
            expect = ep.road.elevation(ep.start + off + ep.speed * (j * H))
            np.testing.assert_allclose(stored, expect, rtol=0, atol=1e-12)
            assert r0[i, k] == pytest.approx(expect[0], abs=1e-12)


def test_draws_follow_the_configuration():
    cfg = RoadConfig(iso_classes=("A", "D"), speed=(12.0, 14.0), obstacle_probability=1.0,
                     obstacle_types=("pothole",))
    roads = EpisodeRoads(cfg, (0.0, -2.0), H, 10, 200)
    rng = np.random.default_rng(0)
    draws = [roads.draw(rng)[0] for _ in range(40)]
    assert {d.road_class for d in draws} == {"A", "D"}
    assert all(12.0 <= d.speed <= 14.0 for d in draws)
    assert all(d.obstacle[0] == "pothole" for d in draws)
    assert all(0.2 * 12.0 * 2.0 * 0.99 <= dict(d.obstacle[1])["position"] <= 0.8 * 14.0 * 2.0 for d in draws)
    # Configured obstacles are evaluated exactly at every physics step (a 10 mm step ramp
    # would not survive a grid of several centimetres).
    fixed = RoadConfig(iso_classes=(), speed=16.0, obstacle_probability=0.0,
                       obstacles=({"type": "step", "height": 0.05, "position": 1.0},))
    roads = EpisodeRoads(fixed, (0.0, -2.0), H, 10, 50, front_rate=GRID)
    assert roads.exact and roads.rates == (1, 1)
    ring = RoadRing(1, 10, roads.samples, roads.lookahead, roads.rates)
    d, ph = roads.draw(rng)
    roads.fill(ring, np.arange(1), 0, [d], [ph])
    x = 16.0 * np.arange(roads.samples) * H
    step = Step(height=0.05, position=1.0)
    for k, off in enumerate((0.0, -2.0)):
        np.testing.assert_array_equal(ring.row(k, 0)[:roads.samples], step.elevation(x + off))
    np.testing.assert_array_equal(roads.episode_road(d).road.elevation(x), step.elevation(x))


@pytest.mark.parametrize("road", [CosineBump(height=0.04, length=0.5, position=1.0),
                                  Step(height=-0.03, position=2.0, ramp=0.0)])
def test_extent_evaluation_equals_full_evaluation(road):
    x = np.linspace(-1.0, 5.0, 1001)
    np.testing.assert_array_equal(_evaluate(road, x), road.elevation(x))
    narrow = np.linspace(1.1, 1.2, 7)  # inside the extent only
    np.testing.assert_array_equal(_evaluate(road, narrow), road.elevation(narrow))


@pytest.mark.parametrize("road", [CosineBump(height=0.04, length=0.5, position=1.0),
                                  Step(height=-0.03, position=2.0, ramp=0.0),
                                  Step(height=0.02, position=-5.0), Step(height=0.02, position=50.0)])
def test_adding_on_the_grid_equals_full_evaluation(road):
    from suspension_gym.envs.gym.episode_roads import _add_on_grid

    z = np.full(400, 0.5)
    _add_on_grid(z, road, -0.3, 0.013)
    np.testing.assert_array_equal(z, 0.5 + road.elevation(-0.3 + 0.013 * np.arange(400)))


class _OtherPCG64(np.random.PCG64):
    """The same generator under another type: draw() then draws every phase."""


def _effective(state: dict) -> tuple:
    """What decides a PCG64's future draws (the buffered half only while it is buffered)."""
    return (state["state"]["state"], state["state"]["inc"], state["has_uint32"],
            state["uinteger"] if state["has_uint32"] else None)


@pytest.mark.parametrize("classes", [("C",), ("A", "B", "D")])
def test_skipping_unused_phases_leaves_the_generator_as_drawing_them(classes):
    # PCG64.advance() replaces the draws of the harmonics past the band; the stream (with
    # the 32-bit half an integer draw may leave buffered) must go on as if they were drawn.
    cfg = RoadConfig(iso_classes=classes, speed=(10.0, 30.0), obstacle_probability=0.5,
                     obstacle_types=("pothole", "cosine_bump"))
    roads = EpisodeRoads(cfg, (0.0, -2.0), H, 10, 300)
    fast = np.random.Generator(np.random.PCG64(7))
    full = np.random.Generator(_OtherPCG64(7))
    for _ in range(30):
        (d1, u1), (d2, u2) = roads.draw(fast), roads.draw(full)
        assert d1._replace(rng_state=None) == d2._replace(rng_state=None)
        assert (d1.rng_state is None) == (d2.rng_state is None)
        if d1.rng_state is not None:
            assert _effective(d1.rng_state) == _effective(d2.rng_state)
        if d1.road_class is None:
            assert u1 is u2 is None
            continue
        lo, hi = roads.band(d1.speed)
        assert u1[0] == u2[0] == lo >= 1 and u1[1].size == u2[1].size == hi + 1 - lo
        np.testing.assert_array_equal(u1[1], u2[1])
        assert _effective(fast.bit_generator.state) == _effective(full.bit_generator.state)
    assert fast.random() == full.random() and fast.integers(3) == full.integers(3)


def test_phasors_equal_cos_and_sin_to_rounding():
    rng = np.random.default_rng(9)
    u = np.concatenate([rng.random(20000), [0.0, 0.25, 0.5, 0.75, np.nextafter(0.5, 0.0),
                                            np.nextafter(1.0, 0.0), 0.125, 0.375]])
    amp = rng.uniform(0.1, 10.0, u.size)
    z = _phasors(u, amp)
    # libm's own error is about an ulp of the amplitude; these stay within a few.
    assert np.all(np.abs(z.real - amp * np.cos(2 * np.pi * u)) <= 2e-15 * amp)
    assert np.all(np.abs(z.imag - amp * np.sin(2 * np.pi * u)) <= 2e-15 * amp)


def test_scalar_uniform_draws_are_numpys_bit_for_bit():
    """The episode's speed and obstacle draws skip ``Generator.uniform``'s argument handling
    but must consume and return exactly what it does (seeded episodes stay as they were)."""
    a, b = np.random.default_rng(7), np.random.default_rng(7)
    for lo, hi in [(10.0, 30.0), (0.2, 0.8), (0, 3), (-1e-3, 5e4), (0.05, 0.050001)]:
        for _ in range(50):
            assert _uniform(a, lo, hi) == float(b.uniform(lo, hi))
    assert a.bit_generator.state == b.bit_generator.state
