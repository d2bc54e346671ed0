"""Log CSV + manifest: round trip, units, and every rejection naming file, column and row."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from suspension_gym.envs.diagnosis.logs import MIN_SAMPLES, check_compatible, read_log, write_log

PARAMS = {"sprung_mass": 187.5, "unsprung_mass": 36.35, "spring_stiffness": 18000.0, "damping": 2388.0,
          "tire_stiffness": 230000.0}


def _columns(n=600, dt=0.005, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    cols = {"road": 0.01 * np.sin(2 * np.pi * t), "force": 100 * rng.normal(size=n),
            "body_acc": rng.normal(size=n), "wheel_acc": 5 * rng.normal(size=n),
            "susp_defl": 0.005 * rng.normal(size=n)}
    return t, cols


def _write(tmp_path, name="log", **overrides):
    t, cols = _columns()
    cols.update(overrides)
    return write_log(tmp_path / f"{name}.csv", t, cols, {"model": "quarter_car", "parameters": PARAMS})


def _edit_csv(path, row, column, text):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    cells = lines[row].split(",")
    cells[header.index(column)] = text
    lines[row] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")


def test_round_trip(tmp_path):
    t, cols = _columns()
    man = {"model": "quarter_car", "parameters": PARAMS, "speed": 12.0}
    path = write_log(tmp_path / "a.csv", t, cols, man)
    log = read_log(path)
    assert log.channels == ("body_acc", "wheel_acc", "susp_defl")
    assert log.has_force and log.speed == 12.0
    assert log.dt == pytest.approx(0.005)
    np.testing.assert_allclose(log.outputs["susp_defl"], cols["susp_defl"], rtol=1e-8)
    np.testing.assert_allclose(log.road[:, 0], cols["road"], rtol=1e-8, atol=1e-15)
    assert log.vehicle.params.damping == 2388.0


@settings(max_examples=20, deadline=None)
@given(st.floats(1e-4, 0.05), st.integers(0, 2 ** 16))
def test_round_trip_preserves_values(tmp_path_factory, amplitude, seed):
    folder = tmp_path_factory.mktemp("rt")
    t, cols = _columns(seed=seed)
    cols["susp_defl"] = amplitude * np.random.default_rng(seed).normal(size=t.size)
    cols["susp_defl"] = np.clip(cols["susp_defl"], -0.4, 0.4)
    log = read_log(write_log(folder / "x.csv", t, cols, {"model": "quarter_car", "parameters": PARAMS}))
    np.testing.assert_allclose(log.outputs["susp_defl"], cols["susp_defl"], rtol=1e-8, atol=1e-300)


def test_declared_units_are_converted(tmp_path):
    path = _write(tmp_path)
    man = json.loads(path.with_suffix(".json").read_text())
    man["channels"]["susp_defl"] = "mm"
    man["channels"]["time"] = "ms"
    path.with_suffix(".json").write_text(json.dumps(man))
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    out = [lines[0]]
    for line in lines[1:]:
        cells = line.split(",")
        cells[0] = repr(float(cells[0]) * 1000)
        i = header.index("susp_defl")
        cells[i] = repr(float(cells[i]) * 1000)
        out.append(",".join(cells))
    path.write_text("\n".join(out) + "\n")
    log = read_log(path)
    assert log.dt == pytest.approx(0.005)
    _, cols = _columns()
    np.testing.assert_allclose(log.outputs["susp_defl"], cols["susp_defl"], rtol=1e-7)


def test_vehicle_by_name_and_known_effects(tmp_path):
    t, cols = _columns()
    man = {"vehicle": "carsim_class_a_quarter_car",
           "effects": {"bump_stop": {"clearance": 0.05, "stiffness": 1e5}}}
    path = write_log(tmp_path / "a.csv", t, cols, man)
    log = read_log(path)
    assert log.vehicle.params.sprung_mass == 187.5
    assert log.vehicle.effects.bump_stop.clearance == 0.05


@pytest.mark.parametrize(("mutate", "needles"), [
    (lambda p: _edit_csv(p, 57, "body_acc", "nan"), ["'body_acc'", "row 57", "NaN"]),
    (lambda p: _edit_csv(p, 12, "wheel_acc", "abc"), ["'wheel_acc'", "row 12", "cannot parse"]),
    (lambda p: _edit_csv(p, 9, "susp_defl", ""), ["'susp_defl'", "row 9", "empty"]),
    (lambda p: _edit_csv(p, 30, "time", "0.001"), ["'time'", "row 30", "not increasing", "(0.001 s after"]),
    (lambda p: _edit_csv(p, 30, "time", "0.1475"), ["'time'", "row 30", "non-uniform"]),
    (lambda p: _edit_csv(p, 100, "susp_defl", "12.5"), ["'susp_defl'", "row 100", "wrong units"]),
    (lambda p: _edit_csv(p, 100, "body_acc", "9800"), ["'body_acc'", "row 100", "wrong units"]),
])
def test_bad_values_name_file_column_row(tmp_path, mutate, needles):
    path = _write(tmp_path)
    mutate(path)
    with pytest.raises(ValueError) as err:
        read_log(path)
    message = str(err.value)
    assert str(path) in message
    for needle in needles:
        assert needle in message
    assert "np." not in message  # numbers as numbers, not as numpy reprs


def test_road_in_mm_is_rejected(tmp_path):
    t, _ = _columns()
    path = _write(tmp_path, road=20.0 * np.sin(2 * np.pi * t))  # mm written as m
    with pytest.raises(ValueError, match=r"'road'.*row .*wrong units"):
        read_log(path)


@pytest.mark.parametrize(("change", "pattern"), [
    (lambda m: m.update(extra=1), "unknown manifest key"),
    (lambda m: m["parameters"].update(spring=1.0), "unknown parameter"),
    (lambda m: m["parameters"].pop("damping"), "missing parameter"),
    (lambda m: m.update(model="bicycle"), "'model' must be one of"),
    (lambda m: m["channels"].pop("wheel_acc"), "column 'wheel_acc' .* has no unit"),
    (lambda m: m["channels"].update(tire_force="N"), "lists column 'tire_force'"),
    (lambda m: m["channels"].update(susp_defl="inch"), "unit 'inch' of column 'susp_defl'"),
    (lambda m: m.update(effects={"warp_drive": {}}), "unknown effect"),
    (lambda m: m.update(model="half_car"), "missing parameter|unknown parameter"),
])
def test_manifest_mismatch(tmp_path, change, pattern):
    path = _write(tmp_path)
    man_path = path.with_suffix(".json")
    man = json.loads(man_path.read_text())
    change(man)
    man_path.write_text(json.dumps(man))
    with pytest.raises(ValueError, match=pattern):
        read_log(path)


def test_columns_checked_against_model(tmp_path):
    t, cols = _columns()
    bad = dict(cols, body_accel=cols["body_acc"])
    with pytest.raises(ValueError, match="unknown column 'body_accel'"):
        read_log(write_log(tmp_path / "a.csv", t, bad, {"model": "quarter_car", "parameters": PARAMS}))
    no_road = {k: v for k, v in cols.items() if k != "road"}
    with pytest.raises(ValueError, match="missing column 'road'"):
        read_log(write_log(tmp_path / "b.csv", t, no_road, {"model": "quarter_car", "parameters": PARAMS}))
    inputs_only = {"road": cols["road"], "force": cols["force"]}
    with pytest.raises(ValueError, match="no measured output column"):
        read_log(write_log(tmp_path / "c.csv", t, inputs_only,
                           {"model": "quarter_car", "parameters": PARAMS}))


def test_too_few_samples_and_missing_files(tmp_path):
    t, cols = _columns(n=MIN_SAMPLES - 1, dt=0.01)
    path = write_log(tmp_path / "short.csv", t, cols, {"model": "quarter_car", "parameters": PARAMS})
    with pytest.raises(ValueError, match="too few samples: 255 rows"):
        read_log(path)
    t, cols = _columns(n=300)
    brief = write_log(tmp_path / "brief.csv", t, cols, {"model": "quarter_car", "parameters": PARAMS})
    with pytest.raises(ValueError, match="too few samples: the log lasts"):
        read_log(brief)
    with pytest.raises(FileNotFoundError):
        read_log(tmp_path / "nothere.csv")
    path.with_suffix(".json").unlink()
    with pytest.raises(FileNotFoundError, match="manifest"):
        read_log(path)


def test_logs_of_one_diagnosis_must_match(tmp_path):
    a = read_log(_write(tmp_path, "a"))
    t, cols = _columns()
    other = write_log(tmp_path / "b.csv", t, cols,
                      {"model": "quarter_car", "parameters": {**PARAMS, "damping": 1.0}})
    with pytest.raises(ValueError, match="vehicle differs"):
        check_compatible([a, read_log(other)])
    fewer = write_log(tmp_path / "c.csv", t, {k: v for k, v in cols.items() if k != "wheel_acc"},
                      {"model": "quarter_car", "parameters": PARAMS})
    with pytest.raises(ValueError, match="wheel_acc"):
        check_compatible([a, read_log(fewer)])
