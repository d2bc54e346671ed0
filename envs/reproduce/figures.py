"""Figures of the reproduction report (matplotlib, Agg backend, PNG, written atomically).

One function per seed draws from that seed's :attr:`SeedResult.data` and returns the paths
it wrote; the figure numbers in titles are the paper's figures they mirror.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import agg_pyplot, save_figure_atomic
from .items import SeedResult


def save_figure(fig, path: Path) -> Path:
    """Save ``fig`` as PNG atomically, then close it."""
    return save_figure_atomic(fig, path)


def seed003(result: SeedResult, out: Path) -> list[Path]:
    plt = agg_pyplot()
    d = result.data
    paths = []
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    f = d["frf_f"]
    for m2, frf in d["frf"].items():
        ax[0].semilogy(f, frf["body_acc"], label=f"m2 = {m2:g} kg")
        ax[1].semilogy(f, frf["tire_load_ratio"], label=f"m2 = {m2:g} kg")
    ax[0].set(xlabel="f [Hz]", ylabel="|G1| [(m/s^2)/m]", title="Chassis acceleration (cf. Fig. 5a)")
    ax[1].set(xlabel="f [Hz]", ylabel="|G2| [1/m]", title="Road holding eta (cf. Fig. 5b)")
    ax[0].legend()
    paths.append(save_figure(fig, out / "seed003_frf_motor_mass.png"))

    dmp = d["damping"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for m2, (aw, eta) in dmp["time_domain"].items():
        for k, vals in enumerate((aw, eta)):
            line = ax[k].semilogx(dmp["fine"], dmp["analytic"][m2][k], label=f"m2 = {m2:g} kg")[0]
            ax[k].errorbar(dmp["grid"], vals.mean(axis=1), yerr=vals.std(axis=1), fmt="o", ms=3,
                           color=line.get_color(), alpha=0.6)
    for k, (pv, name) in enumerate(((461.0, "RMS a_w [m/s^2]"), (2388.0, "RMS eta [-]"))):
        ax[k].axvline(pv, color="k", ls=":", label=f"paper optimum {pv:g} N s/m")
        ax[k].set(xlabel="c4 [N s/m]", ylabel=name)
    ax[0].set_title("Comfort: closed form (lines), 10 s runs mean ± sd (cf. Fig. 7a)")
    ax[1].set_title("Road holding (cf. Fig. 7b)")
    ax[0].legend(fontsize=7)
    paths.append(save_figure(fig, out / "seed003_damping_sweep.png"))

    mnt = d["mounts"]
    line = mnt["line"]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    a_mm = 1e3 * line["alpha"]
    ax[0].semilogx(a_mm, line["aw"], label="a_w [m/s^2]")
    ax[0].semilogx(a_mm, line["eta"], label="eta [-]")
    ax[0].axhline(mnt["rigid"][0], color="C0", ls="--", lw=0.8, label="rigid mounts")
    ax[0].axhline(mnt["rigid"][1], color="C1", ls="--", lw=0.8)
    ax[0].axvline(48.94, color="k", ls=":", label="paper alpha 48.94 mm")
    ax[0].set(xlabel="alpha_2 = alpha_3 [mm]", title="Ride vs mount size (cf. Fig. 10-11)")
    ax[0].set_ylim(0, 3)
    ax[0].legend(fontsize=7)
    ax[1].loglog(a_mm, line["power_lower"], label="lower (i = 2)")
    ax[1].loglog(a_mm, line["power_upper"], label="upper (i = 3)")
    ax[1].axhline(2.3, color="k", ls=":", label="paper 2.3 W")
    ax[1].set(xlabel="alpha [mm]", ylabel="mean power [W]", title="Bushing dissipation (cf. Fig. 11c-d)")
    ax[1].legend(fontsize=7)
    g = 1e3 * mnt["grid"]
    cs = ax[2].contourf(g, g, mnt["surface"][1].T, levels=20)
    fig.colorbar(cs, ax=ax[2], label="RMS eta [-]")
    ax[2].set(xscale="log", yscale="log", xlabel="alpha_2 [mm]", ylabel="alpha_3 [mm]",
              title="Road holding (cf. Fig. 11b)")
    paths.append(save_figure(fig, out / "seed003_mount_sweep.png"))
    return paths


def seed001(result: SeedResult, out: Path) -> list[Path]:
    plt = agg_pyplot()
    d = result.data
    t = d["time"]
    cases = sorted({c for (_, c, _) in d["acc"]}, key=["step_up", "step_down", "cosine", "speed_bump"].index)
    fig, ax = plt.subplots(len(cases), 2, figsize=(11, 2.4 * len(cases)), sharex=True)
    sel = t <= 3.0
    for i, case in enumerate(cases):
        for j, seat in enumerate(("front", "rear")):
            before, after = d["acc"][("ice", case, seat)], d["acc"][("ev", case, seat)]
            ax[i, j].plot(t[sel], before[sel], label="before (ICE)")
            ax[i, j].plot(t[sel], after[sel], label="after (EV)")
            ax[i, j].plot(t[sel], (after - before)[sel], lw=0.8, label="after - before")
            ax[i, j].set(ylabel="seat acc [m/s^2]", title=f"{case}, {seat} seat (cf. Figs 10-17)")
    ax[0, 0].legend(fontsize=7)
    ax[-1, 0].set_xlabel("t [s]")
    ax[-1, 1].set_xlabel("t [s]")
    return [save_figure(fig, out / "seed001_seat_acceleration.png")]


def seed002(result: SeedResult, out: Path) -> list[Path]:
    plt = agg_pyplot()
    d = result.data
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for m, psds in d["analytic"].items():
        for k, name in enumerate(("body_acc", "tire_force")):
            line = ax[k].plot(d["f_analytic"], psds[name], label=f"{m:g} kg closed form")[0]
            ax[k].plot(d["f_sim"], d["simulated"][m][name], color=line.get_color(), lw=0.6, alpha=0.6)
    ax[0].set(xlabel="f [Hz]", ylabel="PSD [(m/s^2)^2/Hz]", title="Body acceleration (cf. Fig. 13)",
              xlim=(0, 25))
    ax[1].set(xlabel="f [Hz]", ylabel="PSD [N^2/Hz]", title="Dynamic tyre load (cf. Fig. 12)",
              xlim=(0, 25))
    ax[0].legend(fontsize=7, title="thin: 30 s simulation")
    return [save_figure(fig, out / "seed002_psd_unsprung_mass.png")]


def seed000(result: SeedResult, out: Path) -> list[Path]:
    plt = agg_pyplot()
    d = result.data
    paths = []
    fig, ax = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    labels = ("displacement [m]", "velocity [m/s]", "acceleration [m/s^2]")
    for j, obst in enumerate(("triangular", "rectangular")):
        for motor in ("no_motor", "motor"):
            t, *sig = d["curves"][(motor, obst)]
            for i in range(3):
                ax[i, j].plot(t, sig[i], label=motor.replace("_", " "))
                ax[i, j].set(ylabel=f"wheel centre {labels[i]}")
        ax[0, j].set_title(f"{obst} obstacle, processed (cf. Figs 10-12)")
        ax[2, j].set(xlabel="t [s]", xlim=(0.0, 0.8))
    ax[0, 0].legend()
    paths.append(save_figure(fig, out / "seed000_wheel_centre.png"))

    summary = d["summary"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for k, (sweep, param, values) in enumerate((("k", "spring_stiffness", (1.2e4, 1.8e4, 2.4e4)),
                                                 ("c", "damping", (1.2e3, 2.4e3, 3.6e3)))):
        nominal = 1.8e4 if sweep == "k" else 2.4e3
        width = 0.2
        for n, (motor, obst) in enumerate((("no_motor", "triangular"), ("motor", "triangular"),
                                           ("no_motor", "rectangular"), ("motor", "rectangular"))):
            vals = [summary[(motor, "nominal") if v == nominal else (motor, sweep, v)][obst]["vdv_body"]
                    for v in values]
            ax[k].bar(np.arange(3) + (n - 1.5) * width, vals, width,
                      label=f"{obst}, {motor.replace('_', ' ')}")
        ax[k].set_xticks(np.arange(3), [f"{v:g}" for v in values])
        ax[k].set(xlabel=f"{param} [{'N/m' if sweep == 'k' else 'N s/m'}]", ylabel="body VDV (Wk) [m/s^1.75]",
                  title="Table 3 sweep (cf. Fig. 18)")
    ax[0].legend(fontsize=7)
    paths.append(save_figure(fig, out / "seed000_sweeps.png"))
    return paths


DRAW = {"seed000": seed000, "seed001": seed001, "seed002": seed002, "seed003": seed003}
"""Seed id -> figure function."""
