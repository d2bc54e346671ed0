"""One cell of a measured CSV table as a finite number, with an error that says where.

Shared by the readers of measured records (:mod:`.comfort.records`) and of measured logs
(:mod:`.diagnosis.logs`), so both reject the same cells with the same words.
"""

from __future__ import annotations

import math


def cell_location(path: str, column: str, row: int, line: int) -> str:
    """``"<path>: column '<name>', row <row> (line <line>)"``: data row ``row`` (1-based,
    header and skipped lines not counted) on file line ``line``."""
    return f"{path}: column {column.strip()!r}, row {row} (line {line})"


def parse_number(text: str, where: str) -> float:
    """``text`` (surrounding blanks ignored) as a finite float.

    Raises
    ------
    ValueError
        ``"<where>: empty value"``, ``"<where>: cannot parse '<text>' as a number"``,
        ``"<where>: value is NaN"`` or ``"<where>: value is infinite"``.
    """
    text = text.strip()
    if not text:
        raise ValueError(f"{where}: empty value")
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{where}: cannot parse {text!r} as a number") from None
    if math.isnan(value):
        raise ValueError(f"{where}: value is NaN")
    if math.isinf(value):
        raise ValueError(f"{where}: value is infinite")
    return value
