"""Random-road responses in closed form: output PSD = |FRF|^2 x road PSD.

For a linear vehicle at speed ``V`` [m/s] over a road of one-sided spatial PSD ``Gd(n)``
[m^3], the one-sided temporal PSD of an output ``y`` is ``|H_y(f)|^2 Gd(f / V) / V``
[unit^2/Hz] and its variance the integral over ``f``. These are expectations over all road
realisations, so they carry none of the random-road scatter of a 10 s or 30 s simulation.
The FRFs come from the core (:func:`suspension_gym.envs.physics.frf.road_frf`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.integrate import trapezoid

from ..physics.frf import road_frf
from ..physics.network import VehicleModel
from ..physics.statespace import StateSpace

PsdFn = Callable[[np.ndarray], np.ndarray]
"""Spatial road PSD ``Gd(n)``: cycles/m -> m^3."""


def output_psds(model: VehicleModel | StateSpace, f_hz: np.ndarray, speed: float, road_psd: PsdFn,
                outputs, weightings: dict[str, Callable[[np.ndarray], np.ndarray]] | None = None,
                road_offsets=None) -> dict[str, np.ndarray]:
    """One-sided temporal PSD of each output [unit^2/Hz] on the grid ``f_hz`` [Hz].

    ``weightings`` maps an output name to a complex weighting ``W(f)`` (e.g. ISO 2631 Wk)
    that multiplies that output's FRF; other outputs are unweighted. Multi-wheel models get
    the wheelbase delay through the core's ``road_frf(..., speed=...)``.
    """
    f = np.asarray(f_hz, dtype=float)
    frf = road_frf(model, f, speed=speed, outputs=list(outputs), road_offsets=road_offsets)
    road = road_psd(f / speed) / speed
    out = {}
    for name, h in frf.items():
        gain = np.abs(h) ** 2
        if weightings and name in weightings:
            gain = gain * np.abs(weightings[name](f)) ** 2
        out[name] = gain * road
    return out


def psd_rms(f_hz: np.ndarray, psd: np.ndarray) -> float:
    """RMS [unit] of a one-sided PSD [unit^2/Hz] sampled on ``f_hz`` (trapezoid rule)."""
    return float(np.sqrt(trapezoid(psd, f_hz)))


def state_rate_system(model: VehicleModel, states: dict[str, str]) -> StateSpace:
    """The model's linear system with outputs = time derivatives of some of its states.

    ``states`` maps an output name to a state name. Row ``i`` of ``x' = A x + B u`` *is*
    the derivative of state ``i``, so ``C = A[rows]``, ``D = B[rows]``: used for the
    velocity across a rubber mount's dashpot (seed 003 power dissipation).
    """
    ss = model.state_space()
    rows = [ss.states.index(s) for s in states.values()]
    return StateSpace(ss.A, ss.B, ss.A[rows], ss.B[rows], ss.states, ss.inputs, tuple(states))


def peak_in_band(f_hz: np.ndarray, psd: np.ndarray, band: tuple[float, float]) -> tuple[float, float]:
    """``(frequency [Hz], value)`` of the largest PSD sample with ``band[0] <= f <= band[1]``."""
    f = np.asarray(f_hz, dtype=float)
    sel = np.flatnonzero((f >= band[0]) & (f <= band[1]))
    if sel.size == 0:
        raise ValueError(f"no frequency in band {band} Hz")
    i = sel[int(np.argmax(psd[sel]))]
    return float(f[i]), float(psd[i])


def resonance_grid(f_hz: np.ndarray, model: VehicleModel | StateSpace, widths: float = 8.0,
                   points: int = 33) -> np.ndarray:
    """``f_hz`` plus dense points around every lightly damped mode of ``model`` [Hz].

    A soft rubber mount gives a sharp resonance that a fixed log grid can step over; around
    each pole ``lambda`` this adds ``points`` samples within ``widths`` half-power
    half-widths (``|Re lambda| / 2 pi``) of ``|lambda| / 2 pi``, inside the grid's range.
    """
    A = model.state_space().A if isinstance(model, VehicleModel) else model.A
    f = np.asarray(f_hz, dtype=float)
    extra = []
    for lam in np.linalg.eigvals(A):
        if lam.imag <= 0:
            continue
        f0, half = abs(lam) / (2 * np.pi), abs(lam.real) / (2 * np.pi)
        if half < 0.05 * f0:  # only sharp peaks need help
            extra.append(f0 + half * np.linspace(-widths, widths, points))
    if not extra:
        return f
    g = np.concatenate([f, *extra])
    return np.unique(g[(g >= f[0]) & (g <= f[-1])])
