"""Class docstrings document every keyword, the default observation and the sections."""

from __future__ import annotations

import pytest

from suspension_gym.envs.gym.config import OPTION_NAMES
from suspension_gym.envs.gym.half_car import HalfCarEnv, HalfCarV1Env
from suspension_gym.envs.gym.quarter_car import (
    InWheelQuarterCarEnv,
    InWheelQuarterCarV1Env,
    QuarterCarEnv,
    QuarterCarV1Env,
)

SECTIONS = ("## Description", "## Action Space", "## Observation Space", "## Rewards", "## Starting State",
            "## Episode End", "## Arguments", "## Version History")


@pytest.mark.parametrize("cls", [QuarterCarEnv, InWheelQuarterCarEnv, HalfCarEnv, QuarterCarV1Env,
                                 InWheelQuarterCarV1Env, HalfCarV1Env])
def test_docstring_covers_keywords_observations_and_sections(cls):
    doc = cls.__doc__
    assert all(section in doc for section in SECTIONS)
    assert all(f"``{name}``" in doc for name in (*OPTION_NAMES, "render_mode"))
    env = cls()
    for k, (name, unit) in enumerate(zip(env.observation_names, env.observation_units)):
        assert f"| {k} | ``{name}``" in doc and unit in doc
