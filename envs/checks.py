"""The package's checks of positive numbers, so every parameter is rejected in the same words.

``positive("dt", 0)`` raises ``ValueError("dt must be a positive finite number, got 0")``;
``check_positive(params, "sprung_mass")`` names the field as ``QuarterCarParams.sprung_mass``.
"""

from __future__ import annotations

import math
from numbers import Real


def positive(name: str, value: object, allow_zero: bool = False) -> float:
    """``value`` as a float if it is a finite real number > 0 (>= 0 with ``allow_zero``).

    Raises ``ValueError`` naming ``name`` otherwise (booleans and strings are not numbers).
    """
    ok = isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)
    if not (ok and (value >= 0 if allow_zero else value > 0)):
        need = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name} must be a {need} finite number, got {value!r}")
    return float(value)


def check_positive(obj: object, *names: str, allow_zero: bool = False) -> None:
    """:func:`positive` for fields ``names`` of ``obj``, named ``<Class>.<field>``."""
    for name in names:
        positive(f"{type(obj).__name__}.{name}", getattr(obj, name), allow_zero)
