"""Markdown tables of evaluation results, relative to the passive vehicle."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .stats import relative_change

METRICS: dict[str, tuple[str, str, bool]] = {
    "reward": ("episode reward", "-", True),
    "a_w_rms": ("a_w RMS", "m/s^2", False),
    "vdv": ("VDV", "m/s^1.75", False),
    "mtvv": ("MTVV", "m/s^2", False),
    "tire_load_rms": ("RMS dyn. tyre-load ratio", "-", False),
    "max_travel": ("max suspension travel", "m", False),
    "force_rms": ("actuator RMS force", "N", False),
    "energy": ("actuator energy", "J", False),
}
"""metric -> (label, unit, higher is better)."""

TABLE_METRICS = ("reward", "a_w_rms", "tire_load_rms", "max_travel", "force_rms")
"""Metrics given a table of their own in the Markdown report."""


def _fmt(x: float) -> str:
    if not np.isfinite(x):
        return "n/a"
    a = abs(x)
    if a != 0 and (a >= 1e4 or a < 1e-3):
        return f"{x:.3g}"
    return f"{x:.4g}" if a < 100 else f"{x:.1f}"


def _pct(x: float) -> str:
    return "n/a" if not np.isfinite(x) else f"{100 * x:+.1f} %"


def metric_table(results: Mapping[str, Any], metric: str, reference: str = "passive") -> str:
    """Rows = scenarios, columns = policies; cells ``mean [+-CI half-width] (change vs reference)``.

    For the reward (negative cost) the change is that of the cost, ``-reward``, so a
    negative percentage is an improvement for every metric.
    """
    summary = results["summary"]
    policies = list(results["policies"])
    label, unit, _ = METRICS[metric]
    head = f"**{label}** [{unit}]" + ("" if reference not in policies else
                                      f", change vs {reference} (negative = better)")
    lines = [head, "", "| scenario | " + " | ".join(policies) + " |",
             "|---|" + "---|" * len(policies)]
    for sc in results["scenarios"]:
        cells = []
        ref = summary.get(reference, {}).get(sc, {}).get(metric, {}).get("mean", float("nan"))
        for p in policies:
            s = summary[p][sc][metric]
            half = 0.5 * (s["ci_high"] - s["ci_low"])
            cell = f"{_fmt(s['mean'])} ±{_fmt(half)}"
            if p != reference and reference in policies:
                cell += f" ({_pct(relative_change(s['mean'], ref))})"
            cells.append(cell)
        lines.append(f"| {sc} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def overview_table(results: Mapping[str, Any], reference: str = "passive",
                   bound: str | None = "lqr", metrics: Sequence[str] = TABLE_METRICS,
                   kind: str | None = None) -> str:
    """One row per policy: mean over scenarios of the change vs ``reference`` per metric.

    The reward column is the change of the episode cost (``-reward``), so that a negative
    percentage is an improvement in every column; metrics the reference does not have
    (the passive car's actuator force is 0) are given as the mean value instead.

    With ``bound`` present, adds the share of its total reward gain over ``reference`` that
    each policy achieves (:func:`recovered`), on the stationary random roads only: there the
    bound (LQR) is the optimum of the linear model, while on the obstacles it is not even
    travel-aware, so a share of its (possibly negative) gain there says nothing.
    """
    summary, policies, scenarios = results["summary"], list(results["policies"]), list(results["scenarios"])
    info = results.get("scenario_info", {})
    if kind is not None:
        scenarios = [s for s in scenarios if info[s]["kind"] == kind]
        if not scenarios:
            return ""
    random_roads = [s for s in scenarios if info.get(s, {}).get("kind") == "random"]
    has_bound = bound in policies and reference in policies and bool(random_roads)
    has_ref = reference in policies
    absolute = {m for m in metrics if not has_ref or all(
        summary[reference][s][m]["mean"] == 0 for s in scenarios)}
    labels = {"reward": "episode cost (-reward)"}
    cols = [labels.get(m, METRICS[m][0]) + (f" [{METRICS[m][1]}]" if m in absolute else "") for m in metrics]
    if has_bound:
        cols.append(f"reward gain on random roads, % of {bound}")
    which = f"{kind} " if kind else ""
    lines = [f"Mean over {len(scenarios)} {which}scenarios of the change vs {reference} (negative = better)",
             "", "| policy | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for p in policies:
        cells = []
        for m in metrics:
            if m in absolute:
                cells.append(_fmt(float(np.mean([summary[p][s][m]["mean"] for s in scenarios]))))
                continue
            ch = [relative_change(summary[p][s][m]["mean"], summary[reference][s][m]["mean"])
                  for s in scenarios]
            ch = [c for c in ch if np.isfinite(c)]
            cells.append(_pct(float(np.mean(ch))) if ch else "n/a")
        if has_bound:
            cells.append(_pct(recovered(summary, p, reference, bound, random_roads)))
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def recovered(summary: Mapping[str, Any], policy: str, reference: str, bound: str,
              scenarios: Sequence[str]) -> float:
    """Share of the bound's total reward gain over ``reference`` that ``policy`` achieves.

    Sums of mean episode rewards over the scenarios: ``(R_p - R_ref) / (R_bound - R_ref)``.
    """
    def total(name: str) -> float:
        return float(sum(summary[name][s]["reward"]["mean"] for s in scenarios))

    gap = total(bound) - total(reference)
    return float("nan") if gap == 0 else (total(policy) - total(reference)) / gap


def markdown_report(results: Mapping[str, Any], reference: str = "passive") -> str:
    """The full Markdown report: header, overview and one table per main metric."""
    meta = results.get("meta", {})
    parts = [f"# Evaluation on {results['env_id']}", "",
             f"Suite `{results['suite']}`, seeds {list(results['seeds'])}; mean ± half-width of "
             "the 95 % Student-t interval over seeds.",
             ""]
    if meta.get("env_kwargs"):
        parts += [f"Environment keywords: `{meta['env_kwargs']}`", ""]
    parts += [overview_table(results, reference), "",
              "On the stationary random roads alone (where LQR is the bound of the linear model; "
              "obstacles can end its episodes at the travel limit):", "",
              overview_table(results, reference, kind="random"), ""]
    for m in TABLE_METRICS:
        parts += [metric_table(results, m, reference), ""]
    return "\n".join(parts)
