"""Sweep summary: trials grouped by their non-replicate parameters, mean and 95 % interval.

Trials that differ only in a replicate parameter (by default ``seed``) form one group; each
summary metric gets the mean over the group's finished trials and the Student-t 95 %
interval of that mean (:func:`.stats.mean_ci`; one trial: the interval collapses to the
value). A metric named without a policy (``reward``) in an evaluation sweep stands for
every ``<policy>:reward`` the trials report. Written as ``summary.json``, ``summary.md``
and one PNG per metric under ``plots/``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.io import agg_pyplot, save_figure_atomic, write_json_atomic, write_text_atomic
from .stats import mean_ci


def _columns(wanted: Sequence[str], records: Sequence[Mapping[str, Any]]) -> list[str]:
    present: list[str] = []
    for r in records:
        for k in r.get("metrics", {}):
            if k not in present:
                present.append(k)
    out = []
    for name in wanted:
        matches = [name] if name in present else [k for k in present if k.split(":")[-1] == name]
        out.extend(m for m in matches if m not in out)
    return out


def _group_key(params: Mapping[str, Any], replicates: Sequence[str]) -> str:
    return json.dumps({k: v for k, v in params.items() if k not in replicates}, sort_keys=True, default=str)


def summarize(cfg, records: Sequence[Mapping[str, Any]], total: int) -> dict[str, Any]:
    """JSON-ready summary of the finished trial ``records`` of sweep ``cfg`` (``total`` trials)."""
    done = [r for r in records if r.get("status") == "finished"]
    failed = [r for r in records if r.get("status") == "failed"]
    columns = _columns(cfg.columns, done)
    groups: dict[str, dict[str, Any]] = {}
    for r in done:
        key = _group_key(r["params"], cfg.replicates)
        g = groups.setdefault(key, {"params": json.loads(key), "trials": [], "values": {}})
        g["trials"].append(r["name"])
        for c in columns:
            g["values"].setdefault(c, []).append(r["metrics"].get(c, math.nan))
    out_groups = []
    for g in groups.values():
        stats = {c: mean_ci(g["values"].get(c, [])) for c in columns}
        out_groups.append({"params": g["params"], "trials": g["trials"], "n": len(g["trials"]),
                           "metrics": stats})
    return {"name": cfg.name, "kind": cfg.kind, "search": cfg.search, "replicates": list(cfg.replicates),
            "columns": columns, "trials_total": total, "trials_finished": len(done),
            "trials_failed": [{"name": r["name"], "error": r.get("error", "")} for r in failed],
            "groups": out_groups,
            "trials": [{k: r.get(k) for k in ("name", "params", "status", "metrics", "wall_time_s")}
                       for r in records]}


def _fmt(s: Mapping[str, float]) -> str:
    if s["n"] == 0:
        return "-"
    if s["n"] == 1:
        return f"{s['mean']:.4g}"
    return f"{s['mean']:.4g} [{s['ci_low']:.4g}, {s['ci_high']:.4g}]"


def markdown(summary: Mapping[str, Any]) -> str:
    """The summary as a Markdown table: one row per group, ``mean [95 % CI]`` per metric."""
    names: list[str] = []
    for g in summary["groups"]:
        names.extend(k for k in g["params"] if k not in names)
    cols = summary["columns"]
    head = ["#", *names, "n", *cols]
    lines = [f"# Sweep {summary['name']} ({summary['kind']}, {summary['search']} search)", "",
             f"{summary['trials_finished']} of {summary['trials_total']} trials finished; "
             f"mean and 95 % interval over the trials of a group (replicates: "
             f"{', '.join(summary['replicates']) or 'none'}).", "",
             "| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for i, g in enumerate(summary["groups"]):
        cells = [str(i), *(str(g["params"].get(k, "")) for k in names), str(g["n"]),
                 *(_fmt(g["metrics"][c]) for c in cols)]
        lines.append("| " + " | ".join(cells) + " |")
    if summary["trials_failed"]:
        lines += ["", "Failed trials:"] + [f"- {f['name']}: {f['error']}" for f in summary["trials_failed"]]
    return "\n".join(lines) + "\n"


def plot_metric(summary: Mapping[str, Any], column: str, out_dir: Path) -> Path:
    """Mean and 95 % interval of one metric per group."""
    plt = agg_pyplot()
    groups = summary["groups"]
    stats = [g["metrics"][column] for g in groups]
    mean = np.array([s["mean"] for s in stats], dtype=float)
    err = np.array([[s["mean"] - s["ci_low"] for s in stats], [s["ci_high"] - s["mean"] for s in stats]],
                   dtype=float)
    labels = [", ".join(f"{k.split('.')[-1]}={v}" for k, v in g["params"].items()) or "all" for g in groups]
    fig, ax = plt.subplots(figsize=(max(5.0, 0.8 * len(groups) + 2), 3.8))
    x = np.arange(len(groups))
    ax.errorbar(x, mean, yerr=np.nan_to_num(err), fmt="o", capsize=4)
    ax.set_xticks(x, labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel(column)
    over = ", ".join(summary["replicates"]) or "trials"
    ax.set_title(f"{summary['name']}: {column} (mean, 95 % CI over {over})", fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in column)
    return save_figure_atomic(fig, out_dir / f"{safe}.png")


def write_summary(cfg, records: Sequence[Mapping[str, Any]], total: int, out: Path,
                  plots: bool = True) -> dict[str, Any]:
    """Write ``summary.json``, ``summary.md`` and (``plots``) ``plots/<metric>.png`` into ``out``."""
    summary = summarize(cfg, records, total)
    if plots and summary["groups"]:
        summary["plots"] = [plot_metric(summary, c, out / "plots").name for c in summary["columns"]]
    write_json_atomic(out / "summary.json", summary)
    write_text_atomic(out / "summary.md", markdown(summary))
    return summary
