"""Summary statistics over evaluation seeds: mean and Student-t 95 % confidence interval, and
paired bootstrap intervals of statistics of several policies on the same episodes."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from scipy import stats


def mean_ci(values: Sequence[float], level: float = 0.95) -> dict[str, float]:
    """Mean, standard deviation and two-sided ``level`` interval of the mean.

    The interval is ``mean +- t_{(1+level)/2, n-1} s / sqrt(n)`` (Student t, ``s`` the
    sample standard deviation); with one value it collapses to the value. Non-finite values
    are dropped and counted in ``n_invalid`` (an episode whose metric could not be formed).

    Returns
    -------
    dict
        ``mean, std, ci_low, ci_high, n, n_invalid`` (units of the values; ``n`` counts).
    """
    a = np.asarray(values, dtype=float).ravel()
    ok = a[np.isfinite(a)]
    n = ok.size
    if n == 0:
        nan = float("nan")
        return {"mean": nan, "std": nan, "ci_low": nan, "ci_high": nan, "n": 0,
                "n_invalid": int(a.size)}
    mean = float(ok.mean())
    std = float(ok.std(ddof=1)) if n > 1 else 0.0
    half = float(stats.t.ppf(0.5 + level / 2, n - 1) * std / np.sqrt(n)) if n > 1 else 0.0
    return {"mean": mean, "std": std, "ci_low": mean - half, "ci_high": mean + half, "n": int(n),
            "n_invalid": int(a.size - n)}


def paired_bootstrap_ci(statistic: Callable[..., np.ndarray], samples: Sequence[Sequence[float]],
                        level: float = 0.95, n_boot: int = 10_000, seed: int = 0) -> tuple[float, float]:
    """Percentile ``level`` interval of ``statistic(*samples)`` with the episodes resampled
    together: ``samples`` are per-episode values of several policies on the same episodes
    (equal lengths), so the road-to-road spread they share cancels in a ratio or difference.
    ``statistic`` maps arrays of shape ``(n_boot, n)`` to ``n_boot`` values. Seeded."""
    arrays = [np.asarray(s, dtype=float).ravel() for s in samples]
    n = arrays[0].size
    if n < 2 or any(a.size != n for a in arrays):
        raise ValueError(f"paired samples need equal lengths >= 2, got {[a.size for a in arrays]}")
    idx = np.random.default_rng(seed).integers(0, n, size=(n_boot, n))
    lo, hi = np.percentile(statistic(*(a[idx] for a in arrays)), [50 * (1 - level), 50 * (1 + level)])
    return float(lo), float(hi)


def relative_change(value: float, reference: float) -> float:
    """``value / reference - 1`` (fraction; negative = lower than the reference), NaN if undefined."""
    if not np.isfinite(value) or not np.isfinite(reference) or reference == 0:
        return float("nan")
    return float(value / reference - 1.0)


def improvement_recovered(value: float, passive: float, bound: float) -> float:
    """Share of the bound's improvement over passive that ``value`` achieves.

    For rewards (higher is better): ``(value - passive) / (bound - passive)``; 1 means the
    policy matches the bound (e.g. LQR), 0 means no better than passive.
    """
    gap = bound - passive
    if not np.isfinite(gap) or gap == 0:
        return float("nan")
    return float((value - passive) / gap)
