"""PNG plots of a diagnosis (matplotlib, Agg backend): bands, regimes, worst windows."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..io import agg_pyplot, save_figure_atomic

WINDOWS_PLOTTED = 3
"""Worst windows drawn in ``windows.png``."""


def plot_bands(report: dict[str, Any], path: str | os.PathLike) -> Path:
    """Per-band holdout gap before and after, one panel per channel, noise floor dashed."""
    plt = agg_pyplot()
    chans = report["channels"]
    bands = report["localization"]["bands"]
    fig, axes = plt.subplots(len(chans), 1, figsize=(8, 2.4 * len(chans)), sharex=True, squeeze=False)
    fc = np.array([b["center_hz"] for b in bands])
    for ax, c in zip(axes[:, 0], chans):
        before = np.array([b["channels"][c]["gap"] or np.nan for b in bands], dtype=float)
        after = np.array([b["channels"][c]["gap_after"] or np.nan for b in bands], dtype=float)
        ax.semilogx(fc, before, "o-", color="tab:red", label="nominal")
        ax.semilogx(fc, after, "s-", color="tab:blue", label="augmented")
        ax.axhline(report["noise_floor"]["channels"][c], color="gray", ls="--",
                   label="noise floor (broadband)")
        ax.set_ylabel(f"{c}\nband NRMSE")
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("1/3-octave band centre [Hz]")
    fig.suptitle("Holdout gap per frequency band")
    fig.tight_layout()
    return save_figure_atomic(fig, path)


def plot_regimes(report: dict[str, Any], path: str | os.PathLike) -> Path:
    """Holdout gap per operating regime (residual RMS over the channel RMS), before and after."""
    plt = agg_pyplot()
    regs = report["localization"]["regimes"]
    fig, ax = plt.subplots(figsize=(8, 3.6))
    x = np.arange(len(regs))
    ax.bar(x - 0.2, [r["gap"]["overall"] for r in regs], 0.4, color="tab:red", label="nominal")
    ax.bar(x + 0.2, [r["gap_after"]["overall"] for r in regs], 0.4, color="tab:blue", label="augmented")
    ax.axhline(report["noise_floor"]["overall"], color="gray", ls="--", label="noise floor")
    ax.set_xticks(x, [f"{r['regime']}\n({100 * r['fraction']:.0f} % of time)" for r in regs], fontsize=7)
    ax.set_ylabel("gap in regime")
    ax.legend(fontsize=8)
    ax.set_title("Holdout gap per operating regime")
    fig.tight_layout()
    return save_figure_atomic(fig, path)


def plot_windows(diag, report: dict[str, Any], path: str | os.PathLike) -> Path:
    """Measured, nominal and augmented responses in the worst holdout windows."""
    plt = agg_pyplot()
    wins = report["localization"]["windows"][:WINDOWS_PLOTTED]
    chans = report["channels"]
    rows = max(1, len(wins))
    fig, axes = plt.subplots(rows, len(chans), figsize=(4 * len(chans), 2.6 * rows), squeeze=False)
    hold = diag.holdout
    for r, w in enumerate(wins):
        i = w["log_index"]
        log = hold.logs[i]
        sel = (log.time >= w["start"]) & (log.time <= w["end"])
        for k, c in enumerate(chans):
            ax = axes[r, k]
            ax.plot(log.time[sel], log.outputs[c][sel], color="0.4", lw=1.0, label="measured")
            ax.plot(log.time[sel], diag.nominal_holdout.channel(i, c)[sel], "--", color="tab:red", lw=1.0,
                    label="nominal")
            ax.plot(log.time[sel], diag.augmented_holdout.channel(i, c)[sel], color="tab:blue", lw=1.0,
                    label="augmented")
            ax.set_title(f"{log.name} {w['start']:.1f}-{w['end']:.1f} s: {c}", fontsize=8)
            ax.grid(True, alpha=0.3)
            if r == rows - 1:
                ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    return save_figure_atomic(fig, path)
