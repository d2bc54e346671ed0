"""Outputs of the blind benchmark: text confusion matrix, JSON, Markdown and a PNG heat map."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..io import agg_pyplot, save_figure_atomic, write_json_atomic, write_text_atomic
from .benchmark import NONE, confusion, confusion_labels

SHORT = {NONE: "none", "damper_asymmetry": "dampAsym", "coulomb_friction": "friction",
         "bump_stop": "bumpStop", "tire_liftoff": "liftoff", "actuator_lag": "actLag",
         "mount_viscoelasticity": "mount", "damper_knee": "knee",
         "unsprung_mass_error": "m_u", "sprung_mass_error": "m_s", "spring_stiffness_error": "k_s",
         "damping_error": "c_s", "tire_stiffness_error": "k_t", "actuator_gain": "gain"}
"""Column labels of the printed matrix."""


def format_confusion(results: list[dict]) -> str:
    """Rows: hidden label; columns: selected label (a pair case counts in two rows)."""
    mat = confusion(results)
    labels = confusion_labels(results)
    width = max(len(v) for v in SHORT.values()) + 1
    head = "hidden \\ selected".ljust(24) + "".join(SHORT.get(c, c).rjust(width) for c in labels)
    rows = [head]
    for h in labels:
        if sum(mat[h].values()) == 0:
            continue
        cells = ((str(mat[h][c]) if mat[h][c] else ".").rjust(width) for c in labels)
        rows.append(h.ljust(24) + "".join(cells))
    return "\n".join(rows)


def _markdown(results: list[dict], summary: dict[str, Any]) -> str:
    s = summary
    lines = [
        "# diagnose-benchmark", "",
        f"- exact selected set: **{s['exact_set_accuracy']:.1%}** of {s['cases']} cases (target >= 90 %)",
        f"- no-effect cases with a selection: **{s['none_cases_with_selection']}/{s['none_cases']}** "
        f"(target 0)",
        f"- correct selections meeting the shrink target (>= 70 % or noise floor): "
        f"**{s['shrink_target_met']}/{s['effect_cases_correct']}**",
        f"- fitted parameters within 15 %: **{s['parameters_within_15pct']}/{s['parameters_compared']}** "
        f"(median error {s['median_parameter_error'] or 0:.2%}, max {s['max_parameter_error'] or 0:.2%})",
        f"- diagnosis time per case: median {s['seconds_median']:.1f} s, max {s['seconds_max']:.1f} s", "",
        "## Confusion matrix (rows hidden, columns selected)", "", "![confusion](confusion.png)", "",
        "```", format_confusion(results), "```", "", "## Cases", "",
        "| case | hidden | selected | gap before | gap after | noise floor (true) | shrink "
        "| max param error | time [s] |", "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        errs = [e for p in r["parameter_errors"].values() for e in p.values()]
        lines.append(
            f"| {r['case']} | {' + '.join(r['hidden']) or 'none'} | {' + '.join(r['selected']) or 'none'}"
            f"{'' if r['correct'] else ' (wrong)'} | {r['gap_before']['overall']:.4f} | "
            f"{r['gap_after']['overall']:.4f} | {r['true_noise_floor']:.4f} | {100 * r['shrink']:.1f} % | "
            f"{(f'{100 * max(errs):.2f} %') if errs else '-'} | {r['seconds']:.1f} |")
    return "\n".join(lines) + "\n"


def _plot(results: list[dict], path: Path) -> Path:
    plt = agg_pyplot()
    mat = confusion(results)
    labels = confusion_labels(results)
    m = np.array([[mat[h][c] for c in labels] for h in labels], dtype=float)
    fig, ax = plt.subplots(figsize=(8, 7))
    ax.imshow(m, cmap="Blues")
    ax.set_xticks(range(len(labels)), [SHORT.get(c, c) for c in labels], rotation=60, fontsize=8)
    ax.set_yticks(range(len(labels)), [SHORT.get(c, c) for c in labels], fontsize=8)
    for i in range(len(labels)):
        for j in range(len(labels)):
            if m[i, j]:
                ax.text(j, i, int(m[i, j]), ha="center", va="center", fontsize=8,
                        color="white" if m[i, j] > m.max() / 2 else "black")
    ax.set_xlabel("selected")
    ax.set_ylabel("hidden")
    ax.set_title("diagnose-benchmark: hidden vs selected")
    fig.tight_layout()
    return save_figure_atomic(fig, path)


def write_benchmark(results: list[dict], summary: dict[str, Any], out_dir: str | os.PathLike,
                    settings: dict[str, Any] | None = None) -> dict[str, Path]:
    """Write ``benchmark.json``, ``benchmark.md`` and ``confusion.png`` into ``out_dir``."""
    out = Path(out_dir)
    data = {"settings": settings or {}, "summary": summary, "confusion": confusion(results), "cases": results}
    return {"png": _plot(results, out / "confusion.png"),
            "markdown": write_text_atomic(out / "benchmark.md", _markdown(results, summary)),
            "json": write_json_atomic(out / "benchmark.json", data)}
