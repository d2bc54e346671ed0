"""ISO 2631-1 interpretation of vibration magnitudes and a one-call comfort report."""

from __future__ import annotations

import math

import numpy as np

from .filtering import weighted
from .metrics import crest_factor, mtvv, rms, vdv
from .weighting import canonical_name

# ISO 2631-1:1997 Annex C.2.3, overall vibration total value a_v [m/s^2]. The standard's
# ranges overlap (e.g. 0.5-0.63 is both "a little" and "fairly uncomfortable"); each range
# is closed, except the open-ended first and last.
COMFORT_BANDS: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)
"""``(low, high, label)`` in m/s^2: ``a < 0.315``, ``low <= a <= high``, ``a > 2``."""

VDV_CAUTION_ZONE: tuple[float, float] = (8.5, 17.0)
"""Health guidance caution zone of ISO 2631-1 Annex B.3.1, Figure B.1 [m/s^1.75]."""

CREST_FACTOR_LIMIT = 9.0
"""ISO 2631-1 6.2.1: above this the basic (RMS) method may underestimate the effects."""

MTVV_RATIO_LIMIT = 1.5
"""ISO 2631-1 6.3.3: MTVV / a_w above this calls for the additional methods."""

VDV_RATIO_LIMIT = 1.75
"""ISO 2631-1 6.3.3: VDV / (a_w T^(1/4)) above this calls for the additional methods."""


def _magnitude(value, what: str) -> float:
    v = float(value)
    if not (np.isfinite(v) and v >= 0.0):
        raise ValueError(f"{what} must be finite and non-negative, got {value}")
    return v


def comfort_reactions(a_w_rms: float) -> tuple[str, ...]:
    """All ISO 2631-1 Annex C comfort-reaction labels whose range holds ``a_w_rms``.

    Parameters
    ----------
    a_w_rms : float
        Weighted RMS acceleration (or vibration total value) [m/s^2].

    Returns
    -------
    tuple of str
        One or two labels, mildest first: the standard's ranges overlap and it does not
        pick one in the overlaps, so neither does this function.

    Examples
    --------
    >>> comfort_reactions(0.2)
    ('not uncomfortable',)
    >>> comfort_reactions(0.9)
    ('fairly uncomfortable', 'uncomfortable')
    """
    a = _magnitude(a_w_rms, "a_w_rms")
    labels = [COMFORT_BANDS[0][2]] if a < COMFORT_BANDS[0][1] else []
    for low, high, label in COMFORT_BANDS[1:-1]:
        if low <= a <= high:
            labels.append(label)
    if a > COMFORT_BANDS[-1][0]:
        labels.append(COMFORT_BANDS[-1][2])
    return tuple(labels)


def comfort_band(a_w_rms: float) -> str:
    """:func:`comfort_reactions` joined with ``" / "``.

    Examples
    --------
    >>> comfort_band(0.9)
    'fairly uncomfortable / uncomfortable'
    """
    return " / ".join(comfort_reactions(a_w_rms))


def vdv_health_zone(vdv_value: float) -> str:
    """Position of a VDV [m/s^1.75] against the ISO 2631-1 Annex B caution zone 8.5-17.

    Returns ``"below"`` (``< 8.5``: health effects not clearly documented), ``"within"``
    (``8.5 <= VDV <= 17``: caution, potential health risk) or ``"above"`` (``> 17``:
    health risk likely). The zone refers to the daily dose; combine the VDVs of a day's
    exposures as ``(sum VDV_i^4)^(1/4)`` before comparing.
    """
    v = _magnitude(vdv_value, "VDV")
    low, high = VDV_CAUTION_ZONE
    if v < low:
        return "below"
    return "within" if v <= high else "above"


def _per_element(values: np.ndarray, fn):
    if values.ndim == 0:
        return fn(float(values))
    out = np.empty(values.shape, dtype=object)
    for index, v in np.ndenumerate(values):
        out[index] = fn(float(v))
    return out


def _ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """``num / den``, NaN (not a warning) where ``den`` is zero, i.e. for a zero record."""
    return np.divide(num, den, out=np.full(np.shape(den), np.nan), where=den > 0.0)


def comfort_report(signal, fs: float, weighting: str | None = "Wk", *, axis: int = -1,
                   tau: float = 1.0) -> dict:
    """ISO 2631-1 evaluation of one acceleration record (or a batch of them).

    Parameters
    ----------
    signal : array_like
        Unweighted acceleration [m/s^2], time along ``axis``, lasting at least ``tau``.
    fs : float
        Sample rate [Hz].
    weighting : str or None, default "Wk"
        Weighting applied first (see :func:`~suspension_gym.envs.comfort.filtering.weighted`);
        ``None`` if ``signal`` is already weighted.
    axis : int, default -1
        Time axis; other axes are a batch.
    tau : float, default 1.0
        MTVV integration time [s].

    Returns
    -------
    dict
        ``rms`` [m/s^2], ``vdv`` [m/s^1.75], ``mtvv`` [m/s^2], ``crest_factor`` [-],
        ``peak`` (max ``|a_w|``) [m/s^2], ``comfort`` (:func:`comfort_band` of ``rms``),
        ``comfort_labels`` (:func:`comfort_reactions`), ``vdv_health_zone``,
        ``mtvv_ratio`` (``mtvv / rms``), ``vdv_ratio`` (``vdv / (rms T^0.25)``),
        ``additional_methods_advised`` (crest factor > 9, or a ratio above 1.5 / 1.75:
        ISO 2631-1 6.3.3 says the RMS alone then underestimates the effects),
        ``duration`` [s], ``fs`` [Hz] and ``weighting``. Floats, strings, tuples and bools
        for a 1-D ``signal``; arrays over the batch axes otherwise.
    """
    x = np.moveaxis(np.asarray(signal, dtype=float), axis, -1)
    name = None if weighting is None else canonical_name(weighting)
    a_w = x if name is None else weighted(x, fs, name)
    duration = x.shape[-1] / float(fs)
    r, d, m = rms(a_w), vdv(a_w, fs), mtvv(a_w, fs, tau=tau)
    cf = crest_factor(a_w)
    mtvv_ratio = _ratio(m, r)
    vdv_ratio = _ratio(d, r * duration ** 0.25)
    advised = (cf > CREST_FACTOR_LIMIT) | (mtvv_ratio > MTVV_RATIO_LIMIT) | (
        vdv_ratio > VDV_RATIO_LIMIT)
    report = {
        "rms": r, "vdv": d, "mtvv": m, "crest_factor": cf,
        "peak": np.max(np.abs(a_w), axis=-1),
        "comfort": _per_element(r, comfort_band),
        "comfort_labels": _per_element(r, comfort_reactions),
        "vdv_health_zone": _per_element(d, vdv_health_zone),
        "mtvv_ratio": mtvv_ratio, "vdv_ratio": vdv_ratio,
        "additional_methods_advised": advised,
    }
    if x.ndim == 1:
        for key in ("rms", "vdv", "mtvv", "crest_factor", "peak", "mtvv_ratio", "vdv_ratio"):
            report[key] = float(report[key])
        report["additional_methods_advised"] = bool(advised)
    report.update(duration=duration, fs=float(fs), weighting=name)
    return report
