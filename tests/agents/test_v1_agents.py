"""Agents shipped for the -v0 ids run on the -v1 ids (same spaces), and the demo uses -v1."""

from __future__ import annotations

import argparse
import json
import warnings

import pytest

from suspension_gym.agents import envtools
from suspension_gym.agents.catalog import models_dir, shipped_agents, trained_for
from suspension_gym.agents.demo_cmd import add_arguments

RUNS = sorted(p for p in models_dir().glob("*-v0/*") if (p / "config.json").is_file())


def _env(env_id, **kwargs):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        return envtools.make_env(env_id, **kwargs)


@pytest.mark.parametrize("run", RUNS, ids=[f"{p.parent.name}/{p.name}" for p in RUNS])
def test_shipped_agents_see_the_same_spaces_on_v1(run):
    cfg = json.loads((run / "config.json").read_text())
    v0 = cfg["env_id"]
    v1 = v0[:-3] + "-v1"
    old, new = _env(v0, **cfg.get("env_kwargs", {})), _env(v1, **cfg.get("env_kwargs", {}))
    assert new.observation_space == old.observation_space and new.action_space == old.action_space
    assert new.unwrapped.observation_names == old.unwrapped.observation_names
    assert trained_for(v0, v1) and not trained_for(v1, v0)
    assert run in shipped_agents(v1)


def test_linear_design_covers_v1_but_not_other_nonlinear_effects():
    assert envtools.linear_design(_env("suspension_gym/QuarterCar-v0"))
    assert envtools.linear_design(_env("suspension_gym/QuarterCar-v1"))
    assert envtools.linear_design(envtools.core_of(_env("suspension_gym/QuarterCar-v1")))
    stops = {"effects": {"bump_stop": {"clearance": 0.05, "stiffness": 1e5}}}
    assert not envtools.linear_design(_env("suspension_gym/QuarterCar-v1", **stops))
    assert not envtools.linear_design(_env("suspension_gym/QuarterCar-v0", effects={"tire_liftoff": {}}))


def test_demo_runs_on_v1_by_default():
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    assert parser.parse_args([]).env == "suspension_gym/QuarterCar-v1"
