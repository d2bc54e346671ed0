"""The shipped comfort-weighted preview agents: their tasks, and a short seeded evaluation."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from suspension_gym.agents import benchmarks
from suspension_gym.agents.catalog import models_dir, shipped_for_task, task_kwargs
from suspension_gym.agents.hyperparams import load_hyperparams
from suspension_gym.agents.rollout import rollout
from suspension_gym.agents.training import TEST_SEED

ENV = "suspension_gym/QuarterCarPreview-v0"
# name -> (largest a_w, largest tyre-load ratio, each relative to passive, on six test roads).
# On 64 held-out episodes passive a_w is 29 % above the default task's reward-optimal
# damper's, whose tyre-load ratio is 1.07 x passive's; preview_comfort: a_w 29 % below that
# damper's (0.55 of passive), tyre load 1.07 x passive's (0.56 and 1.08 on these six);
# preview_comfort_ideal: 38 % below (0.48), 0.91 x; preview_comfort_residual (noisy-preview
# itself, below): 39 % below (0.47), 1.03 x; preview_comfort_fused (plain SAC reading the
# filtered, realigned preview): 37 % below (0.49 on these six), 0.90 x.
AGENTS = {"preview_comfort": (0.6, 1.15), "preview_comfort_ideal": (0.53, 1.0),
          "preview_comfort_residual": (0.52, 1.1), "preview_comfort_fused": (0.53, 1.0)}


def _run(name):
    return models_dir() / "QuarterCarPreview-v0" / name


def _task(name) -> dict:
    return task_kwargs(json.loads((_run(name) / "config.json").read_text())["env_kwargs"])


@pytest.mark.parametrize("name", AGENTS)
def test_it_is_trained_on_its_config_entry_and_not_used_on_the_defaults(name):
    hp = load_hyperparams("sac", benchmarks.EXPERIMENTS[name])
    assert hp["env"] == ENV and _task(name) == task_kwargs(hp["env_kwargs"])
    assert _task(name)["reward"] == {"road_holding": 0.1, "effort": 0.3}
    assert ("preview_sensor" in _task(name)) == name.endswith("ideal")
    assert _run(name) not in shipped_for_task(ENV)[0]  # the default task's reward is another one
    assert _run(name) in shipped_for_task(ENV, _task(name))[0]


@pytest.mark.slow
@pytest.mark.parametrize("name", AGENTS)
def test_it_beats_passive_and_cuts_a_w_on_held_out_roads(name):
    pytest.importorskip("stable_baselines3")
    from suspension_gym.agents.learned import load_agent
    from suspension_gym.agents.policy import passive_policy

    seeds = list(range(TEST_SEED, TEST_SEED + 6))
    kwargs = _task(name)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        agent = rollout(ENV, load_agent(_run(name)), seeds, kwargs)
        passive = rollout(ENV, passive_policy(), seeds, kwargs)
    assert np.all(agent.reward > passive.reward)
    a_w, tyre = (np.mean(agent.metrics[k]) / np.mean(passive.metrics[k])
                 for k in ("a_w_rms", "tire_load_ratio_rms"))
    assert a_w < AGENTS[name][0] and tyre < AGENTS[name][1]


def test_the_shipped_residual_is_noisy_preview_on_its_observations():
    """The residual's best evaluation came before its first actor update (README): its output
    is zero, so on every observation it acts as its base, the sensor's best memoryless gain."""
    pytest.importorskip("stable_baselines3")
    from suspension_gym.agents.envtools import make_env
    from suspension_gym.agents.learned import load_agent
    from suspension_gym.agents.preview_noise import NoisyPreviewPolicy

    agent = load_agent(_run("preview_comfort_residual"))
    assert agent.action_mode == "noisy_preview_residual" and agent.residual_scale == 0.03
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        env = make_env(ENV, 4, **agent.env_kwargs)
    obs, _ = env.reset(seed=TEST_SEED)
    for _ in range(50):
        obs, *_ = env.step(np.zeros((4, 1), dtype=np.float32))
    agent.reset(env)
    base = NoisyPreviewPolicy()
    base.reset(env)
    np.testing.assert_array_equal(agent.model.predict(agent.normalize(obs), deterministic=True)[0], 0.0)
    np.testing.assert_array_equal(agent.act(obs), base.act(obs))


def test_the_fused_agent_reads_the_filtered_preview_and_needs_it():
    """The same network fed the raw sensor (its observation head switched off) loses half its
    reward: what it learnt is a controller for the filtered, realigned preview."""
    pytest.importorskip("stable_baselines3")
    from suspension_gym.agents.learned import load_agent

    agent = load_agent(_run("preview_comfort_fused"))
    assert agent.observation == "fused_preview" and agent.action_mode == "absolute"
    seeds = list(range(TEST_SEED, TEST_SEED + 6))
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        fused = rollout(ENV, agent, seeds, _task("preview_comfort_fused"))
        agent.observation = "raw"
        raw = rollout(ENV, agent, seeds, _task("preview_comfort_fused"))
    assert np.mean(fused.reward) > 1.5 * np.mean(raw.reward)  # rewards are negative: -203 vs -407
