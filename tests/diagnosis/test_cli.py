"""The two command-line entry points, through the package's CLI dispatcher."""

import json
import shutil
from pathlib import Path

import pytest

from suspension_gym.agents.cli import main
from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.diagnosis import synthetic

EXAMPLES = Path(synthetic.__file__).parent / "examples"
REQUIRED = ("gap_before", "noise_floor", "localization", "candidates", "selected", "gap_after")


def test_diagnose_shipped_example(tmp_path, capsys):
    out = tmp_path / "diag"
    code = main(["diagnose", "--fit", str(EXAMPLES / "example_fit.csv"), "--holdout",
                 str(EXAMPLES / "example_holdout.csv"), "--out", str(out), "--no-progress",
                 "--candidates", "damper_asymmetry,damping_error"])
    assert code == 0
    report = json.loads((out / "report.json").read_text())
    for key in REQUIRED:
        assert key in report
    assert set(report["gap_before"]) == {"overall", "channels"} == set(report["noise_floor"])
    assert set(report["localization"]) == {"bands", "regimes", "windows"}
    assert report["candidates"][0]["effect"] == "damper_asymmetry"
    assert all({"effect", "parameters", "gap_after"} <= set(c) for c in report["candidates"])
    assert [s["effect"] for s in report["selected"]] == ["damper_asymmetry"]
    true = synthetic.EXAMPLE_EFFECT["damper_asymmetry"]
    for name, value in report["selected"][0]["parameters"].items():
        assert value == pytest.approx(true[name], rel=0.05)
    assert report["gap_after"]["overall"] < 0.3 * report["gap_before"]["overall"]
    for png in ("bands.png", "regimes.png", "windows.png"):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"
    assert "damper_asymmetry" in (out / "report.md").read_text()
    vehicle = load_vehicle(out / "augmented.yaml")
    assert vehicle.effects.damper_asymmetry is not None
    vehicle.build()
    assert "selected:    damper_asymmetry" in capsys.readouterr().out


def test_bad_log_exits_2_and_writes_nothing(tmp_path, capsys):
    for name in ("example_fit.csv", "example_fit.json"):
        shutil.copy(EXAMPLES / name, tmp_path / name)
    bad = tmp_path / "example_fit.csv"
    lines = bad.read_text().splitlines()
    lines[40] = ",".join([*lines[40].split(",")[:-1], "nan"])
    bad.write_text("\n".join(lines) + "\n")
    out = tmp_path / "never"
    code = main(["diagnose", "--fit", str(bad), "--holdout", str(EXAMPLES / "example_holdout.csv"),
                 "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2
    assert "suspension-gym diagnose: error:" in err and "'susp_defl', row 40" in err
    assert not out.exists()


def test_benchmark_cli_small(tmp_path, capsys):
    out = tmp_path / "bench"
    code = main(["diagnose-benchmark", "--family", "catalogue", "--cases", "2", "--duration", "6",
                 "--out", str(out), "--no-progress", "--candidates", "damping_error,tire_stiffness_error"])
    assert code == 0
    data = json.loads((out / "benchmark.json").read_text())
    assert data["summary"]["cases"] == 2 and data["cases"][0]["hidden"] == []
    assert data["cases"][1]["hidden"] == ["damping_error"]
    assert data["confusion"]["none"]["none"] + sum(data["confusion"]["none"].values()) >= 1
    assert (out / "confusion.png").exists() and (out / "benchmark.md").exists()
    assert "hidden \\ selected" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["diagnose", "--fit", str(EXAMPLES / "example_fit.csv"), "--holdout",
      str(EXAMPLES / "example_holdout.csv"), "--workers", "0"], "--workers must be at least 1"),
    (["diagnose-benchmark", "--fit-workers", "0"], "--fit-workers must be at least 1"),
    (["diagnose-benchmark", "--family", "catalogue", "--fit-workers", "2"], "independent family only"),
])
def test_worker_counts_are_usage_errors(tmp_path, capsys, argv, message):
    out = tmp_path / "never"
    assert main([*argv, "--out", str(out), "--no-progress"]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()
