"""Confidence intervals of fitted parameters: a sandwich covariance clustered by time window.

The residuals of a fit are not independent: coloured sensor noise, anti-alias filtering and
model-form error correlate neighbouring samples, so the textbook ``sigma^2 (J^T J)^-1`` is far
too optimistic. With the Jacobian ``J`` of the normalised residual ``r`` at the optimum and
the samples grouped in windows ``w`` of :data:`~.dataset.WINDOW` seconds (nearly independent
of each other), the cluster-robust covariance is

    C = B M B,  B = (J^T J)^-1,  M = G/(G-1) sum_w (J_w^T r_w)(J_w^T r_w)^T

(``G`` windows), the estimator used for clustered regression residuals. It holds whatever
the residual's spectrum inside a window. Intervals are ``theta +- 1.96 sqrt(C_ii)`` in the
fit's parameterisation (log for positive parameters), mapped back to SI units, so a log
parameter gets an asymmetric interval that never crosses zero.
"""

from __future__ import annotations

import numpy as np

Z95 = 1.959963984540054
"""Two-sided 95 % normal quantile."""


def intervals(jac: np.ndarray, resid: np.ndarray, window_ids: np.ndarray, specs: list, theta: np.ndarray,
              term_names: list[str]) -> dict[str, dict[str, tuple[float, float]]]:
    """95 % intervals ``{term: {parameter: (low, high)}}`` [SI] (NaN where not identifiable).

    ``jac`` (n_res, n_par) and ``resid`` (n_res,) at the optimum ``theta`` (fit space);
    ``window_ids`` (n_res,) the window of every residual; ``specs`` the ``(term index,
    ParamSpec)`` of each column.
    """
    jac = np.asarray(jac, dtype=float)
    resid = np.asarray(resid, dtype=float)
    n_par = jac.shape[1] if jac.ndim == 2 else 0
    out: dict[str, dict[str, tuple[float, float]]] = {}
    if n_par == 0 or jac.shape[0] != window_ids.size or not np.all(np.isfinite(jac)):
        for name, (_, s) in zip(term_names, specs):
            out.setdefault(name, {})[s.name] = (float("nan"), float("nan"))
        return out
    scores = jac * resid[:, None]
    n_win = int(window_ids.max()) + 1
    per_window = np.zeros((n_win, n_par))
    np.add.at(per_window, window_ids, scores)
    used = np.any(per_window != 0, axis=1)
    g = int(used.sum())
    if g < max(2, n_par + 1):
        for name, (_, s) in zip(term_names, specs):
            out.setdefault(name, {})[s.name] = (float("nan"), float("nan"))
        return out
    meat = per_window.T @ per_window * (g / (g - 1))
    try:
        bread = np.linalg.pinv(jac.T @ jac, rcond=1e-12)
        cov = bread @ meat @ bread
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    except np.linalg.LinAlgError:
        sd = np.full(n_par, np.nan)
    for k, (name, (_, s)) in enumerate(zip(term_names, specs)):
        lo, hi = theta[k] - Z95 * sd[k], theta[k] + Z95 * sd[k]
        if not np.isfinite(sd[k]):
            pair = (float("nan"), float("nan"))
        else:
            pair = (s.from_fit(min(max(lo, -700.0), 700.0)) if s.log else s.from_fit(lo),
                    s.from_fit(min(max(hi, -700.0), 700.0)) if s.log else s.from_fit(hi))
        out.setdefault(name, {})[s.name] = pair
    return out
