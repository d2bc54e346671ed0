"""Throughput under training-like protocols (``suspension-gym bench --only protocols``).

The whole-episode benchmark (:mod:`.bench`) starts every vehicle together and never ends an
episode early. Training does not look like that, so this one measures, in the same process
and interleaved rounds as CartPole-v1's own vector env (median reported):

``held``
    one random action per vehicle, drawn once with ``action_space.sample()`` and held for
    ``held_steps`` steps after a reset: biased policies drive into the travel limits, so
    episodes end early and vehicles reset a few at a time (scattered autoresets).
``fresh``
    fresh random actions every step for ``fresh_steps`` steps after a reset (1200 by
    default: the 1000-step episode boundary and its autoreset included), drawn either as
    users draw them (``action_space.sample()`` on the vector env, timed) or from a table
    drawn before the timing (``table``), so both costs are visible.
``single``
    the single env (:func:`gymnasium.make`, wrappers included) with fresh random actions,
    ``sample`` and ``table``, resetting at every episode end.

An id followed by ``+bank`` is that env with its roads read from the road bank
(``road_bank={}``, :mod:`.road_bank`): the -v0 physics with the resets of the -v2 ids.

The per-reset cost is reported in microseconds: for the vector env, the extra time of the
``held`` round over the same loop with the zero action held (passive vehicles, hardly any
episode end), divided by the extra episode ends; for the single env, the mean time of
``env.reset()``.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from typing import Any

import numpy as np

DEFAULT_ENVS = ("suspension_gym/QuarterCar-v0", "suspension_gym/QuarterCar-v0+bank",
                "suspension_gym/QuarterCar-v2", "suspension_gym/HalfCar-v0",
                "suspension_gym/HalfCar-v0+bank", "suspension_gym/HalfCar-v2")
REFERENCE = "CartPole-v1"
BANK = "+bank"
_GOALS = {  # throughput targets: ratios to CartPole-v1's vector env under the same protocol
    "held": {"QuarterCar": 0.5, "HalfCar": 0.2},
    "fresh": {"QuarterCar": 0.8, "HalfCar": 0.3},
    "single": {"QuarterCar": 0.5, "HalfCar": 0.5},
}
TARGETS = {protocol: {f"suspension_gym/{name}{version}": goal for name, goal in goals.items()
                      for version in ("-v0", "-v0" + BANK, "-v2")}
           for protocol, goals in _GOALS.items()}
"""The throughput targets (set for the -v0 ids), shown for their bank variants and -v2 too."""


def _kernel_threads() -> int | None:
    """numba's thread count, which the vector envs' compiled step runs on (None: no numba)."""
    try:
        import numba
    except ImportError:
        return None
    return int(numba.get_num_threads())


def env_args(spec: str) -> tuple[str, dict[str, Any]]:
    """(registered id, keywords) of a benchmark entry: ``ID`` or ``ID+bank``."""
    if spec.endswith(BANK):
        return spec[:-len(BANK)], {"road_bank": {}}
    return spec, {}


def _vector(spec: str, n: int):
    import gymnasium as gym

    env_id, kwargs = env_args(spec)
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def _ends(terminated, truncated) -> int:
    return int(np.count_nonzero(np.logical_or(terminated, truncated)))


def _held(env, steps: int, seed: int, zero: bool = False) -> tuple[float, int]:
    """Seconds and episode ends of ``steps`` steps holding one action per vehicle."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    action = env.action_space.sample()
    if zero:
        action = np.zeros_like(action)
    ends = 0
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(action)
        ends += _ends(term, trunc)
    return time.perf_counter() - t0, ends


def _fresh(env, steps: int, seed: int, table: list | None) -> tuple[float, int]:
    """Seconds and episode ends of ``steps`` steps with fresh random actions."""
    env.reset(seed=seed)
    space = env.action_space
    space.seed(seed)
    ends = 0
    t0 = time.perf_counter()
    if table is None:
        for _ in range(steps):
            _, _, term, trunc, _ = env.step(space.sample())
            ends += _ends(term, trunc)
    else:
        for k in range(steps):
            _, _, term, trunc, _ = env.step(table[k])
            ends += _ends(term, trunc)
    return time.perf_counter() - t0, ends


def _single(env, min_time: float, seed: int, table: list | None) -> tuple[int, float]:
    """Steps and seconds of the single env for at least ``min_time`` s (resets included)."""
    env.reset(seed=seed)
    space = env.action_space
    space.seed(seed)
    steps, t0 = 0, time.perf_counter()
    while True:
        for k in range(1024):
            a = space.sample() if table is None else table[k]
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        steps += 1024
        elapsed = time.perf_counter() - t0
        if elapsed >= min_time:
            return steps, elapsed


def _reset_us(env, count: int) -> float:
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(count):
        env.reset()
    return 1e6 * (time.perf_counter() - t0) / count


def _median_rate(runs: list[tuple[float, int]], env_steps: int) -> dict[str, Any]:
    rates = [env_steps / s for s, _ in runs]
    return {"env_steps_per_s": statistics.median(rates), "rounds": rates,
            "episode_ends": [e for _, e in runs], "seconds": [s for s, _ in runs]}


def run_protocol_benchmark(env_ids=DEFAULT_ENVS, n: int = 4096, rounds: int = 3, held_steps: int = 200,
                           fresh_steps: int = 1200, single_time: float = 0.5, quick: bool = False,
                           reference: str = REFERENCE) -> dict[str, Any]:
    """The three protocols for ``reference`` and ``env_ids``; JSON-ready, with ``table``."""
    import gymnasium as gym

    import suspension_gym  # noqa: F401  (registers the ids)

    if quick:
        n, rounds, held_steps, fresh_steps, single_time = min(n, 64), 1, 20, 30, 0.05
    if not (isinstance(rounds, int) and rounds >= 1):
        raise ValueError(f"rounds must be a positive integer, got {rounds!r}")
    ids = (reference, *env_ids)
    load0 = os.getloadavg() if hasattr(os, "getloadavg") else None
    result: dict[str, Any] = {
        "machine": {"platform": platform.platform(), "python": platform.python_version(),
                    "numpy": np.__version__, "gymnasium": gym.__version__, "cpus": os.cpu_count(),
                    "load_average_start": list(load0) if load0 else None,
                    "kernel_threads": _kernel_threads()},
        "reference": reference, "num_envs": n, "rounds": rounds, "held_steps": held_steps,
        "fresh_steps": fresh_steps, "held": {}, "fresh": {}, "single": {}, "per_reset_us": {},
    }
    vec = {e: _vector(e, n) for e in ids}
    tables = {}
    for e, env in vec.items():
        env.action_space.seed(123)
        tables[e] = [env.action_space.sample() for _ in range(fresh_steps)]
    runs: dict[str, dict[str, list]] = {e: {"held": [], "zero": [], "sample": [], "table": []} for e in ids}
    try:
        for env in vec.values():  # first calls (the bank reader's compiled copy) out of the rounds
            _held(env, 2, seed=0)
        for r in range(rounds):
            for e in ids:  # interleaved: a burst of load slows one round of every env
                env = vec[e]
                runs[e]["held"].append(_held(env, held_steps, seed=r))
                if e != reference:  # CartPole has no action that keeps it up
                    runs[e]["zero"].append(_held(env, held_steps, seed=r, zero=True))
                runs[e]["sample"].append(_fresh(env, fresh_steps, seed=r, table=None))
                runs[e]["table"].append(_fresh(env, fresh_steps, seed=r, table=tables[e]))
    finally:
        for env in vec.values():
            env.close()
    del tables
    for e in ids:
        held = _median_rate(runs[e]["held"], n * held_steps)
        result["held"][e] = held
        result["fresh"][e] = {src: _median_rate(runs[e][src], n * fresh_steps) for src in ("sample", "table")}
        if runs[e]["zero"]:
            zero = _median_rate(runs[e]["zero"], n * held_steps)
            extra_s = statistics.median(h[0] - z[0] for h, z in zip(runs[e]["held"], runs[e]["zero"]))
            extra_ends = statistics.median(h[1] - z[1] for h, z in zip(runs[e]["held"], runs[e]["zero"]))
            result["per_reset_us"][e] = {
                "vector_autoreset": 1e6 * extra_s / extra_ends if extra_ends > 0 else None,
                "held_zero_env_steps_per_s": zero["env_steps_per_s"],
                "zero_action_episode_ends": zero["episode_ends"]}
    singles = {e: gym.make(env_args(e)[0], **env_args(e)[1]) for e in ids}
    single_tables = {}
    for e, env in singles.items():
        env.action_space.seed(7)
        single_tables[e] = [env.action_space.sample() for _ in range(1024)]
    srun: dict[str, dict[str, list]] = {e: {"sample": [], "table": []} for e in ids}
    try:
        for r in range(rounds):
            for e in ids:
                for src in ("sample", "table"):
                    srun[e][src].append(_single(singles[e], single_time, r,
                                                None if src == "sample" else single_tables[e]))
        for e in ids:
            result["single"][e] = {src: {"steps_per_s": statistics.median(s / t for s, t in srun[e][src]),
                                         "rounds": [s / t for s, t in srun[e][src]]}
                                   for src in ("sample", "table")}
            cost = _reset_us(singles[e], 20 if quick else 200)
            result["per_reset_us"].setdefault(e, {})["single_reset"] = cost
    finally:
        for env in singles.values():
            env.close()
    load1 = os.getloadavg() if hasattr(os, "getloadavg") else None
    result["machine"]["load_average_end"] = list(load1) if load1 else None
    result["ratios"] = _ratios(result, env_ids)
    result["targets"] = _targets(result, n)
    result["table"] = format_protocol_table(result)
    return result


def _ratios(result: dict[str, Any], env_ids) -> dict[str, Any]:
    ref = result["reference"]
    out = {}
    for e in env_ids:
        out[e] = {"held": result["held"][e]["env_steps_per_s"] / result["held"][ref]["env_steps_per_s"]}
        for src in ("sample", "table"):
            out[e][f"fresh_{src}"] = (result["fresh"][e][src]["env_steps_per_s"]
                                      / result["fresh"][ref][src]["env_steps_per_s"])
            out[e][f"single_{src}"] = (result["single"][e][src]["steps_per_s"]
                                       / result["single"][ref][src]["steps_per_s"])
    return out


def _targets(result: dict[str, Any], n: int) -> dict[str, bool]:
    """:data:`TARGETS` met or not (N = 4096 only; actions drawn with ``action_space.sample()``)."""
    out = {}
    if n != 4096:
        return out
    for protocol, by_env in TARGETS.items():
        key = {"held": "held", "fresh": "fresh_sample", "single": "single_sample"}[protocol]
        for e, target in by_env.items():
            if e in result["ratios"]:
                name = f"{e} {protocol} >= {target} x {result['reference']}"
                out[name] = result["ratios"][e][key] >= target
    return out


def format_protocol_table(result: dict[str, Any]) -> str:
    """Plain-text table of a :func:`run_protocol_benchmark` result."""
    ref, n = result["reference"], result["num_envs"]
    ids = list(result["held"])
    cols = [("held", f"held N={n}"), ("fresh_sample", f"fresh N={n} sample"),
            ("fresh_table", f"fresh N={n} table"), ("single_sample", "single sample"),
            ("single_table", "single table")]

    def rate(e, key):
        if key == "held":
            return result["held"][e]["env_steps_per_s"]
        kind, src = key.split("_")
        return result[kind][e][src]["env_steps_per_s" if kind == "fresh" else "steps_per_s"]

    head = f"{'environment':36s} " + " ".join(f"{c[1]:>20s}" for c in cols) + f" {'resets/step':>12s}"
    lines = [head, "-" * len(head)]
    for e in ids:
        resets = statistics.median(result["held"][e]["episode_ends"]) / max(result["held_steps"], 1)
        lines.append(f"{e:36s} " + " ".join(f"{rate(e, c[0]):20,.0f}" for c in cols) + f" {resets:12.1f}")
        if e in result["ratios"]:
            r = result["ratios"][e]
            lines.append(f"{'  x ' + ref:36s} " + " ".join(f"{r[c[0]]:20.2f}" for c in cols))
    lines += ["", f"held: one random action per vehicle for {result['held_steps']} steps after a reset; "
              f"fresh: {result['fresh_steps']} steps of fresh random actions after a reset "
              "(sample: action_space.sample() each step; table: drawn before the timing); "
              f"median of {result['rounds']} interleaved rounds.", "per-reset cost [us]:"]
    for e, c in result["per_reset_us"].items():
        vec = c.get("vector_autoreset")
        lines.append(f"  {e:36s} vector autoreset {'n/a' if vec is None else f'{vec:8.1f}'} per vehicle, "
                     f"single env.reset() {c['single_reset']:8.1f}")
    lines += [f"[{'PASS' if ok else 'FAIL'}] {name}" for name, ok in result["targets"].items()]
    m = result["machine"]
    if m.get("load_average_start"):
        lines.append(f"load average {m['load_average_start'][0]:.2f} at the start, "
                     f"{m['load_average_end'][0]:.2f} at the end, on {m['cpus']} CPUs")
    if m.get("kernel_threads"):
        lines.append(f"compiled batch kernels on {m['kernel_threads']} numba thread(s)")
    return "\n".join(lines)
