"""Half car: log validation, replay and a parameter-error diagnosis on both axles."""

import numpy as np
import pytest

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.diagnosis.diagnose import DiagnosisSettings, diagnose_files
from suspension_gym.envs.diagnosis.logs import read_log, write_log
from suspension_gym.envs.roads import iso8608_road
from suspension_gym.envs.sim.run import simulate

CHANNELS = ("seat_acc_front", "body_acc_front", "wheel_acc_front", "susp_defl_front", "wheel_acc_rear",
            "susp_defl_rear")


def _logs(folder, vehicle, truth, seed):
    rng = np.random.default_rng(seed)
    paths = []
    for name, speed in (("fit", 12.0), ("holdout", 18.0)):
        dt, n = 0.005, 1601
        t = np.arange(n) * dt
        road = iso8608_road("C", speed * t[-1] + 10, rng)
        res = simulate(truth.build(), road, speed, t[-1], dt=dt, start=5.0)
        # The log keeps the road under each wheel at the log rate, linear in between.
        cols = {"road_front": res["road_front"][0], "road_rear": res["road_rear"][0]}
        for c in CHANNELS:
            cols[c] = res[c][0] + rng.normal(0, 0.01 * np.std(res[c][0]), n)
        paths.append(write_log(folder / f"{name}.csv", t, cols, {"vehicle": vehicle}))
    return paths


def test_half_car_log_and_damping_error(tmp_path):
    nominal = load_vehicle("ford_ka_ice_half_car")
    p = nominal.params
    stiffer = p.replace(front_damping=1.3 * p.front_damping, rear_damping=1.3 * p.rear_damping)
    truth = nominal.replace(params=stiffer)
    fit, hold = _logs(tmp_path, "ford_ka_ice_half_car", truth, seed=5)
    log = read_log(fit)
    assert log.road.shape[1] == 2 and log.channels == CHANNELS
    diag = diagnose_files([fit], [hold], DiagnosisSettings(candidates=("damping_error", "sprung_mass_error")),
                          progress=False)
    assert diag.selected is not None and diag.selected.names == ("damping_error",)
    report = diag.selected.terms[0].candidate.report(diag.selected.terms[0].values, nominal)
    assert report["front_damping"] == pytest.approx(1.3 * p.front_damping, rel=0.05)
    assert report["rear_damping"] == pytest.approx(1.3 * p.rear_damping, rel=0.05)
    assert diag.gap_after["overall"] < 0.3 * diag.gap_before["overall"]
