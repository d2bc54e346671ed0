"""Seed 003 reproductions: mode frequencies, damping optima, ride at optimal comfort.

``003_16a51ce0f608854a.txt`` section 3.2 (rigid mounts): the sprung and unsprung mode
frequencies for the motors of Table 2 (eqs 26-29), the suspension damping c4 for optimal
comfort (461 N s/m) and optimal road holding (2388 N s/m) with the S400, and RMS a_w at
optimal comfort without motor and with the 40 kg motor (1.15 -> 1.43 m/s^2, +24.3 %).
The rubber-mount part (section 3.4) is in :mod:`.seed003_mounts`.

How the paper found the optima: Fig. 7 is a time-domain sensitivity (10 s runs on ISO C
at 46.5 km/h, RMS of the eq-13-weighted chassis acceleration and of eta). The optimum of a
10 s run is a random variable; ours is the minimiser of the *expected* RMS (closed form,
FRF x road PSD), and the 10 s runs are repeated over several roads to show the scatter.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar
from tqdm import tqdm

from ..physics.frf import road_frf
from ..physics.modal import modal_analysis
from ..physics.models import build_model
from . import seed003_mounts
from .items import Item, SeedResult, percent_change
from .seed003_model import (
    DAMPING_BOUNDS,
    FULL,
    MOTOR_MASSES,
    QUICK,
    S400_MASS,
    SEED,
    Settings,
    freq_grid,
    mean_sd,
    ride_rms,
    rigid_params,
    roads,
    simulate_ride,
)

PAPER_F_S = 1.56
"""Sprung frequency, section 3.2 (eq 28) [Hz]."""
PAPER_F_U = {0.0: 13.15, 17.6: 10.8, 40.0: 9.07}
"""Unsprung frequency without motor, lightest and heaviest motor (eq 29) [Hz]."""
ROAD_SEED = 3003
"""Seed of the time-domain road realisations of this module."""


def modal_frequencies(motor_mass: float) -> tuple[float, float]:
    """``(f_s, f_u)`` [Hz]: undamped modes of the rigid-mount model with c4 = 0 (eq 27)."""
    model = build_model(rigid_params(motor_mass, 0.0))
    f = modal_analysis(model).undamped_frequencies
    return float(f[0]), float(f[1])


def approx_frequencies(motor_mass: float) -> tuple[float, float]:
    """The paper's uncoupled approximations, eqs 28-29 [Hz]."""
    p = rigid_params(motor_mass, 0.0)
    f_s = math.sqrt(p.spring_stiffness / p.chassis_mass) / (2 * math.pi)
    f_u = math.sqrt((p.tire_stiffness + p.spring_stiffness) / p.unsprung_mass) / (2 * math.pi)
    return f_s, f_u


def optimal_damping(motor_mass: float, f_hz: np.ndarray, objective: int) -> tuple[float, float]:
    """``(c4 [N s/m], objective value)`` minimising expected RMS a_w (0) or RMS eta (1)."""
    res = minimize_scalar(
        lambda log_c: ride_rms(rigid_params(motor_mass, math.exp(log_c)), f_hz)[objective],
        bounds=tuple(math.log(b) for b in DAMPING_BOUNDS), method="bounded",
        options={"xatol": 1e-3},
    )
    return math.exp(res.x), float(res.fun)


def _mode_items() -> tuple[list[Item], dict]:
    items, data = [], {}
    for m2 in MOTOR_MASSES:
        f_s, f_u = modal_frequencies(m2)
        a_s, a_u = approx_frequencies(m2)
        data[m2] = (f_s, f_u)
        tag = f"m2_{m2:g}"
        items.append(Item(
            f"seed003.f_s.{tag}", f"{SEED}, section 3.2, eq 28", f"sprung-mode frequency, motor {m2:g} kg",
            "Hz", PAPER_F_S, f_s,
            f"ours: det(sI - A) = 0 for the rigid-mount model with c4 = 0 (eq 27). The paper quotes "
            f"eq 28, sqrt(k4/m4)/2pi = {a_s:.3f} Hz, which ignores the tyre in series with the "
            f"spring; the exact coupled value is {f_s:.3f} Hz.",
        ))
        items.append(Item(
            f"seed003.f_u.{tag}", f"{SEED}, section 3.2, eq 29", f"unsprung-mode frequency, motor {m2:g} kg",
            "Hz", PAPER_F_U.get(m2), f_u,
            f"ours: det(sI - A) = 0, rigid mounts, c4 = 0; eq 29 gives {a_u:.3f} Hz."
            + ("" if m2 in PAPER_F_U else " The paper quotes only 13.15 (none), 10.8 (lightest) "
               "and 9.07 Hz (heaviest)."),
        ))
    return items, data


def _sweep_time_domain(settings: Settings, road_list: list, grid: np.ndarray
                       ) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """10 s RMS a_w and eta, shape (n_damping, n_roads), for every motor mass."""
    out = {}
    total = len(MOTOR_MASSES) * grid.size
    with tqdm(total=total, desc="seed003 damping sweep (10 s runs)", disable=None, leave=False) as bar:
        for m2 in MOTOR_MASSES:
            aw, eta = [], []
            for c in grid:
                a, e = simulate_ride(rigid_params(m2, float(c)), road_list, settings.dt)
                aw.append(a)
                eta.append(e)
                bar.update()
            out[m2] = (np.array(aw), np.array(eta))
    return out


def _grid_optimum(grid: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Per road, the c4 minimising ``values`` (n_grid, n_roads), refined by a parabola in log c."""
    logc = np.log(grid)
    best = []
    for j in range(values.shape[1]):
        i = int(np.clip(np.argmin(values[:, j]), 1, grid.size - 2))
        a, b, _ = np.polyfit(logc[i - 1:i + 2], values[i - 1:i + 2, j], 2)
        best.append(math.exp(-b / (2 * a)) if a > 0 else grid[i])
    return np.array(best)


def _damping_items(settings: Settings, f_hz: np.ndarray) -> tuple[list[Item], dict]:
    grid = np.geomspace(150.0, 6000.0, settings.n_damping)
    road_list = roads(settings.n_roads, ROAD_SEED)
    td = _sweep_time_domain(settings, road_list, grid)
    opt = {m2: (optimal_damping(m2, f_hz, 0), optimal_damping(m2, f_hz, 1)) for m2 in MOTOR_MASSES}
    n = settings.n_roads
    (c_com, aw_min), (c_hold, eta_min) = opt[S400_MASS]
    td_com = _grid_optimum(grid, td[S400_MASS][0])
    td_hold = _grid_optimum(grid, td[S400_MASS][1])
    aw_461, _ = ride_rms(rigid_params(S400_MASS, 461.0), f_hz)
    _, eta_2388 = ride_rms(rigid_params(S400_MASS, 2388.0), f_hz)
    items = [
        Item("seed003.c_opt_comfort.m2_17.6", f"{SEED}, section 3.2, Fig. 7",
             "suspension damping c4 minimising RMS a_w, S400 motor, rigid mounts", "N s/m", 461.0, c_com,
             f"ours: minimiser of the expected RMS a_w (FRF x eq-12 road PSD, eq-13 weighting). The "
             f"optimum is flat: at the paper's 461 N s/m a_w is {aw_461:.4f} vs {aw_min:.4f} m/s^2 "
             f"(+{percent_change(aw_461, aw_min):.1f} %). Minimising each of {n} 10 s runs (as Fig. 7 "
             f"does) gives {mean_sd(td_com)} N s/m: a single 10 s road moves the optimum by this much."),
        Item("seed003.c_opt_holding.m2_17.6", f"{SEED}, section 3.2, Fig. 7",
             "suspension damping c4 minimising RMS eta, S400 motor, rigid mounts", "N s/m", 2388.0, c_hold,
             f"ours: minimiser of the expected RMS eta = k1(z1 - z0)/W. At 2388 N s/m eta is "
             f"{eta_2388:.4f} vs {eta_min:.4f} (+{percent_change(eta_2388, eta_min):.2f} %). "
             f"Per 10 s run: {mean_sd(td_hold)} N s/m over {n} roads."),
    ]
    # a_w and eta at each mass's own optimum, no motor vs the 40 kg M1100.
    f_iso = {}
    for m2 in (0.0, 40.0):
        f_iso[m2] = ride_rms(rigid_params(m2, opt[m2][0][0]), f_hz, weighting="Wk")[0]
    rows = (("aw", 0, "m/s^2", (1.15, 1.43, 24.3), "RMS a_w at optimal comfort"),
            ("eta", 1, "-", (0.354, 0.38, 7.3), "RMS eta at optimal road holding"))
    for key, idx, unit, paper, label in rows:
        vals = {}
        for m2, pv in ((0.0, paper[0]), (40.0, paper[1])):
            c_opt, value = opt[m2][idx]
            vals[m2] = value
            # Time-domain check at the same damping on the same roads.
            td_vals = simulate_ride(rigid_params(m2, c_opt), road_list, settings.dt)[idx]
            extra = (f" With the full ISO 2631 Wk instead of eq 13: {f_iso[m2]:.4f} m/s^2." if idx == 0
                     else " The paper's sentence can also be read as eta at the comfort optimum, "
                          f"which is {ride_rms(rigid_params(m2, opt[m2][0][0]), f_hz)[1]:.3f}.")
            items.append(Item(
                f"seed003.{key}_opt.m2_{m2:g}", f"{SEED}, section 3.2",
                f"{label}, motor {m2:g} kg, rigid mounts", unit, pv, value,
                f"ours: expectation (closed form) at this mass's own optimum c4 = {c_opt:.0f} N s/m. "
                f"10 s runs at that c4: {mean_sd(td_vals)} over {n} roads (the paper's single run "
                f"is one such draw).{extra}"))
        items.append(Item(
            f"seed003.{key}_opt_increase.m2_0_to_40", f"{SEED}, section 3.2",
            f"increase of {label} from no motor to 40 kg", "%", paper[2],
            percent_change(vals[40.0], vals[0.0]),
            "ours: ratio of the two closed-form values above; random-road scatter of single 10 s "
            "runs (see those rows) easily moves a ratio by a few points."))
    fine = np.geomspace(*DAMPING_BOUNDS, 3 * settings.n_damping)
    analytic = {m2: np.array([ride_rms(rigid_params(m2, float(c)), f_hz) for c in fine]).T
                for m2 in MOTOR_MASSES}
    data = {"grid": grid, "time_domain": td, "optima": opt, "fine": fine, "analytic": analytic}
    return items, data


def _frf_data(f_hz: np.ndarray) -> dict:
    """|G1|, |G2| (eq 25) for the motor masses, c4 = 0 and rigid mounts (Fig. 5)."""
    out = {}
    for m2 in MOTOR_MASSES:
        frf = road_frf(build_model(rigid_params(m2, 0.0)), f_hz, outputs=("body_acc", "tire_load_ratio"))
        out[m2] = {k.split("/")[0]: np.abs(v) for k, v in frf.items()}
    return out


def run(quick: bool = False) -> SeedResult:
    """All seed 003 items (modes, damping, ride; mounts via :mod:`.seed003_mounts`)."""
    settings = QUICK if quick else FULL
    f_hz = freq_grid(settings)
    mode_items, modes = _mode_items()
    damping_items, damping = _damping_items(settings, f_hz)
    mount_items, mounts = seed003_mounts.run(settings, f_hz)
    f_frf = np.linspace(0.3, 25.0, 600)
    data = {"modes": modes, "damping": damping, "mounts": mounts, "frf_f": f_frf, "frf": _frf_data(f_frf)}
    return SeedResult("seed003", mode_items + damping_items + mount_items, data)
