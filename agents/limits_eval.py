"""Classical comparators on the ``limits`` task: ``python -m suspension_gym.agents.limits_eval``.

The task is the ``QuarterCar-v0-limits`` entry of ``configs/agents/sac.yaml`` (its task
keywords: 1000 N, 20 kN/s actuator, 50 mm bump stop, tyre lift-off, 80 mm travel limit), scored
on held-out test episodes of its distribution (reset seeds from :data:`~.training.TEST_SEED`,
as :mod:`.benchmarks` does). Policies: passive, optimised passive (simulated), clipped LQR,
clipped preview LQR, MPC and MPC with preview; each MPC is compared with the optimised
passive damper and the clipped LQR by the paired difference of episode rewards (same
episodes), mean and 95 % interval.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

POLICIES = ("passive", "optimised-passive", "lqr", "lqr-preview", "mpc", "mpc-preview")
PAIRS = (("mpc", "optimised-passive"), ("mpc", "lqr"), ("mpc-preview", "optimised-passive"),
         ("mpc-preview", "lqr"), ("mpc-preview", "lqr-preview"))
CONFIG_KEY = "QuarterCar-v0-limits"


def task() -> tuple[str, dict[str, Any]]:
    """(env id, task keywords) of the limits task (observation keywords dropped)."""
    from .hyperparams import load_hyperparams

    hp = load_hyperparams("sac", CONFIG_KEY)
    kw = {k: v for k, v in (hp.get("env_kwargs") or {}).items() if k not in ("observations", "full_state")}
    return hp["env"], kw


def evaluate(n_test: int = 64, policies: tuple[str, ...] = POLICIES) -> dict[str, Any]:
    """Scores (:func:`.benchmarks.score`) and paired reward differences of ``policies``."""
    from .benchmarks import METRICS, _test_seeds
    from .catalog import make_policies
    from .rollout import rollout
    from .stats import mean_ci

    env_id, kw = task()
    out: dict[str, Any] = {"env_id": env_id, "env_kwargs": kw, "n_test": n_test, "policies": {}, "paired": {}}
    for p in make_policies(",".join(policies), env_id, kw):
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
    for a, b in PAIRS:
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
    from ..envs.io import write_json_atomic

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--test-episodes", type=int, default=64)
    parser.add_argument("--policies", default=",".join(POLICIES))
    parser.add_argument("--out", default=None,
                        help="folder for limits_eval.json (nothing written without it)")
    args = parser.parse_args(argv)
    if args.test_episodes < 2:
        parser.error("--test-episodes must be at least 2")
    res = evaluate(args.test_episodes, tuple(p.strip() for p in args.policies.split(",") if p.strip()))
    print(format_table(res))
    if args.out:
        write_json_atomic(Path(args.out) / "limits_eval.json", res)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
