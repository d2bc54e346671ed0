"""Outputs of the truth-family benchmark: ``benchmark.json`` and ``benchmark.md`` (atomic writes)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from ..io import write_json_atomic, write_text_atomic
from .family_benchmark import NONE, confusion


def format_confusion(results: list[dict]) -> str:
    """Rows: expected label; columns: selected label (a pair case counts in two rows)."""
    mat = confusion(results)
    if not mat:
        return "(no cases)"
    cols = list(next(iter(mat.values())))
    width = max(6, *(len(c) for c in cols)) + 1
    lines = ["expected \\ selected".ljust(24) + "".join(c.rjust(width) for c in cols)]
    for h, row in mat.items():
        lines.append(h.ljust(24) + "".join((str(row[c]) if row[c] else ".").rjust(width) for c in cols))
    return "\n".join(lines)


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f} %"


def _param_cell(r: dict) -> str:
    worst = [(e, k, p) for e, ps in r["parameters"].items() for k, p in ps.items() if p["error"] is not None]
    if not worst:
        return "-"
    _, k, p = max(worst, key=lambda w: w[2]["error"] / max(w[2]["tolerance"], 1e-12))
    unit = " (abs)" if p.get("absolute") else ""
    return f"{k} {p['error']:.3g}{unit} {'ok' if p['ok'] else 'X'}"


def case_table(results: list[dict]) -> list[str]:
    """Markdown table, one row per case."""
    lines = [
        "| seed | case | kind | expected | selected | verdict | gap before | after | true floor | shrink "
        "| gap ok | worst parameter (error, tol) | time [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(
            f"| {r['seed']} | {r['name']} | {r['kind']}{' (half)' if r['model'] == 'half' else ''} | "
            f"{' + '.join(r['expected_set']) or NONE} | {' + '.join(r['selected']) or NONE}"
            f"{'' if r['correct'] else ' **(wrong)**'} | {r['verdict'] or 'missing'} | "
            f"{r['gap_before']:.4f} | "
            f"{r['gap_after']:.4f} | {r['true_noise_floor']:.4f} | {_pct(r['shrink'])} | "
            f"{'yes' if r['gap_ok'] else 'no'} | {_param_cell(r)} | {r['seconds']:.0f} |"
        )
    return lines


def markdown(results: list[dict], summary: dict[str, Any]) -> str:
    """The benchmark report: targets, per-seed table, confusion matrix, cases."""
    s = summary
    lines = [
        "# diagnose-benchmark: independent truth family",
        "",
        f"- exact effect set: **{s['exact_set_correct']}/{s['cases']}** ({_pct(s['exact_set_accuracy'])}, "
        f"target >= 90 %)",
        f"- no-effect cases with a selection: **{s['none_cases_with_selection']}/{s['none_cases']}** "
        f"(target 0)",
        f"- correct effect cases meeting the gap target (>= 70 % shrink or <= 1.5x true floor): "
        f"**{s['gap_target_met']}/{s['effect_cases_correct']}**",
        f"- parameters within tolerance (15 % law matches, 30 % equivalent): "
        f"**{s['parameters_within_tolerance']}/{s['parameters_compared']}** "
        f"(median error {_pct(s['median_parameter_error'])}, max {_pct(s['max_parameter_error'])})",
        f"- seconds per diagnosis: median {s['seconds_median'] or 0:.0f}, max {s['seconds_max'] or 0:.0f}",
        "",
        "## Per seed",
        "",
        "| seed | cases | exact set | no-effect with selection | gap target | parameters ok |",
        "|---|---|---|---|---|---|",
    ]
    for seed, f in s["per_seed"].items():
        lines.append(
            f"| {seed} | {f['cases']} | {f['exact_set_correct']}/{f['cases']} | "
            f"{f['none_cases_with_selection']}/{f['none_cases']} | {f['gap_target_met']}/"
            f"{f['effect_cases_correct']} | {f['parameters_within_tolerance']}/{f['parameters_compared']} |"
        )
    lines += [
        "",
        "## Confusion matrix (rows expected, columns selected)",
        "",
        "```",
        format_confusion(results),
        "```",
        "",
        "## Cases",
        "",
        *case_table(results),
    ]
    if any(r.get("control") for r in results):
        from .control_check import control_summary, control_table

        title = "## Control prediction (LQR designed on the nominal / augmented model, in the truth car)"
        lines += ["", title, "", control_summary(results), "", *control_table(results)]
    return "\n".join(lines) + "\n"


def write_family(
    results: list[dict],
    summary: dict[str, Any],
    out_dir: str | os.PathLike,
    settings: dict[str, Any] | None = None,
) -> dict[str, Path]:
    """Write ``benchmark.json`` and ``benchmark.md`` into ``out_dir`` atomically."""
    out = Path(out_dir)
    data = {
        "family": "independent",
        "settings": settings or {},
        "summary": summary,
        "confusion": confusion(results),
        "cases": results,
    }
    return {
        "json": write_json_atomic(out / "benchmark.json", data),
        "markdown": write_text_atomic(out / "benchmark.md", markdown(results, summary)),
    }


def read_done(out_dir: str | os.PathLike, settings: dict[str, Any]) -> list[dict]:
    """Cases of an earlier run in ``out_dir`` with the same generation settings (for resuming)."""
    path = Path(out_dir) / "benchmark.json"
    if not path.exists():
        return []
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return []
    keys = ("duration", "rate", "vehicle", "half_vehicle", "candidates")
    old = data.get("settings", {})
    if data.get("family") != "independent" or any(old.get(k) != settings.get(k) for k in keys):
        return []
    return list(data.get("cases", []))
