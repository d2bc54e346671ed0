"""Evaluation suites: named, seeded road scenarios shared by every policy.

A suite is a YAML file (shipped: ``configs/scenarios/standard.yaml``; its comments document
the keys). Unknown keys are rejected. Roads are built with
:func:`suspension_gym.envs.roads.road_from_spec` from a generator seeded with
``SeedSequence([seed_base, scenario index, seed])``, independent of any environment's
``np_random``, so the evaluation roads are never the training roads.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

SUITE_KEYS = ("name", "description", "seed_base", "seeds", "episode_length", "start", "scenarios")
"""Valid top-level keys of a suite file."""
SCENARIO_KEYS = ("kind", "speed", "road")
"""Valid keys of one scenario."""
KINDS = ("random", "obstacle")
ROAD_MARGIN = 10.0
"""Road beyond the distance driven [m]."""


@dataclass(frozen=True)
class Scenario:
    """One road scenario; positions of its obstacles are from the front axle's start [m]."""

    name: str
    index: int
    kind: str
    speed: float
    """Forward speed [m/s]."""
    road: Mapping[str, Any]


@dataclass(frozen=True)
class Suite:
    """A parsed suite file."""

    name: str
    description: str
    seed_base: int
    seeds: tuple[int, ...]
    episode_length: float
    """Episode duration [s]."""
    start: float
    """Front-axle start on the road [m]."""
    scenarios: tuple[Scenario, ...]

    def scenario(self, name: str) -> Scenario:
        for s in self.scenarios:
            if s.name == name:
                return s
        raise ValueError(f"no scenario {name!r}; available: {[s.name for s in self.scenarios]}")

    def rng(self, scenario: Scenario, seed: int) -> np.random.Generator:
        """The road generator of one (scenario, seed) pair."""
        return np.random.default_rng(np.random.SeedSequence([self.seed_base, scenario.index, int(seed)]))

    def road(self, scenario: Scenario, seed: int):
        """Road object of one (scenario, seed) pair, covering the whole episode."""
        from ..envs.roads import road_from_spec

        spec = copy.deepcopy(dict(scenario.road))
        spec.setdefault("length", self.start + scenario.speed * self.episode_length + ROAD_MARGIN)
        for item in spec.get("obstacles", []):
            item["position"] = float(item.get("position", 0.0)) + self.start
        return road_from_spec(spec, self.rng(scenario, seed))

    def road_config(self, scenario: Scenario, seed: int) -> dict[str, Any]:
        """The environment's ``road`` keyword for one (scenario, seed) pair."""
        return {"profile": self.road(scenario, seed), "iso_classes": (), "speed": (scenario.speed,) * 2,
                "obstacle_probability": 0.0, "start": self.start}

    def subset(self, names) -> Suite:
        """The suite restricted to the named scenarios (order kept)."""
        keep = [self.scenario(n) for n in names]
        return Suite(self.name, self.description, self.seed_base, self.seeds, self.episode_length,
                     self.start, tuple(keep))

    def with_seeds(self, seeds) -> Suite:
        return Suite(self.name, self.description, self.seed_base, tuple(int(s) for s in seeds),
                     self.episode_length, self.start, self.scenarios)


def _check(where: str, data: Mapping, valid: tuple[str, ...]) -> None:
    unknown = sorted(set(data) - set(valid))
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; valid: {list(valid)}")


def default_suite_path() -> Path:
    from ..envs.config import config_dir

    return config_dir("scenarios") / "standard.yaml"


def load_suite(path: str | os.PathLike | None = None) -> Suite:
    """Parse and validate a suite file (default: the shipped standard suite)."""
    path = Path(path) if path is not None else default_suite_path()
    if not path.is_file():
        raise FileNotFoundError(f"suite file not found: {path}")
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, Mapping):
        raise ValueError(f"{path}: a suite must be a mapping")
    _check(str(path), data, SUITE_KEYS)
    items = data.get("scenarios")
    if not isinstance(items, Mapping) or not items:
        raise ValueError(f"{path}: 'scenarios' must be a non-empty mapping of name -> scenario")
    scenarios = []
    for i, (name, sc) in enumerate(items.items()):
        where = f"{path}: scenario {name!r}"
        if not isinstance(sc, Mapping):
            raise ValueError(f"{where} must be a mapping")
        _check(where, sc, SCENARIO_KEYS)
        kind = sc.get("kind", "random")
        if kind not in KINDS:
            raise ValueError(f"{where}: kind must be one of {KINDS}, got {kind!r}")
        speed = float(sc.get("speed", 0))
        if not speed > 0:
            raise ValueError(f"{where}: speed must be positive [m/s]")
        if not isinstance(sc.get("road"), Mapping):
            raise ValueError(f"{where}: 'road' must be a road spec mapping")
        scenarios.append(Scenario(str(name), i, kind, speed, dict(sc["road"])))
    seeds = data.get("seeds", [0, 1, 2])
    if isinstance(seeds, int):
        seeds = list(range(seeds))
    suite = Suite(name=str(data.get("name", path.stem)), description=str(data.get("description", "")),
                  seed_base=int(data.get("seed_base", 0)), seeds=tuple(int(s) for s in seeds),
                  episode_length=float(data.get("episode_length", 10.0)),
                  start=float(data.get("start", 5.0)), scenarios=tuple(scenarios))
    if not suite.seeds:
        raise ValueError(f"{path}: at least one seed is needed")
    for sc in suite.scenarios:  # fail now, not half-way through an evaluation
        suite.road(sc, suite.seeds[0])
    return suite
