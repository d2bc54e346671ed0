"""Environment throughput benchmark (``suspension-gym bench --only env``).

Measures, in one process and one run, the steps per second of each single environment
(through :func:`gymnasium.make`, wrappers included) and the env-steps per second of its native
vector environment at several batch sizes, next to Gymnasium's ``CartPole-v1`` and CartPole's
own native vector environment, and prints the ratios. Actions are random, drawn before the
timing; each timed round lasts at least ``min_time`` seconds and is a whole number of the
suspension env's episodes (at least ``min_episodes``), so the autoresets (new roads) are part
of the rate in their true proportion. Construction and the first reset are timed separately.

Every case runs ``rounds`` times, interleaved with the other environments of its batch size
(CartPole-v1 first), and reports the median round: on a shared machine a burst of load
then slows one round of each environment, not one environment's whole measurement, and
the ratios compare like with like. Every round's rate is in the JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import time
from typing import Any

import numpy as np

DEFAULT_ENVS = ("suspension_gym/QuarterCar-v0", "suspension_gym/QuarterCar-v1",
                "suspension_gym/HalfCar-v0", "suspension_gym/HalfCar-v1")
"""-v1 (tyre lift-off) next to -v0: the table gives -v1's rates as a share of -v0's."""
DEFAULT_SIZES = (1, 64, 1024, 4096)
DEFAULT_ROUNDS = 3
TARGETS = {"single_vs_cartpole": 0.3,
           "suspension_gym/QuarterCar-v0": 5e6, "suspension_gym/HalfCar-v0": 1e6}
"""Throughput targets: single-env rate >= 0.3 x CartPole-v1's; native vector env [env-steps/s] at
N = 4096."""


def _actions(space, n: int, seed: int = 0) -> list:
    space.seed(seed)
    return [space.sample() for _ in range(n)]


class _Timed:
    """One environment under test: built and reset once, then timed in rounds."""

    def __init__(self, env_id: str, n: int | None) -> None:
        import gymnasium as gym

        self.n = n
        t0 = time.perf_counter()
        if n is None:
            self.env = gym.make(env_id)
        else:
            self.env = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
        self.env.reset(seed=0)
        self.setup = time.perf_counter() - t0
        self.actions = _actions(self.env.action_space, 1024 if n is None else 16)

    def run(self, min_time: float, block: int) -> tuple[int, float, float]:
        """Blocks of ``block`` steps for at least ``min_time`` s: (steps, wall s, CPU s)."""
        env, actions, steps = self.env, self.actions, 0
        t0, c0 = time.perf_counter(), time.process_time()
        while True:
            if self.n is None:
                for k in range(steps, steps + block):
                    _, _, terminated, truncated, _ = env.step(actions[k % len(actions)])
                    if terminated or truncated:
                        env.reset()
            else:
                for k in range(block):
                    env.step(actions[k % len(actions)])
            steps += block
            elapsed = time.perf_counter() - t0
            if elapsed >= min_time:
                return steps, elapsed, time.process_time() - c0

    def close(self) -> None:
        self.env.close()


def _blocks(episode: int, min_episodes: float) -> tuple[int, int]:
    """Steps per timed block of a suspension env, (single, vector): whole episodes, at least
    ``min_episodes`` of them (``episode`` steps for the single env, plus the autoreset step
    in the vector env), so that every round pays the same share of episode boundaries; 16
    steps for a smoke run (``min_episodes = 0``)."""
    if min_episodes <= 0:
        return 16, 16
    k = max(1, math.ceil(min_episodes))
    return k * episode, k * (episode + 1)


def _summary(timed: _Timed, runs: list[tuple[int, float, float]]) -> dict[str, Any]:
    """The median round's rates (per wall and per CPU second), with every round's."""
    per = 1 if timed.n is None else timed.n
    rates = [per * steps / wall for steps, wall, _ in runs]
    cpu_rates = [per * steps / cpu for steps, _, cpu in runs]
    key, cpu_key = (("steps_per_s", "steps_per_cpu_s") if timed.n is None
                    else ("env_steps_per_s", "env_steps_per_cpu_s"))
    return {key: statistics.median(rates), cpu_key: statistics.median(cpu_rates),
            "rounds": rates, "steps": sum(r[0] for r in runs), "seconds": sum(r[1] for r in runs),
            "cpu_seconds": sum(r[2] for r in runs), "setup_s": timed.setup}


def _measure(group: dict[str, int | None], rounds: int, min_time: float,
             blocks: dict[str, int]) -> dict[str, dict[str, Any]]:
    """Time the environments of one batch size (None: single envs) in interleaved rounds,
    each a whole number of blocks of steps (``blocks`` by env id, see :func:`_blocks`)."""
    timed = {env_id: _Timed(env_id, n) for env_id, n in group.items()}
    runs: dict[str, list] = {env_id: [] for env_id in group}
    try:
        for _ in range(rounds):
            for env_id, t in timed.items():
                runs[env_id].append(t.run(min_time, blocks[env_id][t.n is not None]))
    finally:
        for t in timed.values():
            t.close()
    return {env_id: _summary(timed[env_id], runs[env_id]) for env_id in group}


def run_env_benchmark(env_ids=DEFAULT_ENVS, sizes=DEFAULT_SIZES, min_time: float = 1.0,
                      min_episodes: float = 1.2, reference: str = "CartPole-v1",
                      quick: bool = False, rounds: int = DEFAULT_ROUNDS) -> dict[str, Any]:
    """Throughput of the suspension envs next to ``reference``, as a JSON-ready dict.

    The result holds ``single``, ``vector`` and ``ratios`` by env id and batch size,
    ``targets`` (:data:`TARGETS`, passed or not), ``machine`` and ``table`` (:func:`format_table`).

    Parameters
    ----------
    env_ids : sequence of str
        Registered suspension env ids.
    sizes : sequence of int
        Batch sizes of the native vector envs.
    min_time : float
        Minimum duration of each timed round [s].
    min_episodes : float
        Minimum episodes (of the suspension env's registered length) per timed round, which
        is always whole episodes, so that resets are included in their true proportion;
        CartPole episodes are short anyway.
    quick : bool
        A smoke run: 0.2 s per round, one round, batch sizes up to 64, no minimum episode
        count.
    rounds : int
        Timed rounds per case, interleaved across the environments; the median is reported.
    """
    import gymnasium as gym

    if quick:
        min_time, min_episodes, rounds = min(min_time, 0.2), 0.0, 1
        sizes = tuple(n for n in sizes if n <= 64) or (1,)
    if not (isinstance(rounds, int) and rounds >= 1):
        raise ValueError(f"rounds must be a positive integer, got {rounds!r}")

    import suspension_gym  # noqa: F401  (registers the ids)

    result: dict[str, Any] = {
        "machine": {"platform": platform.platform(), "python": platform.python_version(),
                    "numpy": np.__version__, "gymnasium": gym.__version__, "cpus": os.cpu_count(),
                    "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None},
        "min_time_s": min_time, "rounds": rounds, "reference": reference,
        "single": {}, "vector": {}, "ratios": {},
    }
    ids = (reference, *env_ids)
    blocks = {reference: (1024, 16)}
    blocks.update({e: _blocks(gym.spec(e).max_episode_steps or 1000, min_episodes) for e in env_ids})
    result["single"] = _measure(dict.fromkeys(ids), rounds, min_time, blocks)
    by_size = {n: _measure(dict.fromkeys(ids, n), rounds, min_time, blocks) for n in sizes}
    for env_id in ids:
        result["vector"][env_id] = {str(n): by_size[n][env_id] for n in sizes}
    ref_single = result["single"][reference]["steps_per_s"]
    for env_id in env_ids:
        vec = result["vector"][env_id]
        result["ratios"][env_id] = {
            "single": result["single"][env_id]["steps_per_s"] / ref_single,
            **{str(n): vec[str(n)]["env_steps_per_s"] / result["vector"][reference][str(n)]["env_steps_per_s"]
               for n in sizes},
        }
    result["targets"] = _targets(result, sizes)
    result["v1_vs_v0"] = version_ratios(result)
    result["table"] = format_table(result)
    return result


def version_ratios(result: dict[str, Any]) -> dict[str, dict[str, float]]:
    """Rates of each measured ``-v1`` id over its ``-v0`` (single and per batch size)."""
    out = {}
    for env_id in result["single"]:
        old = env_id[:-3] + "-v0" if env_id.endswith("-v1") else None
        if old not in result["single"]:
            continue
        ratios = {"single": result["single"][env_id]["steps_per_s"] / result["single"][old]["steps_per_s"]}
        for n, rec in result["vector"][env_id].items():
            ratios[n] = rec["env_steps_per_s"] / result["vector"][old][n]["env_steps_per_s"]
        out[env_id] = ratios
    return out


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
    for env_id, r in result.get("v1_vs_v0", {}).items():
        lines.append(f"{'  ' + env_id.split('/')[-1] + ' / -v0':34s} {r['single']:18.2f} "
                     + " ".join(f"{r[s]:14.2f}" for s in sizes))
    lines.append("")
    rounds = result.get("rounds", 1)
    if rounds > 1:
        lines.append(f"median of {rounds} rounds per case, interleaved across the environments "
                     f"(each at least {result['min_time_s']:g} s and, for the suspension envs, "
                     "whole episodes)")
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
    parser.add_argument("--min-time", type=float, default=1.0, help="seconds per timed round")
    parser.add_argument("--rounds", type=int, default=DEFAULT_ROUNDS,
                        help="timed rounds per case, interleaved; the median is reported")
    parser.add_argument("--quick", action="store_true", help="smoke run (one 0.2 s round per case, N <= 64)")
    parser.add_argument("--json", metavar="PATH", help="also write the result as JSON")


def run(args: argparse.Namespace) -> int:
    result = run_env_benchmark(args.envs, args.sizes, min_time=args.min_time, quick=args.quick,
                               rounds=args.rounds)
    print(result["table"])
    if args.json:
        tmp = f"{args.json}.tmp"  # written whole, then renamed
        with open(tmp, "w") as fh:
            json.dump(result, fh, indent=2)
        os.replace(tmp, args.json)
    return 0
