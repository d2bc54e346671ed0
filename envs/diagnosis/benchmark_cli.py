"""Blind benchmark of `suspension-gym diagnose` on synthetic logs with withheld effects.

Generates "real" quarter-car logs with hidden effects (none, every candidate alone with random
parameters, pairs) using an independent solve_ivp integrator, adds sensor noise, writes a fit
and a holdout log per case (different roads and speeds), diagnoses them blind and scores the
result. Prints and writes DIR/benchmark.json, DIR/benchmark.md and DIR/confusion.png: the
label confusion matrix, exact-set accuracy, holdout gap before/after, parameter errors and
timing.

Example:
  suspension-gym diagnose-benchmark --cases 26 --seed 0 --out bench/
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("--cases", type=int, default=26, metavar="N",
                        help="number of cases (default 26: none, 12 singles, none, 12 pairs)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every random draw (default 0)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")
    parser.add_argument("--duration", type=float, default=40.0, metavar="S",
                        help="length of each log [s] (default 40)")
    parser.add_argument("--rate", type=float, default=200.0, metavar="HZ",
                        help="log sample rate (default 200)")
    parser.add_argument("--vehicle", default="seed003_quarter_car",
                        help="nominal quarter car: shipped config name or YAML path")
    parser.add_argument("--candidates", default=None, metavar="A,B,...",
                        help="hide and try only these candidates (default: all twelve)")
    parser.add_argument("--keep-logs", action="store_true", help="keep the synthetic logs under DIR/cases/")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..config import load_vehicle
    from .benchmark import run_benchmark, summarize
    from .benchmark_report import format_confusion, write_benchmark

    if args.cases < 1:
        raise ValueError(f"--cases must be at least 1, got {args.cases}")
    if not 5 <= args.duration <= 600:
        raise ValueError(f"--duration must be between 5 and 600 s, got {args.duration}")
    if not 50 <= args.rate <= 2000:
        raise ValueError(f"--rate must be between 50 and 2000 Hz, got {args.rate}")
    nominal = load_vehicle(args.vehicle)
    cands = tuple(c.strip() for c in args.candidates.split(",") if c.strip()) if args.candidates else None
    out = Path(args.out)
    keep = out / "cases" if args.keep_logs else None
    plain = {k: v for k, v in vars(args).items() if isinstance(v, int | float | str | bool)}
    results, summary = run_benchmark(
        args.cases, args.seed, nominal, duration=args.duration, dt=1.0 / args.rate, keep_logs=keep,
        progress=not args.no_progress, candidates=cands,
        on_case=lambda done: write_benchmark(done, summarize(done), out, plain))
    paths = write_benchmark(results, summary, out, settings=plain)
    print(format_confusion(results))
    print()
    s = summary
    print(f"exact set correct: {s['exact_set_accuracy']:.1%} of {s['cases']} cases "
          f"(effect cases {s['effect_cases_correct']}/{s['effect_cases']}, "
          f"no-effect cases with a selection {s['none_cases_with_selection']}/{s['none_cases']})")
    print(f"shrink target met: {s['shrink_target_met']}/{s['effect_cases_correct']} correct selections "
          f"(median shrink {s['median_shrink_correct'] or 0:.1%})")
    print(f"parameters within 15 %: {s['parameters_within_15pct']}/{s['parameters_compared']} "
          f"(median error {s['median_parameter_error'] or 0:.2%}, max {s['max_parameter_error'] or 0:.2%})")
    print(f"diagnosis time: median {s['seconds_median']:.1f} s, max {s['seconds_max']:.1f} s")
    print(f"report: {paths['markdown']}")
    return 0
