"""`suspension-gym simulate` refuses requests whose numbers would be silently wrong or that
cannot finish: bad --effects, a --dt too coarse for Wk, a short measured road, a run larger
than the memory."""

from __future__ import annotations

import json

import numpy as np
import pytest

from suspension_gym.agents.cli import main
from suspension_gym.envs.sim import cli as sim_cli


def simulate(capsys, *argv):
    rc = main(["simulate", *argv])
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("text, message", [
    ('{"bump_stop": {"clearance": 0.08}', "--effects is not valid JSON"),
    ("[1, 2]", "--effects must be a JSON mapping"),
    ('{"warp_drive": {}}', "--effects: "),
])
def test_bad_effects_name_the_option(text, message, capsys):
    rc, _, err = simulate(capsys, "--iso-class", "C", "--duration", "2", "--effects", text)
    assert rc == 2 and message in err


def test_a_coarse_dt_is_refused_for_the_weighting(capsys):
    rc, _, err = simulate(capsys, "--iso-class", "C", "--duration", "2", "--dt", "0.1")
    assert rc == 2
    assert "--dt 0.1 s samples the outputs at 10 Hz" in err and "at most 0.00625 s" in err
    rc, out, _ = simulate(capsys, "--iso-class", "C", "--duration", "2", "--dt", "0.005", "--json")
    assert rc == 0 and json.loads(out)["comfort"]["body_acc"]["rms"] > 0


def test_a_measured_road_shorter_than_the_drive_is_an_error_naming_the_lengths(tmp_path, capsys):
    x = np.linspace(0.0, 100.0, 2001)
    path = tmp_path / "road.csv"
    path.write_text("distance,elevation\n" + "\n".join(f"{v:.3f},{0.01 * np.sin(v):.6f}" for v in x) + "\n")
    rc, _, err = simulate(capsys, "--road-csv", str(path), "--speed", "20", "--duration", "20")
    assert rc == 2
    assert "covers 0 to 100 m" in err and "drive 0 to 400 m" in err and "--duration 5 or less" in err
    rc, _, _ = simulate(capsys, "--road-csv", str(path), "--speed", "20", "--duration", "5", "--json")
    assert rc == 0


def test_a_run_larger_than_the_memory_is_refused_before_it_starts(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    rc, _, err = simulate(capsys, "--iso-class", "C", "--duration", "1e6", "--out", str(out))
    assert rc == 2 and "--duration 1e+06 s at --dt 0.001 s needs about" in err and "GB" in err
    assert not out.exists()
    # The estimate against a given budget: 10^4 s needs ~2.6 GB, more than 80 % of 2 GB.
    monkeypatch.setattr(sim_cli, "available_memory", lambda: 2e9)
    rc, _, err = simulate(capsys, "--iso-class", "C", "--duration", "1e4")
    assert rc == 2 and "2 GB are available" in err
