"""ISO 2631-1 vibration magnitudes of weighted acceleration records.

Every function takes the *weighted* acceleration ``a_w`` [m/s^2] (see
:func:`~suspension_gym.envs.comfort.filtering.weighted`) sampled uniformly at ``fs`` [Hz],
time along ``axis`` (default last) and any other axes as a batch; results drop the time
axis. Integrals are rectangle sums over the samples, so a record of ``n`` samples lasts
``T = n / fs``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal as sps

_TINY, _HUGE = 2.0 ** -200, 2.0 ** 200
"""Peaks between these keep ``x^4`` clear of overflow and of the subnormal range."""


def _time_last(x, axis: int, what: str) -> np.ndarray:
    """``x`` as floats with time last (a view, no copy), checked non-empty."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        raise ValueError(f"{what} must be an array with a time axis, got a scalar")
    if axis != -1 and axis != a.ndim - 1:
        a = np.moveaxis(a, axis, -1)
    if a.shape[-1] == 0:
        raise ValueError(f"{what} is empty: need at least one sample")
    return a


def _record(x, axis: int, what: str = "record"
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | float]:
    """A record with time last (a view, no copy), its largest and smallest value, its scale.

    Records whose peak ``max |x|`` lies far from 1 (below 2^-200 or above 2^200) are scaled
    by exact powers of two, so their powers neither underflow nor overflow; ``back`` (1.0
    when no record needed it) undoes the scaling. A power-of-two scale is exact, so RMS, VDV
    and crest factor stay exact ratios of each other for any scale, and a record in the
    usual range is not touched at all.
    """
    a = _time_last(x, axis, what)
    # max and min propagate NaN and inf: this is the finiteness check, at no extra pass (and
    # few calls: a single environment's episode ends every thousand steps).
    hi, lo = a.max(axis=-1), a.min(axis=-1)
    peak = np.maximum(hi, -lo)
    top, bottom = float(peak.max()), float(peak.min())
    if not math.isfinite(top):
        raise ValueError(f"{what} contains NaN or infinite values")
    if top <= _HUGE and bottom >= _TINY:
        return a, hi, lo, 1.0
    far = (peak > 0.0) & ((peak < _TINY) | (peak > _HUGE))
    if not far.any():  # all-zero records need no scale either
        return a, hi, lo, 1.0
    e = np.where(far, np.frexp(peak)[1], 0)
    return np.ldexp(a, -e[..., None]), hi, lo, np.ldexp(1.0, e)


def _sum_squares(a: np.ndarray) -> np.ndarray:
    """``sum(a^2)`` along the last axis, without a temporary (strided views included)."""
    return np.einsum("...t,...t->...", a, a)


def _plain(squares: np.ndarray) -> bool:
    """Whether records with these sums of squares need no scaling (see :func:`_record`).

    A finite sum up to 2^400 bounds every ``x^4`` by 2^800; a sum of at least 2^-400 puts the
    peak's ``x^4`` far above the subnormals (a zero record is exact anyway). NaN or inf
    samples, or an overflowing sum, fail the test and take the checked, scaled path, so a
    record in the usual range costs one pass instead of three.
    """
    top, bottom = float(squares.max()), float(squares.min())
    if not (math.isfinite(top) and top <= _HUGE * _HUGE):
        return False
    return bottom >= _TINY * _TINY or bool(np.all((squares == 0.0) | (squares >= _TINY * _TINY)))


def _for_powers(x, axis: int, what: str = "record") -> tuple[np.ndarray, np.ndarray | float, np.ndarray]:
    """A record ready for its powers: ``(a, back, sum of squares of a)``, time last.

    In the usual range (see :func:`_plain`) ``a`` is the record itself and ``back`` 1.0, at
    one pass; otherwise the record is checked and scaled by :func:`_record`.
    """
    a = _time_last(x, axis, what)
    squares = _sum_squares(a)
    if _plain(squares):
        return a, 1.0, squares
    a, _, _, back = _record(a, -1, what)
    return a, back, _sum_squares(a)


def _rms(x, axis: int, what: str = "record") -> np.ndarray:
    a, back, squares = _for_powers(x, axis, what)
    return back * np.sqrt(squares / a.shape[-1])


def _sum_fourth_powers(a: np.ndarray) -> np.ndarray:
    if a.size <= 1 << 16:
        sq = a * a
        return _sum_squares(sq)
    # No temporary: a fresh array of a large batch's size costs more in page faults than
    # the products themselves.
    return np.einsum("...t,...t,...t,...t->...", a, a, a, a)


def _check_fs(fs: float) -> float:
    fs = float(fs)
    if not (np.isfinite(fs) and fs > 0.0):
        raise ValueError(f"sample rate must be positive and finite, got {fs}")
    return fs


def rms(a_w, *, axis: int = -1) -> np.ndarray:
    """Root-mean-square value (ISO 2631-1 eq. 1) [m/s^2].

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1000) / 100.0
    >>> round(float(rms(2.0 * np.sin(2 * np.pi * t))), 6)  # A / sqrt(2)
    1.414214
    """
    return _rms(a_w, axis)


def vdv(a_w, fs: float, *, axis: int = -1) -> np.ndarray:
    """Fourth-power vibration dose value ``(int a_w^4 dt)^(1/4)`` (ISO 2631-1 eq. 5) [m/s^1.75].

    For a sine of amplitude ``A`` over whole periods, ``VDV = A (3 T / 8)^(1/4)``. Doses of
    consecutive records combine as ``(sum VDV_i^4)^(1/4)``.
    """
    fs = _check_fs(fs)
    a, back, _ = _for_powers(a_w, axis)
    return back * (_sum_fourth_powers(a) / fs) ** 0.25


def running_rms(a_w, fs: float, *, tau: float = 1.0, method: str = "linear",
                axis: int = -1) -> np.ndarray:
    """Running RMS of ISO 2631-1 6.3.1 [m/s^2], time along the last axis of the result.

    Parameters
    ----------
    a_w : array_like
        Weighted acceleration [m/s^2].
    fs : float
        Sample rate [Hz].
    tau : float, default 1.0
        Integration time [s]; ISO 2631-1 recommends 1 s for MTVV.
    method : {"linear", "exponential"}
        ``"linear"`` (eq. 2): ``sqrt(1/tau int_{t0-tau}^{t0} a_w^2 dt)`` over a rectangular
        window of ``round(tau fs)`` samples, evaluated only where the window lies inside
        the record (``n - round(tau fs) + 1`` values; none is made up from the time before
        the record). ``"exponential"`` (eq. 3, ISO 8041): one-pole average of ``a_w^2``
        with time constant ``tau``, started from zero, one value per sample.

    Raises
    ------
    ValueError
        If the linear window is longer than the record or shorter than one sample.
    """
    x, _, _, back = _record(a_w, axis)
    fs = _check_fs(fs)
    if not (np.isfinite(tau) and tau > 0.0):
        raise ValueError(f"tau must be positive, got {tau}")
    sq = x * x
    if method == "exponential":
        alpha = np.exp(-1.0 / (tau * fs))
        ms = sps.lfilter([1.0 - alpha], [1.0, -alpha], sq, axis=-1)
    elif method == "linear":
        n_win = round(tau * fs)
        if n_win < 1:
            raise ValueError(f"tau = {tau} s is shorter than one sample ({1.0 / fs:g} s at {fs:g} Hz): "
                             "are the times in seconds?")
        if n_win > x.shape[-1]:
            raise ValueError(f"record of {x.shape[-1] / fs:g} s is shorter than tau = {tau} s")
        csum = np.concatenate([np.zeros((*x.shape[:-1], 1)), np.cumsum(sq, axis=-1)], axis=-1)
        ms = (csum[..., n_win:] - csum[..., :-n_win]) / n_win
    else:
        raise ValueError(f"method must be 'linear' or 'exponential', got {method!r}")
    # Differences of a cumulative sum can round to tiny negatives.
    return np.asarray(back)[..., None] * np.sqrt(np.maximum(ms, 0.0))


def mtvv(a_w, fs: float, *, tau: float = 1.0, method: str = "linear",
         axis: int = -1) -> np.ndarray:
    """Maximum transient vibration value: maximum of :func:`running_rms` [m/s^2].

    The default is ISO 2631-1 eq. 2 (linear integration, ``tau = 1 s``) over full
    windows only, so the record must last at least ``tau``. For a stationary sine this
    equals the RMS when ``tau`` holds whole periods.
    """
    return np.max(running_rms(a_w, fs, tau=tau, method=method, axis=axis), axis=-1)


def crest_factor(a_w, *, axis: int = -1) -> np.ndarray:
    """Peak over RMS, ``max |a_w| / rms(a_w)`` (ISO 2631-1 6.2.1) [-]; NaN for a zero record.

    ISO 2631-1 advises the additional methods (MTVV, VDV) above a crest factor of 9.
    """
    a, hi, lo, back = _record(a_w, axis)
    peak = np.maximum(hi, -lo)
    r = np.sqrt(_sum_squares(a) / a.shape[-1])
    return np.divide(peak / back, r, out=np.full(np.shape(r), np.nan), where=peak > 0.0)


def psd(signal, fs: float, *, nperseg: int | None = None, overlap: float = 0.5,
        window: str = "hann", detrend: str | bool = "constant",
        axis: int = -1) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch power spectral density.

    Parameters
    ----------
    signal : array_like
        Record in any unit ``u`` (m/s^2, m, N, ...), time along ``axis``.
    fs : float
        Sample rate [Hz].
    nperseg : int, optional
        Segment length [samples]. Default: the power of two nearest ``10 fs`` (about
        0.1 Hz resolution, enough to resolve a 1-1.5 Hz body mode), reduced to the largest
        power of two that still gives about 8 averaged segments when the record is short.
    overlap : float, default 0.5
        Segment overlap as a fraction of ``nperseg``.
    window, detrend
        As in :func:`scipy.signal.welch`; the mean is removed per segment by default.

    Returns
    -------
    f : numpy.ndarray
        Frequencies [Hz].
    pxx : numpy.ndarray
        PSD [u^2/Hz], frequency along the last axis; ``sum(pxx) * df`` approximates the
        variance of the (detrended) signal.
    """
    x = np.moveaxis(np.asarray(signal, dtype=float), axis, -1)
    fs = _check_fs(fs)
    n = x.shape[-1]
    if n < 2:
        raise ValueError("need at least two samples for a PSD")
    if nperseg is None:
        target = 2 ** round(np.log2(10.0 * fs))
        # 50 % overlap: k segments need (k + 1) nperseg / 2 samples.
        short = 2 ** int(np.floor(np.log2(max(2 * n / 9, 2))))
        nperseg = int(min(n, target, max(short, min(n, 256))))
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap must be in [0, 1), got {overlap}")
    f, pxx = sps.welch(x, fs=fs, window=window, nperseg=nperseg,
                       noverlap=int(overlap * nperseg), detrend=detrend, axis=-1,
                       scaling="density")
    return f, pxx
