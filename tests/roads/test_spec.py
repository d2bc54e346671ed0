"""road_from_spec: composition and error messages."""

from __future__ import annotations

import doctest
from pathlib import Path

import numpy as np
import pytest

from suspension_gym.envs.roads import (
    OBSTACLE_TYPES,
    CosineBump,
    ProfileRoad,
    SumRoad,
    iso8608_road,
    road_from_spec,
    shaping_filter_road,
    spec,
)


def test_iso_road_with_obstacle_matches_manual_composition() -> None:
    config = {
        "iso_class": "C",
        "length": 400,
        "obstacles": [{"type": "cosine_bump", "height": 0.05, "length": 0.5, "position": 30}],
    }
    road = road_from_spec(config, np.random.default_rng(11))
    assert isinstance(road, SumRoad)
    manual = iso8608_road("C", 400, np.random.default_rng(11)) + CosineBump(0.05, 0.5, 30)
    x = np.linspace(0.0, 400.0, 10001)
    assert np.array_equal(road.elevation(x), manual.elevation(x))
    assert road.extent == (0.0, 400.0)


def test_shaping_filter_generator() -> None:
    config = {"iso_class": "B", "length": 100, "generator": "shaping_filter", "speed": 20.0}
    road = road_from_spec(config, np.random.default_rng(2))
    expected = shaping_filter_road("B", 100, 20.0, np.random.default_rng(2))
    assert isinstance(road, ProfileRoad) and np.array_equal(road.z, expected.z)


def test_every_obstacle_type_builds_from_defaults() -> None:
    required = {
        "step": {"height": 0.075},
        "cosine_depression": {"depth": 0.075, "wavelength": 3.0},
        "half_sine_bump": {"height": 0.1, "length": 5.0},
        "triangular": {"height": 0.044, "length": 0.085},
        "rectangular": {"height": 0.044, "length": 0.2},
        "cosine_bump": {"height": -0.05, "length": 0.5},
        "pothole": {"depth": 0.05, "length": 0.5},
    }
    for kind in OBSTACLE_TYPES:
        road = road_from_spec({"obstacles": [{"type": kind, **required.get(kind, {})}]}, None)
        assert road.length > 0


def test_flat_length_measured_and_enveloping(tmp_path: Path) -> None:
    flat = road_from_spec({"length": 10, "dx": 0.5}, None)
    assert isinstance(flat, ProfileRoad) and flat.n == 21 and not flat.z.any()
    (tmp_path / "p.csv").write_text("distance,elevation\n0,0\n1,0.01\n2,0\n", encoding="utf-8")
    measured = road_from_spec({"measured": "p.csv"}, None, base_dir=tmp_path)
    assert measured.elevation(1.0) == pytest.approx(0.01)
    nested = road_from_spec({"measured": {"path": str(tmp_path / "p.csv"), "dx": 0.5}}, None)
    assert nested.dx == 0.5
    smooth = road_from_spec(
        {"obstacles": [{"type": "seed000_rectangular"}], "contact_length": 0.2}, None
    )
    assert isinstance(smooth, ProfileRoad) and smooth.z.max() < 0.044


@pytest.mark.parametrize(
    ("config", "match"),
    [
        ({"iso": "C"}, r"unknown key\(s\) \['iso'\]; valid: \['iso_class', 'length'"),
        ({"obstacles": [{"type": "speed_hump"}]}, r"unknown type 'speed_hump'; valid: \['step'"),
        ({"obstacles": [{"height": 0.1}]}, "unknown type None"),
        (
            {"obstacles": [{"type": "cosine_bump", "height": 0.1, "len": 1}]},
            r"obstacles\[0\] \(cosine_bump\): unknown key\(s\) \['len'\]; valid: .*'length'",
        ),
        (
            {"obstacles": [{"type": "half_sine_bump", "height": 0.1}]},
            r"missing required key\(s\) \['length'\]",
        ),
        ({"obstacles": [{"type": "cosine_bump", "height": 0.1, "length": -1}]}, "length"),
        ({"obstacles": {"type": "step"}}, "must be a list"),
        ({"iso_class": "X", "length": 10}, "valid: A, B"),
        ({"iso_class": "C"}, "needs 'length'"),
        ({"iso_class": "C", "length": 10, "generator": "ar1"}, "valid: \\['fft'"),
        ({"iso_class": "C", "length": 10, "generator": "shaping_filter"}, "needs 'speed'"),
        ({"iso_class": "C", "length": 10, "speed": 10}, "only applies"),
        ({"speed": 10, "length": 10}, "need 'iso_class'"),
        ({"measured": {"file": "a.csv"}}, "mapping with 'path'"),
        ({}, "at least one of"),
    ],
)
def test_spec_errors(config, match) -> None:
    with pytest.raises(ValueError, match=match):
        road_from_spec(config, np.random.default_rng(0))


def test_random_road_needs_rng() -> None:
    with pytest.raises(ValueError, match="Generator"):
        road_from_spec({"iso_class": "C", "length": 10}, None)


def test_doctests() -> None:
    assert doctest.testmod(spec, raise_on_error=True).failed == 0
