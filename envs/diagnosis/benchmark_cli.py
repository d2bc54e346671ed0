"""Blind benchmark of `suspension-gym diagnose` on synthetic logs with withheld effects.

``--family independent`` (default): the independent truth family (its own laws, integrator
and measurement chain, quarter and half car; :mod:`.family_benchmark`): 45 cases per seed,
``--seed 0,1,2`` for several seeds, ``--workers N`` in parallel, ``--cases``/``--kinds`` for a
subset; a rerun into the same DIR skips finished cases.

``--family catalogue``: the original benchmark below. It generates "real" quarter-car logs with
hidden effects (none, every candidate alone with random parameters, pairs) using an independent
solve_ivp integrator, adds sensor noise, writes a fit and a holdout log per case (different
roads and speeds), diagnoses them blind and scores the result. Prints and writes
DIR/benchmark.json, DIR/benchmark.md and DIR/confusion.png: the label confusion matrix, exact-
set accuracy, holdout gap before/after, parameter errors and timing.

Examples:
  suspension-gym diagnose-benchmark --seed 0,1,2 --workers 2 --out bench/
  suspension-gym diagnose-benchmark --cases none_chain,stribeck --duration 20 --out bench/
  suspension-gym diagnose-benchmark --family catalogue --cases 26 --seed 0 --out bench/
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("--family", choices=("independent", "catalogue"), default="independent",
                        help="truth family (default independent; catalogue: the original catalogue-law "
                             "benchmark)")
    parser.add_argument("--cases", default=None, metavar="N|A,B,...",
                        help="independent: first N cases or case names/indices (default all 45); "
                             "catalogue: number of cases (default 26: none, 12 singles, none, 12 pairs)")
    parser.add_argument("--seed", default="0", metavar="S[,S...]",
                        help="seed(s) of every random draw (default 0; several only with the independent "
                             "family)")
    parser.add_argument("--kinds", default=None, metavar="K,...",
                        help="independent: only these kinds (none, single, pair, sensor, unexplained, half)")
    parser.add_argument("--workers", type=int, default=1, metavar="N",
                        help="independent: cases run in N processes (default 1; results do not depend on N)")
    parser.add_argument("--fit-workers", type=int, default=1, metavar="N",
                        help="independent: processes of each diagnosis's own fits (default 1; results do not "
                             "depend on N; the per-diagnosis time on 2 cores is measured with 2)")
    parser.add_argument("--half-vehicle", default=None,
                        help="independent: nominal half car (default ford_ka_ev_half_car or seed001_ev)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")
    parser.add_argument("--duration", type=float, default=40.0, metavar="S",
                        help="length of each log [s] (default 40)")
    parser.add_argument("--rate", type=float, default=200.0, metavar="HZ",
                        help="log sample rate (default 200)")
    parser.add_argument("--vehicle", default="carsim_class_a_quarter_car",
                        help="nominal quarter car: shipped config name or YAML path")
    parser.add_argument("--candidates", default=None, metavar="A,B,...",
                        help="try only these candidates (catalogue: also hide only these; default all)")
    parser.add_argument("--keep-logs", action="store_true", help="keep the synthetic logs under DIR/cases/")
    parser.add_argument("--control-check", action="store_true",
                        help="independent: design the env's LQR on the nominal and on the augmented "
                             "model and report predicted vs true closed-loop a_w and tyre load in each "
                             "truth car (also for resumed cases)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def _seeds(text: str) -> list[int]:
    try:
        seeds = [int(s) for s in str(text).split(",") if s.strip()]
    except ValueError:
        raise ValueError(f"--seed must be an integer or a comma-separated list, got {text!r}") from None
    if not seeds:
        raise ValueError("--seed needs at least one seed")
    return seeds


def _half_vehicle(name: str | None):
    from ..config import load_vehicle

    if name:
        return load_vehicle(name)
    for candidate in ("ford_ka_ev_half_car", "seed001_ev"):
        try:
            return load_vehicle(candidate)
        except ValueError:
            continue
    raise ValueError("no shipped seed 001 half car (ford_ka_ev_half_car or seed001_ev); give --half-vehicle")


def run_independent(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..config import load_vehicle
    from .family_benchmark import run_family, select_cases, summarize
    from .family_report import format_confusion, read_done, write_family

    if not 5 <= args.duration <= 600:
        raise ValueError(f"--duration must be between 5 and 600 s, got {args.duration}")
    if args.rate not in (100.0, 200.0, 250.0, 400.0, 500.0, 1000.0):
        raise ValueError(f"--rate must divide the 2 kHz truth rate (100, 200, 250, 400, 500, 1000), "
                         f"got {args.rate}")
    if args.workers < 1:
        raise ValueError(f"--workers must be at least 1, got {args.workers}")
    if args.fit_workers < 1:
        raise ValueError(f"--fit-workers must be at least 1, got {args.fit_workers}")
    seeds = _seeds(args.seed)
    kinds = [k.strip() for k in args.kinds.split(",") if k.strip()] if args.kinds else None
    plan = select_cases(args.cases, kinds)
    if not plan:
        raise ValueError("--cases/--kinds select no case")
    nominal = load_vehicle(args.vehicle)
    if nominal.model != "quarter_car" or nominal.effects.active:
        raise ValueError(f"--vehicle must be a plain quarter car, got {nominal.model}")
    half = _half_vehicle(args.half_vehicle)
    if half.model != "half_car" or half.effects.active:
        raise ValueError(f"--half-vehicle must be a plain half car, got {half.model}")
    cands = tuple(c.strip() for c in args.candidates.split(",") if c.strip()) if args.candidates else None
    out = Path(args.out)
    settings = {"family": "independent", "duration": args.duration, "rate": args.rate,
                "vehicle": nominal.name, "half_vehicle": half.name, "candidates": args.candidates,
                "seeds": seeds, "workers": args.workers}
    done = read_done(out, settings)
    results = run_family(seeds, plan, {"quarter": nominal, "half": half}, duration=args.duration,
                         log_rate=args.rate, workers=args.workers, candidates=cands,
                         keep_logs=out / "cases" if args.keep_logs else None, done=done,
                         progress=not args.no_progress,
                         on_case=lambda rs: write_family(rs, summarize(rs), out, settings),
                         control=args.control_check, fit_workers=args.fit_workers)
    summary = summarize(results)
    paths = write_family(results, summary, out, settings)
    print(format_confusion(results))
    s = summary
    print(f"\nexact set correct: {s['exact_set_correct']}/{s['cases']}; no-effect cases with a selection "
          f"{s['none_cases_with_selection']}/{s['none_cases']}; gap target {s['gap_target_met']}/"
          f"{s['effect_cases_correct']}; parameters ok {s['parameters_within_tolerance']}/"
          f"{s['parameters_compared']}")
    print(f"diagnosis time: median {s['seconds_median']:.1f} s, max {s['seconds_max']:.1f} s "
          f"({len(done)} case(s) resumed from {paths['json']})")
    print(f"report: {paths['markdown']}")
    return 0


def run(args: argparse.Namespace) -> int:
    if args.family == "independent":
        return run_independent(args)
    from pathlib import Path

    from ..config import load_vehicle
    from .benchmark import run_benchmark, summarize
    from .benchmark_report import format_confusion, write_benchmark

    try:
        args.cases = 26 if args.cases is None else int(args.cases)
        args.seed = int(args.seed)
    except ValueError:
        raise ValueError("--family catalogue takes an integer --cases and a single integer --seed") from None
    if args.kinds or args.workers != 1 or args.fit_workers != 1:
        raise ValueError("--kinds, --workers and --fit-workers apply to the independent family only")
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
