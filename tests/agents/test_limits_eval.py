"""The limits-task comparison (agents.limits_eval): controllers on the optimised damper, agents."""

import numpy as np
import pytest

from suspension_gym.agents import limits_eval
from suspension_gym.agents.training import TEST_SEED


@pytest.fixture
def short_task(monkeypatch):
    env_id, kw = limits_eval.task()
    # One-second episodes keep the damper's optimisation (~90 simulated episodes) fast.
    monkeypatch.setattr(limits_eval, "task", lambda: (env_id, {**kw, "episode_length": 1.0}))
    return env_id, {**kw, "episode_length": 1.0}


def test_lqr_on_the_optimised_damper_and_the_paired_differences(short_task):
    from suspension_gym.agents.catalog import make_policies
    from suspension_gym.agents.rollout import rollout

    res = limits_eval.evaluate(3, ("optimised-passive", "lqr", "lqr-optimised-passive"))
    pol = res["policies"]
    env_id, kw = short_task
    damper = make_policies("optimised-passive", env_id, kw)[0]
    # The LQR on the car with the optimised damper: the damper's env keywords under the LQR.
    lqr = make_policies("lqr", env_id, kw)[0]
    lqr.env_kwargs = {**lqr.env_kwargs, **damper.env_kwargs}
    expected = rollout(env_id, lqr, list(range(TEST_SEED, TEST_SEED + 3)), kw).reward
    np.testing.assert_allclose(pol["lqr-optimised-passive"]["episode_rewards"], expected)
    assert pol["lqr-optimised-passive"]["episode_rewards"] != pol["lqr"]["episode_rewards"]
    assert "agent:" not in " ".join(res["paired"])


def test_cli_rejects_a_directory_without_an_agent(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        limits_eval.main(["--agents", str(tmp_path), "--test-episodes", "2"])
    assert exc.value.code == 2
    assert "no trained agent" in capsys.readouterr().err


def test_shipped_limits_agent_is_the_mpc_residual_on_its_recorded_damper():
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("daqp")
    import json

    from suspension_gym.agents.catalog import task_kwargs
    from suspension_gym.agents.learned import load_agent
    from suspension_gym.agents.policy import passive_policy
    from suspension_gym.agents.rollout import rollout

    run = limits_eval.shipped_agent()
    cfg = json.loads((run / "config.json").read_text())
    env_id, kw = limits_eval.task()
    # Trained on the limits task itself (so `shipped` and the benchmarks evaluate it there).
    assert cfg["env_id"] == env_id and task_kwargs(cfg["env_kwargs"]) == kw
    agent = load_agent(run)
    assert agent.action_mode == "passive_mpc_residual" and agent.residual_scale == 0.2
    assert agent.env_kwargs["vehicle"].params.damping == cfg["base_damper"]["damping"]["damping"]
    assert agent.env_kwargs["reward"] == cfg["base_damper"]["reward"]
    short = {**kw, "episode_length": 2.0}
    seeds = [TEST_SEED]
    passive = rollout(env_id, passive_policy(), seeds, short).reward[0]
    assert rollout(env_id, agent, seeds, short).reward[0] > passive
