"""ISO 8608 random road profiles in space.

Displacement PSD (one-sided, waviness w = 2)::

    Gd(n) = Gd(n0) * (n / n0) ** -2,    n0 = 0.1 cycles/m,

with the class value ``Gd(n0)`` the *geometric mean* of the class bounds (A = 16e-6 m^3; using
the upper bound 32e-6 doubles the PSD). One-sided means ``var(z) = ∫_0^∞ Gd(n) dn``.

Two generators:

* :func:`iso8608_road` - harmonic superposition (random phases) over the ISO band
  0.011-2.83 cycles/m, evaluated with one inverse real FFT.
* :func:`shaping_filter_road` - first-order shaping filter driven by white noise, the form of
  seed 003 (``003_16a51ce0f608854a.txt``, eqs 11-12), for reproducing that paper.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.fft
from scipy.signal import lfilter

from ..checks import positive
from .base import ProfileRoad

__all__ = [
    "ISO8608_CLASSES",
    "ISO8608_N0",
    "iso8608_psd",
    "iso8608_road",
    "road_velocity_intensity",
    "shaping_filter_psd",
    "shaping_filter_road",
]

ISO8608_N0 = 0.1
"""Reference spatial frequency n0 of ISO 8608 [cycles/m]."""

ISO8608_CLASSES: dict[str, float] = {
    "A": 16e-6,
    "B": 64e-6,
    "C": 256e-6,
    "D": 1024e-6,
    "E": 4096e-6,
    "F": 16384e-6,
    "G": 65536e-6,
    "H": 262144e-6,
}
"""ISO 8608 class -> Gd(n0) [m^3], geometric mean of the class bounds."""


def _class_value(road_class: str) -> float:
    key = str(road_class).strip().upper()
    if key not in ISO8608_CLASSES:
        raise ValueError(
            f"unknown ISO 8608 road class {road_class!r}; valid: {', '.join(ISO8608_CLASSES)}"
        )
    return ISO8608_CLASSES[key]


def _check_rng(rng: object) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            "rng must be a numpy.random.Generator (e.g. numpy.random.default_rng(seed)), "
            f"got {type(rng).__name__}"
        )
    return rng


def _check_positive(name: str, value: float) -> float:
    return positive(name, value)


def road_velocity_intensity(gd_n0: float, speed: float, n0: float = ISO8608_N0) -> float:
    """Intensity ``q`` [m^2/s] of the white road velocity of an ISO 8608 road under one wheel.

    ``Gd(n) = Gd(n0) (n / n0)^-2`` seen at ``speed`` ``v`` has the one-sided temporal
    elevation PSD ``Gd(n0) n0^2 v / f^2``, so its velocity is white with one-sided PSD
    ``4 pi^2 Gd(n0) n0^2 v`` [(m/s)^2/Hz], i.e. ``E[w(t) w(t + tau)] = q delta(tau)`` with
    ``q = 2 pi^2 Gd(n0) n0^2 v``. ``gd_n0`` is the class value [m^3] (e.g. 256e-6 for class
    C, :data:`ISO8608_CLASSES`), ``speed`` in m/s, ``n0`` in cycles/m.
    """
    gd_n0, speed = positive("gd_n0", gd_n0), positive("speed", speed)
    return 2.0 * math.pi ** 2 * gd_n0 * n0 ** 2 * speed


def iso8608_psd(n: np.ndarray, road_class: str) -> np.ndarray:
    """ISO 8608 one-sided displacement PSD.

    Parameters
    ----------
    n : array_like
        Spatial frequencies [cycles/m], all positive.
    road_class : str
        ``"A"`` to ``"H"`` (case-insensitive).

    Returns
    -------
    numpy.ndarray
        ``Gd(n) = Gd(n0) (n / n0)^-2`` [m^3], same shape as ``n``. The formula is not band
        limited; the generators only realise 0.011-2.83 cycles/m by default.

    Examples
    --------
    >>> float(iso8608_psd(0.1, "A"))
    1.6e-05
    """
    n = np.asarray(n, dtype=np.float64)
    if not np.all(n > 0):
        raise ValueError("spatial frequencies n must be positive")
    return _class_value(road_class) * (n / ISO8608_N0) ** -2


def iso8608_road(
    road_class: str,
    length: float,
    rng: np.random.Generator,
    dx: float = 0.05,
    n_min: float = 0.011,
    n_max: float = 2.83,
) -> ProfileRoad:
    """Random ISO 8608 road by harmonic superposition, evaluated with an inverse real FFT.

    ``z(x) = Σ_k sqrt(2 Gd(n_k) Δn) cos(2π n_k x + φ_k)`` over the harmonics
    ``n_k = k / P`` with ``n_min <= n_k <= n_max``, ``Δn = 1 / P`` and ``φ_k`` uniform on
    [0, 2π). The period ``P = N dx >= length`` uses an FFT-friendly ``N``. The factor 2 in the
    amplitude makes the *one-sided* PSD equal ``Gd``: each cosine carries variance
    ``A_k^2 / 2 = Gd(n_k) Δn``.

    Parameters
    ----------
    road_class : str
        ISO 8608 class ``"A"`` to ``"H"``.
    length : float
        Road length [m]; the grid covers ``[0, length]`` (rounded to a multiple of ``dx``).
    rng : numpy.random.Generator
        Source of the phases; the same generator state gives a bit-identical road.
    dx : float, optional
        Grid step [m]. ``n_max`` must stay below the Nyquist frequency ``1 / (2 dx)``.
    n_min, n_max : float, optional
        Band of realised spatial frequencies [cycles/m]. Roads shorter than ``1 / n_min``
        (about 91 m) cannot hold the lowest harmonics; they start at ``1 / P``.

    Returns
    -------
    ProfileRoad
        Profile on ``x = dx * arange(round(length / dx) + 1)``, zero mean in expectation.
    """
    gd0 = _class_value(road_class)
    length = _check_positive("length", length)
    dx = _check_positive("dx", dx)
    n_min = _check_positive("n_min", n_min)
    n_max = _check_positive("n_max", n_max)
    rng = _check_rng(rng)
    if n_min >= n_max:
        raise ValueError(f"need n_min < n_max, got n_min={n_min}, n_max={n_max}")
    if n_max >= 0.5 / dx:
        raise ValueError(
            f"n_max={n_max} cycles/m is not below the Nyquist frequency {0.5 / dx} of dx={dx} m"
        )
    n_pts = max(2, round(length / dx) + 1)
    n_fft = scipy.fft.next_fast_len(n_pts, real=True)
    dn = 1.0 / (n_fft * dx)
    k = np.arange(n_fft // 2 + 1)
    # Phases for every bin, band or not, so the draw count depends only on the grid.
    phase = rng.uniform(0.0, 2.0 * np.pi, size=k.size)
    nk = k * dn
    band = (nk >= n_min) & (nk <= n_max) & (k > 0) & (2 * k < n_fft)
    amp = np.zeros(k.size)
    amp[band] = np.sqrt(2.0 * gd0 * (nk[band] / ISO8608_N0) ** -2 * dn)
    # irfft returns (1/N) Σ (X_k e^{..} + c.c.), so X_k = (N/2) A_k e^{iφ} gives A_k cos(.+φ).
    spectrum = 0.5 * n_fft * amp * np.exp(1j * phase)
    z = scipy.fft.irfft(spectrum, n_fft)[:n_pts]
    return ProfileRoad(x0=0.0, dx=dx, z=z)


def shaping_filter_psd(n: np.ndarray, road_class: str, lambda0: float = 100.0) -> np.ndarray:
    """One-sided displacement PSD [m^3] of :func:`shaping_filter_road`.

    ``Gd(n0) n0^2 / (n^2 + n00^2)`` with ``n00 = 1 / lambda0`` [cycles/m]; it equals the ISO
    PSD for ``n >> n00`` and stays finite at ``n = 0``.

    Parameters
    ----------
    n : array_like
        Spatial frequencies [cycles/m], non-negative.
    road_class : str
        ISO 8608 class ``"A"`` to ``"H"``.
    lambda0 : float, optional
        Cut-off wavelength [m].
    """
    n = np.asarray(n, dtype=np.float64)
    n00 = 1.0 / _check_positive("lambda0", lambda0)
    return _class_value(road_class) * ISO8608_N0**2 / (n**2 + n00**2)


def shaping_filter_road(
    road_class: str,
    length: float,
    speed: float,
    rng: np.random.Generator,
    dx: float = 0.05,
    lambda0: float = 100.0,
    *,
    stationary_start: bool = True,
) -> ProfileRoad:
    """Random road from the first-order shaping filter of seed 003 (eqs 11-12).

    Seed 003 (``003_16a51ce0f608854a.txt``, section 2.3.1) writes the road PSD in *time*,
    ``S0(f) = Gr V / f^2`` (eq 11), realised by white noise through
    ``H(s) = 2π sqrt(Gr V) / (s + 2π f0)`` with ``f0 = V / lambda0``, ``lambda0 ≈ 100 m``
    (eq 12).

    Mapping to ISO 8608: with ``n = f / V`` a one-sided spatial PSD maps as
    ``S(f) = Gd(f / V) / V = Gd(n0) n0^2 V / f^2``, so ``Gr = Gd(n0) n0^2`` [m]
    (class C: ``Gr = 256e-6 * 0.01 = 2.56e-6 m``). The filter gives
    ``|H|^2 = Gr V / (f^2 + f0^2)``, i.e. in space ``Gd(n0) n0^2 / (n^2 + n00^2)`` with the
    low cut ``n00 = 1 / lambda0``. Traps: that cut must be near the ISO band edge
    (``n00 ≈ 0.011`` cycles/m, ``lambda0 ≈ 90-100 m``); putting it at ``n0 = 0.1`` (``f0 =
    n0 V``) halves the PSD at ``n0`` and removes most of the low-frequency content. And the
    "unit-power" white noise must have a *one-sided* PSD of 1 (two-sided 1/2, i.e. variance
    ``1 / (2 dt)`` per sample of step ``dt``); unit two-sided PSD doubles the road PSD.

    The filter is discretised exactly (the AR(1) solution of the Ornstein-Uhlenbeck equation
    between samples), not by Euler steps, so the variance is right for any step:
    ``z[k+1] = a z[k] + e[k]``, ``a = exp(-2π f0 dt)``, ``var(e) = π Gr lambda0 (1 - a^2) / 2``,
    with ``dt = dx / V``. ``V`` cancels: the road in space does not depend on the speed, which
    only sets the time step the paper's simulation used.

    Parameters
    ----------
    road_class : str
        ISO 8608 class ``"A"`` to ``"H"``.
    length : float
        Road length [m]; the grid covers ``[0, length]``.
    speed : float
        Vehicle speed V [m/s] of the paper's time-domain form; positive.
    rng : numpy.random.Generator
        Source of the white noise.
    dx : float, optional
        Grid step [m].
    lambda0 : float, optional
        Cut-off wavelength [m] (seed 003: ≈ 100 m).
    stationary_start : bool, optional
        Draw ``z[0]`` from the stationary distribution (variance ``π Gr lambda0 / 2``) so the
        whole profile is stationary; ``False`` starts at 0 like a filter at rest, with a
        transient over about ``lambda0 / (2π)`` metres.

    Returns
    -------
    ProfileRoad
        Profile on ``x = dx * arange(round(length / dx) + 1)``.
    """
    gr = _class_value(road_class) * ISO8608_N0**2
    length = _check_positive("length", length)
    speed = _check_positive("speed", speed)
    dx = _check_positive("dx", dx)
    lambda0 = _check_positive("lambda0", lambda0)
    rng = _check_rng(rng)
    n_pts = max(2, round(length / dx) + 1)
    dt = dx / speed
    alpha = 2.0 * np.pi * speed / lambda0  # 2π f0 [1/s]
    gain_sq = 4.0 * np.pi**2 * gr * speed  # (2π sqrt(Gr V))^2 [m^2/s]
    a = math.exp(-alpha * dt)
    # Two-sided noise intensity 1/2 (one-sided unit PSD): stationary variance gain_sq / (4 alpha).
    var_stat = gain_sq / (4.0 * alpha)
    var_step = var_stat * -math.expm1(-2.0 * alpha * dt)
    e = rng.standard_normal(n_pts)
    e[1:] *= math.sqrt(var_step)
    e[0] = e[0] * math.sqrt(var_stat) if stationary_start else 0.0
    z = lfilter([1.0], [1.0, -a], e)
    return ProfileRoad(x0=0.0, dx=dx, z=z)
