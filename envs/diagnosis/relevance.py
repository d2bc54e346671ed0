"""When fitted values are a practical no-change: "nominal within tolerance".

A manufacturer's data sheet, a scale and a measurement chain are not better than a few per
cent, so a fitted change of that size explains residuals of the measurement or of model form,
not of the car. These rules say, per candidate kind, what counts as no change; a candidate
whose values fall under them is reported, never selected.
"""

from __future__ import annotations

import math

import numpy as np

from ..config import Vehicle
from .candidates import Candidate

PARAMETER_TOLERANCE = 0.05
"""Relative change of a nominal parameter (or an actuator gain) below which it is "nominal
within tolerance": manufacturers' data and a measurement chain are not better than that."""
SENSOR_GAIN_TOLERANCE = 0.05
"""Relative sensor-gain change below which a sensor is "nominal within tolerance": as for the
parameters, a calibrated chain's gain is not known better than that (accelerometer sensitivity
tolerances are a few per cent), and a model-form mismatch elsewhere (a mount law outside the
catalogue, seen at 3.1 %) is absorbed by a small gain change otherwise."""
SENSOR_OFFSET_TOLERANCE = 0.05
"""Sensor offset below this fraction of the channel's RMS is "nominal within tolerance"."""
OFFSET_SHIFT_TOLERANCE = 0.25
"""Sensor offset below this fraction of the mean shift that the explanation's vehicle effects
give its channel is their model form, not the sensor: an asymmetric damper pumps the mean
deflection by centimetres, and a real damper's knees, which the catalogue's law does not follow
exactly, leave a mean error of about a tenth of that (an independent asymmetric damper with
knees: 0.83 mm beside a 10 mm shift), which an offset absorbs."""
ASYMMETRY_TOLERANCE = 0.15
"""Rebound/compression damping ratio within this of 1 is a symmetric damper."""
KNEE_TOLERANCE = 0.15
"""High-speed over low-speed damping slope within this of 1 is a linear damper."""
FRICTION_TOLERANCE = 0.005
"""Friction below this fraction of the static tyre load is negligible."""
LAG_TOLERANCE = 5e-4
"""Lag time constant and dead time both below this are no actuator dynamics [s]."""


def irrelevance(cand: Candidate, values: dict[str, float], nominal: Vehicle,
                intervals: dict[str, tuple[float, float]] | None = None) -> str | None:
    """Why ``values`` are a practical no-change (``None`` when they are a real effect).

    ``intervals``: 95 % confidence intervals of the parameters; a change whose interval
    contains the no-change value is not established either.
    """
    iv = intervals or {}

    def contains(name: str, value: float) -> bool:
        lo, hi = iv.get(name, (np.nan, np.nan))
        return bool(lo <= value <= hi)

    if cand.kind in ("parameter", "gain") or cand.name.startswith("sensor_gain"):
        s = cand.specs[0]
        ref = _nominal_value(nominal, cand.fields[0]) if cand.kind == "parameter" else 1.0
        tol = SENSOR_GAIN_TOLERANCE if cand.kind == "sensor" else PARAMETER_TOLERANCE
        change = values[s.name] / ref - 1.0
        if abs(change) < tol:
            return f"nominal within tolerance ({100 * change:+.1f} %, tolerance {100 * tol:.0f} %)"
        if contains(s.name, ref):
            return f"nominal within uncertainty ({100 * change:+.1f} %, interval contains nominal)"
        return None
    if cand.name.startswith("sensor_offset"):
        b = values["offset"]
        if abs(b) < SENSOR_OFFSET_TOLERANCE * cand.scale:
            return f"offset {b:.3g} below {100 * SENSOR_OFFSET_TOLERANCE:.0f} % of the channel RMS"
        if contains("offset", 0.0):
            return "offset interval contains 0"
        return None
    if cand.name == "damper_asymmetry":
        ratio = values["rebound_damping"] / values["compression_damping"]
        if abs(ratio - 1.0) < ASYMMETRY_TOLERANCE:
            return f"rebound/compression ratio {ratio:.3g}: a symmetric damper (a damping change)"
        return None
    if cand.name == "damper_knee":
        ratio, knee = values["high_speed_ratio"], values["knee_velocity"]
        if abs(ratio - 1.0) < KNEE_TOLERANCE:
            return f"high/low-speed slope ratio {ratio:.3g}: a linear damper"
        if knee >= cand.scale:
            return f"knee {knee:.3g} m/s above the 95th percentile of strut speed ({cand.scale:.3g} m/s)"
        if contains("high_speed_ratio", 1.0):
            return "slope-ratio interval contains 1"
        return None
    if cand.name == "coulomb_friction":
        f = values["friction_force"]
        if f < FRICTION_TOLERANCE * cand.scale:
            return f"friction {f:.3g} N below {100 * FRICTION_TOLERANCE:.1f} % of the static load"
        return None
    if cand.name in ("bump_stop", "rebound_stop"):
        if values["clearance"] >= cand.scale:
            return f"clearance {values['clearance']:.3g} m beyond the largest deflection on that side"
        return None
    if cand.kind == "chain" and cand.specs:
        rep = cand.report(values, nominal)
        # The filter's own group delay counts: 4th-order Butterworth, 2.61 / (2 pi fc).
        lag = rep["delay"] + 2.6131 / (2 * math.pi * rep["cutoff"])
        if lag < LAG_TOLERANCE:
            return "measurement-chain delay below 0.5 ms"
        return None
    if cand.name == "actuator_lag":
        rep = cand.report(values, nominal)
        if rep["time_constant"] < LAG_TOLERANCE and rep["delay"] < LAG_TOLERANCE:
            return "lag time constant and dead time both below 0.5 ms"
        return None
    return None


def offset_confounded(offset: float, shift: float) -> str | None:
    """Why a sensor ``offset`` is the explanation's model form (``None`` when it is not).

    ``shift``: change of the channel's mean replay that the explanation's vehicle effects make
    (same unit as ``offset``).
    """
    if abs(offset) < OFFSET_SHIFT_TOLERANCE * abs(shift):
        return (f"offset {offset:.3g} within {100 * OFFSET_SHIFT_TOLERANCE:.0f} % of the mean shift "
                f"{shift:.3g} that the other effects give the channel: their model form, not the sensor")
    return None


def _nominal_value(vehicle: Vehicle, field: str) -> float:
    return float(getattr(vehicle.params, field))
