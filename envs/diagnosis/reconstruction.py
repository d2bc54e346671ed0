"""How a replay turns logged input samples into the road and force the model is driven by.

The replay's default reads the inputs the way a controller writes them: the force column is a
digital command **held** from its sample to the next, the road a profile **linear** between
samples, and an output at a sample sees the command of the interval just ended. That is exact
when the command is logged as issued (the catalogue benchmark, a rig whose log stores the
controller's output).

A data-acquisition system that *measures* the inputs (a force transducer, the command voltage,
a rig's actuator displacement, a profilometer) records them like the outputs: through the same
anti-alias filter, sampled at the same instants. The logged samples are then samples of
continuous, band-limited signals, and a held command is half a sample late against them (at
25 Hz, 0.4 rad) while a straight line between road samples loses ``sinc^2(f dt)`` of their
content. For such **sampled inputs** the replay reconstructs the band-limited signals:

* the held value of interval ``k`` is chosen so that the staircase has the signal's in-band
  content: samples advanced by half a step and divided by the hold's droop,
  ``exp(i pi f dt) / sinc(f dt)``;
* the road between samples stays linear, its node values divided by the interpolation's
  droop ``sinc^2(f dt)``;
* what an output at a sample sees directly (an acceleration's share of the actuator force,
  a tyre load's share of the road) is the input at that same instant: the logged sample
  itself, and the central-difference road rate.

An actuator dead time ``delay`` shifts the band-limited command (``exp(-2 pi i f delay)``), so
it is smooth in ``delay`` as the held one is. Filters are applied with one FFT of the
even extension of each column (no jump at the ends), which is exact in the interior and
touches only the first and last samples; the diagnosis skips the first second anyway.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class SampledInputs:
    """Replay inputs of one log under the sampled-input reading (arrays ``(T, n)``, SI units)."""

    road: np.ndarray
    """Road node values driving the states, linear between samples [m]."""
    force: np.ndarray
    """Held force of each interval driving the states (delayed, not yet scaled by a gain) [N]."""
    road_now: np.ndarray
    """Road at each sample instant, for the outputs' direct terms [m]."""
    rate_now: np.ndarray
    """Road rate at each sample instant (central difference) [m/s]."""
    force_now: np.ndarray
    """Force at each sample instant (delayed), for the outputs' direct terms [N]."""


def band_limited(x: np.ndarray, dt: float, response) -> np.ndarray:
    """Columns of ``x`` ``(T, n)`` sampled every ``dt`` [s] through ``response(f)`` (``f`` [Hz]).

    The even extension ``[x, x reversed]`` keeps the circular FFT free of a jump at the ends.
    """
    x = np.asarray(x, dtype=float)
    t = x.shape[0]
    if t < 2 or not np.any(x):
        return x.copy()
    ext = np.concatenate([x, x[::-1]], axis=0)
    f = np.fft.rfftfreq(2 * t, dt)
    h = np.asarray(response(f))
    return np.fft.irfft(np.fft.rfft(ext, axis=0) * h[:, None], n=2 * t, axis=0)[:t]


def central_rate(road: np.ndarray, dt: float) -> np.ndarray:
    """Road rate at every sample [m/s]: central differences, one-sided at the ends."""
    road = np.asarray(road, dtype=float)
    if road.shape[0] < 2:
        return np.zeros_like(road)
    return np.gradient(road, dt, axis=0)


def sampled_inputs(road: np.ndarray, force: np.ndarray, dt: float, delay: float = 0.0) -> SampledInputs:
    """Band-limited reconstruction of logged ``road`` [m] and ``force`` [N] (see module docstring).

    ``dt``: sample period [s]; ``delay``: actuator dead time applied to the force [s].
    """
    shift = (lambda f: np.exp(-2j * np.pi * f * delay)) if delay > 0 else (lambda f: np.ones_like(f))
    # sinc(f dt) >= 2/pi up to the Nyquist frequency: the division stays bounded.
    held = band_limited(force, dt, lambda f: shift(f) * np.exp(1j * np.pi * f * dt) / np.sinc(f * dt))
    now = band_limited(force, dt, shift) if delay > 0 else np.asarray(force, dtype=float)
    nodes = band_limited(road, dt, lambda f: 1.0 / np.sinc(f * dt) ** 2)
    return SampledInputs(nodes, held, np.asarray(road, dtype=float), central_rate(road, dt), now)
