"""Classical comparators on the ``limits`` task: ``python -m suspension_gym.agents.limits_eval``.

The task is the ``QuarterCar-v0-limits`` entry of ``configs/agents/sac.yaml`` (its task
keywords: 1000 N, 20 kN/s actuator, 50 mm bump stop, tyre lift-off, 80 mm travel limit), scored
on held-out test episodes of its distribution (reset seeds from :data:`~.training.TEST_SEED`,
as :mod:`.benchmarks` does). Policies: passive, optimised passive (simulated), clipped LQR,
clipped preview LQR, MPC and MPC with preview, and the clipped LQR and the MPC on the car
with the optimised damper instead of the nominal one (``lqr-optimised-passive``,
``mpc-optimised-passive``: the same actuator on top of that damper, the base of the
``passive_*residual`` agents); trained agents (``--agents``, default the shipped ``limits``
agent) are scored on the same episodes. Each MPC and agent is compared with the optimised
passive damper and the clipped LQR by the paired difference of episode rewards (same
episodes), mean and 95 % interval.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

POLICIES = ("passive", "optimised-passive", "lqr", "lqr-preview", "mpc", "mpc-preview",
            "lqr-optimised-passive", "mpc-optimised-passive")
PAIRS = (("mpc", "optimised-passive"), ("mpc", "lqr"), ("mpc-preview", "optimised-passive"),
         ("mpc-preview", "lqr"), ("mpc-preview", "lqr-preview"),
         ("mpc-optimised-passive", "optimised-passive"), ("mpc-optimised-passive", "lqr"))
ON_DAMPER = {"lqr-optimised-passive": "lqr", "mpc-optimised-passive": "mpc"}
"""Controllers scored on the car with the task's optimised passive damper."""
AGENT_REFS = ("optimised-passive", "lqr", "mpc-optimised-passive")
"""What every agent is compared with."""
CONFIG_KEY = "QuarterCar-v0-limits"


def task() -> tuple[str, dict[str, Any]]:
    """(env id, task keywords) of the limits task (observation keywords dropped)."""
    from .hyperparams import load_hyperparams

    hp = load_hyperparams("sac", CONFIG_KEY)
    kw = {k: v for k, v in (hp.get("env_kwargs") or {}).items() if k not in ("observations", "full_state")}
    return hp["env"], kw


def shipped_agent() -> Path:
    """The shipped ``limits`` agent's directory."""
    from .catalog import models_dir

    return models_dir() / "QuarterCar-v0" / "limits"


def _policies(env_id: str, kw: dict[str, Any], names: tuple[str, ...], agents: tuple[str, ...]) -> list:
    """The named baselines (the optimised damper designed once) and the agents, in order."""
    from .catalog import make_policies
    from .envtools import merge_kwargs
    from .learned import load_agent

    damper = None
    if "optimised-passive" in names or set(ON_DAMPER) & set(names):
        damper = make_policies("optimised-passive", env_id, kw)[0]
    out = []
    for name in names:
        if name == "optimised-passive":
            out.append(damper)
        elif name in ON_DAMPER:
            p = make_policies(ON_DAMPER[name], env_id, kw)[0]
            p.env_kwargs = merge_kwargs(p.env_kwargs, damper.env_kwargs)
            p.name = name
            out.append(p)
        else:
            out.extend(make_policies(name, env_id, kw))
    for path in agents:
        p = Path(path)
        label = f"{p.parent.name}/{p.stem}" if p.suffix == ".zip" else p.name
        out.append(load_agent(p, name=f"agent:{label}"))
    return out


def evaluate(n_test: int = 64, policies: tuple[str, ...] = POLICIES,
             agents: tuple[str, ...] = ()) -> dict[str, Any]:
    """Scores (:func:`.benchmarks.score`) and paired reward differences of ``policies`` and the
    agents in the run directories ``agents``."""
    from .benchmarks import METRICS, _test_seeds
    from .rollout import rollout
    from .stats import mean_ci

    env_id, kw = task()
    out: dict[str, Any] = {"env_id": env_id, "env_kwargs": kw, "n_test": n_test, "policies": {}, "paired": {}}
    for p in _policies(env_id, kw, policies, agents):
        t0 = time.time()
        res = rollout(env_id, p, _test_seeds(n_test), kw)
        rec = {"reward": mean_ci(res.reward), "terminated": float(np.mean(res.terminated)),
               "episode_rewards": [float(r) for r in res.reward],
               **{k: mean_ci(v) for k, v in res.metrics.items() if k.startswith((*METRICS, "clipped"))}}
        rec.update(wall_s=time.time() - t0, details=repr(p))
        if getattr(p, "clip_share", None) is not None:  # force elements the policy clipped itself
            rec["own_clipped_share"] = float(p.clip_share)
        if hasattr(p, "fallbacks"):
            rec["qp_fallbacks"] = int(p.fallbacks)
        out["policies"][p.name] = rec
    pol = out["policies"]
    pairs = list(PAIRS) + [(a, b) for a in pol if a.startswith("agent:") for b in AGENT_REFS]
    for a, b in pairs:
        if a in pol and b in pol:
            diff = np.asarray(pol[a]["episode_rewards"]) - np.asarray(pol[b]["episode_rewards"])
            out["paired"][f"{a} - {b}"] = mean_ci(diff)
    return out


def format_table(res: dict[str, Any]) -> str:
    """Markdown table of the scores and the paired differences."""
    lines = [f"{res['env_id']} limits task, {res['n_test']} held-out episodes "
             "(mean; reward ± 95 % half-width)", "",
             "| policy | episode reward | a_w RMS [m/s^2] | RMS tyre-load ratio | max travel [mm] | "
             "RMS force [N] | own clipping | terminated |", "|---|---|---|---|---|---|---|---|"]
    for name, r in res["policies"].items():
        rw = r["reward"]
        force = r.get("actuator_rms_force", {}).get("mean", float("nan"))
        clip = f"{100 * r['own_clipped_share']:.1f} % of steps" if "own_clipped_share" in r else "-"
        lines.append(f"| {name} | {rw['mean']:.1f} ± {rw['ci_high'] - rw['mean']:.1f} | "
                     f"{r['a_w_rms']['mean']:.3f} | {r['tire_load_ratio_rms']['mean']:.4f} | "
                     f"{1e3 * r['max_travel']['mean']:.1f} | {force:.0f} | {clip} | "
                     f"{100 * r['terminated']:.0f} % |")
    lines += ["", "| paired reward difference | mean | 95 % interval |", "|---|---|---|"]
    for k, d in res["paired"].items():
        lines.append(f"| {k} | {d['mean']:+.1f} | {d['ci_low']:+.1f} to {d['ci_high']:+.1f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from ..envs.io import write_json_atomic, write_text_atomic

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--test-episodes", type=int, default=64)
    parser.add_argument("--policies", default=",".join(POLICIES))
    parser.add_argument("--agents", default=str(shipped_agent()),
                        help="comma-separated run directories (or model .zip files in one) of trained "
                             "limits agents ('' for none; default: the shipped one)")
    parser.add_argument("--out", default=None,
                        help="folder for limits_eval.json / .md (nothing written without it)")
    args = parser.parse_args(argv)
    if args.test_episodes < 2:
        parser.error("--test-episodes must be at least 2")
    agents = tuple(a.strip() for a in args.agents.split(",") if a.strip())
    missing = [a for a in agents if not (Path(a).suffix == ".zip" and Path(a).is_file())
               and not (Path(a) / "model.zip").is_file()]
    if missing:
        parser.error(f"no trained agent (model.zip) in {', '.join(missing)}")
    names = tuple(p.strip() for p in args.policies.split(",") if p.strip())
    res = evaluate(args.test_episodes, names, agents)
    table = format_table(res)
    print(table)
    if args.out:
        write_json_atomic(Path(args.out) / "limits_eval.json", res)
        write_text_atomic(Path(args.out) / "limits_eval.md", table + "\n")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
