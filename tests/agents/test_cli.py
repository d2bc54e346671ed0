"""The train / evaluate / demo subcommands through the package's command line."""

import json

import pytest

from suspension_gym.agents.catalog import BASELINES, make_policies, shipped_agents
from suspension_gym.agents.cli import main

ENV = "suspension_gym/QuarterCar-v0"


def test_subcommand_modules_are_wired():
    for cmd in ("train", "evaluate", "demo"):
        with pytest.raises(SystemExit) as exc:
            main([cmd, "--help"])
        assert exc.value.code == 0


def test_demo_runs_and_writes_the_table(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--seeds", "1", "--scenarios", "iso_C_20ms",
                 "--policies", "passive,lqr", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "| lqr |" in out
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["policies"][:2] == ["passive", "lqr"]


def test_evaluate_rejects_unknown_policies(tmp_path):
    assert main(["evaluate", "--policies", "passive,telepathy", "--out", str(tmp_path)]) == 2
    assert set(BASELINES) >= {"passive", "lqr", "skyhook"}


def test_shipped_agents_load_and_act():
    import numpy as np

    from suspension_gym.agents.envtools import make_env

    assert {r.name for r in shipped_agents(ENV)} >= {"quarter", "quarter_sensors", "limits"}
    for agent in make_policies("shipped", ENV):
        env = make_env(ENV, 2, **agent.env_kwargs)
        obs, _ = env.reset(seed=0)
        agent.reset(env)
        action = agent.act(obs)
        assert action.shape == (2, 1) and np.all(np.abs(action) <= 1.0)


def test_in_wheel_shipped_agent_is_used_on_its_defaults():
    import numpy as np

    from suspension_gym.agents.catalog import shipped_for_task
    from suspension_gym.agents.envtools import make_env

    env_id = "suspension_gym/InWheelQuarterCar-v0"
    runs, others = shipped_for_task(env_id)  # what demo and `evaluate --policies shipped` use
    assert [r.name for r in runs] == ["in_wheel"] and not others
    (agent,) = make_policies("shipped", env_id)
    assert agent.env_id == env_id
    env = make_env(env_id, 2, **agent.env_kwargs)
    obs, _ = env.reset(seed=0)
    agent.reset(env)
    action = agent.act(obs)
    assert action.shape == (2, 1) and np.all(np.abs(action) <= 1.0)


@pytest.mark.parametrize("command", ["evaluate", "frontier"])
def test_unknown_env_id_is_a_usage_error(command, tmp_path, capsys):
    assert main([command, "--env", "suspension_gym/Nope-v0", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown environment id 'suspension_gym/Nope-v0'" in err and "QuarterCar-v0" in err


def test_frontier_command_prints_the_gains(tmp_path, capsys):
    assert main(["frontier", "--out", str(tmp_path)]) == 0
    assert "reward_optimal_passive" in capsys.readouterr().out
    assert (tmp_path / "frontier.json").is_file() and (tmp_path / "frontier.png").is_file()
