"""Seed 003 rubber-mount sizing: the geometric-factor sweep of section 3.4.

``003_16a51ce0f608854a.txt``, Fig. 11: alpha_2 (lower mount, wheel-motor) and alpha_3
(upper mount, motor-arm) from 10 mm to 1 m with the S400 motor and c4 = 2388 N s/m; road
holding is convex with its minimum at alpha_2 = alpha_3 = 48.94 mm, which improves RMS a_w
by 15.78 % and RMS eta by 24.66 % against rigid mounts; each bushing dissipates at most
2.3 W on average; the peak bushing forces give minimum cross-sections of 590.33 and
565.03 mm^2 (eqs 35-37, safety factor 2, 5.34 MPa tensile strength).

Mount power: the Zener mount's only dissipative element is the dashpot c1 in the Maxwell
branch, so the mean power is ``c1 E[v^2]`` with ``v`` the rate of the branch deflection
state, in closed form via :func:`.spectral.state_rate_system`.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar
from tqdm import tqdm

from ..physics.models import build_model
from ..sim.run import sample_roads
from ..sim.simulator import Simulator
from .items import Item, percent_change
from .seed003_model import (
    DURATION,
    S400_MASS,
    SEED,
    SPEED,
    Settings,
    base_params,
    mean_sd,
    mounted_params,
    ride_rms,
    road_psd,
    roads,
)
from .spectral import output_psds, psd_rms, resonance_grid, state_rate_system

ALPHA_BOUNDS = (0.01, 1.0)
"""Range of the paper's sensitivity analysis (Fig. 11) [m]."""
TENSILE_STRENGTH = 5.34e6
"""Minimum ultimate tensile strength of the rubber (section 3.3.1) [Pa]."""
SAFETY_FACTOR = 2.0
"""Safety factor on the bushing section (section 3.4) [-]."""
ROAD_SEED = 3004
"""Seed of the time-domain roads of this module."""
MOUNTS = ("lower_mount", "upper_mount")


def mount_power(params, f_hz: np.ndarray) -> dict[str, float]:
    """Expected mean power dissipated in each mount's dashpot [W]."""
    model = build_model(params)
    f_hz = resonance_grid(f_hz, model)
    rates = state_rate_system(model, {m: f"{m}_branch_deflection" for m in MOUNTS})
    psds = output_psds(rates, f_hz, SPEED, road_psd, MOUNTS)
    c1 = dict(zip(model.zener_names, model.zc1, strict=True))
    return {m: float(c1[m]) * psd_rms(f_hz, psds[m]) ** 2 for m in MOUNTS}


def optimal_alpha(f_hz: np.ndarray) -> tuple[float, float]:
    """``(alpha [m], RMS eta)`` minimising expected road holding with alpha_2 = alpha_3."""
    res = minimize_scalar(
        lambda la: ride_rms(mounted_params(math.exp(la), math.exp(la)), f_hz)[1],
        bounds=tuple(math.log(b) for b in ALPHA_BOUNDS), method="bounded", options={"xatol": 1e-4},
    )
    return math.exp(res.x), float(res.fun)


def mount_forces_time_domain(params, road_list: list, dt: float) -> dict[str, np.ndarray]:
    """Per road, the peak dynamic mount force over a 10 s run (eqs 35-36) [N], and mean power [W].

    Needs the internal branch states, which are not model outputs, so this steps the core
    :class:`Simulator` directly instead of calling ``simulate``.
    """
    model = build_model(params)
    sim = Simulator(model, dt)
    n_steps = round(DURATION / dt)
    t_fine = np.arange(n_steps * sim.substeps + 1) * sim.h
    road = sample_roads(road_list, SPEED * t_fine, model.road_offsets)
    state = sim.equilibrium_state(road[:, 0])
    nq, nz = model.n_coords, len(model.zener_names)
    peak = np.zeros((len(road_list), nz))
    energy = np.zeros((len(road_list), nz))
    for k in range(n_steps):
        sim.step(state, road[:, k * sim.substeps:(k + 1) * sim.substeps + 1])
        q, s = state.x[:, :nq], state.x[:, 2 * nq:2 * nq + nz]
        dz = q @ model.Gz.T
        branch = model.zk1 * (dz - s)  # force in the Maxwell branch = dashpot force
        peak = np.maximum(peak, np.abs(model.zk0 * dz + branch))
        energy += branch ** 2 / model.zc1 * dt
    out = {}
    for i, m in enumerate(model.zener_names):
        out[f"{m}_peak_force"] = peak[:, i]
        out[f"{m}_power"] = energy[:, i] / DURATION
    return out


def _sweeps(settings: Settings, f_hz: np.ndarray) -> dict:
    line = np.geomspace(1e-3, 1.0, 4 * settings.n_alpha)
    grid = np.geomspace(*ALPHA_BOUNDS, settings.n_alpha)
    curves = {"alpha": line, "aw": [], "eta": [], "power_lower": [], "power_upper": []}
    surf = np.zeros((2, grid.size, grid.size))
    total = line.size + grid.size ** 2
    with tqdm(total=total, desc="seed003 mount sweep", disable=None, leave=False) as bar:
        for a in line:
            p = mounted_params(a, a)
            aw, eta = ride_rms(p, f_hz)
            pw = mount_power(p, f_hz)
            for key, v in (("aw", aw), ("eta", eta), ("power_lower", pw["lower_mount"]),
                           ("power_upper", pw["upper_mount"])):
                curves[key].append(v)
            bar.update()
        for i, a2 in enumerate(grid):
            for j, a3 in enumerate(grid):
                surf[:, i, j] = ride_rms(mounted_params(a2, a3), f_hz)
                bar.update()
    return {"line": {k: np.asarray(v) for k, v in curves.items()}, "grid": grid, "surface": surf}


def run(settings: Settings, f_hz: np.ndarray) -> tuple[list[Item], dict]:
    """Items of section 3.4 and the data of the Fig. 11 analogue."""
    sweeps = _sweeps(settings, f_hz)
    a_opt, eta_opt = optimal_alpha(f_hz)
    p_opt = mounted_params(a_opt, a_opt)
    aw_opt, _ = ride_rms(p_opt, f_hz)
    rigid = base_params().replace(lower_mount=None, upper_mount=None)
    aw_rigid, eta_rigid = ride_rms(rigid, f_hz)
    grid, surf = sweeps["grid"], sweeps["surface"]
    i2, i3 = np.unravel_index(int(np.argmin(surf[1])), surf[1].shape)
    c4 = base_params().damping
    items = [
        Item("seed003.alpha_opt", f"{SEED}, section 3.4, Fig. 11",
             "geometric factor alpha_2 = alpha_3 minimising RMS eta (S400, c4 = 2388 N s/m)", "mm",
             48.94, 1e3 * a_opt,
             f"ours: minimiser of the expected RMS eta along alpha_2 = alpha_3 (closed form, Table 3 "
             f"rubber, c4 = {c4:.0f} N s/m). On the {grid.size} x {grid.size} grid over 10 mm-1 m the "
             f"best cell is alpha_2 = {1e3 * grid[i2]:.1f} mm, alpha_3 = {1e3 * grid[i3]:.1f} mm, "
             "consistent with the paper's alpha_2 ~ alpha_3. The minimum is shallow, so a 10 s "
             "road realisation shifts it."),
        Item("seed003.alpha_opt.aw_change", f"{SEED}, section 3.4",
             "change of RMS a_w at the optimal alpha vs rigid mounts", "%", -15.78,
             percent_change(aw_opt, aw_rigid),
             f"ours: closed form, a_w {aw_rigid:.4f} -> {aw_opt:.4f} m/s^2 (eq-13 weighting)."),
        Item("seed003.alpha_opt.eta_change", f"{SEED}, section 3.4",
             "change of RMS eta at the optimal alpha vs rigid mounts", "%", -24.66,
             percent_change(eta_opt, eta_rigid),
             f"ours: closed form, eta {eta_rigid:.4f} -> {eta_opt:.4f}."),
    ]
    power = mount_power(p_opt, f_hz)
    td = mount_forces_time_domain(p_opt, roads(settings.n_roads, ROAD_SEED), settings.dt)
    names = {"lower_mount": ("lower", "alpha_2, wheel-motor", 590.33),
             "upper_mount": ("upper", "alpha_3, motor-arm", 565.03)}
    for m, (tag, label, area) in names.items():
        items.append(Item(
            f"seed003.bushing_power.{tag}", f"{SEED}, section 3.4, Fig. 11c-d",
            f"mean power dissipated in the {label} bushing at the optimal alpha", "W", 2.3, power[m],
            f"paper: 'does not exceed 2.3 W' (an upper bound). Ours: c1 E[v^2] in closed form; "
            f"10 s runs: {mean_sd(td[f'{m}_power'])} W over {settings.n_roads} roads."))
        a_min = SAFETY_FACTOR * td[f"{m}_peak_force"] / TENSILE_STRENGTH * 1e6
        items.append(Item(
            f"seed003.bushing_area.{tag}", f"{SEED}, section 3.4, eqs 35-37",
            f"minimum cross-section of the {label} bushing (peak force x 2 / 5.34 MPa)", "mm^2", area,
            float(np.mean(a_min)),
            f"ours: mean over {settings.n_roads} 10 s runs of the peak dynamic mount force (eqs 35-36, "
            f"static preload excluded as in the paper's state space); per run {mean_sd(a_min)} mm^2: "
            "a peak over one 10 s road is a noisy statistic."))
    data = dict(sweeps, alpha_opt=a_opt, rigid=(aw_rigid, eta_rigid), motor_mass=S400_MASS)
    return items, data
