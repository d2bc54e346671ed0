"""One trial of a sweep, run inside a Ray worker: a normal run directory and flat metrics.

A ``train`` trial is a ``suspension-gym train`` run directory (config.json, model.zip,
evaluations.json, checkpoints/, ...; see :mod:`.training`), continued from its newest
checkpoint when a killed sweep is restarted; with an ``evaluate`` block the trained agent
is then evaluated on a scenario suite into ``evaluation/`` beside it. An ``evaluate``
trial is a ``suspension-gym evaluate`` output directory (results.json, results.md), a
``diagnose-benchmark`` trial a ``suspension-gym diagnose-benchmark`` one (benchmark.json,
benchmark.md, confusion.png).

Metrics are flat ``{name: float}``: a train trial's last periodic evaluation (``reward``,
``improvement``, ``a_w_rms``, ...) and run log (``timesteps``, ``wall_time_s``); evaluation
results as ``<policy>:<metric>``, the mean over the evaluated scenarios (the trained agent
of a train trial is called ``agent``); a diagnosis benchmark's numeric summary figures.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

DEFAULT_ENV = "suspension_gym/QuarterCar-v0"


def run_trial(kind: str, settings: Mapping[str, Any], trial_dir: str, label: str = "") -> dict[str, Any]:
    """Run one trial into ``trial_dir``; returns ``{"metrics": ..., "wall_time_s": ...}``."""
    t0 = time.time()
    out = Path(trial_dir)
    out.mkdir(parents=True, exist_ok=True)
    runners = {"train": _train, "evaluate": _evaluate, "diagnose-benchmark": _diagnose_benchmark}
    metrics = runners[kind](dict(settings), out, label)
    clean = {k: float(v) for k, v in metrics.items()
             if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(float(v))}
    return {"metrics": clean, "wall_time_s": time.time() - t0}


def _resumable(run_dir: Path) -> bool:
    from .learned import CONFIG_FILE, MODEL_FILE

    if not (run_dir / CONFIG_FILE).is_file():
        return False
    return (run_dir / MODEL_FILE).is_file() or any((run_dir / "checkpoints").glob("model_*.zip"))


def _train(s: dict[str, Any], run_dir: Path, label: str) -> dict[str, Any]:
    from .envtools import merge_kwargs
    from .hyperparams import validate
    from .learned import CONFIG_FILE
    from .training import Trainer, resolve_config

    command = f"suspension-gym sweep {label}".strip()
    if _resumable(run_dir):
        cfg = json.loads((run_dir / CONFIG_FILE).read_text())
        trainer = Trainer(cfg["algo"], cfg["hyperparams"], run_dir, cfg["seed"], command=command,
                          progress=False)
        trainer.setup(resume=True)
    else:
        algo, env_id = s.get("algo", "ppo"), s.get("env", DEFAULT_ENV)
        overrides = dict(s.get("hyperparams") or {})
        if s.get("timesteps") is not None:
            overrides["n_timesteps"] = int(s["timesteps"])
        hp = resolve_config(algo, env_id, s.get("config"), s.get("experiment"), overrides)
        if s.get("env_kwargs"):
            hp = validate(algo, {**hp, "env_kwargs": merge_kwargs(hp.get("env_kwargs"), s["env_kwargs"])},
                          "sweep trial")
        trainer = Trainer(algo, hp, run_dir, int(s.get("seed", 0)), command=command, progress=False)
        trainer.setup()
    status = trainer.learn()
    if status != "finished":
        raise RuntimeError(f"training in {run_dir} was {status}")
    evals = run_dir / "evaluations.json"  # the evaluation callback's history, also after a resume
    history = json.loads(evals.read_text())["evaluations"] if evals.is_file() else []
    metrics: dict[str, Any] = dict(history[-1]) if history else {}
    log = json.loads((run_dir / "train_log.json").read_text())
    metrics.update(timesteps=log.get("timesteps"), wall_time_s=log.get("wall_time_s"))
    block = s.get("evaluate")
    if block:
        from .learned import load_agent

        ev = dict(block)
        agent = load_agent(run_dir, name="agent")
        results = _run_evaluation(trainer.env_id, ev, run_dir / "evaluation", trainer.env_kwargs, [agent])
        metrics.update(evaluation_metrics(results))
    return metrics


def _run_evaluation(env_id: str, s: Mapping[str, Any], out: Path, env_kwargs: Mapping[str, Any] | None,
                    extra: list | None = None) -> dict[str, Any]:
    from .evaluate_cmd import run_evaluation

    policies = s.get("policies", "passive" if extra else "passive,lqr")
    if isinstance(policies, list):
        policies = ",".join(policies)
    scenarios = s.get("scenarios")
    if isinstance(scenarios, list):
        scenarios = ",".join(scenarios)
    return run_evaluation(env_id, policies, str(out), s.get("suite"), scenarios, s.get("seeds"),
                          dict(env_kwargs or {}), sweep=bool(s.get("damping_sweep", False)), plots=False,
                          progress=False, extra_policies=extra)


def evaluation_metrics(results: Mapping[str, Any]) -> dict[str, float]:
    """``<policy>:<metric>``: the metric's mean over seeds, averaged over the scenarios."""
    out = {}
    for policy, by_scenario in results["summary"].items():
        per_metric: dict[str, list[float]] = {}
        for stats in by_scenario.values():
            for metric, s in stats.items():
                per_metric.setdefault(metric, []).append(s["mean"])
        for metric, values in per_metric.items():
            finite = [v for v in values if math.isfinite(v)]
            if finite:
                out[f"{policy}:{metric}"] = sum(finite) / len(finite)
    return out


def _evaluate(s: dict[str, Any], out: Path, label: str) -> dict[str, Any]:
    return evaluation_metrics(_run_evaluation(s.get("env", DEFAULT_ENV), s, out, s.get("env_kwargs")))


def _diagnose_benchmark(s: dict[str, Any], out: Path, label: str) -> dict[str, Any]:
    from ..envs.config import load_vehicle
    from ..envs.diagnosis.benchmark import run_benchmark
    from ..envs.diagnosis.benchmark_report import write_benchmark

    cands = s.get("candidates")
    if isinstance(cands, str):
        cands = tuple(c.strip() for c in cands.split(",") if c.strip())
    settings = {"cases": int(s.get("cases", 26)), "seed": int(s.get("seed", 0)),
                "duration": float(s.get("duration", 40.0)), "rate": float(s.get("rate", 200.0)),
                "vehicle": s.get("vehicle", "carsim_class_a_quarter_car")}
    results, summary = run_benchmark(settings["cases"], settings["seed"], load_vehicle(settings["vehicle"]),
                                     duration=settings["duration"], dt=1.0 / settings["rate"],
                                     progress=False, candidates=tuple(cands) if cands else None)
    write_benchmark(results, summary, out, settings=settings)
    return summary
