"""Digital application of the ISO 2631-1 weightings to sampled records.

Each analog section of :func:`~suspension_gym.envs.comfort.weighting.analog_sections` is
mapped by the bilinear transform prewarped at the section's own pole frequency, giving a
``scipy.signal`` SOS array for :func:`scipy.signal.sosfilt`. The bilinear transform
compresses the frequency axis near Nyquist: at fs = 200 Hz, Wk is 18.3 dB low at 80 Hz
unprewarped and still 7.7 dB low prewarped per section, since prewarping makes each
section exact at one frequency only. The relative error of a digital weighting at rate
``fs`` grows like ``3 (f / fs)^2``. :func:`weighted` therefore runs
the filter at an integer multiple ``m`` of the record's rate: it upsamples with a
long linear-phase interpolation filter, filters, and keeps every ``m``-th sample.

Accuracy of :func:`weighted` (checked by ``tests/comfort/test_filtering.py``): the complex
gain is within 0.5 % of the analog weighting (measured <= 0.34 %) for
``f <= min(0.8 fs/2, band_hz)`` at every ``fs``, ``band_hz`` defaulting to 100 Hz, the
upper band limit of the ISO weightings. Above ``band_hz`` the *relative* error grows
(about 9 % at 400 Hz for fs = 1 kHz), but the weight itself falls like ``f^-3`` there
(|Wk| < 0.09 above 100 Hz), so the absolute error stays below 1e-3. Pass
``band_hz=0.4 * fs`` to hold 1 % up to 0.8 Nyquist at the cost of a higher internal rate
(the bilinear error there is about ``(pi/32)^2`` where the weight falls like ``f^-3``).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy import signal as sps

from .weighting import _natural_frequency, analog_sections, canonical_name

WEIGHTING_TOP_BAND_HZ = 80.0
"""Highest one-third-octave band of Wk and Wd in ISO 2631-1 (Table 3) [Hz]: a record sampled
below twice this misses part of what the weighting weighs."""

WEIGHTING_PEAK_HZ = {"Wk": 8.0, "Wd": 2.0}
"""Upper end of each weighting's plateau [Hz] (Wk 4-8 Hz, Wd 0.5-2 Hz): below twice this a
record cannot hold the band the weighting weighs most (e.g. a time column in milliseconds)."""


def weighting_rate_check(fs: float, weighting: str) -> str | None:
    """Raise ``ValueError`` for a sample rate [Hz] below twice :data:`WEIGHTING_PEAK_HZ`;
    return a warning (text) below twice :data:`WEIGHTING_TOP_BAND_HZ`; None when fine."""
    family = "Wd" if canonical_name(weighting).startswith("Wd") else "Wk"
    peak = WEIGHTING_PEAK_HZ[family]
    if fs < 2.0 * peak:
        raise ValueError(f"sampled at {fs:.6g} Hz (time step {1.0 / fs:.6g} s): too slow to hold "
                         f"the band up to {peak:g} Hz where {family} weighs most; is the time in "
                         "milliseconds? It must be in seconds")
    if fs < 2.0 * WEIGHTING_TOP_BAND_HZ:
        return (f"sampled at {fs:.6g} Hz: the {family} weighting reaches {WEIGHTING_TOP_BAND_HZ:g} Hz, "
                f"the record only {fs / 2:.6g} Hz, so a_w, VDV and MTVV miss the content above")
    return None


ACCURATE_UP_TO_HZ = 100.0
"""Highest frequency [Hz] for which :func:`weighted` keeps its 0.5 % accuracy target."""

OVERSAMPLING_RATIO = 32.0
"""Internal rate per Hz of the accurate band: bilinear error ~ 3 (pi/32)^2 / 3 ~ 0.3 %."""

_INTERP_HALF_LENGTH = 24
"""Interpolation filter half-length, in input samples (taps = 2 * 24 * m + 1)."""

_INTERP_KAISER_BETA = 8.0
"""Kaiser window beta of the interpolation filter (~80 dB image rejection)."""


def _bilinear_quadratic(c2: float, c1: float, c0: float, k: float) -> np.ndarray:
    """``(c2 s^2 + c1 s + c0) (1 + q)^2`` at ``s = k (1 - q)/(1 + q)``, in powers of ``q = 1/z``."""
    k2 = k * k
    return np.array([c2 * k2 + c1 * k + c0, 2.0 * (c0 - c2 * k2), c2 * k2 - c1 * k + c0])


def _prewarped_bilinear(row: np.ndarray, fs: float, band_hz: float) -> np.ndarray:
    # Prewarping at a pole above the band of interest would shift the whole band (at
    # 260 Hz, a 100 Hz pole prewarped exactly maps 8 Hz to 3.7 Hz); such sections are
    # matched at the top of the band instead.
    wp = min(_natural_frequency(row), 2.0 * np.pi * band_hz)
    k = wp / np.tan(wp / (2.0 * fs))
    # A first-order row is a quadratic with c2 = 0; its (1 + q)^2 factor leaves a common
    # root at q = -1 (z = -1) in numerator and denominator, removed here.
    b = _bilinear_quadratic(*row[:3], k)
    a = _bilinear_quadratic(*row[3:], k)
    if row[3] == 0.0:
        b = np.r_[np.polydiv(b[::-1], [1.0, 1.0])[0][::-1], 0.0]
        a = np.r_[np.polydiv(a[::-1], [1.0, 1.0])[0][::-1], 0.0]
    return np.r_[b / a[0], a / a[0]]


def digital_sos(weighting: str, fs: float, *, band_hz: float | None = None) -> np.ndarray:
    """Digital SOS of a weighting at sample rate ``fs``, without oversampling.

    Parameters
    ----------
    weighting : str
        One of ``"Wk"``, ``"Wd"``, ``"Wk_seed001"``, ``"Wk_seed003"``.
    fs : float
        Sample rate [Hz].
    band_hz : float, optional
        Top of the frequency band that matters [Hz], default ``0.4 fs`` (0.8 Nyquist).
        Each section is prewarped at its pole frequency, or at ``band_hz`` if lower.

    Returns
    -------
    numpy.ndarray
        ``(n_sections, 6)`` array for :func:`scipy.signal.sosfilt`. Its relative error
        against the analog weighting is about ``3 (f/fs)^2`` (0.5 % at 80 Hz for
        ``fs = 2 kHz``); :func:`weighted` oversamples records sampled slower than 3.2 kHz.
    """
    fs = _check_fs(fs)
    band = 0.4 * fs if band_hz is None else min(float(band_hz), 0.4 * fs)
    return np.array([_prewarped_bilinear(row, fs, band)
                     for row in analog_sections(canonical_name(weighting))])


def _band(fs: float, band_hz: float | None) -> float:
    if band_hz is None:
        return min(0.4 * fs, ACCURATE_UP_TO_HZ)
    band_hz = float(band_hz)
    if not (np.isfinite(band_hz) and band_hz > 0.0):
        raise ValueError(f"band_hz must be positive and finite, got {band_hz}")
    return min(band_hz, 0.4 * fs)


def oversampling_factor(fs: float, band_hz: float | None = None) -> int:
    """Integer factor ``m`` by which :func:`weighted` raises the rate ``fs`` [Hz] internally.

    ``m = ceil(32 * band / fs)`` with ``band = min(band_hz, 0.4 fs)`` [Hz] and ``band_hz``
    defaulting to 100 Hz: ``m = 13`` for records sampled at up to 250 Hz, 1 from 3.2 kHz.
    """
    fs = _check_fs(fs)
    return max(1, math.ceil(OVERSAMPLING_RATIO * _band(fs, band_hz) / fs - 1e-9))


@lru_cache(maxsize=16)
def _interpolation_filter(m: int) -> np.ndarray:
    taps = sps.firwin(2 * _INTERP_HALF_LENGTH * m + 1, 1.0 / m,
                      window=("kaiser", _INTERP_KAISER_BETA))
    taps.setflags(write=False)
    return taps


def weighted(signal, fs: float, weighting: str = "Wk", *, axis: int = -1,
             band_hz: float | None = None, oversample: int | None = None) -> np.ndarray:
    """Frequency-weighted acceleration ``a_w`` of a sampled record.

    The filter starts at rest (the record is taken as zero before its first sample), so
    remove any static offset such as gravity first: the 0.4 Hz high-pass needs several
    seconds to forget a step. The oversampled record is held in memory (13 times the
    input for records sampled at up to 250 Hz).

    Parameters
    ----------
    signal : array_like
        Acceleration [m/s^2], time along ``axis``; other axes are a batch.
    fs : float
        Sample rate [Hz].
    weighting : str, default "Wk"
        One of ``"Wk"``, ``"Wd"``, ``"Wk_seed001"``, ``"Wk_seed003"``.
    axis : int, default -1
        Time axis.
    band_hz : float, optional
        Band [Hz] in which the weighting must be accurate (0.5 % below 100 Hz, 1 % above);
        default ``min(0.8 fs/2, 100 Hz)``. Larger values (up to ``0.4 fs``) raise the
        internal rate.
    oversample : int, optional
        Internal rate multiple, overriding the one :func:`oversampling_factor` derives from
        ``band_hz``. ``1`` filters at ``fs`` directly (see :func:`digital_sos`).

    Returns
    -------
    numpy.ndarray
        Weighted acceleration [m/s^2], same shape as ``signal``.

    Raises
    ------
    ValueError
        For an unknown weighting, ``fs <= 0``, a non-finite signal or ``oversample < 1``.
    """
    x = np.asarray(signal, dtype=float)
    if not np.all(np.isfinite(x)):
        raise ValueError("signal contains NaN or infinite values")
    m = oversampling_factor(fs, band_hz) if oversample is None else int(oversample)
    if m < 1:
        raise ValueError(f"oversample must be >= 1, got {oversample}")
    sos = digital_sos(weighting, fs * m, band_hz=_band(fs, band_hz))
    if x.shape[axis] == 0:
        return x.copy()
    if m == 1:
        return sps.sosfilt(sos, x, axis=axis)
    up = sps.resample_poly(x, m, 1, axis=axis, window=_interpolation_filter(m))
    y = sps.sosfilt(sos, up, axis=axis)
    # The interpolator is band-limited to the input Nyquist, so plain decimation is alias-free.
    return np.take(y, np.arange(0, up.shape[axis], m), axis=axis)


def _check_fs(fs: float) -> float:
    fs = float(fs)
    if not (np.isfinite(fs) and fs > 0.0):
        raise ValueError(f"sample rate must be positive and finite, got {fs}")
    return fs
