"""The package's one JSON writer is strict, and the shared CSV cell parser says where a cell failed."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from suspension_gym.envs.csv_cells import cell_location, parse_number
from suspension_gym.envs.io import jsonable, write_json_atomic


def test_json_writer_is_strict_and_converts_numpy(tmp_path):
    data = {"nan": float("nan"), "inf": -math.inf, "arr": np.array([1.0, np.nan, 2.5]),
            "scalar": np.float32(0.5), "int": np.int64(3), "flag": np.bool_(True), "z": 1 + 2j,
            "path": Path("a/b"), 4: (np.inf, "x"), "nested": [{"v": np.array([[np.inf]])}]}
    path = write_json_atomic(tmp_path / "out.json", data)
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    back = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard constant {c}"))
    assert back == {"nan": None, "inf": None, "arr": [1.0, None, 2.5], "scalar": 0.5, "int": 3,
                    "flag": True, "z": [1.0, 2.0], "path": "a/b", "4": [None, "x"],
                    "nested": [{"v": [[None]]}]}
    assert jsonable({np.int64(2): 1.0}) == {2: 1.0}
    with pytest.raises(TypeError):
        write_json_atomic(tmp_path / "bad.json", {"x": object()})
    assert not (tmp_path / "bad.json").exists()


def test_cell_parser_names_the_cell():
    where = cell_location("log.csv", " body_acc ", 3, 5)
    assert where == "log.csv: column 'body_acc', row 3 (line 5)"
    assert parse_number(" -1.5e-3 ", where) == -1.5e-3
    for text, why in (("", "empty value"), ("  ", "empty value"), ("abc", "cannot parse 'abc'"),
                      ("nan", "value is NaN"), ("-inf", "value is infinite")):
        with pytest.raises(ValueError, match=rf"^log\.csv: column 'body_acc', row 3 \(line 5\): {why}"):
            parse_number(text, where)


def test_one_positive_number_check_everywhere():
    from suspension_gym.envs.checks import positive
    from suspension_gym.envs.gym.config import parse_options
    from suspension_gym.envs.gym.quarter_car import QUARTER_CAR
    from suspension_gym.envs.physics.params import QuarterCarParams
    from suspension_gym.envs.roads import iso8608_road
    from suspension_gym.envs.roads.obstacles import HalfSineBump

    assert positive("x", np.int64(2)) == 2.0 and positive("x", 0, allow_zero=True) == 0.0
    for bad in (0, -1.0, math.nan, math.inf, True, "3"):
        with pytest.raises(ValueError, match=r"^x must be a positive finite number, got "):
            positive("x", bad)
    with pytest.raises(ValueError, match=r"^QuarterCarParams\.sprung_mass must be a positive finite number"):
        QuarterCarParams(0.0, 35.0, 16000.0, 1200.0, 160000.0, 150.0)
    with pytest.raises(ValueError, match=r"^dt must be a positive finite number"):
        parse_options(QUARTER_CAR, {"dt": -0.01})
    with pytest.raises(ValueError, match=r"^reward\.comfort must be a non-negative finite number"):
        parse_options(QUARTER_CAR, {"reward": {"comfort": -1.0}})
    with pytest.raises(ValueError, match=r"^dx must be a positive finite number"):
        iso8608_road("C", 10.0, np.random.default_rng(0), dx=0.0)
    with pytest.raises(ValueError, match=r"^HalfSineBump\.height must be a positive finite number"):
        HalfSineBump(height=-0.1, length=1.0)
