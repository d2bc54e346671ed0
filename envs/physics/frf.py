"""Frequency responses to the road and closed-form RMS responses to random roads.

For a vehicle travelling at speed ``v`` every wheel sees the same road, delayed by its
distance behind the front axle, so the response to the road profile is
``H(f) = sum_j H_j(f) exp(-2 pi i f L_j / v)`` with ``L_j = -road_offsets[j]``. With a
one-sided spatial displacement PSD ``Gd(n)`` the temporal PSD is ``Gd(f / v) / v`` and
the variance of an output is ``integral |H(f)|^2 Gd(f/v)/v df``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.integrate import trapezoid

from .network import VehicleModel
from .statespace import StateSpace

FRF_OUTPUTS = {
    "quarter_car": ("body_acc", "tire_force", "susp_defl"),
    "in_wheel_quarter_car": ("body_acc", "tire_force", "susp_defl"),
    "half_car": ("seat_acc_front", "seat_acc_rear", "body_acc", "tire_force_front",
                 "tire_force_rear", "susp_defl_front", "susp_defl_rear"),
}
"""Default outputs: body/seat acceleration, dynamic tyre load, suspension travel."""


def road_frf(model: VehicleModel | StateSpace, freq_hz: np.ndarray, speed: float | None = None,
             outputs=None, road_offsets=None) -> dict[str, np.ndarray]:
    """Complex FRFs from road elevation to outputs [output unit / m].

    Without ``speed``: one FRF per (output, road input), keys ``"output/road_input"``.
    With ``speed`` [m/s]: the wheelbase-delayed sum over wheels, keys ``"output"``.
    """
    if isinstance(model, VehicleModel):
        ss = model.state_space()
        offsets = model.road_offsets
        if outputs is None:
            outputs = FRF_OUTPUTS.get(model.name, ss.outputs)
    else:
        ss = model
        offsets = road_offsets if road_offsets is not None else (0.0,) * sum(
            1 for n in ss.inputs if not n.endswith(("_rate", "_command")))
    per_input = ss.road_frf(freq_hz, outputs)
    if speed is None:
        return per_input
    if not speed > 0:
        raise ValueError(f"speed must be positive [m/s], got {speed!r}")
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    roads = [n for n in ss.inputs if not n.endswith(("_rate", "_command"))]
    result = {}
    for o in outputs if outputs is not None else ss.outputs:
        total = np.zeros(f.size, dtype=complex)
        for r, off in zip(roads, offsets, strict=True):
            total += per_input[f"{o}/{r}"] * np.exp(2j * np.pi * f * off / speed)
        result[o] = total
    return result


def random_road_rms(model: VehicleModel | StateSpace, psd: Callable[[np.ndarray], np.ndarray],
                    speed: float, outputs=None, n_min: float = 0.011, n_max: float = 2.83,
                    n_points: int = 4000, weighting: Callable[[np.ndarray], np.ndarray] | None = None,
                    road_offsets=None) -> dict[str, float]:
    """RMS of each output for a road of spatial PSD ``psd(n)`` [m^3] driven at ``speed``.

    ``weighting(f_hz) -> complex`` multiplies every FRF (e.g. ISO 2631 Wk for a_w). The
    integral runs over the road band ``[n_min, n_max]`` cycles/m on a log grid.
    """
    f = np.geomspace(n_min * speed, n_max * speed, n_points)
    frf = road_frf(model, f, speed=speed, outputs=outputs, road_offsets=road_offsets)
    road_psd = psd(f / speed) / speed
    w = 1.0 if weighting is None else np.abs(weighting(f)) ** 2
    return {k: float(np.sqrt(trapezoid(np.abs(h) ** 2 * w * road_psd, f))) for k, h in frf.items()}
