"""Evaluate policies (baselines and trained agents) on a seeded scenario suite.

Every policy drives the same held-out roads of the suite (default
configs/scenarios/standard.yaml). Writes DIR/results.json (per policy and scenario: a_w
RMS, VDV, MTVV, RMS dynamic tyre-load ratio, max suspension travel, actuator RMS force and
energy, episode reward; mean and 95 % interval over seeds), DIR/results.md (tables relative
to passive) and PNG plots: bars per metric, time histories of the worst obstacle,
acceleration PSDs against Wk, and the comfort-vs-road-holding trade-off with the passive
damping sweep.
"""

from __future__ import annotations

import argparse
from typing import Any

DEFAULT_POLICIES = "passive,optimised-passive,optimised-passive-comfort,skyhook,lqr"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--env", default="suspension_gym/QuarterCar-v0", help="environment id")
    parser.add_argument("--policies", default=DEFAULT_POLICIES,
                        help="comma-separated: passive, optimised-passive[-comfort|-road-holding], skyhook, "
                             "groundhook, hybrid, lqr, shipped, or run directories")
    parser.add_argument("--suite", default=None, help="scenario suite YAML (default: the standard suite)")
    parser.add_argument("--scenarios", default=None, help="comma-separated subset of the suite's scenarios")
    parser.add_argument("--seeds", type=int, default=None, help="use the first N seeds of the suite")
    parser.add_argument("--env-kwargs", default=None,
                        help="environment keywords as a YAML mapping or a YAML file path")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--no-sweep", action="store_true", help="skip the passive damping sweep")
    parser.add_argument("--no-plots", action="store_true", help="write results only")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")


def parse_env_kwargs(text: str | None) -> dict[str, Any]:
    """``--env-kwargs``: a YAML file path or an inline YAML mapping."""
    from pathlib import Path

    import yaml

    if not text:
        return {}
    path = Path(text)
    data = yaml.safe_load(path.read_text()) if path.suffix in (".yaml", ".yml") and path.is_file() \
        else yaml.safe_load(text)
    if not isinstance(data, dict):
        raise ValueError(f"--env-kwargs must be a mapping, got {text!r}")
    return data


def run_evaluation(env_id: str, policy_names: str, out: str, suite_path: str | None = None,
                   scenarios: str | None = None, seeds: int | None = None, env_kwargs: dict | None = None,
                   sweep: bool = True, plots: bool = True, progress: bool = True,
                   extra_policies: list | None = None) -> dict[str, Any]:
    """The ``evaluate`` command as a function (used by ``demo`` and the benchmark)."""
    from pathlib import Path

    from ..envs.io import write_json_atomic, write_text_atomic
    from .catalog import make_policies
    from .evaluation import damping_sweep, evaluate
    from .report import markdown_report
    from .suite import load_suite

    suite = load_suite(suite_path)
    if scenarios:
        suite = suite.subset([s.strip() for s in scenarios.split(",") if s.strip()])
    if seeds is not None:
        if not 1 <= seeds <= len(suite.seeds):
            raise ValueError(f"--seeds must be between 1 and {len(suite.seeds)}")
        suite = suite.with_seeds(suite.seeds[:seeds])
    policies = make_policies(policy_names, env_id, env_kwargs) + list(extra_policies or [])
    results, traces = evaluate(env_id, policies, suite, env_kwargs, record=plots, progress=progress)
    out_dir = Path(out)
    sweeps = None
    if sweep:
        random = [s.name for s in suite.scenarios if s.kind == "random"]
        chosen = [s for s in random if s.startswith("iso_C")] or random[:3]
        if chosen:
            sweeps = damping_sweep(env_id, suite, chosen, env_kwargs, progress=progress)
            results["damping_sweep"] = sweeps
    write_json_atomic(out_dir / "results.json", results)
    text = markdown_report(results)
    write_text_atomic(out_dir / "results.md", text)
    if plots:
        from .plots import write_all

        files = write_all(results, traces, sweeps, out_dir)
        results["plots"] = [f.name for f in files]
        write_json_atomic(out_dir / "results.json", results)
    return results


def run(args: argparse.Namespace) -> int:
    from .report import overview_table

    results = run_evaluation(args.env, args.policies, args.out, args.suite, args.scenarios, args.seeds,
                             parse_env_kwargs(args.env_kwargs), sweep=not args.no_sweep,
                             plots=not args.no_plots, progress=not args.no_progress)
    print(overview_table(results))
    print()
    print(overview_table(results, kind="random"))
    print(f"\nwrote {args.out}/results.json, results.md" + ("" if args.no_plots else " and plots"))
    return 0
