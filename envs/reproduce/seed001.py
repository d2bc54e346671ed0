"""Seed 001 reproduction: seat comfort of the Ford Ka before (ICE) and after (EV) conversion.

``001_01f27f058d4b0ec3.txt``: the 6-DOF half car with two seats (shipped as ``ford_ka_ice_half_car``
and ``ford_ka_ev_half_car``, Tables 4-5) at 60 km/h over four road cases (section 3.2.1): +0.075 m
and -0.075 m steps, two cosine dips (h 0.075 m, lambda 3 m) and a half-sine speed bump
(0.1 m x 5 m); the rear wheel follows the front with the delay (a + b) / V, which the core
realises by sampling the same road one wheelbase behind. Seat accelerations are weighted
with the paper's 5th-order Wk approximation (section 4.1.1), run as filter states inside
the simulation, then RMS (eq 17) and VDV (eq 18): Tables 6-7 and section 4.1.3.

Two damper variants: the symmetric equivalent 1425 N s/m of the vehicle files (the paper's
Table 5 note says an equivalent value was used, without giving it) and the 2200 / 650 N s/m
tension / compression damper of Table 4 (the ``damper_asymmetry`` effect).

The paper gives no evaluation time T, which RMS depends on (VDV does not, once the response
has decayed). We use T = 10 s from the moment the front wheel meets the obstacle (Simulink's
default stop time); each RMS note gives the T that would reproduce the paper's RMS from our
integral of a_w^2, and those differ from case to case.
"""

from __future__ import annotations

import numpy as np
from tqdm import tqdm

from ..comfort import rms, vdv, weighting_state_space
from ..config import load_vehicle
from ..roads import (
    SEED001_SPEED,
    seed001_cosine_depression,
    seed001_speed_bump,
    seed001_step_down,
    seed001_step_up,
)
from ..sim.run import simulate
from .items import Item, SeedResult, percent_change

SEED = "001_01f27f058d4b0ec3.txt"
WINDOW = 10.0
"""Evaluation time T of RMS and VDV, from the front wheel reaching the obstacle [s]."""
DT = 1e-3
"""Output step [s]."""
WEIGHTING = "Wk_seed001"
CASES = {
    "step_up": seed001_step_up,
    "step_down": seed001_step_down,
    "cosine": seed001_cosine_depression,
    "speed_bump": seed001_speed_bump,
}
"""Road case id -> road factory (``envs.roads``), obstacle starting at x = 0."""
CASE_NAMES = {"step_up": "positive step +0.075 m", "step_down": "negative step -0.075 m",
              "cosine": "two cosine dips 0.075 m x 3 m", "speed_bump": "half-sine bump 0.1 m x 5 m"}
VEHICLES = {"ice": "ford_ka_ice_half_car", "ev": "ford_ka_ev_half_car"}
SEATS = ("front", "rear")
DAMPERS = {
    "sym": None,
    "bilinear": {"damper_asymmetry": {"rebound_damping": 2200.0, "compression_damping": 650.0}},
}
"""Damper variant id -> effects (None: the linear 1425 N s/m of the vehicle files)."""
DAMPER_NAMES = {"sym": "symmetric 1425 N s/m", "bilinear": "bilinear 2200/650 N s/m (rebound/compression)"}

# (case, seat) -> (before ICE, after EV): Table 6 (= Table 7) VDV [m/s^1.75], section 4.1.3 RMS [m/s^2].
PAPER_VDV = {
    ("step_up", "front"): (2.6322, 2.7210), ("step_up", "rear"): (4.7191, 5.4561),
    ("step_down", "front"): (1.4245, 1.4553), ("step_down", "rear"): (2.3738, 2.5740),
    ("cosine", "front"): (1.6766, 1.7257), ("cosine", "rear"): (2.7992, 3.2900),
    ("speed_bump", "front"): (1.98, 2.01), ("speed_bump", "rear"): (3.56, 4.05),
}
PAPER_VDV_CHANGE = {
    ("step_up", "front"): 3.37, ("step_up", "rear"): 15.62, ("step_down", "front"): 2.16,
    ("step_down", "rear"): 8.44, ("cosine", "front"): 2.93, ("cosine", "rear"): 17.53,
    ("speed_bump", "front"): 1.86, ("speed_bump", "rear"): 13.68,
}
"""Table 6 'Increase in severity' column [%]."""
PAPER_RMS = {
    ("step_up", "front"): (2.221, 2.114), ("step_up", "rear"): (1.306, 1.814),
    ("step_down", "front"): (1.061, 1.097), ("step_down", "rear"): (1.690, 1.833),
    ("cosine", "front"): (1.177, 1.270), ("cosine", "rear"): (2.146, 2.631),
    ("speed_bump", "front"): (0.73, 0.76), ("speed_bump", "rear"): (1.3, 1.46),
}


def simulate_cases(vehicle: str, damper: str, window: float = WINDOW) -> dict[str, dict[str, np.ndarray]]:
    """Weighted seat accelerations of all road cases: ``{case: {"front"|"rear": a_w (T,)}}``.

    Also returns the unweighted seat accelerations under ``"acc_front"``/``"acc_rear"``. The
    four cases run as one batch (one vehicle per road).
    """
    v = load_vehicle(VEHICLES[vehicle])
    if DAMPERS[damper] is not None:
        v = v.with_effects(DAMPERS[damper])
    wk = weighting_state_space(WEIGHTING)
    res = simulate(v.build(), [make() for make in CASES.values()], SEED001_SPEED, window, dt=DT,
                   weightings={f"aw_{s}": (f"seat_acc_{s}", wk) for s in SEATS})
    out = {}
    for i, case in enumerate(CASES):
        out[case] = {s: res[f"aw_{s}"][i, 1:] for s in SEATS}
        out[case].update({f"acc_{s}": res[f"seat_acc_{s}"][i] for s in SEATS})
    out["time"] = res.time
    return out


def _metrics(a_w: np.ndarray) -> tuple[float, float, float]:
    """``(RMS [m/s^2], VDV [m/s^1.75], integral of a_w^2 [m^2/s^3])`` over the record."""
    fs = 1.0 / DT
    return float(rms(a_w)), float(vdv(a_w, fs)), float(np.sum(a_w ** 2) / fs)


def _case_note(case: str, damper: str) -> str:
    base = (f"ours: T = {{t:g}} s from the obstacle, {WEIGHTING} (paper's 5th-order Wk) as filter "
            f"states, {DAMPER_NAMES[damper]}.")
    if case == "step_down" and damper == "sym":
        base += (" A linear model answers -0.075 m exactly as the mirror of +0.075 m, so our up "
                 "and down rows are equal; the paper's differ, so its model was not linear in "
                 "this sense (a bilinear damper, or a different profile behind 'bump').")
    if case in ("step_up", "step_down"):
        base += (" Our step VDVs are about half the paper's for both vehicles and seats, while the "
                 "speed-bump VDVs agree within ~8 %: the paper's 'bump' (Table 6 wording; Figs 5-6 "
                 "are not in the text) is probably not the plain 0.075 m displacement step modelled here.")
    if case == "cosine":
        base += (" Eq 13 written literally (cos(w (t - tau)) at the front too) starts with a jump; "
                 "the road here starts at zero phase and the rear delay comes from the wheelbase.")
    return base


def run(quick: bool = False) -> SeedResult:
    """Tables 6-7 and section 4.1.3 for both vehicles, both seats, all cases, both dampers."""
    results, items = {}, []
    jobs = [(veh, d) for d in DAMPERS for veh in VEHICLES]
    for veh, d in tqdm(jobs, desc="seed001 half car", disable=None, leave=False):
        # The bilinear damper needs RK4 (slow); --quick shortens only those runs.
        window = 2.0 if quick and d == "bilinear" else WINDOW
        results[(veh, d)] = simulate_cases(veh, d, window)
    for d in DAMPERS:
        for case in CASES:
            for seat in SEATS:
                m = {veh: _metrics(results[(veh, d)][case][seat]) for veh in VEHICLES}
                t = results[("ice", d)]["time"][-1]
                note = _case_note(case, d).format(t=t)
                where = f"{SEED}, Tables 6-7"
                for k, veh in enumerate(VEHICLES):
                    r, v, i2 = m[veh]
                    p_rms = PAPER_RMS[(case, seat)][k]
                    items.append(Item(
                        f"seed001.vdv.{case}.{seat}.{veh}.{d}", where,
                        f"VDV, {seat} seat, {veh.upper()}, {CASE_NAMES[case]}", "m/s^1.75",
                        PAPER_VDV[(case, seat)][k], v, note))
                    items.append(Item(
                        f"seed001.rms.{case}.{seat}.{veh}.{d}", f"{SEED}, section 4.1.3",
                        f"weighted RMS, {seat} seat, {veh.upper()}, {CASE_NAMES[case]}", "m/s^2", p_rms, r,
                        note + f" The paper's RMS would need T = {i2 / p_rms ** 2:.3g} s with our "
                               f"integral of a_w^2 ({i2:.4g} m^2/s^3)."))
                items.append(Item(
                    f"seed001.vdv_change.{case}.{seat}.{d}", f"{SEED}, Table 6",
                    f"VDV change ICE -> EV, {seat} seat, {CASE_NAMES[case]}", "%",
                    PAPER_VDV_CHANGE[(case, seat)], percent_change(m["ev"][1], m["ice"][1]), note))
                p_before, p_after = PAPER_RMS[(case, seat)]
                ours_same = (m["ev"][0] - m["ice"][0]) * (m["ev"][1] - m["ice"][1]) > 0
                clash = ("" if (p_after - p_before) * PAPER_VDV_CHANGE[(case, seat)] > 0 else
                         " The paper's RMS falls while its VDV rises (possible only if the peaks sharpen, "
                         "VDV weighting peaks more)"
                         + ("; ours moves both the same way." if ours_same else "."))
                items.append(Item(
                    f"seed001.rms_change.{case}.{seat}.{d}", f"{SEED}, section 4.1.3",
                    f"RMS change ICE -> EV, {seat} seat, {CASE_NAMES[case]}", "%",
                    round(percent_change(p_after, p_before), 2), percent_change(m["ev"][0], m["ice"][0]),
                    note + " Paper value derived from its two RMS values; a ratio does not depend on T."
                    + clash))
    data = {"time": results[("ice", "sym")]["time"],
            "acc": {(veh, case, seat): results[(veh, "sym")][case][f"acc_{seat}"]
                    for veh in VEHICLES for case in CASES for seat in SEATS}}
    return SeedResult("seed001", items, data)
