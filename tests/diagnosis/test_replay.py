"""Replay: against the core simulate(), its own two paths, and the independent truth integrator."""

import numpy as np
import pytest

from suspension_gym.envs.diagnosis import synthetic as syn
from suspension_gym.envs.diagnosis.logs import MeasuredLog
from suspension_gym.envs.diagnosis.replay import Replayer, linear_part, propagate, rk4_step
from suspension_gym.envs.diagnosis.truth import TruthCar, simulate_truth
from suspension_gym.envs.physics.effects import Effects
from suspension_gym.envs.roads import ProfileRoad
from suspension_gym.envs.sim.run import simulate
from suspension_gym.envs.sim.simulator import Simulator

EFFECTS = {
    "damper_asymmetry": {"rebound_damping": 4000.0, "compression_damping": 900.0},
    "damper_knee": {"knee_velocity": 0.08, "high_speed_ratio": 0.4},
    "coulomb_friction": {"friction_force": 120.0},
    "bump_stop": {"clearance": 0.012, "stiffness": 2e5},
    "tire_liftoff": {},
    "actuator_lag": {"time_constant": 0.012},
    "mount_viscoelasticity": {"mounted_mass": 14.0, "mount": {"alpha": 0.03}},
}


@pytest.fixture(scope="module")
def inputs(nominal):
    rng = np.random.default_rng(11)
    return syn.excitation(rng, 8.0, 0.005, 12.0, syn.static_weight(nominal))


def _log(nominal, exc):
    return MeasuredLog("synthetic.csv", nominal, exc.time, exc.road[:, None], exc.force[:, None], {}, True)


def _nrmse(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2) / np.mean(a ** 2)))


@pytest.mark.parametrize("effect", [None, "actuator_lag", "mount_viscoelasticity"])
def test_linear_replay_equals_core_simulate(nominal, inputs, effect):
    """The logged road is linear between samples: simulate() over that profile is the same input."""
    vehicle = nominal.with_effects({effect: EFFECTS[effect]} if effect else {})
    road = ProfileRoad(0.0, inputs.speed * 0.005, inputs.road)
    ref = simulate(vehicle.build(), road, inputs.speed, inputs.time[-1], dt=0.005,
                   force=inputs.force[:-1, None, None])
    rep = Replayer([_log(nominal, inputs)]).run(vehicle)
    for c in ("body_acc", "wheel_acc", "susp_defl", "tire_force"):
        np.testing.assert_allclose(rep.channel(0, c), ref[c][0], rtol=1e-9, atol=1e-9 * np.abs(ref[c]).max())


def test_modal_propagation_equals_loop():
    rng = np.random.default_rng(0)
    a = 0.9 * np.linalg.qr(rng.normal(size=(6, 6)))[0]
    drive = rng.normal(size=(3, 50, 6))
    x0 = rng.normal(size=(3, 6))
    x = propagate(x0, a, drive)
    ref = [x0]
    for k in range(50):
        ref.append(ref[-1] @ a + drive[:, k])
    np.testing.assert_allclose(x, np.stack(ref, axis=1), atol=1e-10)


def test_fast_path_equals_simulator_step_with_gain(nominal, inputs):
    rep = Replayer([_log(nominal, inputs)])
    vehicle = nominal.with_effects({"actuator_lag": EFFECTS["actuator_lag"]})
    fast = rep.run(vehicle, gain=0.8).outputs[0]
    sim = Simulator(vehicle.build(), 0.005, substeps=1, method="exact")
    slow = rep._sequential_step(sim, [0], 0.8)[0]
    np.testing.assert_allclose(fast, slow, rtol=1e-9, atol=1e-9 * np.abs(slow).max())


@pytest.mark.parametrize("effect", ["damper_asymmetry", "damper_knee", "coulomb_friction", "bump_stop",
                                    "tire_liftoff"])
def test_segmented_matches_sequential(nominal, inputs, effect):
    vehicle = nominal.with_effects({effect: EFFECTS[effect]})
    rep = Replayer([_log(nominal, inputs)])  # the defaults every diagnosis uses
    h = rk4_step(vehicle)
    seq, seg = rep.run(vehicle, mode="sequential", max_step=h), rep.run(vehicle, mode="segmented", max_step=h)
    for c in ("body_acc", "wheel_acc", "susp_defl"):
        assert _nrmse(seq.channel(0, c), seg.channel(0, c)) < 2e-3


@pytest.mark.parametrize("effect", [None, *EFFECTS])
def test_replay_agrees_with_independent_truth(nominal, inputs, effect):
    """Core model + Simulator and the separate solve_ivp truth implement the same laws."""
    effects = {effect: EFFECTS[effect]} if effect else {}
    truth = simulate_truth(TruthCar(nominal.params, Effects.from_mapping(effects)), inputs.time, inputs.road,
                           inputs.force)
    rep = Replayer([_log(nominal, inputs)]).run(nominal.with_effects(effects))
    for c in ("body_acc", "wheel_acc", "susp_defl", "tire_force"):
        assert _nrmse(truth[c], rep.channel(0, c)) < 2e-3, c


def test_truth_delay_and_gain_agree(nominal, inputs):
    lag = {"actuator_lag": {"time_constant": 0.01, "delay": 0.004}}
    truth = simulate_truth(TruthCar(nominal.params, Effects.from_mapping(lag), gain=1.3), inputs.time,
                           inputs.road, inputs.force)
    rep = Replayer([_log(nominal, inputs)]).run(nominal.with_effects(lag), gain=1.3)
    assert _nrmse(truth["body_acc"], rep.channel(0, "body_acc")) < 1e-6


def test_truth_rejects_unsupported_and_rests_at_equilibrium(nominal):
    with pytest.raises(ValueError, match="tire_contact"):
        TruthCar(nominal.params, Effects.from_mapping({"tire_contact": {}}))
    t = np.arange(300) * 0.005
    out = simulate_truth(TruthCar(nominal.params), t, np.full(t.size, 0.03), np.zeros(t.size))
    assert np.max(np.abs(out["body_acc"])) < 1e-9
    np.testing.assert_allclose(out["body_disp"], 0.03, atol=1e-12)


def test_linear_part_keeps_states_and_mean_damping(nominal):
    vehicle = nominal.with_effects({"damper_asymmetry": EFFECTS["damper_asymmetry"],
                                    "actuator_lag": EFFECTS["actuator_lag"]})
    lin = linear_part(vehicle)
    assert lin.build().is_linear
    assert lin.build().n_states == vehicle.build().n_states
    assert lin.params.damping == pytest.approx(2450.0)
