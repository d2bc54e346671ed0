"""The shipped comfort-weighted preview agent: its task, and a short seeded evaluation."""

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
RUN = models_dir() / "QuarterCarPreview-v0" / "preview_comfort"


def _task() -> dict:
    return task_kwargs(json.loads((RUN / "config.json").read_text())["env_kwargs"])


def test_it_is_trained_on_its_config_entry_and_not_used_on_the_defaults():
    hp = load_hyperparams("sac", benchmarks.EXPERIMENTS["preview_comfort"])
    assert hp["env"] == ENV and _task() == task_kwargs(hp["env_kwargs"])
    assert _task()["reward"] == {"road_holding": 0.1, "effort": 0.3}
    assert RUN not in shipped_for_task(ENV)[0]  # the default task's reward is another one
    assert RUN in shipped_for_task(ENV, _task())[0]


@pytest.mark.slow
def test_it_beats_passive_and_cuts_a_w_on_held_out_roads():
    pytest.importorskip("stable_baselines3")
    from suspension_gym.agents.learned import load_agent
    from suspension_gym.agents.policy import passive_policy

    seeds = list(range(TEST_SEED, TEST_SEED + 6))
    kwargs = _task()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        agent = rollout(ENV, load_agent(RUN), seeds, kwargs)
        passive = rollout(ENV, passive_policy(), seeds, kwargs)
    assert np.all(agent.reward > passive.reward)
    # On 64 held-out episodes passive a_w is 29 % above the default task's reward-optimal
    # damper's and the agent's 29 % below it (0.55 of passive); that damper's tyre-load ratio
    # is 1.07 x passive's and the agent's 1.07 x too (0.56 and 1.08 on these six).
    a_w, tyre = (np.mean(agent.metrics[k]) / np.mean(passive.metrics[k])
                 for k in ("a_w_rms", "tire_load_ratio_rms"))
    assert a_w < 0.6 and tyre < 1.15
