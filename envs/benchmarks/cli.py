"""``suspension-gym bench``: simulator accuracy, simulation throughput and env throughput.

Accuracy against solve_ivp, simulation throughput, env throughput (whole episodes, and the
training-like protocols of ``envs.gym.bench_protocols``).

Prints tables (``--json`` prints JSON instead) and, with ``--out DIR``, writes
``DIR/bench.json`` atomically. ``--quick`` shortens every run (for smoke tests); the
figures quoted in the README come from a full run.
"""

from __future__ import annotations

import argparse

PARTS = ("accuracy", "throughput", "env", "protocols")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--only", default=",".join(PARTS),
                        help=f"comma-separated parts to run, from {','.join(PARTS)} (default: all)")
    parser.add_argument("--quick", action="store_true", help="short runs (smoke test, not for figures)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of tables")
    parser.add_argument("--out", default=None, help="directory to write bench.json into")


def _table(rows: list[dict], columns: list[tuple[str, str, str]]) -> str:
    head = [c[1] for c in columns]
    body = [[format(r[c[0]], c[2]) if c[2] else str(r[c[0]]) for c in columns] for r in rows]
    widths = [max(len(h), *(len(b[i]) for b in body)) if body else len(h) for i, h in enumerate(head)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True)),
             "  ".join("-" * w for w in widths)]
    for b in body:
        cells = zip(b, widths, strict=True)
        lines.append("  ".join(v.rjust(w) if i else v.ljust(w) for i, (v, w) in enumerate(cells)))
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    import dataclasses
    import importlib.util
    import json
    import sys

    parts = [p.strip() for p in args.only.split(",") if p.strip()]
    unknown = sorted(set(parts) - set(PARTS))
    if unknown:
        raise ValueError(f"unknown benchmark part(s) {unknown}; valid: {list(PARTS)}")
    report: dict = {}
    if "accuracy" in parts:
        from .accuracy import run_accuracy

        res = run_accuracy(duration=1.0 if args.quick else 20.0)
        report["accuracy"] = {
            "scenario": "ISO 8608 class C, 20 m/s, output 1 kHz, road piecewise linear at 0.1 m; "
                        "reference solve_ivp DOP853 rtol=1e-10 per road segment",
            "duration_s": 1.0 if args.quick else 20.0,
            "cases": [dataclasses.asdict(r) for r in res],
        }
    if "throughput" in parts:
        from .throughput import run_throughput

        report["throughput"] = run_throughput(min_time=0.2 if args.quick else 2.0)
    if "env" in parts:
        if importlib.util.find_spec("suspension_gym.envs.gym.bench") is None:
            print("env benchmark not available", file=sys.stderr)
        else:
            from suspension_gym.envs.gym.bench import run_env_benchmark

            report["env"] = run_env_benchmark(quick=args.quick)
    if "protocols" in parts:
        # Training-like protocols (scattered resets, an episode boundary), next to CartPole-v1.
        from suspension_gym.envs.gym.bench_protocols import run_protocol_benchmark

        report["protocols"] = run_protocol_benchmark(quick=args.quick)
    if args.out:
        from pathlib import Path

        from ..io import write_json_atomic

        write_json_atomic(Path(args.out) / "bench.json", report)
    if args.json:
        print(json.dumps(report, indent=2, default=float))
        return 0
    if "accuracy" in report:
        print(f"\nAccuracy vs solve_ivp: {report['accuracy']['scenario']}")
        print(_table(report["accuracy"]["cases"], [
            ("case", "case", ""), ("method", "method", ""), ("substeps", "substeps", ""),
            ("rel_rms_error", "rel. RMS error", ".2e"), ("worst_output", "worst output", ""),
            ("sim_seconds", "sim [s]", ".2f"), ("reference_seconds", "solve_ivp [s]", ".1f")]))
    if "throughput" in report:
        print("\nSimulation throughput (physics output step 1 ms)")
        print(_table(report["throughput"], [
            ("case", "case", ""), ("N", "N", ""), ("method", "method", ""),
            ("substeps", "substeps", ""), ("vehicle_seconds_per_second", "vehicle-s / s", ",.0f"),
            ("steps_per_second", "steps / s", ",.0f")]))
    if "env" in report and report["env"].get("table"):
        print("\nEnvironment throughput")
        print(report["env"]["table"])
    if "protocols" in report:
        print("\nEnvironment throughput under training-like protocols")
        print(report["protocols"]["table"])
    return 0
