"""Vocabulary of measured logs: column names per model, their SI units and accepted unit aliases.

A log column is an *input* (``time``, ``road*``, ``force*``) or a measured *output*; outputs are
named as the core model's outputs (:mod:`suspension_gym.envs.physics.models`), so a replay
can be compared column by column. The unit table converts the few non-SI units a manifest
may declare (``mm``, ``g``, ``kN``, ...) into SI at read time.
"""

from __future__ import annotations

from ..physics.params import GRAVITY

QUARTER_CAR_OUTPUTS = ("body_acc", "wheel_acc", "susp_defl", "body_disp", "wheel_disp", "tire_force")
"""Measurable outputs of the quarter-car models (also the in-wheel quarter car)."""

HALF_CAR_OUTPUTS = (
    "seat_acc_front", "seat_acc_rear",
    *(f"{name}_{end}" for end in ("front", "rear") for name in QUARTER_CAR_OUTPUTS),
)
"""Measurable outputs of the half car: per-axle quarter-car names plus the two seats."""

ROAD_COLUMNS = {
    "quarter_car": ("road",),
    "in_wheel_quarter_car": ("road",),
    "half_car": ("road_front", "road_rear"),
}
"""Model -> road input columns [m] (elevation under each tyre), in model road-input order."""

FORCE_COLUMNS = {
    "quarter_car": ("force",),
    "in_wheel_quarter_car": ("force",),
    "half_car": ("force_front", "force_rear"),
}
"""Model -> actuator force-command columns [N] (optional, default 0), in actuator order."""

OUTPUT_COLUMNS = {
    "quarter_car": QUARTER_CAR_OUTPUTS,
    "in_wheel_quarter_car": QUARTER_CAR_OUTPUTS,
    "half_car": HALF_CAR_OUTPUTS,
}
"""Model -> measurable output columns."""


def quantity(column: str) -> str:
    """Physical quantity of a column: ``time``, ``length``, ``acceleration`` or ``force``."""
    if column == "time":
        return "time"
    if column.startswith(("road", "susp_defl", "body_disp", "wheel_disp", "seat_disp")):
        return "length"
    if "_acc" in column:
        return "acceleration"
    if column.startswith(("force", "tire_force")):
        return "force"
    raise ValueError(f"unknown column {column!r}")


SI_UNITS = {"time": "s", "length": "m", "acceleration": "m/s^2", "force": "N"}
"""Quantity -> SI unit every column is converted to."""

UNIT_FACTORS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3},
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "acceleration": {"m/s^2": 1.0, "m/s2": 1.0, "m/s**2": 1.0, "mm/s^2": 1e-3, "g": GRAVITY},
    "force": {"N": 1.0, "kN": 1e3},
}
"""Quantity -> {unit as written in a manifest: factor to SI}."""


def unit_factor(column: str, unit: str, where: str) -> float:
    """Factor turning values of ``column`` given in ``unit`` into SI; ``ValueError`` if unknown."""
    table = UNIT_FACTORS[quantity(column)]
    key = str(unit).strip()
    if key not in table:
        raise ValueError(f"{where}: unit {unit!r} of column {column!r} is not a unit of "
                         f"{quantity(column)}; use one of {', '.join(table)}")
    return table[key]
