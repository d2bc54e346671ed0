"""``suspension-gym sweep`` end to end on a local Ray of 2 CPUs with tiny budgets."""

import json

import numpy as np
import pytest
import yaml

from suspension_gym.agents.cli import main
from suspension_gym.agents.sweep_cmd import run_sweep


def _write(tmp_path, data, name="sweep.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return str(path)


def _eval_sweep(suite, **kw):
    return {"name": "ev", "kind": "evaluate", "replicates": ["seeds"], "metrics": ["a_w_rms", "reward"],
            "base": {"policies": "passive,lqr", "suite": str(suite)},
            "parameters": {"scenarios": ["iso_C_20ms", "iso_D_20ms"], "seeds": [2, 3]}, **kw}


def test_evaluation_sweep_writes_evaluate_directories_a_summary_and_resumes(ray_local, tmp_path, tiny_suite):
    cfg = _write(tmp_path, _eval_sweep(tiny_suite))
    out = tmp_path / "out"
    lines = []
    summary = run_sweep(cfg, str(out), echo=lines.append)
    assert summary["trials_finished"] == summary["trials_total"] == 4
    trials = sorted((out / "trials").iterdir())
    assert len(trials) == 4
    for d in trials:  # each trial is a normal `evaluate` output directory
        assert {"results.json", "results.md", "trial.json"} <= {p.name for p in d.iterdir()}
    # A trial's metric is the mean over its seeds of the evaluation's own per-seed values.
    rec = json.loads((trials[1] / "trial.json").read_text())
    res = json.loads((trials[1] / "results.json").read_text())
    assert rec["params"] == {"scenarios": "iso_C_20ms", "seeds": 3}
    assert rec["metrics"]["passive:a_w_rms"] == pytest.approx(
        np.mean(res["per_seed"]["passive"]["iso_C_20ms"]["a_w_rms"]), rel=1e-12)
    # Groups average the replicates (2 and 3 seeds) of each scenario.
    assert [g["params"] for g in summary["groups"]] == [{"scenarios": "iso_C_20ms"},
                                                        {"scenarios": "iso_D_20ms"}]
    assert all(g["n"] == 2 for g in summary["groups"])
    assert set(summary["columns"]) == {"passive:a_w_rms", "lqr:a_w_rms", "passive:reward", "lqr:reward"}
    assert (out / "summary.md").read_text().count("\n| ") == 3
    assert len(list((out / "plots").glob("*.png"))) == 4

    # Killed while trial 2 ran: its marker never written, its outputs half there.
    kept = {d.name: (d / "trial.json").stat().st_mtime_ns for d in trials if d != trials[2]}
    (trials[2] / "trial.json").unlink()
    (trials[2] / "results.json").unlink()
    lines.clear()
    again = run_sweep(cfg, str(out), echo=lines.append)
    assert "3 already finished, 1 to run" in lines[0]
    assert {d.name: (d / "trial.json").stat().st_mtime_ns for d in trials if d != trials[2]} == kept
    assert (trials[2] / "results.json").is_file()
    assert again["trials_finished"] == 4
    assert again["groups"][1]["metrics"] == summary["groups"][1]["metrics"]  # same seeds, same roads

    lines.clear()
    run_sweep(cfg, str(out), echo=lines.append)  # nothing left: Ray is not even needed
    assert "4 already finished, 0 to run" in lines[0]


def test_an_edited_sweep_is_not_resumed_into_the_old_directory(ray_local, tmp_path, tiny_suite):
    out = tmp_path / "out"
    data = _eval_sweep(tiny_suite, parameters={"scenarios": ["iso_C_20ms"], "seeds": [1]})
    run_sweep(_write(tmp_path, data), str(out), echo=lambda _: None)
    data["base"]["policies"] = "passive"  # same trial names, other settings
    with pytest.raises(ValueError, match="holds another sweep"):
        run_sweep(_write(tmp_path, data, "edited.yaml"), str(out), echo=lambda _: None)


def test_a_failing_trial_is_recorded_and_the_others_finish(ray_local, tmp_path, tiny_suite):
    data = _eval_sweep(tiny_suite, parameters={"scenarios": ["iso_C_20ms", "no_such_road"], "seeds": [1]})
    summary = run_sweep(_write(tmp_path, data), str(tmp_path / "out"), echo=lambda _: None)
    assert summary["trials_finished"] == 1
    [failed] = summary["trials_failed"]
    assert failed["name"].startswith("t1_") and "no_such_road" in failed["error"]
    rec = json.loads((tmp_path / "out" / "trials" / failed["name"] / "trial.json").read_text())
    assert rec["status"] == "failed"


def test_training_sweep_trials_are_run_directories(ray_local, tmp_path):
    data = {"name": "tr", "kind": "train", "metrics": ["reward", "improvement", "timesteps"],
            "base": {"algo": "ppo", "timesteps": 64, "env_kwargs": {"episode_length": 0.3},
                     "hyperparams": {"n_envs": 2, "n_steps": 32, "batch_size": 32, "n_epochs": 1,
                                     "eval_freq": 10_000, "eval_episodes": 1,
                                     "policy_kwargs": {"net_arch": [8]}}},
            "parameters": {"seed": [0, 1]}}
    summary = run_sweep(_write(tmp_path, data), str(tmp_path / "out"), echo=lambda _: None, plots=False)
    assert summary["trials_finished"] == 2, summary["trials_failed"]
    [group] = summary["groups"]
    assert group["n"] == 2 and group["metrics"]["timesteps"]["mean"] == 64
    for name in group["trials"]:
        run = tmp_path / "out" / "trials" / name
        files = {p.name for p in run.iterdir()}
        assert {"config.json", "model.zip", "evaluations.json", "train_log.json"} <= files
        evals = json.loads((run / "evaluations.json").read_text())["evaluations"]
        rec = json.loads((run / "trial.json").read_text())
        assert rec["metrics"]["reward"] == evals[-1]["reward"]
        assert json.loads((run / "config.json").read_text())["seed"] == rec["params"]["seed"]


def test_cli_dry_run_and_usage_errors(tmp_path, tiny_suite, capsys):
    cfg = _write(tmp_path, _eval_sweep(tiny_suite))
    assert main(["sweep", cfg, "--dry-run"]) == 0
    assert capsys.readouterr().out.count("\n") == 4
    bad = _write(tmp_path, {"kind": "fit"}, "bad.yaml")
    assert main(["sweep", bad, "--out", str(tmp_path / "o")]) == 2
    assert "kind must be one of" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
