"""Control check: the truth's closed loop against the project's simulator, and the prediction table."""

from __future__ import annotations

import argparse
import json
import math

import pytest

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.diagnosis import benchmark_cli
from suspension_gym.envs.diagnosis import control_check as cc
from suspension_gym.envs.diagnosis import family_benchmark as fb
from suspension_gym.envs.diagnosis.family_cases import build_truth
from suspension_gym.envs.diagnosis.truth_cases import Parts
from suspension_gym.envs.diagnosis.variant import Variant


@pytest.fixture(scope="module")
def nominal():
    return load_vehicle("carsim_class_a_quarter_car")


@pytest.fixture(scope="module")
def road():
    return cc.held_out_road(5.0)


@pytest.fixture(scope="module")
def lqr(nominal):
    return cc.design(nominal)


def _truth(nominal, gain=1.0):
    parts = Parts()
    parts.actuator = (math.inf, 1.0, 0.0, gain)
    return build_truth(parts, nominal)


def test_truth_closed_loop_matches_the_project_simulator(nominal, road, lqr):
    # Two independent integrators (the truth's RK4 with its own laws and its own copy of the Wk
    # filter; the project's exact discretisation) closing the same LQR on the same road.
    pred = cc.predict(lqr, nominal, road)
    true = cc.truth_run(lqr, _truth(nominal), road)
    assert pred["stable"] and true["stable"]
    assert abs(pred["a_w"] / true["a_w"] - 1) < 1e-3
    assert abs(pred["tyre_load"] / true["tyre_load"] - 1) < 1e-3
    # ... and the comparison sees a 20 % weaker actuator in the truth.
    weak = cc.truth_run(lqr, _truth(nominal, 0.8), road)
    assert abs(pred["a_w"] / weak["a_w"] - 1) > 0.01


def test_second_order_actuator_closed_loop_matches_the_truth(nominal, road):
    # The LQR designed on a second-order actuator reads the truth's force and force rate; the
    # truth's own law (wn, zeta) is the catalogue's m tau^2 F'' + tau F' + F = u exactly.
    wn, zeta = 2 * math.pi * 10.0, 0.6
    lagged = nominal.with_effects({"actuator_lag": {"time_constant": 2 * zeta / wn,
                                                    "second_order": 1 / (4 * zeta**2)}})
    ctrl = cc.design(lagged)
    assert {"actuator_force", "actuator_force_rate"} <= set(ctrl.states)
    source = dict(zip(ctrl.states, cc.TruthController(ctrl)._source))
    assert source["actuator_force_rate"] == ("signal", "actuator_force_rate")
    parts = Parts()
    parts.actuator = (wn, zeta, 0.0, 1.0)
    pred, true = cc.predict(ctrl, lagged, road), cc.truth_run(ctrl, build_truth(parts, nominal), road)
    assert pred["stable"] and true["stable"]
    assert abs(pred["a_w"] / true["a_w"] - 1) < 2e-3
    assert abs(pred["tyre_load"] / true["tyre_load"] - 1) < 2e-3


def test_prediction_table_end_to_end(nominal, road):
    truth = _truth(nominal, 0.3)  # a rescaled command: the diagnosis found the gain
    out = cc.control_check(truth, nominal, Variant(nominal, gain=0.3), road)
    for label in ("nominal", "augmented"):
        assert set(out[label]) == {"predicted", "true", "error"}
        assert set(out[label]["error"]) == set(cc.METRICS)
    # The augmented model is the truth's own: only the integrators differ.
    assert max(abs(e) for e in out["augmented"]["error"].values()) < 2e-3
    assert out["nominal_misses"] and out["augmented_within"] and out["verdict"] == "yes"
    case = {"seed": 0, "name": "act_rescaled", "selected": ["actuator_gain"], "control": out}
    rows = cc.control_table([case])
    assert len(rows) == 3 and "act_rescaled" in rows[2] and rows[2].endswith("| yes |")
    assert "1/1" in cc.control_summary([{"control": out}])


def test_unstable_in_both_counts_as_predicted():
    unstable = dict(cc.UNSTABLE)
    assert cc._error(unstable, unstable, "a_w") == 0.0
    assert cc._error({"a_w": 1.0}, unstable, "a_w") is None
    assert cc.judge({"a_w": 0.2, "tyre_load": 0.0}, {"a_w": 0.0, "tyre_load": 0.01})["verdict"] == "yes"
    both = cc.judge({"a_w": None, "tyre_load": None}, {"a_w": 0.0, "tyre_load": 0.0}, augmented_unstable=True)
    assert both["verdict"] == "yes (instability predicted)"
    verdict = cc.judge({"a_w": 0.01, "tyre_load": 0.0}, {"a_w": None, "tyre_load": 0.0})["verdict"]
    assert verdict == "no (nominal within)"


def test_variant_from_selected_rebuilds_the_augmented_model(nominal):
    v = cc.variant_from_selected(nominal, {
        "actuator_gain": {"gain": -0.8},
        "actuator_lag": {"time_constant": 0.01, "delay": 0.005},
        "sprung_mass_error": {"sprung_mass": 200.0},
        "damper_asymmetry": {"rebound_damping": 3000.0, "compression_damping": 1500.0},
        "sensor_gain.body_acc": {"gain": 1.1},
    })
    assert v.gain == -0.8 and v.delay == pytest.approx(0.005) and v.sensors == ()
    assert v.vehicle.params.sprung_mass == pytest.approx(200.0)
    assert v.vehicle.effects.actuator_lag.time_constant == pytest.approx(0.01)
    assert v.vehicle.effects.damper_asymmetry.rebound_damping == pytest.approx(3000.0)
    assert v.augmented_vehicle().effects.actuator_lag.delay == pytest.approx(0.005)
    m = cc.variant_from_selected(nominal, {"mount_viscoelasticity": {
        "mounted_mass": 12.0, "mount": {"alpha": 0.04, "E1": 2.4e6, "C1": 3.0e4}}}).vehicle.effects
    assert m.mount_viscoelasticity.mounted_mass == 12.0
    assert m.mount_viscoelasticity.mount.E1 == 2.4e6
    with pytest.raises(ValueError, match="unknown selected effect"):
        cc.variant_from_selected(nominal, {"warp_drive": {}})


def test_half_car_truth_closed_loop_matches_the_project_simulator():
    # Two tyres on one road (the rear one a wheelbase behind), both seats' Wk filters in the controller.
    half = load_vehicle("ford_ka_ev_half_car")
    road = cc.held_out_road(3.0, wheelbase=half.params.wheelbase)
    lqr = cc.design(half)
    assert lqr.K.shape[0] == 2 and lqr.comfort == ("seat_acc_front_w", "seat_acc_rear_w")
    pred = cc.predict(lqr, half, road)
    true = cc.truth_run(lqr, build_truth(Parts(), half), road)
    assert abs(pred["a_w"] / true["a_w"] - 1) < 1e-3
    assert abs(pred["tyre_load"] / true["tyre_load"] - 1) < 1e-3
    # A fitted lag adds one force state per actuator; the truth supplies its actuators' forces.
    lagged = cc.design(half.with_effects({"actuator_lag": {"time_constant": 0.01}}))
    assert cc.TruthController(lagged)._source[12:14] == [("signal", "actuator_force_front"),
                                                         ("signal", "actuator_force_rear")]
    # A fitted mount: its mass moves with the wheel in the controller's view, its branch relaxed.
    mount = {"mount_viscoelasticity": {"mounted_mass": 1.1, "mount": {"alpha": 0.18}}}
    mounted = cc.design(half.with_effects(mount))
    source = dict(zip(mounted.states, cc.TruthController(mounted)._source))
    assert source["motor_front"] == ("signal", "wheel_disp_front")
    assert source["mount_rear_branch_deflection"] == ("zero", None)


def test_benchmark_control_check_column_on_a_resumed_case(tmp_path, monkeypatch):
    # A finished case (no control entry) gets the check from its regenerated truth and its
    # selected parameters when the benchmark is rerun with --control-check.
    out = tmp_path / "bench"
    argv = ["--cases", "c_error", "--duration", "6", "--out", str(out), "--no-progress",
            "--candidates", "damping_error,tire_stiffness_error"]

    def parse(*extra):
        p = argparse.ArgumentParser()
        benchmark_cli.add_arguments(p)
        return p.parse_args([*argv, *extra])

    assert benchmark_cli.run(parse()) == 0
    assert "control" not in json.loads((out / "benchmark.json").read_text())["cases"][0]
    short = cc.held_out_road(3.0)
    monkeypatch.setattr(cc, "held_out_road", lambda **kw: short)

    def boom(*a, **k):
        raise AssertionError("a finished case was diagnosed again")

    monkeypatch.setattr(fb, "run_case", boom)
    assert benchmark_cli.run(parse("--control-check")) == 0
    case = json.loads((out / "benchmark.json").read_text())["cases"][0]
    control = case["control"]
    assert set(control) >= {"nominal", "augmented", "verdict"}, control
    assert control["nominal"]["true"]["stable"] and control["augmented"]["predicted"]["stable"]
    md = (out / "benchmark.md").read_text()
    assert "## Control prediction" in md and "| 0 | c_error |" in md.split("## Control prediction")[1]
