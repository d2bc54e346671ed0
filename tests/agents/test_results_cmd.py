"""``suspension-gym results``: every part in order into one folder, indexed; failures reported."""

import json

import pytest

from suspension_gym.agents import results_cmd
from suspension_gym.agents.catalog import models_dir
from suspension_gym.agents.cli import main


def _fake_parts(monkeypatch, fail=()):
    """Parts that record their arguments and write one file each instead of their work."""
    calls = []

    def run_part(part, argv):
        calls.append((part, argv))
        out = argv[argv.index("--out") + 1]
        from pathlib import Path

        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / f"{part}.md").write_text(part)
        if part in fail:
            raise RuntimeError(f"{part} broke")
        return 0

    monkeypatch.setattr(results_cmd, "_run_part", run_part)
    return calls


def test_every_part_runs_in_order_and_is_indexed(tmp_path, monkeypatch, capsys):
    calls = _fake_parts(monkeypatch)
    assert main(["results", "--out", str(tmp_path), "--test-episodes", "8"]) == 0
    assert [p for p, _ in calls] == list(results_cmd.PARTS)
    argv = dict(calls)
    assert argv["agents"][argv["agents"].index("--test-episodes") + 1] == "8"
    assert "--train" not in argv["agents"]
    shipped = models_dir() / "QuarterCarPreview-v0" / "preview_comfort_fused"
    assert argv["preview_sensitivity"][-2:] == ["--agent", str(shipped)]  # the README's agent
    assert argv["limits"][-2:] == ["--agents", str(models_dir() / "QuarterCar-v0" / "limits")]
    assert (shipped / "model.zip").is_file()
    assert argv["frontier"][:1] == ["frontier"] and "0.25" in argv["frontier"]
    index = json.loads((tmp_path / "results.json").read_text())
    assert all(rec["status"] == "ok" for rec in index["parts"].values())
    assert index["parts"]["motor_mass"]["files"] == ["motor_mass/motor_mass.md"]
    md = (tmp_path / "results.md").read_text()
    assert "python -m suspension_gym.agents.limits_eval --test-episodes 8" in md
    assert md in capsys.readouterr().out


def test_a_failing_part_is_reported_and_the_others_still_run(tmp_path, monkeypatch):
    calls = _fake_parts(monkeypatch, fail=("limits",))
    assert main(["results", "--out", str(tmp_path), "--only", "motor_mass,limits,frontier"]) == 1
    assert [p for p, _ in calls] == ["frontier", "limits", "motor_mass"]  # PARTS order
    parts = json.loads((tmp_path / "results.json").read_text())["parts"]
    assert parts["limits"]["status"] == "error: RuntimeError: limits broke"
    assert "RuntimeError" in parts["limits"]["traceback"]
    assert parts["frontier"]["status"] == parts["motor_mass"]["status"] == "ok"
    # Redoing one part into the same folder keeps the others' entries.
    _fake_parts(monkeypatch)
    assert main(["results", "--out", str(tmp_path), "--only", "limits", "--test-episodes", "4"]) == 0
    parts = json.loads((tmp_path / "results.json").read_text())["parts"]
    assert list(parts) == ["frontier", "limits", "motor_mass"]
    assert parts["limits"]["status"] == "ok" and parts["limits"]["test_episodes"] == 4
    assert parts["motor_mass"]["test_episodes"] == 64
    assert "| limits | ok | shipped | 4 |" in (tmp_path / "results.md").read_text()


def test_training_scores_the_trained_agents_best_evaluations(tmp_path, monkeypatch):
    calls = _fake_parts(monkeypatch)
    run = tmp_path / "runs" / "sac_limits_s3"
    run.mkdir(parents=True)
    for name in ("model.zip", "best_model.zip"):
        (run / name).write_bytes(name.encode())
    (run / "config.json").write_text("{}")
    assert main(["results", "--out", str(tmp_path), "--train", "--seed", "3", "--only",
                 "agents,limits,preview_sensitivity", "--experiments", "limits"]) == 1
    argv = dict(calls)
    assert argv["agents"][-1] == "--train" and argv["agents"][argv["agents"].index("--only") + 1] == "limits"
    shipped = tmp_path / "models" / "QuarterCar-v0" / "limits"
    assert argv["limits"][argv["limits"].index("--agents") + 1] == str(shipped)
    assert (shipped / "model.zip").read_bytes() == b"best_model.zip"
    # No trained preview agent in the runs: that part fails with the reason, not silently.
    status = json.loads((tmp_path / "results.json").read_text())["parts"]["preview_sensitivity"]["status"]
    assert status.startswith("error: FileNotFoundError: no trained preview_comfort_fused agent")
    assert "preview_sensitivity" not in argv


@pytest.mark.parametrize("argv", [["--only", "agents,telepathy"], ["--test-episodes", "1"],
                                  ["--experiments", "quarter,telepathy"]])
def test_bad_arguments_are_usage_errors(tmp_path, argv, capsys):
    assert main(["results", "--out", str(tmp_path), *argv]) == 2
    assert "error" in capsys.readouterr().err
    assert not (tmp_path / "results.json").exists()


def test_the_frontier_part_for_real(tmp_path):
    assert main(["results", "--out", str(tmp_path), "--only", "frontier"]) == 0
    files = json.loads((tmp_path / "results.json").read_text())["parts"]["frontier"]["files"]
    assert files == ["frontier/frontier.json", "frontier/frontier.png"]
    preview = json.loads((tmp_path / "frontier" / "frontier.json").read_text())["preview"]
    assert len(preview["horizons"]) == len(results_cmd.PREVIEW_HORIZONS) + 1  # and no preview
