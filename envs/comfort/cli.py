"""``suspension-gym comfort``: ISO 2631-1 metrics of acceleration records in a CSV file.

The CSV needs a header with a "time" column [s] and one or more acceleration columns
[m/s^2]. Each column is frequency weighted, then its weighted RMS a_w [m/s^2], VDV
[m/s^1.75], MTVV (1 s linear running RMS) [m/s^2], crest factor and ISO 2631-1 Annex C
comfort reaction are printed. Records with non-uniform time steps are linearly
interpolated onto their median step (with a warning). The filter starts at rest, so a static
offset such as gravity inflates every figure (its step response; over short records the
0.4 Hz high-pass does not remove it from VDV and MTVV): a column whose mean exceeds its
fluctuation is reported with a warning, and --remove-mean subtracts each column's mean
first. Time must be in seconds: a record too slow for the weighting is an error, one
sampled below 160 Hz (Wk and Wd reach 80 Hz) a warning.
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
    parser.add_argument("--remove-mean", action="store_true",
                        help="subtract each column's mean first (a static offset such as gravity)")
    parser.add_argument("--json", action="store_true",
                        help="print JSON keyed by column name instead of a table")


MEAN_FLOOR = 0.1
"""Means [m/s^2] below this are never reported as an offset (sensor bias, drift)."""
OFFSET_INFLATION = 1.1
"""An offset is reported when it raises a_w by more than this factor."""


def offset_warning(path: str, name: str, values, fs: float, weighting: str) -> str | None:
    """Warning text when a column's mean is a static offset larger than its fluctuation."""
    import numpy as np

    from .assessment import comfort_report

    mean = float(np.mean(values))
    spread = float(np.std(values))
    if abs(mean) < MEAN_FLOOR or abs(mean) <= spread:
        return None
    with_it = comfort_report(values, fs, weighting)["rms"]
    without = comfort_report(values - mean, fs, weighting)["rms"]
    if with_it <= OFFSET_INFLATION * without:  # a slow motion, not an offset the filter steps on
        return None
    return (f"{path}: column {name!r} has a mean of {mean:.4g} m/s^2 (fluctuation {spread:.3g} "
            f"m/s^2 RMS): a static offset such as gravity? The weighting filter starts at rest, "
            f"so it inflates the figures (a_w {with_it:.4g} with it, {without:.4g} without); "
            "pass --remove-mean to subtract it")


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
    from .filtering import weighting_rate_check

    record = read_acceleration_csv(args.file, columns)
    try:
        slow = weighting_rate_check(record.fs, args.weighting)
    except ValueError as exc:
        raise ValueError(f"{record.path}: {exc}") from None
    if slow:
        print(f"suspension-gym comfort: warning: {record.path}: {slow}", file=sys.stderr)
    if record.resampled_from is not None:
        lo, hi = record.resampled_from
        print(f"suspension-gym comfort: warning: {record.path}: non-uniform time steps "
              f"({lo:.6g} to {hi:.6g} s); resampled by linear interpolation to the median "
              f"step {1.0 / record.fs:.6g} s ({record.fs:.6g} Hz)", file=sys.stderr)
    reports = {}
    for name, values in record.columns.items():
        if args.remove_mean:
            values = values - values.mean()
        else:
            offset = offset_warning(record.path, name, values, record.fs, args.weighting)
            if offset:
                print(f"suspension-gym comfort: warning: {offset}", file=sys.stderr)
        rep = comfort_report(values, record.fs, args.weighting)
        rep["mean_removed"] = bool(args.remove_mean)
        rep["resampled"] = record.resampled_from is not None
        reports[name] = rep
    if args.json:
        out = {name: {k: _jsonable(v) for k, v in rep.items()} for name, rep in reports.items()}
        print(json.dumps(out, indent=2))
    else:
        print(_table(record, reports, args.weighting))
    return 0
