"""Simulation throughput (``suspension-gym bench --only throughput``): vehicle-seconds per wall second."""

from __future__ import annotations

import time

import numpy as np

from ..config import load_vehicle
from ..sim.simulator import Simulator
from .accuracy import ALL_EFFECTS

CASES = (
    ("quarter_car", "carsim_class_a_quarter_car", None),
    ("quarter_car + all effects", "carsim_class_a_quarter_car", ALL_EFFECTS),
    ("in_wheel", "carsim_class_a_in_wheel_s400", None),
    ("half_car", "ford_ka_ev_half_car", None),
    ("half_car + all effects", "ford_ka_ev_half_car", ALL_EFFECTS),
)


def run_throughput(batch_sizes=(1, 1024), dt: float = 1e-3, min_time: float = 1.0, cases=CASES,
                   progress: bool = True) -> list[dict]:
    """Vehicle-seconds per second stepping ``N`` vehicles at output step ``dt`` over a random road."""
    from tqdm.auto import tqdm

    rows = []
    jobs = [(c, n) for c in cases for n in batch_sizes]
    for (label, vehicle, effects), n in tqdm(jobs, desc="simulation throughput", disable=not progress):
        model = load_vehicle(vehicle).with_effects(effects or {}).build()
        sim = Simulator(model, dt)
        rng = np.random.default_rng(0)
        road = rng.normal(scale=1e-3, size=(n, sim.substeps + 1, model.n_road))
        cmd = np.zeros((n, model.n_actuators))
        state = sim.initial_state(n)
        steps, elapsed = 0, 0.0
        t0 = time.perf_counter()
        while elapsed < min_time or steps < 5:
            for _ in range(10):
                sim.step(state, road, cmd)
            steps += 10
            elapsed = time.perf_counter() - t0
        rows.append({
            "case": label, "N": n, "method": sim.method, "substeps": sim.substeps, "dt": dt,
            "vehicle_seconds_per_second": steps * n * dt / elapsed,
            "steps_per_second": steps / elapsed,
        })
    return rows
