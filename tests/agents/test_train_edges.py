"""Training edges a first user meets: budgets, defaults, resumes, the run's history, agents
evaluated on the task they were trained for."""

import json

import pytest

from suspension_gym.agents import callbacks
from suspension_gym.agents.catalog import make_policies, shipped_for_task
from suspension_gym.agents.cli import main
from suspension_gym.agents.training import Trainer, resolve_config

ENV = "suspension_gym/QuarterCar-v0"


def tiny_config(tmp_path, algo="sac", **extra):
    """A hyperparameter file with a tiny budget for ``ENV`` (for the command line)."""
    import yaml

    hp = {"n_timesteps": 200, "n_envs": 2, "eval_freq": 0, "eval_episodes": 1, "checkpoint_freq": 0,
          **extra}
    if algo == "sac":
        hp.update({"learning_starts": 50, "buffer_size": 1000, "batch_size": 16})
    path = tmp_path / f"{algo}.yaml"
    path.write_text(yaml.safe_dump({ENV: hp}))
    return path


@pytest.mark.parametrize("value", ["0", "-5", "x"])
def test_non_positive_timesteps_are_a_usage_error_and_write_nothing(value, tmp_path, capsys):
    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exc:
        main(["train", "--env", ENV, "--timesteps", value, "--out", str(out)])
    assert exc.value.code == 2
    assert "--timesteps" in capsys.readouterr().err
    assert not out.exists()


def test_zero_sub_environments_are_rejected(tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["train", "--env", ENV, "--n-envs", "0", "--out", str(tmp_path / "run")])
    assert exc.value.code == 2
    with pytest.raises(ValueError, match="n_envs must be a positive integer"):
        resolve_config("sac", ENV, overrides={"n_envs": 0})
    with pytest.raises(ValueError, match="n_timesteps must be a positive integer"):
        resolve_config("sac", ENV, overrides={"n_timesteps": -1})


def test_train_without_env_is_a_usage_error(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["train"]) == 2
    assert "--env is required" in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()


def test_help_says_the_minimum_and_the_bar_counts_the_real_steps(tmp_path, capsys):
    from suspension_gym.agents.cli import build_parser

    parser, _ = build_parser()
    with pytest.raises(SystemExit):
        parser.parse_args(["train", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "n_steps x n_envs for PPO" in text and "train_freq x n_envs for SAC/TD3" in text
    # PPO with 64 steps x 2 envs: asked 1, trains one rollout of 128, and says so.
    cfg = tiny_config(tmp_path, "ppo", n_steps=64, batch_size=32, n_epochs=1)
    out = tmp_path / "run"
    assert main(["train", "--algo", "ppo", "--env", ENV, "--config", str(cfg), "--timesteps", "1",
                 "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "128 steps to 128 (asked 1: rounded up to whole rollouts of 128)" in captured.out
    assert "128/128" in captured.err and "1/1" not in captured.err
    assert json.loads((out / "train_log.json").read_text())["timesteps"] == 128


def test_run_interrupted_after_its_last_step_resumes_to_finished(tmp_path, monkeypatch, capsys):
    cfg = tiny_config(tmp_path, eval_freq=10_000)  # the only evaluation is the final one
    out = tmp_path / "run"
    calls = []

    def interrupt_first(self):
        calls.append(self.num_timesteps)
        if len(calls) == 1:
            raise KeyboardInterrupt
        return real(self)

    real = callbacks.EvalCallback.run_now
    monkeypatch.setattr(callbacks.EvalCallback, "run_now", interrupt_first)
    args = ["--env", ENV, "--config", str(cfg), "--out", str(out), "--no-progress"]
    assert main(["train", *args]) == 130
    log = json.loads((out / "train_log.json").read_text())
    assert log == {**log, "status": "interrupted", "timesteps": 200}
    assert main(["train", "--resume", str(out), "--no-progress"]) == 0
    assert json.loads((out / "train_log.json").read_text())["status"] == "finished"
    evals = json.loads((out / "evaluations.json").read_text())["evaluations"]
    assert [e["timesteps"] for e in evals] == [200]
    assert "finished: 200 steps" in capsys.readouterr().out


def test_resume_appends_the_command_and_the_progress_log(tmp_path):
    hp = resolve_config("sac", ENV, overrides={"n_timesteps": 200, "n_envs": 2})
    hp.update({"eval_freq": 0, "checkpoint_freq": 0, "learning_starts": 50, "buffer_size": 1000,
               "batch_size": 16})
    # Short training episodes: SB3 writes a log row every 4 episodes.
    hp["train_env_kwargs"] = {**hp["train_env_kwargs"], "episode_length": 0.2}
    run = tmp_path / "run"
    first = Trainer("sac", hp, run, command="first", progress=False)
    first.setup()
    first.learn()
    rows = (run / "tb" / "progress.csv").read_text().splitlines()
    assert len(rows) >= 2
    again = Trainer("sac", {**hp, "n_timesteps": 400}, run, command="second", progress=False)
    again.setup(resume=True)
    again.learn()
    assert (run / "command.txt").read_text().splitlines() == ["first", "second"]
    after = (run / "tb" / "progress.csv").read_text().splitlines()
    assert len(after) > len(rows)
    header = after[0].split(",")
    steps = header.index("time/total_timesteps")
    # The first run's rows are kept (padded with empty columns if new keys appeared).
    assert [r.split(",")[steps] for r in after[1:len(rows)]] == [r.split(",")[steps] for r in rows[1:]]


def test_shipped_agents_of_another_task_are_skipped_with_a_message(capsys):
    same, others = shipped_for_task(ENV)
    assert "limits" in {run.name for run, _ in others} and "quarter" in {r.name for r in same}
    names = [p.name for p in make_policies("shipped", ENV)]
    err = capsys.readouterr().err
    assert "sac-limits" not in names and "sac-quarter" in names
    assert "skipping shipped agent 'limits'" in err and "--env-kwargs" in err
    # With the limits task's keywords the limits agent is the one evaluated.
    limits = dict(next(own for run, own in others if run.name == "limits"))
    names = [p.name for p in make_policies("shipped", ENV, limits)]
    assert names == ["sac-limits"]
