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


def _scenarios(results: Mapping[str, Any], kind: str | None) -> list[str]:
    info = results.get("scenario_info", {})
    return [s for s in results["scenarios"] if kind is None or info[s]["kind"] == kind]


def absolute_table(results: Mapping[str, Any], metrics: Sequence[str] = TABLE_METRICS,
                   kind: str | None = None) -> str:
    """One row per policy: the mean over scenarios of each metric's mean, in its unit, and the
    share of episodes that ended early (a travel limit reached; the env's termination)."""
    summary, policies = results["summary"], list(results["policies"])
    scenarios = _scenarios(results, kind)
    if not scenarios:
        return ""
    own = any("own_clipped_share" in summary[p][s] for p in policies for s in scenarios)
    cols = [f"{METRICS[m][0]} [{METRICS[m][1]}]" for m in metrics] + ["episodes ended early"]
    cols += ["force commands the policy clipped"] if own else []
    which = f"{kind} " if kind else ""
    lines = [f"Mean over {len(scenarios)} {which}scenarios (absolute values)", "",
             "| policy | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for p in policies:
        cells = [_fmt(float(np.mean([summary[p][s][m]["mean"] for s in scenarios]))) for m in metrics]
        cells.append(f"{100 * _ended(summary, p, scenarios):.0f} %")
        if own:
            vals = [summary[p][s]["own_clipped_share"]["mean"] for s in scenarios
                    if "own_clipped_share" in summary[p][s]]
            cells.append(f"{100 * np.mean(vals):.1f} %" if vals else "-")
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _ended(summary: Mapping[str, Any], policy: str, scenarios: Sequence[str]) -> float:
    vals = [summary[policy][s].get("terminated", {}).get("mean", 0.0) for s in scenarios]
    return float(np.mean(vals)) if vals else 0.0


def overview_table(results: Mapping[str, Any], reference: str = "passive",
                   bound: str | None = "lqr", metrics: Sequence[str] = TABLE_METRICS,
                   kind: str | None = None) -> str:
    """One row per policy: mean over scenarios of the relative change vs ``reference`` per metric.

    Relative changes only (:func:`absolute_table` gives the values): the reward column is the
    change of the episode cost (``-reward``), so that a negative percentage is an improvement
    in every column; metrics the reference does not have (the passive car's actuator force
    is 0) are left out. Where a policy ended episodes early a note says so: an episode that
    reaches the travel limit is charged ``termination_penalty`` for every remaining step, so
    its cost is several times the passive car's. The LQR, optimal for the linear problem but
    blind to the travel limit, gets its "+282 %" on the standard suite that way: it reaches the
    80 mm limit on the step up, the step down and the speed bump (+305 %, +295 %, +4199 %: the
    passive car's whole episode over the bump on class A costs 80, the LQR's 3421) and the mean
    of the 16 per-scenario ratios is dominated by them; on the random roads it is -21 %.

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
    metrics = [m for m in metrics if has_ref and not all(summary[reference][s][m]["mean"] == 0
                                                         for s in scenarios)]
    labels = {"reward": "episode cost (-reward)"}
    cols = [labels.get(m, METRICS[m][0]) for m in metrics]
    if has_bound:
        cols.append(f"reward gain on random roads, % of {bound}'s (optimum of the linear, "
                    "unconstrained problem without preview)")
    which = f"{kind} " if kind else ""
    lines = [f"Mean over {len(scenarios)} {which}scenarios of the change vs {reference} (negative = better)",
             "", "| policy | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for p in policies:
        cells = []
        for m in metrics:
            ch = [relative_change(summary[p][s][m]["mean"], summary[reference][s][m]["mean"])
                  for s in scenarios]
            ch = [c for c in ch if np.isfinite(c)]
            cells.append(_pct(float(np.mean(ch))) if ch else "n/a")
        if has_bound:
            cells.append(_pct(recovered(summary, p, reference, bound, random_roads)))
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    ended = {p: _ended(summary, p, scenarios) for p in policies}
    ended = {p: e for p, e in ended.items() if e > 0}
    if ended and "reward" in metrics:
        def where(p: str) -> str:
            hit = [s for s in scenarios if summary[p][s].get("terminated", {}).get("mean", 0.0) > 0]
            return ", ".join(hit[:4]) + (", ..." if len(hit) > 4 else "")
        lines += ["", "Episodes ended early at a travel limit: " + "; ".join(
            f"{p} {100 * e:.0f} % ({where(p)})" for p, e in ended.items()) + ". Such an episode is "
            "charged the termination penalty for every remaining step, which can multiply its cost; "
            "the cost column is a mean of per-scenario ratios, so one such scenario where the "
            "reference costs little (a speed bump on a smooth road) can make it hundreds of per cent: "
            "it then says how often and how early a policy hits the limit, not how it rides."]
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
    parts += [absolute_table(results), "", overview_table(results, reference), "",
              "On the stationary random roads alone (where the LQR is the optimum of the linear, "
              "unconstrained model without preview; "
              "obstacles can end its episodes at the travel limit):", "",
              overview_table(results, reference, kind="random"), ""]
    for m in TABLE_METRICS:
        parts += [metric_table(results, m, reference), ""]
    return "\n".join(parts)
