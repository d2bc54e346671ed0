"""Diagnose the sim-to-real gap of a vehicle model from measured logs.

Replays the nominal model (from each log's JSON manifest) with the logged road and force,
estimates the sensor-noise floor, localises the gap (channels, 1/3-octave bands, operating
regimes, time windows), fits every candidate effect of the catalogue and every parameter
error on the --fit logs, and selects the explanation by its improvement on the --holdout
logs. Writes DIR/report.json, DIR/report.md, DIR/*.png and DIR/augmented.yaml.

Example:
  suspension-gym diagnose --fit run1.csv run2.csv --holdout run3.csv --out diag/
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("--fit", nargs="+", required=True, metavar="LOG.csv",
                        help="logs the candidate parameters are fitted on (manifest LOG.json beside each)")
    parser.add_argument("--holdout", nargs="+", required=True, metavar="LOG.csv",
                        help="logs that judge the candidates; never used for fitting")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")
    parser.add_argument("--skip", type=float, default=1.0, metavar="S",
                        help="seconds excluded at the start of every log (default 1.0)")
    parser.add_argument("--candidates", default=None, metavar="A,B,...",
                        help="comma-separated candidates to try (default: all that apply)")
    parser.add_argument("--max-effects", type=int, default=3, metavar="N",
                        help="most vehicle effects selected together (default 3; measurement-chain "
                             "readings come on top)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="processes for the independent fits (default: the CPUs available, at most 4; "
                             "the result does not depend on N)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from .attribution import SelectionRules
    from .diagnose import DiagnosisSettings, diagnose_files
    from .parallel import default_workers
    from .report import summary_gap, write_report

    if not args.skip >= 0:
        raise ValueError(f"--skip must be non-negative, got {args.skip}")
    if args.max_effects < 1:
        raise ValueError(f"--max-effects must be at least 1, got {args.max_effects}")
    workers = default_workers() if args.workers is None else args.workers
    if workers < 1:
        raise ValueError(f"--workers must be at least 1, got {workers}")
    cands = None
    if args.candidates:
        cands = tuple(c.strip() for c in args.candidates.split(",") if c.strip())
    settings = DiagnosisSettings(skip=args.skip, candidates=cands,
                                 rules=SelectionRules(max_effects=args.max_effects), workers=workers)
    diag = diagnose_files(args.fit, args.holdout, settings, progress=not args.no_progress)
    paths = write_report(diag, args.out)
    sel = ", ".join(diag.selected.names) if diag.selected is not None else "none"
    print(f"gap before:  {summary_gap(diag.gap_before)}")
    print(f"noise floor: {summary_gap(diag.noise)}")
    print(f"selected:    {sel}")
    print(f"gap after:   {summary_gap(diag.gap_after)}")
    print(f"time {diag.seconds:.1f} s; report: {paths['markdown']}")
    return 0
