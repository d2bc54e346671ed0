"""CSV profile loader: resampling and error messages."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from suspension_gym.envs.roads import ProfileRoad, load_profile_csv


def _write(tmp_path: Path, text: str, name: str = "profile.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_uniform_file_round_trips(tmp_path: Path) -> None:
    x = np.arange(0.0, 10.001, 0.1)
    z = 0.01 * np.sin(x)
    body = "\n".join(f"{a:.6f},{b:.9f},extra" for a, b in zip(x, z))
    path = _write(tmp_path, "# measured 2024\ndistance,elevation,note\n" + body + "\n\n")
    road = load_profile_csv(path)
    assert isinstance(road, ProfileRoad)
    assert road.x0 == 0.0 and road.dx == pytest.approx(0.1) and road.n == x.size
    assert np.allclose(road.z, z, atol=1e-9)


def test_irregular_file_is_linearly_resampled(tmp_path: Path) -> None:
    path = _write(tmp_path, "Elevation,Distance\n0.0,1.0\n0.3,1.5\n0.1,3.5\n")
    road = load_profile_csv(path, dx=0.25)
    assert road.x0 == 1.0 and road.n == 11 and road.x_end == pytest.approx(3.5)
    assert np.allclose(road.z, np.interp(road.x, [1.0, 1.5, 3.5], [0.0, 0.3, 0.1]))


def test_millimetre_files(tmp_path: Path) -> None:
    path = _write(tmp_path, "distance,elevation\n0,0\n1,12.5\n2,-3\n")
    with pytest.raises(ValueError, match=r"profile\.csv.*line 3.*'elevation'.*millimetres"):
        load_profile_csv(path)
    assert load_profile_csv(path, elevation_scale=1e-3).z[1] == pytest.approx(0.0125)
    assert load_profile_csv(path, allow_large_elevation=True).z[1] == 12.5


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("distance,height\n0,0\n1,0\n", r"missing column 'elevation'.*found \['distance'"),
        ("distance,elevation\n0,0\n1,nan\n", r"line 3, column 'elevation'.*not finite"),
        ("distance,elevation\n0,0\nNaN,0\n", r"line 3, column 'distance'"),
        ("distance,elevation\n0,0\n1,0\n1,0\n", r"line 4, column 'distance'.*does not increase"),
        ("distance,elevation\n0,0\n2,0\n1,0\n", r"line 4.*previous 2.0 on line 3"),
        ("distance,elevation\n0,0\n1,abc\n", r"line 3.*cannot parse 'abc'"),
        ("distance,elevation\n0,0\n", r"at least 2 data rows, found 1"),
        ("", "no header"),
        ("distance,elevation\n0,0\n1\n", "line 3 has 1 fields"),
    ],
)
def test_errors_name_file_column_and_line(tmp_path: Path, text: str, match: str) -> None:
    path = _write(tmp_path, text, name="bad_road.csv")
    with pytest.raises(ValueError, match=match) as info:
        load_profile_csv(path)
    assert "bad_road.csv" in str(info.value)


def test_bad_dx(tmp_path: Path) -> None:
    path = _write(tmp_path, "distance,elevation\n0,0\n1,0\n")
    with pytest.raises(ValueError, match="dx"):
        load_profile_csv(path, dx=0.0)
