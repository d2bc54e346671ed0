"""Reading acceleration records from CSV files (``time`` column plus acceleration columns).

Parsing uses the :mod:`csv` module. Every problem raises :class:`ValueError` with a message
naming the file and, where it applies, the column, the data row (1 = first row after the
header) and the file line.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field

import numpy as np

from ..csv_cells import cell_location, parse_number

UNIFORM_TOLERANCE = 0.01
"""Largest step deviation from the mean step, as a fraction of it, still read as uniform.

The deviation allowed is also never below the resolution of the printed time values
(``1e-4`` s for ``0.0033``; at most a quarter of the step): a 300 Hz log printed with 4
decimals has steps of 0.0033 and 0.0034 s, and is uniform. For uniform records the mean
step gives the rate, which such rounding does not bias."""


@dataclass(frozen=True, eq=False)
class AccelerationRecord:
    """Uniformly sampled acceleration columns read from a CSV file."""

    path: str
    """File the record came from."""
    fs: float
    """Sample rate [Hz]."""
    t0: float
    """Time of the first sample [s]."""
    columns: dict[str, np.ndarray] = field(default_factory=dict)
    """Acceleration per column name [m/s^2], all of the same length."""
    resampled_from: tuple[float, float] | None = None
    """``(smallest, largest)`` original step [s] if the record was non-uniform and was
    linearly interpolated onto the median step; ``None`` otherwise."""

    @property
    def n_samples(self) -> int:
        """Samples per column."""
        return len(next(iter(self.columns.values())))

    @property
    def duration(self) -> float:
        """``n_samples / fs`` [s], the ``T`` of the rectangle-rule integrals."""
        return self.n_samples / self.fs


def _data_rows(path: str):
    """``(line number, cells)`` of non-blank, non-comment lines."""
    with open(path, newline="", encoding="utf-8-sig") as fh:
        reader = csv.reader(fh)
        for cells in reader:
            if not any(c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
                continue
            yield reader.line_num, [c.strip() for c in cells]


def _parse(path: str, name: str, row: int, line: int, text: str) -> float:
    return parse_number(text, cell_location(path, name, row, line))


def _resolution(texts: list[str]) -> float:
    """Finest decimal place written in ``texts`` [s] (0 if any uses an exponent)."""
    decimals = 0
    for text in texts:
        if "e" in text.lower():
            return 0.0
        if "." in text:
            decimals = max(decimals, len(text) - text.index(".") - 1)
    return 10.0 ** -decimals


def _select(path: str, header: list[str], time_index: int, columns) -> list[int]:
    available = [i for i in range(len(header)) if i != time_index]
    if columns is None:
        chosen = available
    else:
        chosen = []
        for name in columns:
            if name not in header or header.index(name) == time_index:
                names = ", ".join(header[i] for i in available) or "none"
                raise ValueError(f"{path}: no acceleration column {name!r} "
                                 f"(acceleration columns: {names})")
            chosen.append(header.index(name))
    if not chosen:
        raise ValueError(f"{path}: no acceleration columns besides {header[time_index]!r}")
    return chosen


def read_acceleration_csv(path, columns=None, *, min_duration: float = 1.0
                          ) -> AccelerationRecord:
    """Read a CSV of a ``time`` column [s] and acceleration columns [m/s^2].

    Parameters
    ----------
    path : str or os.PathLike
        CSV file with a header row; blank lines and lines starting with ``#`` are skipped.
        The time column is the one named ``time`` (case-insensitive).
    columns : sequence of str, optional
        Acceleration columns to read (default: all but ``time``); others are not parsed.
    min_duration : float, default 1.0
        Shortest accepted record [s] (``n / fs``); 1 s is the ISO 2631-1 MTVV window.

    Returns
    -------
    AccelerationRecord
        If the time steps differ from their mean by more than
        :data:`UNIFORM_TOLERANCE`, every column is linearly interpolated onto a uniform
        grid at the median step and ``resampled_from`` is set (callers should warn).

    Raises
    ------
    ValueError
        Missing ``time`` column, no acceleration columns, unknown selected column, ragged
        row, empty/unparsable/NaN/infinite value, time not strictly increasing, fewer than
        two rows, or a record shorter than ``min_duration``.
    FileNotFoundError
        If ``path`` does not exist.
    """
    path = str(path)
    rows = _data_rows(path)
    try:
        _, header = next(rows)
    except StopIteration:
        raise ValueError(f"{path}: file is empty (expected a header row)") from None
    lowered = [h.lower() for h in header]
    if lowered.count("time") != 1:
        problem = "no 'time' column" if "time" not in lowered else "several 'time' columns"
        raise ValueError(f"{path}: {problem} in header {header}")
    for i, name in enumerate(header):
        if not name:
            raise ValueError(f"{path}: header column {i + 1} has no name")
        if header.index(name) != i:
            raise ValueError(f"{path}: column name {name!r} appears twice in the header")
    time_index = lowered.index("time")
    chosen = _select(path, header, time_index, columns)
    times, time_texts, lines, values = [], [], [], [[] for _ in chosen]
    for row, (line, cells) in enumerate(rows, start=1):
        if len(cells) != len(header):
            raise ValueError(f"{path}: row {row} (line {line}) has {len(cells)} fields, "
                             f"the header has {len(header)}")
        times.append(_parse(path, header[time_index], row, line, cells[time_index]))
        time_texts.append(cells[time_index])
        lines.append(line)
        for out, i in zip(values, chosen):
            out.append(_parse(path, header[i], row, line, cells[i]))
    if len(times) < 2:
        raise ValueError(f"{path}: need at least two data rows, found {len(times)}")
    t = np.array(times)
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0.0)
    if bad.size:
        k = int(bad[0]) + 1
        raise ValueError(f"{path}: time is not strictly increasing at row {k + 1} "
                         f"(line {lines[k]}): {times[k]!r} s after {times[k - 1]!r} s")
    data = {header[i]: np.array(v) for i, v in zip(chosen, values)}
    mean_step = (t[-1] - t[0]) / (t.size - 1)
    resampled_from = None
    # Rounding allowance capped at a quarter step: coarser printing cannot tell jitter apart.
    tolerance = max(UNIFORM_TOLERANCE * mean_step,
                    min(1.001 * _resolution(time_texts), 0.25 * mean_step))
    if np.max(np.abs(dt - mean_step)) > tolerance:
        step = float(np.median(dt))
        grid = t[0] + step * np.arange(int(np.floor((t[-1] - t[0]) / step + 1e-9)) + 1)
        data = {name: np.interp(grid, t, v) for name, v in data.items()}
        resampled_from = (float(dt.min()), float(dt.max()))
        mean_step = step
    record = AccelerationRecord(path, 1.0 / mean_step, float(t[0]), data, resampled_from)
    if record.duration < min_duration - 1e-9:
        raise ValueError(f"{path}: record lasts {record.duration:.3g} s "
                         f"({record.n_samples} samples at {record.fs:.6g} Hz); at least "
                         f"{min_duration:g} s is needed (ISO 2631-1 MTVV window)")
    return record
