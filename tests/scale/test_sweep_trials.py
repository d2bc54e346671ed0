"""A training trial continues from its newest checkpoint when the sweep is restarted."""

import json

from suspension_gym.agents.sweep_trials import run_trial

SETTINGS = {"algo": "ppo", "timesteps": 128, "seed": 3, "env_kwargs": {"episode_length": 0.3},
            "hyperparams": {"n_envs": 2, "n_steps": 32, "batch_size": 32, "n_epochs": 1, "eval_freq": 0,
                            "checkpoint_freq": 64, "policy_kwargs": {"net_arch": [8]}}}


def test_a_killed_training_trial_resumes_from_its_checkpoint(tmp_path):
    run = tmp_path / "t0"
    run_trial("train", SETTINGS, str(run))
    log = json.loads((run / "train_log.json").read_text())
    assert log["status"] == "finished" and log["timesteps"] == 128
    # Killed after the checkpoint at 64 steps: the later files never written.
    for name in ("model.zip", "vecnormalize.pkl", "checkpoints/model_128.zip",
                 "checkpoints/vecnormalize_128.pkl"):
        (run / name).unlink()
    (run / "train_log.json").unlink()
    first = (run / "checkpoints" / "model_64.zip").stat().st_mtime_ns
    result = run_trial("train", SETTINGS, str(run))
    log = json.loads((run / "train_log.json").read_text())
    assert log["status"] == "finished"
    assert log["timesteps"] == 128 == result["metrics"]["timesteps"]  # 64 resumed + 64, not 128 + 128
    assert (run / "model.zip").is_file()
    # Continued from step 64: a fresh start would have written the 64-step checkpoint again.
    assert (run / "checkpoints" / "model_64.zip").stat().st_mtime_ns == first
    assert (run / "checkpoints" / "model_128.zip").is_file()
    assert json.loads((run / "config.json").read_text())["seed"] == 3


def test_a_diagnosis_trial_passes_its_settings_and_keeps_numeric_summary_figures(tmp_path, monkeypatch):
    from suspension_gym.envs.diagnosis import benchmark, benchmark_report

    seen = {}

    def fake_run(n_cases, seed, nominal, duration, dt, progress, candidates):
        seen.update(n_cases=n_cases, seed=seed, model=nominal.model, duration=duration, dt=dt,
                    candidates=candidates)
        return [{"case": 0}], {"cases": n_cases, "exact_set_accuracy": 0.5, "median_shrink_correct": None}

    monkeypatch.setattr(benchmark, "run_benchmark", fake_run)
    monkeypatch.setattr(benchmark_report, "write_benchmark",
                        lambda results, summary, out, settings: seen.update(out=out, settings=settings))
    result = run_trial("diagnose-benchmark", {"cases": 3, "seed": 4, "duration": 10.0, "rate": 50.0,
                                              "candidates": "bump_stop, coulomb_friction"}, str(tmp_path))
    assert seen["n_cases"] == 3 and seen["seed"] == 4 and seen["duration"] == 10.0 and seen["dt"] == 0.02
    assert seen["model"] == "quarter_car" and seen["candidates"] == ("bump_stop", "coulomb_friction")
    assert seen["out"] == tmp_path and seen["settings"]["rate"] == 50.0
    assert result["metrics"] == {"cases": 3.0, "exact_set_accuracy": 0.5}  # None dropped
