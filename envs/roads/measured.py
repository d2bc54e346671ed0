"""Measured longitudinal road profiles from CSV files."""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path

import numpy as np

from .base import ProfileRoad

__all__ = ["load_profile_csv"]

_DISTANCE = "distance"
_ELEVATION = "elevation"
# Real road elevations relative to a local datum stay well under a metre; more than that in a
# file almost always means millimetres.
_MAX_PLAUSIBLE_ELEVATION = 1.0


def _parse(path: Path, line: int, column: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(
            f"{path}: line {line}, column {column!r}: cannot parse {text!r} as a number"
        ) from None
    if not math.isfinite(value):
        raise ValueError(
            f"{path}: line {line}, column {column!r}: value {text.strip()!r} is not finite"
        )
    return value


def load_profile_csv(
    path: str | os.PathLike[str],
    dx: float | None = None,
    *,
    elevation_scale: float = 1.0,
    allow_large_elevation: bool = False,
) -> ProfileRoad:
    """Load a measured profile and resample it onto a uniform grid.

    The file has a header row with at least the columns ``distance`` [m, strictly increasing]
    and ``elevation`` [m]; other columns are ignored, as are blank lines and lines starting
    with ``#``. Samples are linearly interpolated onto ``distance[0] + dx * k`` up to the last
    distance.

    Parameters
    ----------
    path : str or os.PathLike
        CSV file.
    dx : float, optional
        Grid step [m]; default the median spacing of the file's distances.
    elevation_scale : float, optional
        Factor applied to the elevation column before checks, e.g. ``1e-3`` for millimetres.
    allow_large_elevation : bool, optional
        Accept ``|elevation| > 1 m`` (after scaling), which otherwise raises because it
        suggests a file in millimetres.

    Returns
    -------
    ProfileRoad
        Resampled profile; holds the first/last elevation outside the measured span.

    Raises
    ------
    ValueError
        Naming the file, and the column and line where relevant, for a missing column, an
        unparseable or NaN/inf value, non-increasing distance, fewer than 2 rows, or
        elevations in the millimetre range.
    """
    path = Path(path)
    distance: list[float] = []
    elevation: list[float] = []
    lines: list[int] = []
    with path.open(newline="", encoding="utf-8") as handle:
        rows = (
            (number, row)
            for number, row in enumerate(csv.reader(handle), start=1)
            if row and any(cell.strip() for cell in row) and not row[0].lstrip().startswith("#")
        )
        try:
            header_line, header = next(rows)
        except StopIteration:
            raise ValueError(f"{path}: file has no header row") from None
        names = [cell.strip().lower() for cell in header]
        for column in (_DISTANCE, _ELEVATION):
            if column not in names:
                raise ValueError(
                    f"{path}: missing column {column!r} in header on line {header_line}; "
                    f"found {names}, need {[_DISTANCE, _ELEVATION]}"
                )
        i_d, i_e = names.index(_DISTANCE), names.index(_ELEVATION)
        for number, row in rows:
            if len(row) <= max(i_d, i_e):
                raise ValueError(
                    f"{path}: line {number} has {len(row)} fields, expected {len(names)}"
                )
            d = _parse(path, number, _DISTANCE, row[i_d])
            e = _parse(path, number, _ELEVATION, row[i_e]) * elevation_scale
            if distance and d <= distance[-1]:
                raise ValueError(
                    f"{path}: line {number}, column {_DISTANCE!r}: distance {d} does not "
                    f"increase (previous {distance[-1]} on line {lines[-1]})"
                )
            if abs(e) > _MAX_PLAUSIBLE_ELEVATION and not allow_large_elevation:
                raise ValueError(
                    f"{path}: line {number}, column {_ELEVATION!r}: |elevation| = {abs(e)} m "
                    "exceeds 1 m; the file is probably in millimetres (pass "
                    "elevation_scale=1e-3) or pass allow_large_elevation=True"
                )
            distance.append(d)
            elevation.append(e)
            lines.append(number)
    if len(distance) < 2:
        raise ValueError(f"{path}: need at least 2 data rows, found {len(distance)}")
    d_arr = np.asarray(distance)
    e_arr = np.asarray(elevation)
    if dx is None:
        dx = float(np.median(np.diff(d_arr)))
    elif not (math.isfinite(dx) and dx > 0):
        raise ValueError(f"dx must be positive, got {dx!r}")
    span = d_arr[-1] - d_arr[0]
    # The tolerance keeps the last sample when span is a multiple of dx up to rounding.
    n = max(2, math.floor(span / dx * (1.0 + 1e-12)) + 1)
    x = d_arr[0] + dx * np.arange(n)
    return ProfileRoad(x0=float(d_arr[0]), dx=float(dx), z=np.interp(x, d_arr, e_arr))
