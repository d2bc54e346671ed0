"""Seed 000 signal processing and obstacle geometry.

* :func:`measured_derivatives` - what seed ``000_2757edbcc49af7e7.txt`` (section 6) did to its
  road-test records: wheel-centre displacement recorded at 100 Hz, cubic-spline
  interpolation, velocity and acceleration by central differences, 4th-order Butterworth
  low-pass at 16 Hz. Applied to simulated displacements it makes our wheel-centre curves
  comparable with the paper's (the raw model acceleration has obstacle-edge spikes far
  above 16 Hz that the paper's processing cannot show).
* :func:`rigid_wheel_envelope` - the road as seen by the centre of a rigid wheel. The
  paper's MSC.Adams contact acts between solid tyre and obstacle geometries, so a 44 mm
  block is climbed along a circular arc starting ~0.15 m ahead of it; a point-contact tyre
  model needs that effective profile, not the raw block.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import butter, sosfiltfilt

from ..roads import ProfileRoad, Road

MEASUREMENT_RATE = 100.0
"""Recording frequency of the road tests [Hz]."""
CUTOFF = 16.0
"""Butterworth low-pass cut-off [Hz]."""
ORDER = 4
"""Butterworth order."""


def measured_derivatives(time: np.ndarray, displacement: np.ndarray, out_rate: float = 1000.0
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Displacement [m] -> ``(t, z, v, a)`` [s, m, m/s, m/s^2] as the paper processed it.

    ``displacement`` (..., T) is sampled at ``time`` (T,), uniformly and faster than 100 Hz;
    it is decimated to 100 Hz (the recorder), spline-interpolated to ``out_rate`` [Hz],
    differentiated twice by central differences and low-passed. The paper does not say
    whether the filter ran forwards only; we run it forwards and backwards (zero phase),
    the usual post-processing choice, which keeps the peaks where they occurred.
    """
    time = np.asarray(time, dtype=float)
    step = round(1.0 / (MEASUREMENT_RATE * (time[1] - time[0])))
    if step < 1:
        raise ValueError("the simulated record must be sampled at 100 Hz or faster")
    t_meas = time[::step]
    z_meas = np.asarray(displacement, dtype=float)[..., ::step]
    t = np.arange(t_meas[0], t_meas[-1], 1.0 / out_rate)
    z = CubicSpline(t_meas, z_meas, axis=-1)(t)
    v = np.gradient(z, t, axis=-1)
    a = np.gradient(v, t, axis=-1)
    sos = butter(ORDER, CUTOFF, fs=out_rate, output="sos")
    return t, z, sosfiltfilt(sos, v, axis=-1), sosfiltfilt(sos, a, axis=-1)


def dominant_frequency(t: np.ndarray, signal: np.ndarray, band: tuple[float, float] = (1.0, CUTOFF)
                       ) -> float:
    """Frequency [Hz] of the largest Fourier amplitude of a transient within ``band``.

    The record is zero-padded to 16x its length so the peak is located to a fraction of
    the 1/T resolution.
    """
    n = 16 * signal.shape[-1]
    spec = np.abs(np.fft.rfft(signal - np.mean(signal), n=n))
    f = np.fft.rfftfreq(n, t[1] - t[0])
    sel = (f >= band[0]) & (f <= band[1])
    return float(f[sel][np.argmax(spec[sel])])


def rigid_wheel_envelope(road: Road, radius: float, x_start: float, x_end: float, dx: float = 1e-3
                         ) -> ProfileRoad:
    """Height of a rigid wheel of ``radius`` [m] resting on ``road``, over [x_start, x_end] [m].

    The wheel centre above ``x`` sits at ``max_s (z(x + s) + sqrt(R^2 - s^2)) - R`` over
    ``|s| <= R``: the first point of the road the rim touches. On flat road it equals the
    road; tyre compliance is left to the contact law (``tire_contact``).
    """
    if not (math.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be positive, got {radius!r}")
    m = math.ceil(radius / dx)
    x = x_start + dx * np.arange(math.ceil((x_end - x_start) / dx) + 1)
    z = road.elevation(x_start + dx * np.arange(-m, x.size + m))
    best = np.full(x.size, -np.inf)
    for j in range(-m, m + 1):
        s = j * dx
        if abs(s) > radius:
            continue
        lift = math.sqrt(radius * radius - s * s) - radius
        best = np.maximum(best, z[m + j:m + j + x.size] + lift)
    return ProfileRoad(x0=float(x[0]), dx=dx, z=best)
