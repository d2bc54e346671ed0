"""Accuracy of the fixed-step simulator against ``scipy.integrate.solve_ivp``.

Scenario: 20 s of an ISO 8608 class C road at 20 m/s, outputs at 1 kHz. The
road is piecewise linear in space (the package's road representation), here on a 0.1 m
grid, so the reference integrates each 5 ms segment separately with DOP853 at
``rtol=1e-10`` (no solver ever steps across a kink of the input). The error measure is the
relative RMS error ``rms(y - y_ref) / rms(y_ref)`` per output, worst over the outputs
that matter (body/seat acceleration, suspension travel, dynamic tyre load).
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..config import load_vehicle
from ..physics.network import VehicleModel
from ..roads import iso8608_road
from ..sim.run import simulate

ALL_EFFECTS = {
    "damper_asymmetry": {"rebound_damping": 2200.0, "compression_damping": 650.0},
    "damper_knee": {"knee_velocity": 0.15, "high_speed_ratio": 0.5},
    "coulomb_friction": {"friction_force": 50.0},
    "bump_stop": {"clearance": 0.02, "stiffness": 1.0e5},
    "tire_liftoff": {},
    "actuator_lag": {"time_constant": 0.01, "delay": 0.005},
    "actuator_limits": {"max_force": 600.0, "max_rate": 6.0e4},
    "mount_viscoelasticity": {"mounted_mass": 10.0},
}
"""Every catalogue effect at once (``tire_contact``, which replaces the linear tyre, has its
own case so lift-off is exercised through both tyre laws)."""

WITH_CONTACT = {**{k: v for k, v in ALL_EFFECTS.items() if k != "tire_liftoff"}, "tire_contact": {}}

CASES = (
    ("quarter_car (seed003)", "carsim_class_a_quarter_car", None),
    ("in_wheel (seed003 S400)", "carsim_class_a_in_wheel_s400", None),
    ("half_car (seed001 EV)", "ford_ka_ev_half_car", None),
    ("quarter_car + all effects", "carsim_class_a_quarter_car", ALL_EFFECTS),
    ("quarter_car + all, tire_contact", "carsim_class_a_quarter_car", WITH_CONTACT),
    ("in_wheel + all but mounts", "carsim_class_a_in_wheel_s400",
     {k: v for k, v in ALL_EFFECTS.items() if k != "mount_viscoelasticity"}),
    # Seed 001's wheels are 11 kg: hang 4 kg of each on the mount.
    ("half_car + all effects", "ford_ka_ev_half_car",
     {**ALL_EFFECTS, "mount_viscoelasticity": {"mounted_mass": 4.0}}),
)


def force_commands(n_steps: int, n_act: int, seed: int, amplitude: float = 800.0) -> np.ndarray:
    """Band-limited random force commands (T, 1, n_act) [N] that drive the actuator effects
    (saturation at 600 N, slew limit, lag, delay) on the cases that have them."""
    rng = np.random.default_rng(seed)
    raw = rng.normal(size=(n_steps + 50, n_act))
    kernel = np.hanning(41)
    smooth = np.stack([np.convolve(raw[:, j], kernel / kernel.sum(), "same") for j in range(n_act)], 1)
    smooth = smooth[25:25 + n_steps]
    return (amplitude * smooth / smooth.std())[:, None, :]


KEY_OUTPUTS = ("actuator_force", "actuator_force_front", "body_acc", "seat_acc_front", "seat_acc_rear",
               "susp_defl", "susp_defl_front", "susp_defl_rear", "tire_force", "tire_force_front",
               "tire_force_rear")


@dataclass(frozen=True)
class AccuracyResult:
    case: str
    linear: bool
    method: str
    substeps: int
    rel_rms_error: float
    worst_output: str
    per_output: dict
    sim_seconds: float
    reference_seconds: float


def reference_solution(model: VehicleModel, road, speed: float, t_out: np.ndarray, dx: float,
                       force: np.ndarray | None = None) -> np.ndarray:
    """Outputs at ``t_out`` from solve_ivp restarted at every road breakpoint and output instant.

    ``force`` (T, n_act) [N]: commands held over each output interval; saturation and the
    transport delay (a whole number of intervals here) are applied as the actuator would.
    """
    na = model.n_actuators
    lag = model.effects.actuator_lag
    lim = model.effects.actuator_limits
    dt = t_out[1] - t_out[0]
    delay_steps = round(lag.delay / dt) if lag is not None else 0
    if force is None:
        force = np.zeros((t_out.size - 1, na))
    force = np.clip(force, -lim.max_force, lim.max_force) if lim is not None else force

    def command(a):
        k = int(np.floor(a / dt + 1e-9)) - delay_steps
        return force[k] if k >= 0 else np.zeros(na)

    nr = model.n_road
    offsets = np.array(model.road_offsets)

    def road_at(t):
        return road.elevation(speed * t + offsets)

    x = np.zeros(model.n_states)
    z0 = road_at(0.0)
    if np.any(z0 != 0):
        ss = model.state_space()
        x = -np.linalg.solve(ss.A, ss.B[:, :nr] @ z0)
    ys = [model.outputs(x[None], z0[None], np.zeros((1, nr)))[0]]
    # Breakpoints of every wheel's road input, merged with the output instants.
    n_kinks = int(speed * t_out[-1] / dx - offsets.min() / dx) + 2
    kinks = [(k * dx - off) / speed for off in offsets for k in range(n_kinks)]
    kinks = np.array([k for k in kinks if 0 < k < t_out[-1]])
    # Kinks that coincide with output instants up to rounding must not create ~1e-17 s
    # segments, whose finite-difference slope would be noise.
    near = np.min(np.abs(kinks[:, None] - t_out[None, :]), axis=1) < 1e-9 if kinks.size else kinks
    grid = np.unique(np.concatenate([t_out, kinks[~near]]))
    out_idx = np.searchsorted(grid, t_out)
    want = set(out_idx.tolist())
    for a, b in itertools.pairwise(grid):
        ra, rb = road_at(a), road_at(b)
        slope = ((rb - ra) / (b - a))[None]
        u = command(a)[None]

        def f(t, xx, a=a, ra=ra, slope=slope, u=u):
            r = (ra + slope[0] * (t - a))[None]
            return model.rhs(xx[None], r, slope, u)[0]

        x = solve_ivp(f, (a, b), x, method="DOP853", rtol=1e-10, atol=1e-13).y[:, -1]
        idx = int(np.searchsorted(grid, b))
        if idx in want:
            ys.append(model.outputs(x[None], rb[None], slope, u)[0])
    return np.array(ys)


def run_accuracy(duration: float = 20.0, speed: float = 20.0, dt: float = 1e-3, dx: float = 0.1,
                 seed: int = 2026, cases=CASES, progress: bool = True) -> list[AccuracyResult]:
    """Run every case; returns one :class:`AccuracyResult` each."""
    from tqdm.auto import tqdm

    rng = np.random.default_rng(seed)
    length = speed * duration + 10.0
    road = iso8608_road("C", length, rng, dx=dx)
    results = []
    for label, vehicle, effects in tqdm(cases, desc="accuracy vs solve_ivp", disable=not progress):
        model = load_vehicle(vehicle).with_effects(effects or {}).build()
        n_steps = round(duration / dt)
        force = force_commands(n_steps, model.n_actuators, seed) if effects else None
        t0 = time.perf_counter()
        res = simulate(model, road, speed, duration, dt=dt, force=force)
        t_sim = time.perf_counter() - t0
        t0 = time.perf_counter()
        ref = reference_solution(model, road, speed, res.time, dx, None if force is None else force[:, 0])
        t_ref = time.perf_counter() - t0
        per = {}
        for name in KEY_OUTPUTS:
            if name in res.output_names:
                j = res.output_names.index(name)
                if not np.any(ref[:, j]):
                    continue  # e.g. the actuator force of a passive run
                err = res.outputs[0, :, j] - ref[:, j]
                per[name] = float(np.sqrt(np.mean(err**2)) / np.sqrt(np.mean(ref[:, j] ** 2)))
        worst = max(per, key=per.get)
        results.append(AccuracyResult(label, model.is_linear, "exact" if model.is_linear else "rk4",
                                      _substeps(model, dt), per[worst], worst, per, t_sim, t_ref))
    return results


def _substeps(model, dt):
    from ..sim.simulator import Simulator

    return Simulator(model, dt).substeps
