"""ISO 2631-1 metrics of acceleration records in a CSV file.

The CSV needs a header with a "time" column [s] and one or more acceleration columns
[m/s^2]. Each column is frequency weighted, then its weighted RMS a_w [m/s^2], VDV
[m/s^1.75], MTVV (1 s linear running RMS) [m/s^2], crest factor and ISO 2631-1 Annex C
comfort reaction are printed. Records with non-uniform time steps are linearly
interpolated onto their median step (with a warning). The filter starts at rest, so
remove static offsets such as gravity from the columns first.
"""

from __future__ import annotations

import argparse
import json
import sys

# Spelled out (not imported from .weighting) so building the parser does not load NumPy.
_WEIGHTINGS = ("Wk", "Wd", "Wk_seed001", "Wk_seed003")

_TABLE = (("a_w RMS [m/s^2]", "rms", "{:.4f}"), ("VDV [m/s^1.75]", "vdv", "{:.4f}"),
          ("MTVV [m/s^2]", "mtvv", "{:.4f}"), ("crest factor", "crest_factor", "{:.2f}"))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``comfort`` subcommand's arguments to ``parser``."""
    parser.add_argument("file", metavar="FILE.csv", help="CSV with 'time' [s] and acceleration "
                        "columns [m/s^2]")
    parser.add_argument("--weighting", default="Wk", choices=_WEIGHTINGS,
                        help="ISO 2631-1 frequency weighting (default: Wk, vertical seat; "
                        "Wd: horizontal); the seed approximations are for comparison")
    parser.add_argument("--columns", metavar="A,B", default=None,
                        help="comma-separated acceleration columns (default: all but time)")
    parser.add_argument("--json", action="store_true",
                        help="print JSON keyed by column name instead of a table")


def _jsonable(value):
    if isinstance(value, float) and value != value:  # NaN is not valid JSON
        return None
    if isinstance(value, tuple):
        return list(value)
    return value


def _table(record, reports: dict[str, dict], weighting: str) -> str:
    head = (f"{record.path}: {record.n_samples} samples at {record.fs:.6g} Hz "
            f"({record.duration:.6g} s), weighting {weighting}")
    names = ["column", *(title for title, _, _ in _TABLE), "comfort (ISO 2631-1 Annex C)"]
    body = [[name, *(fmt.format(rep[key]) for _, key, fmt in _TABLE), rep["comfort"]]
            for name, rep in reports.items()]
    widths = [max(len(r[i]) for r in [names, *body]) for i in range(len(names))]
    lines = [head, ""]
    for r in [names, *body]:
        cells = [r[0].ljust(widths[0])]
        cells += [c.rjust(w) for c, w in zip(r[1:-1], widths[1:-1])]
        lines.append("  ".join([*cells, r[-1]]).rstrip())
    if any(rep["additional_methods_advised"] for rep in reports.values()):
        lines.append("")
        lines.append("note: crest factor > 9, MTVV/a_w > 1.5 or VDV/(a_w T^0.25) > 1.75 for "
                     "some column: ISO 2631-1 6.3.3 advises judging by MTVV/VDV, not a_w alone")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run ``suspension-gym comfort``; returns the exit status (errors raise ValueError)."""
    from .assessment import comfort_report
    from .records import read_acceleration_csv

    columns = None
    if args.columns is not None:
        columns = [c.strip() for c in args.columns.split(",") if c.strip()]
        if not columns:
            raise ValueError(f"--columns {args.columns!r} names no column")
    record = read_acceleration_csv(args.file, columns)
    if record.resampled_from is not None:
        lo, hi = record.resampled_from
        print(f"suspension-gym comfort: warning: {record.path}: non-uniform time steps "
              f"({lo:.6g} to {hi:.6g} s); resampled by linear interpolation to the median "
              f"step {1.0 / record.fs:.6g} s ({record.fs:.6g} Hz)", file=sys.stderr)
    reports = {}
    for name, values in record.columns.items():
        rep = comfort_report(values, record.fs, args.weighting)
        rep["resampled"] = record.resampled_from is not None
        reports[name] = rep
    if args.json:
        out = {name: {k: _jsonable(v) for k, v in rep.items()} for name, rep in reports.items()}
        print(json.dumps(out, indent=2))
    else:
        print(_table(record, reports, args.weighting))
    return 0
