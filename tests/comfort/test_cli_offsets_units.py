"""`suspension-gym comfort` on records that silently gave wrong numbers: gravity left in the
column, time in milliseconds, a rate below the weighting's band."""

from __future__ import annotations

import json

import numpy as np
import pytest

from suspension_gym.agents.cli import main
from suspension_gym.envs.comfort import comfort_report
from suspension_gym.envs.comfort.metrics import mtvv

FS = 500.0


def write(path, t, a):
    path.write_text("time,seat\n" + "\n".join(f"{ti:.6f},{ai:.6f}" for ti, ai in zip(t, a)) + "\n")
    return str(path)


def seat(duration=6.0, fs=FS):
    t = np.arange(round(duration * fs)) / fs
    rng = np.random.default_rng(1)
    return t, 0.4 * np.sin(2 * np.pi * 5.0 * t) + 0.05 * rng.standard_normal(t.size)


def cli(capsys, *argv):
    rc = main(["comfort", *argv])
    out, err = capsys.readouterr()
    return rc, out, err


def test_gravity_in_the_record_is_reported_and_removed_on_request(tmp_path, capsys):
    t, a = seat()
    clean = write(tmp_path / "clean.csv", t, a)
    path = write(tmp_path / "gravity.csv", t, a + 9.81)
    rc, out, err = cli(capsys, path, "--json")
    assert rc == 0 and "gravity.csv" in err and "mean of 9.81 m/s^2" in err and "--remove-mean" in err
    inflated = json.loads(out)["seat"]
    rc, out, err = cli(capsys, path, "--json", "--remove-mean")
    assert rc == 0 and err == ""
    fixed = json.loads(out)["seat"]
    rc, out, err = cli(capsys, clean, "--json")
    assert rc == 0 and err == ""  # no offset, no warning
    reference = json.loads(out)["seat"]
    for key in ("rms", "vdv", "mtvv"):
        assert fixed[key] == pytest.approx(reference[key], rel=1e-4)
        assert inflated[key] > 1.2 * reference[key]  # what the warning is about
    assert fixed["mean_removed"] is True and inflated["mean_removed"] is False


def test_time_in_milliseconds_is_an_error_naming_the_file_and_the_unit(tmp_path, capsys):
    t, a = seat()
    path = write(tmp_path / "ms.csv", 1e3 * t, a)
    rc, _, err = cli(capsys, path)
    assert rc == 2
    assert "ms.csv" in err and "0.5 Hz" in err and "milliseconds" in err


def test_a_rate_below_the_weighting_band_is_a_warning(tmp_path, capsys):
    t, a = seat(fs=100.0)
    rc, _, err = cli(capsys, write(tmp_path / "slow.csv", t, a))
    assert rc == 0 and "slow.csv" in err and "reaches 80 Hz, the record only 50 Hz" in err


def test_mtvv_window_shorter_than_a_sample_asks_about_units():
    with pytest.raises(ValueError, match="are the times in seconds"):
        mtvv(np.ones(100), 0.5)
    assert comfort_report(np.zeros(600), FS)["rms"] == 0.0
