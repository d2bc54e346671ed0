"""Gap measures between measured and replayed outputs, and the sensor-noise floor.

The gap of a channel is its NRMSE over a set of logs: RMS residual over RMS measured signal,
pooled over every sample of every log (the first ``skip`` seconds of each log excluded).
The overall gap is the RMS of the channel gaps, so ``overall**2`` is the mean squared NRMSE
that the fits minimise.

The noise floor is the gap that white sensor noise alone would leave. It is estimated from
the nominal residual by differencing: the k-th difference of white noise of variance
``sigma**2`` has variance ``C(2k, k) sigma**2``, while the smooth model-gap part of the
residual (body and wheel modes, well below the Nyquist frequency) is suppressed by
``|2 sin(pi f / fs)|**k``. Any coloured content only adds variance, so the smallest estimate
over the orders :data:`NOISE_ORDERS` is the tightest.
"""

from __future__ import annotations

from math import comb

import numpy as np

NOISE_ORDERS = (2, 3, 4, 5)
"""Difference orders of the noise estimate."""


def gap_dict(per_channel: dict[str, float]) -> dict:
    """``{"overall": rms of channel gaps, "channels": {...}}``."""
    values = np.array(list(per_channel.values()), dtype=float)
    overall = float(np.sqrt(np.mean(values ** 2))) if values.size else 0.0
    return {"overall": overall, "channels": {k: float(v) for k, v in per_channel.items()}}


def pooled_nrmse(residuals: list[np.ndarray], measured: list[np.ndarray]) -> float:
    """sqrt(sum residual^2 / sum measured^2) over several logs."""
    num = sum(float(np.sum(r ** 2)) for r in residuals)
    den = sum(float(np.sum(m ** 2)) for m in measured)
    return float(np.sqrt(num / den)) if den > 0 else float("inf")


def noise_sigma(residuals: list[np.ndarray]) -> float:
    """White-noise standard deviation in the residuals of several logs (same units)."""
    best = np.inf
    for k in NOISE_ORDERS:
        num = sum(float(np.sum(np.diff(r, n=k) ** 2)) for r in residuals if r.size > k + 1)
        count = sum(r.size - k for r in residuals if r.size > k + 1)
        if count:
            best = min(best, num / count / comb(2 * k, k))
    return float(np.sqrt(best)) if np.isfinite(best) else 0.0


def noise_floor(residuals: dict[str, list[np.ndarray]], measured: dict[str, list[np.ndarray]]) -> dict:
    """Noise floor as a gap: per channel estimated noise RMS over measured RMS."""
    out = {}
    for name, res in residuals.items():
        sig = noise_sigma(res)
        rms = np.sqrt(sum(float(np.sum(m ** 2)) for m in measured[name])
                      / sum(m.size for m in measured[name]))
        out[name] = sig / rms if rms > 0 else 0.0
    return gap_dict(out)


def shrink(before: float, after: float) -> float:
    """Fraction of the gap removed, ``1 - after / before`` (0 when there was no gap)."""
    return float(1.0 - after / before) if before > 0 else 0.0
