"""Seed 000 reproduction: Fiat Panda III rear corner over two obstacles, with and without motors.

``000_2757edbcc49af7e7.txt``: the rear suspension crosses a triangular obstacle (44 mm high,
85 mm base) and a rectangular one (44 x 200 mm) at ~12 km/h, without and with the masses
of two in-wheel motors (section 4.2). The paper's model is an MSC.Adams multibody model
with the nonlinear tyre-road contact of Table 4; ours is the quarter car of the shipped
``fiat_panda_rear_quarter_car`` / ``fiat_panda_rear_in_wheel_motor_quarter_car`` files
(Table 2 masses, Table 3 spring and damper, the ``tire_contact`` effect of Table 4) driven
by the rigid-wheel envelope of the obstacle (tyre radius 0.29 m, the Panda's 175/65 R14:
the paper gives none).

Reported by the paper as numbers: the wheel-centre natural frequency of ~4.5 Hz seen in the
velocity and acceleration spectra (Figs 13-14) and a body VDV rising "from 6 to 12" with the
motors (Fig. 18 text). The rest (Figs 10-12 wheel-centre courses, Figs 15-18 stiffness and
damping sweeps of Table 3) are figures: our values carry ``paper_value = None`` and the
notes state the paper's qualitative claims and whether ours agree. Wheel-centre signals go
through the paper's measurement processing (:func:`.processing.measured_derivatives`);
comfort uses the ISO 2631 Wk weighting of the body ("passenger above the wheel").
"""

from __future__ import annotations

import numpy as np
from tqdm import tqdm

from ..comfort import rms, vdv, weighted
from ..config import load_vehicle
from ..roads import SEED000_SPEED, seed000_rectangular, seed000_triangular
from ..sim.run import simulate
from .items import Item, SeedResult, percent_change
from .processing import dominant_frequency, measured_derivatives, rigid_wheel_envelope

SEED = "000_2757edbcc49af7e7.txt"
TYRE_RADIUS = 0.29
"""Unloaded tyre radius of a 175/65 R14 [m] (not in the paper)."""
OBSTACLE_AT = 0.5
"""Distance of the obstacle from the start of the run [m]."""
WINDOW = 3.0
"""Length of each run, and of the RMS / VDV evaluation [s]."""
DT = 1e-3
"""Output step [s]."""
OBSTACLES = {"triangular": seed000_triangular, "rectangular": seed000_rectangular}
MOTOR = {"no_motor": "fiat_panda_rear_quarter_car", "motor": "fiat_panda_rear_in_wheel_motor_quarter_car"}
NOMINAL = {"spring_stiffness": 1.8e4, "damping": 2.4e3}
SWEEPS = {
    "k": ("spring_stiffness", (1.2e4, 1.8e4, 2.4e4), "N/m"),
    "c": ("damping", (1.2e3, 2.4e3, 3.6e3), "N s/m"),
}
"""Table 3: spring stiffness at c = 2.4e3 N s/m, damping at k = 1.8e4 N/m."""
SWEEP_METRICS = (("rms_body", "m/s^2", "Wk RMS body acceleration"),
                 ("vdv_body", "m/s^1.75", "Wk VDV of the body"),
                 ("wheel_acc_peak", "m/s^2", "peak processed wheel-centre acceleration"))
"""(key, unit, label) of the quantities reported per sweep value."""
PAPER_VDV = {"no_motor": 6.0, "motor": 12.0}
"""Fig. 18 text: 'a significant increase in the value of the VDV indicator from 6 to 12'."""
CONTRADICTION = ("The paper contradicts itself here: the Fig. 18 text says the motors raise VDV "
                 "from 6 to 12, its conclusions say RMS and VDV of the rear seat are reduced "
                 "with the motors.")


def envelope_roads(window: float = WINDOW) -> dict[str, object]:
    """Rigid-wheel envelopes of both obstacles (what the wheel centre follows)."""
    length = SEED000_SPEED * window + 1.0
    return {name: rigid_wheel_envelope(make(OBSTACLE_AT), TYRE_RADIUS, -0.5, length)
            for name, make in OBSTACLES.items()}


def run_config(motor: str, changes: dict[str, float], road_map: dict, window: float = WINDOW
               ) -> dict[str, dict[str, float]]:
    """Simulate both obstacles for one parameter set; metrics per obstacle.

    Keys: ``rms_body``/``vdv_body`` (Wk-weighted body acceleration over the window),
    ``wheel_disp_peak``/``wheel_vel_peak``/``wheel_acc_peak`` (processed wheel centre),
    ``f_vel``/``f_acc`` (dominant spectral frequencies), ``raw_acc_peak`` (model output),
    and the processed curves under ``curves``.
    """
    v = load_vehicle(MOTOR[motor])
    v = v.replace(params=v.params.replace(**changes))
    model = v.build()
    res = simulate(model, list(road_map.values()), SEED000_SPEED, window, dt=DT)
    fs = 1.0 / res.dt
    t, z, vel, acc = measured_derivatives(res.time, res["wheel_disp"])
    a_w = weighted(res["body_acc"], fs, "Wk")
    out = {}
    for i, name in enumerate(road_map):
        out[name] = {
            "rms_body": float(rms(a_w[i])), "vdv_body": float(vdv(a_w[i], fs)),
            "wheel_disp_peak": float(np.max(z[i])), "wheel_vel_peak": float(np.max(np.abs(vel[i]))),
            "wheel_acc_peak": float(np.max(np.abs(acc[i]))),
            "f_vel": dominant_frequency(t, vel[i]), "f_acc": dominant_frequency(t, acc[i]),
            "raw_acc_peak": float(np.max(np.abs(res["wheel_acc"][i]))),
            "min_tire_load": float(np.min(res["tire_force"][i] + model.static_tire_loads[0])),
            "curves": (t, z[i], vel[i], acc[i]), "window": window,
        }
    return out


def _configs() -> list[tuple[str, str, float]]:
    """(sweep, parameter, value) of every distinct run; the nominal one is shared."""
    runs = [("nominal", "spring_stiffness", NOMINAL["spring_stiffness"])]
    for sweep, (param, values, _) in SWEEPS.items():
        runs += [(sweep, param, val) for val in values if val != NOMINAL[param]]
    return runs


def _nominal_items(res: dict) -> list[Item]:
    items = []
    where = f"{SEED}, section 6"
    for obst in OBSTACLES:
        for motor in MOTOR:
            r = res[(motor, "nominal")][obst]
            case = f"{obst} obstacle, {motor.replace('_', ' ')}"
            lift = ("" if r["min_tire_load"] > 1.0
                    else " The wheel leaves the road (contact force 0) after the obstacle.")
            for sig, label in (("vel", "velocity"), ("acc", "acceleration")):
                items.append(Item(
                    f"seed000.f_dominant.{obst}.{motor}.{sig}", f"{where}, Figs 13-14",
                    f"dominant frequency of the wheel-centre {label} spectrum, {case}", "Hz", 4.5,
                    r[f"f_{sig}"],
                    "paper: 'natural frequency ... about 4.5 Hz' (experiment and Adams). Ours: peak "
                    "of the Fourier amplitude of the processed transient in 1-16 Hz. Our quarter car "
                    "has a 1.6 Hz body mode and an over- or heavily damped wheel mode (c = 2.4e3 plus the "
                    "4.8e3 N s/m contact damping on 35-71 kg), so a crossing spectrum peaks where "
                    "the obstacle's own spectrum and the modes overlap; the Adams twist-beam "
                    "geometry (motion ratios, body not modelled) is not in Table 2-3." + lift))
            for key, unit, label in (("wheel_disp_peak", "m", "peak wheel-centre displacement"),
                                     ("wheel_vel_peak", "m/s", "peak wheel-centre velocity"),
                                     ("wheel_acc_peak", "m/s^2", "peak wheel-centre acceleration")):
                extra = (f" Unprocessed model acceleration peaks at {r['raw_acc_peak']:.0f} m/s^2: the "
                         "16 Hz processing is what makes it comparable." if key == "wheel_acc_peak" else "")
                items.append(Item(
                    f"seed000.{key}.{obst}.{motor}", f"{where}, Figs 10-12", f"{label}, {case}", unit,
                    None, r[key],
                    "paper: figure only. Ours: simulated wheel displacement through the paper's "
                    "processing (100 Hz, spline, central differences, 4th-order 16 Hz Butterworth)."
                    + extra))
            items.append(Item(
                f"seed000.rms_body.{obst}.{motor}", f"{SEED}, Fig. 17",
                f"Wk-weighted RMS body acceleration, {case}",
                "m/s^2", None, r["rms_body"],
                f"paper: figure only. Ours: ISO 2631 Wk, T = {r['window']:g} s from 0.5 m before the "
                "obstacle (the paper gives no T)."))
            items.append(Item(
                f"seed000.vdv_body.{obst}.{motor}", f"{SEED}, Fig. 18 text",
                f"Wk-weighted VDV of the body, {case}",
                "m/s^1.75", PAPER_VDV[motor], r["vdv_body"],
                "ours: ISO 2631 Wk body acceleration of the quarter car ('passenger sitting above the "
                "wheel'; the Adams model has no body, so what the paper weighted is unclear). "
                + CONTRADICTION))
        base, with_motor = res[("no_motor", "nominal")][obst], res[("motor", "nominal")][obst]
        for key, label in (("wheel_acc_peak", "peak wheel-centre acceleration"), ("vdv_body", "body VDV")):
            items.append(Item(
                f"seed000.motor_effect.{key}.{obst}", f"{SEED}, section 7 / Fig. 18",
                f"change of {label} with the motor masses, {obst} obstacle", "%",
                100.0 if key == "vdv_body" else None, percent_change(with_motor[key], base[key]),
                ("paper: 'installation of electric motors ... reduces the amplitude of displacements, "
                 "velocities and accelerations of the wheel centre'; ours agrees if negative."
                 if key == "wheel_acc_peak" else "paper value: 6 -> 12 (+100 %). " + CONTRADICTION)))
    return items


def _trend(values: list[float]) -> str:
    """'rises' / 'falls' / 'is not monotonic' for a sweep."""
    d = np.diff(values)
    return "rises" if np.all(d > 0) else "falls" if np.all(d < 0) else "is not monotonic"


def _sweep_items(res: dict) -> list[Item]:
    items = []
    claims = {"k": "'change of suspension stiffness in analysed range slightly affects the dynamics'",
              "c": "'increasing the damping ... results in a significant reduction of the amplitudes "
                   "of acceleration' and VDV 'can be reduced ... by increasing the damping'"}
    for sweep, (param, values, unit) in SWEEPS.items():
        for obst in OBSTACLES:
            for motor in MOTOR:
                runs = {val: res[(motor, "nominal") if val == NOMINAL[param] else (motor, sweep, val)][obst]
                        for val in values}
                for val in values:
                    if val == NOMINAL[param]:
                        continue
                    for key, u, label in SWEEP_METRICS:
                        items.append(Item(
                            f"seed000.sweep.{sweep}_{val:.1e}.{obst}.{motor}.{key}".replace("+0", ""),
                            f"{SEED}, Table 3, Figs 15-18", f"{label}, {param} = {val:g} {unit}, {obst}, "
                            f"{motor.replace('_', ' ')}", u, None, runs[val][key],
                            "paper: figure only; nominal values are the seed000.rms_body / vdv_body / "
                            "wheel_acc_peak rows."))
                vdvs = [runs[v]["vdv_body"] for v in values]
                peaks = [runs[v]["wheel_acc_peak"] for v in values]
                nominal = runs[NOMINAL[param]]
                trend = (f" Going up the sweep, the peak wheel acceleration {_trend(peaks)} and the "
                         f"body VDV {_trend(vdvs)}.")
                items.append(Item(
                    f"seed000.sweep_effect.{sweep}.{obst}.{motor}", f"{SEED}, section 6-7, Figs 15-18",
                    f"spread of body VDV over the {param} sweep ((max - min) / nominal), {obst}, "
                    f"{motor.replace('_', ' ')}", "%", None,
                    100.0 * (max(vdvs) - min(vdvs)) / nominal["vdv_body"],
                    f"paper: {claims[sweep]}. Ours: VDV {', '.join(f'{x:.3g}' for x in vdvs)} and peak "
                    f"wheel acceleration {', '.join(f'{x:.3g}' for x in peaks)} m/s^2 for "
                    f"{', '.join(f'{v:g}' for v in values)} {unit}." + trend))
    return items


def run(quick: bool = False) -> SeedResult:
    """Seed 000 items: obstacle crossings, motor effect, Table 3 sweeps.

    ``quick`` halves the runs (RK4 with the stiff contact is the cost); RMS then covers the
    shorter window, so quick numbers are for smoke tests only.
    """
    window = WINDOW / 2 if quick else WINDOW
    road_map = envelope_roads(window)
    res = {}
    jobs = [(motor, cfg) for motor in MOTOR for cfg in _configs()]
    for motor, (sweep, param, val) in tqdm(jobs, desc="seed000 obstacle runs", disable=None, leave=False):
        key = (motor, "nominal") if sweep == "nominal" else (motor, sweep, val)
        changes = dict(NOMINAL)
        changes[param] = val
        res[key] = run_config(motor, changes, road_map, window)
    items = _nominal_items(res) + _sweep_items(res)
    curves = {(motor, obst): res[(motor, "nominal")][obst]["curves"] for motor in MOTOR for obst in OBSTACLES}
    summary = {key: {o: {k: v for k, v in r[o].items() if k != "curves"} for o in OBSTACLES}
               for key, r in res.items()}
    data = {"curves": curves, "summary": summary, "roads": road_map}
    return SeedResult("seed000", items, data)
