"""Seed 002 reproduction: PSD growth with the unsprung mass of an in-wheel-motor quarter car.

``002_49bcd25fea6c202a.txt``: the Table 1 quarter car (shipped as ``in_wheel_ev_quarter_car``,
sprung 200 kg, unsprung 25 kg + 20 kg motor) on an ISO 8608 class B road at 30 m/s for
30 s, with the unsprung mass m1 + m3 = 45, 50, 55, 60 kg (Figs 4-13). The paper reads off
the body-acceleration PSD peak near 10 Hz (55 -> 84 m^2/s^3, +52.7 % from 45 to 60 kg) and
the dynamic tyre-load PSD peak (1.9e13 -> 2.1e13 N^2 s for 45 -> 50 kg, 2.6e13 -> 2.9e13
for 55 -> 60 kg, with the whole spectrum up about 30 % for 45 -> 50 kg).

Ours two ways: in closed form (|FRF|^2 x ISO 8608 PSD, the expectation) and from one 30 s
simulation per mass over the same road realisation (Welch PSD), as the paper did.
"""

from __future__ import annotations

import numpy as np

from ..comfort import psd
from ..config import load_vehicle
from ..roads import iso8608_psd, iso8608_road
from ..sim.run import simulate
from .items import Item, SeedResult, percent_change
from .spectral import output_psds, peak_in_band, psd_rms

SEED = "002_49bcd25fea6c202a.txt"
SPEED = 30.0
"""Vehicle speed [m/s]."""
DURATION = 30.0
"""Simulated time [s]."""
ROAD_CLASS = "B"
UNSPRUNG_MASSES = (45.0, 50.0, 55.0, 60.0)
"""m1 + m3 [kg]."""
WHEEL_BAND = (5.0, 20.0)
"""Where the 'about 10 Hz' (wheel-hop) peaks are searched [Hz]."""
ROAD_SEED = 2002
PAPER_ACC_PEAK = {45.0: 55.0, 60.0: 84.0}
"""Body-acceleration PSD peaks read from Fig. 13 text [m^2/s^3]."""
PAPER_LOAD_PEAK = {45.0: 1.9e13, 50.0: 2.1e13, 55.0: 2.6e13, 60.0: 2.9e13}
"""Tyre-load PSD peaks from the Fig. 12 text [N^2 s]."""
TIRE_PAIRS = [(lo, hi, round(percent_change(PAPER_LOAD_PEAK[hi], PAPER_LOAD_PEAK[lo]), 2))
              for lo, hi in ((45.0, 50.0), (55.0, 60.0), (45.0, 60.0))]
"""Tyre-load peak growths derived from the paper's quoted peaks [%]."""
UNITS_NOTE = ("The paper's absolute levels cannot be physical PSDs for ISO B at 30 m/s: a 55 m^2/s^3 "
              "peak a few Hz wide means a body RMS near 10 m/s^2 (ours is about 1.2), and 1e13 N^2 s "
              "means a tyre-load RMS of millions of N. Its PSD scaling (FFT normalisation or units) "
              "is unknown, so only the relative growth is comparable.")


def _params(unsprung_mass: float):
    vehicle = load_vehicle("in_wheel_ev_quarter_car")
    return vehicle.replace(params=vehicle.params.replace(unsprung_mass=unsprung_mass))


def _analytic(f_hz: np.ndarray) -> dict[float, dict[str, np.ndarray]]:
    road = lambda n: iso8608_psd(n, ROAD_CLASS)  # noqa: E731
    return {m: output_psds(_params(m).build(), f_hz, SPEED, road, ("body_acc", "tire_force"))
            for m in UNSPRUNG_MASSES}


def _simulated(quick: bool) -> tuple[np.ndarray, dict[float, dict[str, np.ndarray]]]:
    duration = 8.0 if quick else DURATION
    road = iso8608_road(ROAD_CLASS, SPEED * duration + 5.0, np.random.default_rng(ROAD_SEED))
    out, f = {}, None
    for m in UNSPRUNG_MASSES:
        res = simulate(_params(m).build(), road, SPEED, duration, dt=2e-3)
        fs = 1.0 / res.dt
        out[m] = {}
        for name in ("body_acc", "tire_force"):
            # 4 s segments: 0.25 Hz resolution, enough to place a 9-11 Hz peak.
            f, out[m][name] = psd(res[name][0], fs, nperseg=int(4 * fs))
    return f, out


def _growth_items(kind: str, unit: str, f_a, ana, f_s, sim, pairs, paper: dict, what: str) -> list[Item]:
    items = []
    peaks_a = {m: peak_in_band(f_a, ana[m][kind], WHEEL_BAND) for m in UNSPRUNG_MASSES}
    peaks_s = {m: peak_in_band(f_s, sim[m][kind], WHEEL_BAND) for m in UNSPRUNG_MASSES}
    tag = "body_acc" if kind == "body_acc" else "tire_load"
    for m in UNSPRUNG_MASSES:
        fa, va = peaks_a[m]
        items.append(Item(
            f"seed002.{tag}_psd_peak.mu_{m:g}", f"{SEED}, Figs 12-13 text",
            f"{what} PSD peak in {WHEEL_BAND[0]:g}-{WHEEL_BAND[1]:g} Hz, unsprung {m:g} kg", unit,
            paper.get(m), va,
            f"ours: closed form at {fa:.2f} Hz; 30 s simulation (Welch, 4 s segments): "
            f"{peaks_s[m][1]:.4g} at {peaks_s[m][0]:.2f} Hz. {UNITS_NOTE}"))
    for lo, hi, pv in pairs:
        for src, peaks, label in (("analytic", peaks_a, "closed form |H|^2 x ISO 8608 PSD (expectation)"),
                                  ("simulated", peaks_s, "one 30 s run per mass, same road, Welch PSD")):
            items.append(Item(
                f"seed002.{tag}_psd_peak_growth.{src}.mu_{lo:g}_to_{hi:g}", f"{SEED}, Figs 12-13 text",
                f"growth of the {what} PSD peak, unsprung {lo:g} -> {hi:g} kg", "%", pv,
                percent_change(peaks[hi][1], peaks[lo][1]),
                f"ours: {label}; peak {peaks[lo][0]:.2f} -> {peaks[hi][0]:.2f} Hz (the wheel-hop "
                "peak moves down as the mass grows, so 'the peak' is not one frequency). "
                + ("The paper's growth is derived from its two quoted peak values."
                   if kind == "tire_force" else "The paper's +52.7 % is one 30 s realisation; ours "
                   "simulated is one too (seeded), the closed form is the expectation.")))
    return items


def run(quick: bool = False) -> SeedResult:
    """Seed 002 items: PSD peaks and their growth, closed form and simulated."""
    f_a = np.linspace(0.2, 40.0, 1000 if quick else 4000)
    ana = _analytic(f_a)
    f_s, sim = _simulated(quick)
    items = _growth_items("body_acc", "m^2/s^3", f_a, ana, f_s, sim, [(45.0, 60.0, 52.7)], PAPER_ACC_PEAK,
                          "body-acceleration")
    items += _growth_items("tire_force", "N^2/Hz", f_a, ana, f_s, sim, TIRE_PAIRS,
                           PAPER_LOAD_PEAK, "dynamic tyre-load")
    var = {m: psd_rms(f_a, ana[m]["tire_force"]) ** 2 for m in UNSPRUNG_MASSES}
    items.append(Item(
        "seed002.tire_load_variance_growth.mu_45_to_50", f"{SEED}, Fig. 12 text",
        "growth of the whole tyre-load spectrum (variance), unsprung 45 -> 50 kg", "%", 30.0,
        percent_change(var[50.0], var[45.0]),
        "paper: 'the overall power spectral density of each frequency section increases about "
        "30 %'. Ours: ratio of the closed-form variances over 0.2-40 Hz; per band the growth is "
        "near zero at the body mode and largest around wheel hop."))
    for m in (45.0, 60.0):
        f_pk, _ = peak_in_band(f_a, ana[m]["body_acc"], WHEEL_BAND)
        items.append(Item(
            f"seed002.body_acc_psd_peak_freq.mu_{m:g}", f"{SEED}, Fig. 13 text",
            f"frequency of the upper body-acceleration PSD peak, unsprung {m:g} kg", "Hz", 10.0, f_pk,
            "paper: 'concentrated at about 10 Hz'. Ours: closed-form wheel-hop peak of the body "
            "acceleration PSD (the body mode near 1.6 Hz gives a second peak the paper does not "
            "discuss)."))
    return SeedResult("seed002", items, {"f_analytic": f_a, "analytic": ana, "f_sim": f_s, "simulated": sim})
