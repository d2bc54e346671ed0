"""Sweep configurations: a grid or random search over the settings of one kind of trial.

A sweep YAML holds::

    name: ppo-quarter-seeds        # labels the outputs
    kind: train                    # train | evaluate | diagnose-benchmark
    search: grid                   # grid (every combination) | random (num_samples draws)
    num_samples: 8                 # random search only
    seed: 0                        # random search: the draws come from default_rng(seed)
    cpus_per_trial: 1              # Ray resources of one trial
    replicates: [seed]             # parameters averaged over in the summary (default [seed])
    metrics: [reward, improvement] # summary columns (default: per kind, see DEFAULT_METRICS)
    base: {...}                    # settings shared by every trial (see TRIAL_KEYS)
    parameters:                    # swept settings; dotted names reach into mappings of base
      seed: [0, 1, 2]
      hyperparams.learning_rate: [3.0e-4, 1.0e-3]          # grid: a list of values
      # random search: a list (uniform choice) or {uniform | loguniform | randint: [low, high]}

The trial list is a pure function of the file, so re-running a sweep finds the same trials
(same names, same settings) and skips those already finished.
"""

from __future__ import annotations

import copy
import itertools
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

KINDS = ("train", "evaluate", "diagnose-benchmark")
TRIAL_KEYS: dict[str, tuple[str, ...]] = {
    "train": ("algo", "env", "experiment", "config", "seed", "timesteps", "hyperparams", "env_kwargs",
              "evaluate"),
    "evaluate": ("env", "policies", "suite", "scenarios", "seeds", "env_kwargs", "damping_sweep"),
    "diagnose-benchmark": ("cases", "seed", "duration", "rate", "vehicle", "candidates"),
}
"""Settings a trial of each kind accepts (top-level names of ``base`` and ``parameters``)."""
DEFAULT_METRICS: dict[str, tuple[str, ...]] = {
    "train": ("reward", "improvement", "a_w_rms", "tire_load_ratio_rms", "max_travel", "wall_time_s"),
    "evaluate": ("reward", "a_w_rms", "vdv", "tire_load_rms", "max_travel"),
    "diagnose-benchmark": ("exact_set_accuracy", "median_parameter_error", "seconds_median"),
}
DISTRIBUTIONS = ("uniform", "loguniform", "randint")
TOP_KEYS = {"name", "kind", "search", "num_samples", "seed", "cpus_per_trial", "replicates", "metrics",
            "base", "parameters", "description"}


@dataclass(frozen=True)
class Trial:
    """One trial: its directory name, the swept values and the full settings."""

    index: int
    name: str
    params: dict[str, Any]
    settings: dict[str, Any]


@dataclass(frozen=True)
class SweepConfig:
    """A validated sweep file (see the module docstring)."""

    name: str
    kind: str
    search: str
    base: dict[str, Any]
    parameters: dict[str, Any]
    num_samples: int = 1
    seed: int = 0
    cpus_per_trial: float = 1.0
    replicates: tuple[str, ...] = ("seed",)
    metrics: tuple[str, ...] = ()
    source: str = ""
    raw: dict[str, Any] = field(default_factory=dict, compare=False)

    def trials(self) -> list[Trial]:
        """Every trial of the sweep, in a fixed order (same file, same list)."""
        combos = _grid(self.parameters) if self.search == "grid" else _random(
            self.parameters, self.num_samples, self.seed)
        width = len(str(max(len(combos) - 1, 0)))
        out = []
        for i, params in enumerate(combos):
            settings = copy.deepcopy(self.base)
            for dotted, value in params.items():
                _set_dotted(settings, dotted, value)
            out.append(Trial(i, f"t{i:0{width}d}" + _slug(params), params, settings))
        return out

    @property
    def columns(self) -> tuple[str, ...]:
        """Summary metrics: the configured ones or the kind's defaults."""
        return self.metrics or DEFAULT_METRICS[self.kind]


def _grid(parameters: Mapping[str, Any]) -> list[dict[str, Any]]:
    names = list(parameters)
    values = [parameters[n] for n in names]
    return [dict(zip(names, combo)) for combo in itertools.product(*values)]


def _random(parameters: Mapping[str, Any], n: int, seed: int) -> list[dict[str, Any]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        params = {}
        for name, spec in parameters.items():
            params[name] = _draw(spec, rng)
        out.append(params)
    return out


def _draw(spec: Any, rng: np.random.Generator) -> Any:
    if isinstance(spec, list):
        return copy.deepcopy(spec[int(rng.integers(len(spec)))])
    (kind, (low, high)), = spec.items()
    if kind == "uniform":
        return float(rng.uniform(low, high))
    if kind == "loguniform":
        return float(math.exp(rng.uniform(math.log(low), math.log(high))))
    return int(rng.integers(low, high + 1))  # randint: both ends included


def _set_dotted(target: dict[str, Any], dotted: str, value: Any) -> None:
    *path, last = dotted.split(".")
    node = target
    for part in path:
        child = node.get(part)
        if child is None:
            child = node[part] = {}
        if not isinstance(child, dict):
            raise ValueError(f"parameter {dotted!r}: {part!r} is not a mapping in base")
        node = child
    node[last] = copy.deepcopy(value)


def _slug(params: Mapping[str, Any]) -> str:
    """``_seed=1_learning_rate=0.001``: readable, filesystem-safe, bounded in length."""
    parts = []
    for name, value in params.items():
        short = name.split(".")[-1]
        text = f"{value:.4g}" if isinstance(value, float) else str(value).split("/")[-1]
        parts.append(f"{short}={text}")
    slug = re.sub(r"[^A-Za-z0-9_=.+-]+", "-", "_".join(parts)).strip("-")
    return f"_{slug[:80]}" if slug else ""


def _check_spec(name: str, spec: Any, search: str) -> None:
    if isinstance(spec, list):
        if not spec:
            raise ValueError(f"parameters.{name}: an empty list of values")
        return
    if search == "grid":
        raise ValueError(f"parameters.{name}: a grid search needs a list of values, got {spec!r}")
    if not (isinstance(spec, Mapping) and len(spec) == 1 and next(iter(spec)) in DISTRIBUTIONS):
        raise ValueError(f"parameters.{name}: a list or one of {{{' | '.join(DISTRIBUTIONS)}: [low, high]}}, "
                         f"got {spec!r}")
    (kind, bounds), = spec.items()
    if not (isinstance(bounds, list | tuple) and len(bounds) == 2
            and all(isinstance(b, int | float) for b in bounds) and bounds[0] < bounds[1]):
        raise ValueError(f"parameters.{name}.{kind}: [low, high] with low < high, got {bounds!r}")
    if kind == "loguniform" and bounds[0] <= 0:
        raise ValueError(f"parameters.{name}.loguniform: bounds must be positive, got {bounds!r}")


def parse_sweep(data: Any, source: str = "<sweep>") -> SweepConfig:
    """Validate a loaded sweep mapping; every error names the offending field."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: a sweep file is a mapping, got {type(data).__name__}")
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        raise ValueError(f"{source}: unknown key(s) {unknown}; valid: {sorted(TOP_KEYS)}")
    kind = data.get("kind")
    if kind not in KINDS:
        raise ValueError(f"{source}: kind must be one of {list(KINDS)}, got {kind!r}")
    search = data.get("search", "grid")
    if search not in ("grid", "random"):
        raise ValueError(f"{source}: search must be grid or random, got {search!r}")
    base = dict(data.get("base") or {})
    parameters = dict(data.get("parameters") or {})
    allowed = set(TRIAL_KEYS[kind])
    for where, names in (("base", base), ("parameters", [p.split(".")[0] for p in parameters])):
        bad = sorted(set(names) - allowed)
        if bad:
            raise ValueError(f"{source}: {where} has key(s) {bad} that a {kind} trial does not take; "
                             f"valid: {sorted(allowed)}")
    for name, spec in parameters.items():
        _check_spec(name, spec, search)
    num_samples = data.get("num_samples", 1 if search == "grid" else None)
    if not (isinstance(num_samples, int) and num_samples >= 1):
        raise ValueError(f"{source}: num_samples must be a positive integer, got {num_samples!r}")
    seed = data.get("seed", 0)
    if not isinstance(seed, int):
        raise ValueError(f"{source}: seed must be an integer, got {seed!r}")
    cpus = data.get("cpus_per_trial", 1)
    if not (isinstance(cpus, int | float) and cpus > 0):
        raise ValueError(f"{source}: cpus_per_trial must be positive, got {cpus!r}")
    replicates = tuple(data.get("replicates", ["seed"]) or ())
    metrics = tuple(data.get("metrics") or ())
    if not all(isinstance(m, str) for m in (*replicates, *metrics)):
        raise ValueError(f"{source}: replicates and metrics are lists of names")
    name = str(data.get("name") or Path(source).stem)
    cfg = SweepConfig(name=name, kind=kind, search=search, base=base, parameters=parameters,
                      num_samples=num_samples, seed=seed, cpus_per_trial=float(cpus),
                      replicates=replicates, metrics=metrics, source=source, raw=dict(data))
    if not cfg.trials():
        raise ValueError(f"{source}: the sweep has no trials")
    return cfg


def load_sweep(path: str | Path) -> SweepConfig:
    """Read and validate a sweep YAML file."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no sweep file {path}")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML ({exc})") from None
    return parse_sweep(data, str(path))
