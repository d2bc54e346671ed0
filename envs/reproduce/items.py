"""One row of the reproduction table: a paper's number next to ours.

Every reproduced quantity becomes an :class:`Item`. Ids are stable, dotted and lower case
(``seed003.f_u.m2_17.6``): the first field is the seed, the rest name the quantity and the
case, so the JSON can be diffed between versions and tests can refer to rows by id.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

ITEM_KEYS = ("id", "paper", "quantity", "unit", "paper_value", "ours", "rel_diff", "note")
"""Keys of every JSON item, in output order."""

ID_PATTERN = re.compile(r"^seed00[0-4](\.[a-z0-9_+\-]+)+$")
"""Allowed ids: ``seedNNN`` then dot-separated lower-case fields (so ``m2_17.6`` is fine)."""

SIGNIFICANT_DIGITS = 6
"""Our values are rounded to this many significant digits in the JSON (noise below is numerics)."""


def _round(value: float | None) -> float | None:
    if value is None:
        return None
    value = float(value)
    if not math.isfinite(value) or value == 0.0:
        return value
    digits = SIGNIFICANT_DIGITS - 1 - math.floor(math.log10(abs(value)))
    return round(value, digits)


@dataclass(frozen=True)
class Item:
    """A reproduced quantity.

    ``rel_diff`` is ``(ours - paper_value) / |paper_value|`` (dimensionless), ``None`` where
    the paper gives no number (figures only, or a qualitative statement in ``note``).
    """

    id: str
    """Stable dotted id, see :data:`ID_PATTERN`."""
    paper: str
    """Where the paper's number comes from: seed file, table / section / equation."""
    quantity: str
    """What is compared, in words."""
    unit: str
    """Unit of ``paper_value`` and ``ours`` (``"-"`` dimensionless, ``"%"`` percent)."""
    paper_value: float | None
    """The paper's number, ``None`` if it reports none."""
    ours: float
    """Our number, computed from the package's models."""
    note: str = ""
    """How ours was computed and why it may differ."""

    def __post_init__(self) -> None:
        if not ID_PATTERN.match(self.id):
            raise ValueError(f"invalid reproduction id {self.id!r}; expected {ID_PATTERN.pattern}")
        if not (isinstance(self.ours, int | float) and math.isfinite(self.ours)):
            raise ValueError(f"{self.id}: ours must be a finite number, got {self.ours!r}")
        if self.paper_value is not None and not math.isfinite(self.paper_value):
            raise ValueError(f"{self.id}: paper_value must be finite or None")

    @property
    def rel_diff(self) -> float | None:
        """Relative difference to the paper [-], ``None`` without a (non-zero) paper value."""
        if self.paper_value is None or self.paper_value == 0:
            return None
        return (self.ours - self.paper_value) / abs(self.paper_value)

    def to_json(self) -> dict:
        """The JSON object, keys in :data:`ITEM_KEYS` order, numbers rounded."""
        return {
            "id": self.id,
            "paper": self.paper,
            "quantity": self.quantity,
            "unit": self.unit,
            "paper_value": self.paper_value,
            "ours": _round(self.ours),
            "rel_diff": _round(self.rel_diff),
            "note": self.note,
        }


def percent_change(new: float, old: float) -> float:
    """``100 (new - old) / old`` [%]."""
    return 100.0 * (new - old) / old


def check_unique(items: list[Item]) -> None:
    """Raise ``ValueError`` naming the first duplicated id."""
    seen: set[str] = set()
    for item in items:
        if item.id in seen:
            raise ValueError(f"duplicate reproduction id {item.id!r}")
        seen.add(item.id)


@dataclass
class SeedResult:
    """What one seed's reproduction returns: its table rows and the curves for its figures."""

    seed: str
    """``"seed000"`` ... ``"seed003"``."""
    items: list[Item]
    """Rows of the reproduction table."""
    data: dict[str, Any] = field(default_factory=dict)
    """Arrays the figures are drawn from (see :mod:`.figures`)."""
