"""`suspension-gym comfort FILE.csv`: table, JSON, column selection, resampling, errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from suspension_gym.agents.cli import main
from suspension_gym.envs.comfort import WEIGHTINGS, analog_response, comfort_report
from suspension_gym.envs.comfort import cli as comfort_cli

FS = 100.0


def write_csv(path, header, rows, fmt="{:.6f}"):
    lines = [",".join(header)]
    lines += [",".join(fmt.format(v) if isinstance(v, float) else str(v) for v in row)
              for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def signals(duration=5.0, fs=FS):
    t = np.arange(round(duration * fs)) / fs
    return t, 1.2 * np.sin(2 * np.pi * 5 * t), 0.3 * np.sin(2 * np.pi * 1.5 * t)


@pytest.fixture
def good_csv(tmp_path):
    t, a, b = signals()
    return write_csv(tmp_path / "good.csv", ["time", "az_front", "az_rear"],
                     [(float(ti), float(ai), float(bi)) for ti, ai, bi in zip(t, a, b)])


def run_cli(capsys, *argv):
    rc = main(["comfort", *argv])
    out, err = capsys.readouterr()
    return rc, out, err


def test_table(good_csv, capsys):
    rc, out, err = run_cli(capsys, good_csv)
    # The only warning: 100 Hz holds the weighting up to 50 Hz, not its 80 Hz band.
    assert rc == 0 and err.count("warning") == 1 and "reaches 80 Hz, the record only 50 Hz" in err
    _, a, _ = signals()
    expected = comfort_report(np.round(a, 6), FS, "Wk")
    line = next(ln for ln in out.splitlines() if ln.startswith("az_front"))
    assert f"{expected['rms']:.4f}" in line and f"{expected['vdv']:.4f}" in line
    assert expected["comfort"] in line
    assert "az_rear" in out and "500 samples at 100 Hz" in out


def test_json_matches_comfort_report(good_csv, capsys):
    rc, out, _ = run_cli(capsys, good_csv, "--json", "--weighting", "Wd")
    assert rc == 0
    data = json.loads(out)
    assert list(data) == ["az_front", "az_rear"]
    _, _, b = signals()
    expected = comfort_report(np.round(b, 6), FS, "Wd")
    for key in ("rms", "vdv", "mtvv", "crest_factor"):
        assert data["az_rear"][key] == pytest.approx(expected[key], rel=1e-12)
    assert data["az_rear"]["comfort"] == expected["comfort"]
    assert data["az_rear"]["weighting"] == "Wd" and data["az_rear"]["resampled"] is False


def test_columns_selection(good_csv, capsys):
    rc, out, _ = run_cli(capsys, good_csv, "--json", "--columns", "az_rear")
    assert rc == 0 and list(json.loads(out)) == ["az_rear"]
    rc, _, err = run_cli(capsys, good_csv, "--columns", "az_rear,seat")
    assert rc == 2 and "'seat'" in err and "az_front, az_rear" in err
    rc, _, err = run_cli(capsys, good_csv, "--columns", "time")
    assert rc == 2 and "'time'" in err


def test_non_uniform_sampling_is_resampled_with_a_warning(tmp_path, capsys):
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.008, 0.012, 600))
    a = np.sin(2 * np.pi * 4 * t)
    path = write_csv(tmp_path / "jitter.csv", ["time", "a"],
                     [(float(ti), float(ai)) for ti, ai in zip(t, a)])
    rc, out, err = run_cli(capsys, path, "--json")
    assert rc == 0
    assert "warning" in err and "non-uniform" in err and "jitter.csv" in err
    rep = json.loads(out)["a"]
    assert rep["resampled"] is True
    assert rep["fs"] == pytest.approx(1 / np.median(np.diff(t)), rel=1e-4)
    # A 4 Hz sine keeps its weighted RMS through the linear resampling (6 s record, so
    # the filter start-up still counts for ~1 %).
    assert rep["rms"] == pytest.approx(abs(analog_response(4.0, "Wk")) / np.sqrt(2), rel=0.03)


def test_rounded_uniform_time_column_is_not_resampled(tmp_path, capsys):
    t = np.arange(400) / 300.0  # 4 decimals: printed steps 0.0033 / 0.0034
    path = write_csv(tmp_path / "rounded.csv", ["time", "a"],
                     [(f"{ti:.4f}", f"{np.sin(ti):.4f}") for ti in t])
    rc, out, err = run_cli(capsys, path, "--json")
    assert rc == 0 and err == ""
    assert json.loads(out)["a"]["fs"] == pytest.approx(300.0, rel=1e-3)


def test_comments_and_blank_lines_are_skipped(tmp_path, capsys):
    t, a, _ = signals(2.0)
    body = "\n".join(f"{ti:.6f},{ai:.6f}" for ti, ai in zip(t, a))
    path = tmp_path / "commented.csv"
    path.write_text(f"# exported by a logger\n\ntime,a\n{body}\n\n")
    rc, out, _ = run_cli(capsys, str(path), "--json")
    assert rc == 0 and "a" in json.loads(out)


def _rows(n=200):
    t, a, _ = signals(n / FS)
    return [[f"{ti:.6f}", f"{ai:.6f}"] for ti, ai in zip(t, a)]


def _bad(rows, row, col, value):
    rows[row - 1][col] = value
    return rows


@pytest.mark.parametrize("header, rows, needles", [
    (["time", "a"], _bad(_rows(), 7, 1, "nan"), ["'a'", "row 7", "line 8", "NaN"]),
    (["time", "a"], _bad(_rows(), 9, 1, "1.2.3"), ["'a'", "row 9", "line 10", "'1.2.3'"]),
    (["time", "a"], _bad(_rows(), 4, 1, ""), ["'a'", "row 4", "empty"]),
    (["time", "a"], _bad(_rows(), 5, 1, "inf"), ["'a'", "row 5", "infinite"]),
    (["time", "a"], _bad(_rows(), 12, 0, "0.100000"), ["row 12", "line 13", "increasing"]),
    (["time", "a"], _bad(_rows(), 3, 0, "nan"), ["'time'", "row 3", "NaN"]),
    (["time", "a"], _rows(80), ["0.8 s", "at least 1 s"]),
    (["t", "a"], _rows(), ["no 'time' column"]),
    (["time"], [[r[0]] for r in _rows()], ["no acceleration columns"]),
    (["time", "a", "a"], [[*r, r[1]] for r in _rows()], ["'a'", "twice"]),
    (["time", "a"], [["0.0", "1.0"]], ["at least two data rows"]),
    (["time", "a"], [*_rows(150), ["1.5", "0.1", "9"]], ["row 151", "3 fields"]),
])
def test_bad_files_exit_2_with_a_message(tmp_path, capsys, header, rows, needles):
    path = tmp_path / "bad.csv"
    path.write_text("\n".join([",".join(header), *(",".join(r) for r in rows)]) + "\n")
    rc, out, err = run_cli(capsys, str(path))
    assert rc == 2 and out == ""
    assert err.startswith("suspension-gym comfort: error: ") and "bad.csv" in err
    for needle in needles:
        assert needle in err, (needle, err)


def test_empty_and_missing_files(tmp_path, capsys):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    rc, _, err = run_cli(capsys, str(empty))
    assert rc == 2 and "empty" in err
    rc, _, err = run_cli(capsys, str(tmp_path / "nope.csv"))
    assert rc == 2 and "nope.csv" in err


def test_cli_weighting_choices_match_the_library():
    assert comfort_cli._WEIGHTINGS == WEIGHTINGS


def test_cli_module_import_does_not_load_the_numerics():
    code = ("import sys, suspension_gym.envs.comfort.cli; "
            "print([m for m in ('weighting', 'filtering', 'metrics', 'records') "
            "if f'suspension_gym.envs.comfort.{m}' in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
