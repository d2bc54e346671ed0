"""Evaluation plots (matplotlib, Agg backend, PNG next to ``results.json``).

Every axis carries its unit; legends sit outside the axes (right of them), so they never
cover a trace; a time history that ended before the episode length (a termination: the
rollout stops recording there) ends in a cross.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.gym.layout import output_unit
from ..envs.io import agg_pyplot, save_figure_atomic
from .report import METRICS


def metric_bars(results: Mapping[str, Any], metric: str, out_dir: Path) -> Path:
    """Grouped bars (scenarios x policies) of one metric with 95 % intervals."""
    plt = agg_pyplot()
    summary, policies, scenarios = results["summary"], results["policies"], results["scenarios"]
    label, unit, _ = METRICS[metric]
    width = 0.8 / max(len(policies), 1)
    x = np.arange(len(scenarios))
    fig, ax = plt.subplots(figsize=(max(8.0, 0.7 * len(scenarios) * max(1, len(policies) / 4)), 4.2))
    early = False
    for i, p in enumerate(policies):
        s = [summary[p][sc][metric] for sc in scenarios]
        mean = np.array([v["mean"] for v in s])
        err = np.array([[v["mean"] - v["ci_low"] for v in s], [v["ci_high"] - v["mean"] for v in s]])
        bars = ax.bar(x + (i - (len(policies) - 1) / 2) * width, mean, width, yerr=err, capsize=2, label=p)
        for bar, sc in zip(bars, scenarios):
            if summary[p][sc].get("terminated", {}).get("mean", 0.0) > 0:  # shorter episodes
                bar.set_hatch("xx")
                early = True
    if early:
        ax.bar([np.nan], [np.nan], color="white", edgecolor="k", hatch="xx",
               label="some episodes terminated")
    ax.set_xticks(x, scenarios, rotation=45, ha="right")
    ax.set_ylabel(f"{label} [{unit}]")
    ax.set_title(f"{results['env_id']}: {label} (mean, 95 % CI over seeds)")
    ax.set_xlabel("scenario")
    outside_legend(ax)
    ax.grid(axis="y", alpha=0.3)
    return save_figure_atomic(fig, out_dir / f"bars_{metric}.png")


def outside_legend(ax, handles=None, labels=None) -> None:
    """Legend right of ``ax``, outside it (the figure is saved with a tight bounding box)."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def signal_label(name: str) -> str:
    """Axis label of a recorded signal with its SI unit, e.g. ``body_acc_w [m/s^2]``."""
    return f"{name} [{output_unit(name)}]"


def worst_obstacle(results: Mapping[str, Any], reference: str = "passive") -> str | None:
    """Obstacle scenario with the largest VDV of ``reference`` (or of the first policy)."""
    info = results["scenario_info"]
    obstacles = [s for s in results["scenarios"] if info[s]["kind"] == "obstacle"]
    if not obstacles:
        return None
    ref = reference if reference in results["policies"] else results["policies"][0]
    return max(obstacles, key=lambda s: results["summary"][ref][s]["vdv"]["mean"])


def time_histories(traces: Mapping[str, Any], scenario: str, out_dir: Path) -> Path | None:
    """Weighted comfort signal, tyre-load ratio, deflection and force vs time (first seed)."""
    if scenario not in traces:
        return None
    plt = agg_pyplot()
    data = {k: v for k, v in traces[scenario].items() if not k.startswith("_")}
    dt = traces[scenario]["_dt"]
    first = next(iter(data.values()))
    signals = [k for k in first if k.endswith("_w") or k.startswith(("tire_load_ratio", "susp_defl",
                                                                       "actuator_force"))]
    fig, axes = plt.subplots(len(signals), 1, figsize=(9, 1.8 * len(signals)), sharex=True, squeeze=False)
    ended = False
    for ax, sig in zip(axes[:, 0], signals):
        for p, tr in data.items():
            y = tr[sig]
            (line,) = ax.plot(np.arange(y.size) * dt, y, lw=0.9, label=p)
            last = np.flatnonzero(np.isfinite(y))
            if last.size and last[-1] < y.size - 1:  # recorded up to a termination
                ax.plot(last[-1] * dt, y[last[-1]], "x", color=line.get_color(), ms=8, mew=2)
                ended = True
        ax.set_ylabel(signal_label(sig), fontsize=8)
        ax.grid(alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    if ended:
        handles.append(plt.Line2D([], [], ls="none", marker="x", color="k", ms=8, mew=2))
        labels.append("episode terminated")
    outside_legend(axes[0, 0], handles, labels)
    axes[0, 0].set_title(f"{scenario}: time histories (first seed)")
    axes[-1, 0].set_xlabel("time [s]")
    return save_figure_atomic(fig, out_dir / f"time_history_{scenario}.png")


def acceleration_psd(traces: Mapping[str, Any], scenario: str, out_dir: Path, weighting: str = "Wk"
                     ) -> Path | None:
    """Welch PSD of the unweighted comfort acceleration per policy, with |Wk|^2 for reference."""
    from ..envs.comfort import analog_response, psd

    if scenario not in traces:
        return None
    plt = agg_pyplot()
    data = {k: v for k, v in traces[scenario].items() if not k.startswith("_")}
    fs = 1.0 / traces[scenario]["_dt"]
    first = next(iter(data.values()))
    raw = [k for k in first if "acc" in k and not k.endswith("_w")]
    if not raw:
        return None
    fig, axes = plt.subplots(1, len(raw), figsize=(6.5 * len(raw), 4), squeeze=False)
    for ax, sig in zip(axes[0], raw):
        for p, tr in data.items():
            y = tr[sig][np.isfinite(tr[sig])]
            if y.size < 64:
                continue
            f, s = psd(y, fs, nperseg=min(256, y.size))
            ax.loglog(f[1:], s[1:], lw=1.0, label=p)
        ax.set_xlabel("frequency [Hz]")
        unit = output_unit(sig)
        ax.set_ylabel(f"PSD of {sig} [({unit})^2/Hz]")
        ax.grid(alpha=0.3, which="both")
        tw = ax.twinx()
        fw = np.geomspace(0.5, fs / 2, 200)
        tw.semilogx(fw, np.abs(analog_response(fw, weighting)) ** 2, "k--", lw=0.8, label=f"|{weighting}|^2")
        tw.set_ylabel(f"|{weighting}|^2 [-]")
        ax.set_title(f"{scenario}: {sig}")
    handles, labels = axes[0, -1].get_legend_handles_labels()
    extra, extra_labels = tw.get_legend_handles_labels()
    # One legend (the policies are the same in every panel), right of the last panel's
    # weighting axis: past its tick labels, not over them.
    axes[0, -1].legend(handles + extra, labels + extra_labels, fontsize=7, loc="upper left",
                       bbox_to_anchor=(1.14, 1.0), borderaxespad=0.0)
    return save_figure_atomic(fig, out_dir / f"psd_{scenario}.png")


def tradeoff(sweeps: Mapping[str, Mapping[str, Any]], results: Mapping[str, Any], out_dir: Path) -> Path:
    """Comfort vs road holding: passive damping sweep per scenario, every controller a point.

    A sweep entry may carry ``frontier_tire_load_rms`` / ``frontier_a_w_rms`` (the analytic
    active frontier scaled to its road, :func:`.frontier.sweep_keys`); it is drawn dashed.
    """
    plt = agg_pyplot()
    names = list(sweeps)
    fig, axes = plt.subplots(1, len(names), figsize=(5.2 * len(names), 4.3), squeeze=False)
    markers = "osD^v<>PX*hp"
    for ax, sc in zip(axes[0], names):
        sw = sweeps[sc]
        ax.plot(sw["tire_load_rms"], sw["a_w_rms"], "k.-", lw=1, ms=4, label="passive sweep (simulated)")
        if "frf_tire_load_rms" in sw:
            ax.plot(sw["frf_tire_load_rms"], sw["frf_a_w_rms"], "k:", lw=1, label="passive sweep (FRF)")
        if "frontier_tire_load_rms" in sw:  # from agents.frontier.sweep_keys
            # Only the frontier's part over the sweep's tyre range, so the axes stay the sweep's.
            t, a = np.asarray(sw["frontier_tire_load_rms"]), np.asarray(sw["frontier_a_w_rms"])
            keep = t <= 1.05 * max(sw["tire_load_rms"])
            ax.plot(t[keep], a[keep], "C3--", lw=1, label="best controller without preview (LQR frontier)")
        for c, tl, aw in zip(sw["damping"][::4], sw["tire_load_rms"][::4], sw["a_w_rms"][::4]):
            ax.annotate(f"{c:.0f}", (tl, aw), fontsize=6, alpha=0.7)
        for i, p in enumerate(results["policies"]):
            s = results["summary"][p][sc]
            ax.errorbar(s["tire_load_rms"]["mean"], s["a_w_rms"]["mean"],
                        xerr=[[s["tire_load_rms"]["mean"] - s["tire_load_rms"]["ci_low"]],
                              [s["tire_load_rms"]["ci_high"] - s["tire_load_rms"]["mean"]]],
                        yerr=[[s["a_w_rms"]["mean"] - s["a_w_rms"]["ci_low"]],
                              [s["a_w_rms"]["ci_high"] - s["a_w_rms"]["mean"]]],
                        fmt=markers[i % len(markers)], ms=6, capsize=2, label=p)
        ax.set_xlabel("RMS dynamic tyre-load ratio [-]")
        ax.set_ylabel("a_w RMS [m/s^2]")
        ax.set_title(f"{sc} (damping in N s/m)")
        ax.grid(alpha=0.3)
    outside_legend(axes[0, -1])
    return save_figure_atomic(fig, out_dir / "tradeoff.png")


def write_all(results: Mapping[str, Any], traces: Mapping[str, Any], sweeps: Mapping[str, Any] | None,
              out_dir: str | Path, psd_scenario: str | None = None) -> list[Path]:
    """Every plot of an evaluation; returns the files written."""
    out_dir = Path(out_dir)
    files = [metric_bars(results, m, out_dir) for m in METRICS]
    worst = worst_obstacle(results)
    if worst is not None:
        files.append(time_histories(traces, worst, out_dir))
    random = [s for s in results["scenarios"] if results["scenario_info"][s]["kind"] == "random"]
    target = psd_scenario or (random[len(random) // 2] if random else None)
    if target is not None:
        files.append(acceleration_psd(traces, target, out_dir))
    if sweeps:
        files.append(tradeoff(sweeps, results, out_dir))
    return [f for f in files if f is not None]
