"""Evaluate the shipped trained agents against the baselines on the defaults, in minutes.

Runs the standard suite (by default its first 3 seeds) on the environment's defaults with
the passive vehicle, the optimised passive damper, skyhook, LQR and every agent shipped for
that environment and trained on its defaults (agents/models/<env>/...), prints the overview
table and writes results.json, results.md and the plots to --out. No training needed; without
the [train] extra (Stable-Baselines3) it runs the baselines alone and says so.

The default environment is ``QuarterCar-v1``, whose tyre leaves the road instead of pulling
on it (on the obstacles a -v0 tyre shows load ratios far below -1); the agents shipped for
``QuarterCar-v0`` run on it unchanged (same observation and action spaces).
"""

from __future__ import annotations

import argparse

DEMO_POLICIES = "passive,optimised-passive,skyhook,lqr"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--env", default="suspension_gym/QuarterCar-v1",
                        help="environment id (default QuarterCar-v1: the tyre can leave the road)")
    parser.add_argument("--out", default="demo_results", help="output directory (default demo_results)")
    parser.add_argument("--seeds", type=int, default=3, help="seeds of the suite to use (default 3)")
    parser.add_argument("--policies", default=DEMO_POLICIES, help=f"baselines (default {DEMO_POLICIES})")
    parser.add_argument("--scenarios", default=None, help="comma-separated subset of the standard suite")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")


def run(args: argparse.Namespace) -> int:
    import importlib.util
    import time

    from .catalog import shipped_for_task, skipped_message
    from .evaluate_cmd import run_evaluation
    from .learned import load_agent
    from .report import absolute_table, overview_table

    t0 = time.time()
    # Only agents trained on the defaults: variants (other effects, vehicles) need their own env.
    runs, others = shipped_for_task(args.env)
    agents = []
    if runs and importlib.util.find_spec("stable_baselines3") is None:
        print("the trained agents need the [train] extra (stable-baselines3 is not installed): "
              "evaluating the baselines alone; pip install 'suspension-gym[train]' to include them")
    else:
        agents = [load_agent(r, name=f"sac-{r.name}") for r in runs]
        for run, own in others:
            print(skipped_message(run, own, None))
        if not agents:
            print(f"no shipped agents for {args.env}; evaluating the baselines only")
    results = run_evaluation(args.env, args.policies, args.out, scenarios=args.scenarios, seeds=args.seeds,
                             progress=not args.no_progress, extra_policies=agents)
    print(absolute_table(results))
    print()
    print(overview_table(results))
    print()
    print(overview_table(results, kind="random"))
    print(f"\n{len(results['policies'])} policies x {len(results['scenarios'])} scenarios x "
          f"{len(results['seeds'])} seeds in {time.time() - t0:.0f} s; wrote {args.out}/results.json, "
          "results.md and the plots")
    return 0

