"""Environment throughput benchmark (``suspension-gym bench`` env part).

Measures, in one process and one run, the steps per second of each single environment
(through :func:`gymnasium.make`, wrappers included) and the env-steps per second of its native
vector environment at several batch sizes, next to Gymnasium's ``CartPole-v1`` and CartPole's
own native vector environment, and prints the ratios. Actions are random, drawn before the
timing; each timed run lasts at least ``min_time`` seconds and at least ``min_episodes``
episodes of the suspension env, so the autoresets (new roads) are part of the rate.
Construction and the first reset are timed separately.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from typing import Any

import numpy as np

DEFAULT_ENVS = ("suspension_gym/QuarterCar-v0", "suspension_gym/HalfCar-v0")
DEFAULT_SIZES = (1, 64, 1024, 4096)
TARGETS = {"single_vs_cartpole": 0.3,
           "suspension_gym/QuarterCar-v0": 5e6, "suspension_gym/HalfCar-v0": 1e6}
"""Issue 3 targets: single-env rate >= 0.3 x CartPole-v1's; native vector env at N = 4096."""


def _actions(space, n: int, seed: int = 0) -> list:
    space.seed(seed)
    return [space.sample() for _ in range(n)]


def _time_single(env_id: str, min_time: float, min_steps: int) -> dict[str, float]:
    import gymnasium as gym

    t0 = time.perf_counter()
    env = gym.make(env_id)
    env.reset(seed=0)
    setup = time.perf_counter() - t0
    actions = _actions(env.action_space, 1024)
    steps, t0, c0 = 0, time.perf_counter(), time.process_time()
    while True:
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        steps += len(actions)
        elapsed = time.perf_counter() - t0
        if elapsed >= min_time and steps >= min_steps:
            break
    cpu = time.process_time() - c0
    env.close()
    return {"steps_per_s": steps / elapsed, "steps_per_cpu_s": steps / cpu, "steps": steps,
            "seconds": elapsed, "cpu_seconds": cpu, "setup_s": setup}


def _time_vector(env_id: str, n: int, min_time: float, min_steps: int) -> dict[str, float]:
    import gymnasium as gym

    t0 = time.perf_counter()
    envs = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    envs.reset(seed=0)
    setup = time.perf_counter() - t0
    actions = _actions(envs.action_space, 16)
    steps, t0, c0 = 0, time.perf_counter(), time.process_time()
    while True:
        for a in actions:
            envs.step(a)
        steps += len(actions)
        elapsed = time.perf_counter() - t0
        if elapsed >= min_time and steps >= min_steps:
            break
    cpu = time.process_time() - c0
    envs.close()
    return {"env_steps_per_s": n * steps / elapsed, "env_steps_per_cpu_s": n * steps / cpu,
            "steps": steps, "seconds": elapsed, "cpu_seconds": cpu, "setup_s": setup}


def run_env_benchmark(env_ids=DEFAULT_ENVS, sizes=DEFAULT_SIZES, min_time: float = 2.0,
                      min_episodes: float = 1.2, reference: str = "CartPole-v1",
                      quick: bool = False) -> dict[str, Any]:
    """Throughput of the suspension envs next to ``reference``, as a JSON-ready dict.

    The result holds ``single``, ``vector`` and ``ratios`` by env id and batch size,
    ``targets`` (issue 3's, passed or not), ``machine`` and ``table`` (:func:`format_table`).

    Parameters
    ----------
    env_ids : sequence of str
        Registered suspension env ids.
    sizes : sequence of int
        Batch sizes of the native vector envs.
    min_time : float
        Minimum duration of each timed run [s].
    min_episodes : float
        Minimum episodes (of the suspension env's registered length) per timed run, so that
        resets are included; CartPole episodes are short anyway.
    quick : bool
        A smoke run: 0.2 s per case, batch sizes up to 64, no minimum episode count.
    """
    import gymnasium as gym

    if quick:
        min_time, min_episodes = min(min_time, 0.2), 0.0
        sizes = tuple(n for n in sizes if n <= 64) or (1,)

    import suspension_gym  # noqa: F401  (registers the ids)

    result: dict[str, Any] = {
        "machine": {"platform": platform.platform(), "python": platform.python_version(),
                    "numpy": np.__version__, "gymnasium": gym.__version__, "cpus": os.cpu_count(),
                    "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None},
        "min_time_s": min_time, "reference": reference, "single": {}, "vector": {}, "ratios": {},
    }
    ref_single = _time_single(reference, min_time, 0)
    result["single"][reference] = ref_single
    ref_vector = {n: _time_vector(reference, n, min_time, 0) for n in sizes}
    result["vector"][reference] = {str(n): v for n, v in ref_vector.items()}
    for env_id in env_ids:
        episode = gym.spec(env_id).max_episode_steps or 1000
        steps = math.ceil(min_episodes * episode)
        single = _time_single(env_id, min_time, steps)
        result["single"][env_id] = single
        vec = {n: _time_vector(env_id, n, min_time, steps) for n in sizes}
        result["vector"][env_id] = {str(n): v for n, v in vec.items()}
        result["ratios"][env_id] = {
            "single": single["steps_per_s"] / ref_single["steps_per_s"],
            **{str(n): vec[n]["env_steps_per_s"] / ref_vector[n]["env_steps_per_s"] for n in sizes},
        }
    result["targets"] = _targets(result, sizes)
    result["table"] = format_table(result)
    return result


def _targets(result: dict[str, Any], sizes) -> dict[str, Any]:
    out = {}
    for env_id, ratios in result["ratios"].items():
        out[f"{env_id} single >= {TARGETS['single_vs_cartpole']} x {result['reference']}"] = (
            ratios["single"] >= TARGETS["single_vs_cartpole"])
        if env_id in TARGETS and 4096 in sizes:
            rate = result["vector"][env_id]["4096"]["env_steps_per_s"]
            out[f"{env_id} N=4096 >= {TARGETS[env_id]:.0e} env-steps/s"] = rate >= TARGETS[env_id]
    return out


def format_table(result: dict[str, Any]) -> str:
    """Plain-text table of a :func:`run_env_benchmark` result."""
    ref = result["reference"]
    sizes = list(result["vector"][ref])
    head = f"{'environment':34s} {'single [steps/s]':>18s} " + " ".join(f"{'N=' + s:>14s}" for s in sizes)
    lines = [head, "-" * len(head)]
    for env_id in result["single"]:
        single = result["single"][env_id]["steps_per_s"]
        row = f"{env_id:34s} {single:18,.0f} " + " ".join(
            f"{result['vector'][env_id][s]['env_steps_per_s']:14,.0f}" for s in sizes)
        lines.append(row)
        if env_id in result["ratios"]:
            r = result["ratios"][env_id]
            ratios = " ".join(f"{r[s]:14.2f}" for s in sizes)
            lines.append(f"{'  x ' + ref:34s} {r['single']:18.2f} {ratios}")
    lines.append("")
    lines += [f"[{'PASS' if ok else 'FAIL'}] {name}" for name, ok in result["targets"].items()]
    load = result["machine"].get("load_average")
    if load:
        lines.append(f"load average at the start: {load[0]:.2f} on {result['machine']['cpus']} CPUs; "
                     "rates per CPU-second (what an idle machine would give):")
        for env_id in result["single"]:
            single = result["single"][env_id]["steps_per_cpu_s"]
            vec = result["vector"][env_id]
            lines.append(f"  {env_id:32s} {single:18,.0f} " + " ".join(
                f"{vec[s]['env_steps_per_cpu_s']:14,.0f}" for s in sizes))
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--envs", nargs="+", default=list(DEFAULT_ENVS), help="env ids to time")
    parser.add_argument("--sizes", nargs="+", type=int, default=list(DEFAULT_SIZES),
                        help="native vector env sizes")
    parser.add_argument("--min-time", type=float, default=2.0, help="seconds per timed run")
    parser.add_argument("--quick", action="store_true", help="smoke run (0.2 s per case, N <= 64)")
    parser.add_argument("--json", metavar="PATH", help="also write the result as JSON")


def run(args: argparse.Namespace) -> int:
    result = run_env_benchmark(args.envs, args.sizes, min_time=args.min_time, quick=args.quick)
    print(result["table"])
    if args.json:
        tmp = f"{args.json}.tmp"  # written whole, then renamed
        with open(tmp, "w") as fh:
            json.dump(result, fh, indent=2)
        os.replace(tmp, args.json)
    return 0
