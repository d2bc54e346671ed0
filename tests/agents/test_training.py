"""Training pipeline: run directory, loading back, resume, Ctrl-C, hyperparameter files."""

import json

import numpy as np
import pytest

from suspension_gym.agents.hyperparams import ALGOS, available, load_hyperparams, validate
from suspension_gym.agents.learned import load_agent
from suspension_gym.agents.rollout import rollout
from suspension_gym.agents.training import Trainer, resolve_config

ENV = "suspension_gym/QuarterCar-v0"


def _tiny(algo="sac", **extra):
    hp = resolve_config(algo, ENV, overrides={"n_timesteps": 400, "n_envs": 2})
    hp.update({"eval_freq": 200, "eval_episodes": 2, "checkpoint_freq": 200, **extra})
    if algo != "ppo":
        hp.update({"learning_starts": 100, "buffer_size": 2000, "batch_size": 32})
    else:
        hp.update({"n_steps": 64, "batch_size": 32, "n_epochs": 1})
    return hp


@pytest.mark.parametrize("algo", ALGOS)
def test_shipped_hyperparameters_validate(algo):
    keys = available(algo)
    assert ENV in keys
    for key in keys:
        hp = load_hyperparams(algo, key)
        assert hp["env"].startswith("suspension_gym/")


@pytest.mark.parametrize("algo", ALGOS)
def test_in_wheel_hyperparameters_build_their_training_and_evaluation_envs(algo):
    from suspension_gym.agents.envtools import make_env, merge_kwargs

    env_id = "suspension_gym/InWheelQuarterCar-v0"
    hp = load_hyperparams(algo, env_id)
    assert hp["env"] == env_id
    for kwargs in (hp["env_kwargs"], merge_kwargs(hp["env_kwargs"], hp.get("train_env_kwargs"))):
        env = make_env(env_id, 2, **kwargs)
        obs, _ = env.reset(seed=0)
        names = env.observation_names
        # Full state: the motor and both rubber-mount branches are observed (what the LQR uses).
        assert {"x_motor", "x_motor_rate", "x_lower_mount_branch_deflection", "road"} <= set(names)
        assert obs.shape == (2, len(names)) and np.all(np.isfinite(obs))
        env.step(np.zeros((2, 1), dtype=np.float32))
        env.close()


def test_unknown_hyperparameter_is_rejected():
    with pytest.raises(ValueError, match="learnin_rate"):
        validate("sac", {"learnin_rate": 1e-3})
    with pytest.raises(ValueError, match="no hyperparameters"):
        load_hyperparams("sac", "suspension_gym/Nope-v0")


def test_train_writes_a_run_that_loads_and_resumes(tmp_path):
    run = tmp_path / "run"
    trainer = Trainer("sac", _tiny(), run, seed=3, command="test", progress=False)
    trainer.setup()
    assert trainer.learn() == "finished"
    for name in ("model.zip", "vecnormalize.pkl", "obs_stats.json", "config.json", "command.txt",
                 "evaluations.json", "train_log.json", "best_model.zip"):
        assert (run / name).is_file(), name
    assert list((run / "checkpoints").glob("model_*.zip"))
    assert list((run / "tb").iterdir())
    evals = json.loads((run / "evaluations.json").read_text())["evaluations"]
    assert evals[-1]["timesteps"] == 400 and "improvement" in evals[-1]
    agent = load_agent(run)
    res = rollout(ENV, agent, [1, 2])
    assert np.all(np.isfinite(res.reward))
    # Resume to more steps: the step counter continues, the history is kept.
    hp = json.loads((run / "config.json").read_text())["hyperparams"]
    hp["n_timesteps"] = 600
    again = Trainer("sac", hp, run, seed=3, command="test", progress=False)
    again.setup(resume=True)
    assert again.model.num_timesteps == 400
    again.learn()
    assert again.model.num_timesteps >= 600
    assert len(json.loads((run / "evaluations.json").read_text())["evaluations"]) > len(evals)


def test_ctrl_c_saves_before_exiting(tmp_path, monkeypatch):
    from suspension_gym.agents import callbacks

    def interrupt(self):
        if self.num_timesteps >= 200:
            raise KeyboardInterrupt
        return True

    monkeypatch.setattr(callbacks.CheckpointCallback, "_on_step", interrupt)
    trainer = Trainer("td3", _tiny("td3", eval_freq=0), tmp_path / "run", progress=False)
    trainer.setup()
    assert trainer.learn() == "interrupted"
    log = json.loads((tmp_path / "run" / "train_log.json").read_text())
    assert log["status"] == "interrupted" and 200 <= log["timesteps"] < 400
    assert (tmp_path / "run" / "model.zip").is_file()
    load_agent(tmp_path / "run")


def test_sigterm_saves_like_ctrl_c(tmp_path, monkeypatch):
    import os
    import signal

    from suspension_gym.agents import callbacks

    def terminate(self):
        if self.num_timesteps >= 200:
            os.kill(os.getpid(), signal.SIGTERM)
        return True

    monkeypatch.setattr(callbacks.CheckpointCallback, "_on_step", terminate)
    before = signal.getsignal(signal.SIGTERM)
    trainer = Trainer("td3", _tiny("td3", eval_freq=0), tmp_path / "run", progress=False)
    trainer.setup()
    assert trainer.learn() == "interrupted"
    assert signal.getsignal(signal.SIGTERM) is before  # the handler is restored
    log = json.loads((tmp_path / "run" / "train_log.json").read_text())
    assert log["status"] == "interrupted" and 200 <= log["timesteps"] < 400
    load_agent(tmp_path / "run")


def test_ppo_trains(tmp_path):
    trainer = Trainer("ppo", _tiny("ppo", eval_freq=0, checkpoint_freq=0), tmp_path / "run", progress=False)
    trainer.setup()
    assert trainer.learn() == "finished"
    assert load_agent(tmp_path / "run").act(np.zeros((3, 7), dtype=np.float32)).shape == (3, 1)


def test_incremental_action_agent_trains_saves_and_applies_its_head(tmp_path):
    from suspension_gym.agents.actions import action_transform
    from suspension_gym.agents.envtools import make_env

    kwargs = {"effects": {"actuator_limits": {"max_force": 1000.0, "max_rate": 20000.0}},
              "observations": ["body_acc", "susp_defl", "susp_vel", "actuator_force"]}
    hp = _tiny("sac", eval_freq=0, checkpoint_freq=0, action="increment", env_kwargs=kwargs)
    trainer = Trainer("sac", hp, tmp_path / "run", progress=False)
    trainer.setup()
    assert trainer.learn() == "finished"
    agent = load_agent(tmp_path / "run")
    assert agent.action_mode == "increment"
    env = make_env(ENV, 3, **kwargs)
    obs, _ = env.reset(seed=5)
    agent.reset(env)
    raw, _ = agent.model.predict(agent.normalize(obs), deterministic=True)
    np.testing.assert_allclose(agent.act(obs), action_transform("increment", env)(raw, obs))
    assert np.all(np.isfinite(rollout(ENV, agent, [1, 2], kwargs).reward))
    with pytest.raises(ValueError, match="action"):
        validate("sac", {"action": "relative"})


def test_normalize_until_freezes_the_observation_statistics(tmp_path):
    hp = _tiny(eval_freq=0, normalize_until=200)
    trainer = Trainer("sac", hp, tmp_path / "run", seed=3, command="test", progress=False)
    trainer.setup()
    trainer.learn()  # 400 steps
    count = json.loads((tmp_path / "run" / "obs_stats.json").read_text())["count"]
    # One sample per step and env (2 envs) until step 200, plus the first reset's two; 402
    # if the statistics kept updating.
    assert count == pytest.approx(202, abs=1e-3)
    assert trainer.venv.training is False


@pytest.mark.parametrize("burn_in", [300, None])
def test_critic_burn_in_keeps_the_actor_fixed_until_its_step(tmp_path, burn_in):
    import torch

    hp = _tiny(eval_freq=0, checkpoint_freq=0, n_timesteps=300, critic_burn_in=burn_in)
    trainer = Trainer("sac", hp, tmp_path / "run", seed=3, command="test", progress=False)
    trainer.setup()
    actor = [p.detach().clone() for p in trainer.model.actor.parameters()]
    critic = [p.detach().clone() for p in trainer.model.critic.parameters()]
    trainer.learn()  # 200 gradient-step rounds after the 100-step warm-up
    same = lambda a, b: all(torch.equal(x, y) for x, y in zip(a, b))  # noqa: E731
    assert not same(critic, trainer.model.critic.parameters())
    assert same(actor, trainer.model.actor.parameters()) == (burn_in is not None)
