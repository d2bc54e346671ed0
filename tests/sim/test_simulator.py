"""The simulator against scipy's solve_ivp, closed forms and its own invariants."""

import pickle

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import lsim

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.physics.effects import Effects
from suspension_gym.envs.physics.models import quarter_car
from suspension_gym.envs.physics.params import QuarterCarParams
from suspension_gym.envs.sim.run import simulate
from suspension_gym.envs.sim.simulator import Simulator

P = QuarterCarParams(250.0, 35.0, 16000.0, 1200.0, 160000.0, 150.0)
ALL_EFFECTS = {
    "damper_asymmetry": {"rebound_damping": 1800.0, "compression_damping": 600.0},
    "damper_knee": {"knee_velocity": 0.1, "high_speed_ratio": 0.4},
    "coulomb_friction": {"friction_force": 60.0},
    "bump_stop": {"clearance": 0.012, "stiffness": 1.5e5},
    "tire_liftoff": {},
}


def _piecewise_road(seed, n=1201, dx=0.02, scale=4e-3):
    rng = np.random.default_rng(seed)
    z = np.concatenate([[0.0], np.cumsum(rng.normal(size=n - 1)) * scale])
    xg = np.arange(n) * dx
    return xg, z


def _reference(model, xg, z, speed, t_out, u=None):
    """solve_ivp (DOP853, rtol 1e-10) restarted at each road breakpoint: the road is linear between."""
    dx = xg[1] - xg[0]
    x = np.zeros(model.n_states)
    ys = [model.outputs(x[None], np.zeros((1, 1)), np.zeros((1, 1)))[0]]
    seg_t = dx / speed
    for k in range(len(t_out) - 1):
        i = round(t_out[k] / seg_t)
        slope = (z[i + 1] - z[i]) / seg_t

        def f(t, xx, i=i, slope=slope, k=k):
            r = np.array([[z[i] + slope * (t - i * seg_t)]])
            return model.rhs(xx[None], r, np.array([[slope]]), None if u is None else u[k][None])[0]

        x = solve_ivp(f, (t_out[k], t_out[k + 1]), x, method="DOP853", rtol=1e-10, atol=1e-13).y[:, -1]
        ys.append(model.outputs(x[None], np.array([[z[i + 1]]]), np.array([[slope]]),
                                None if u is None else u[k][None])[0])
    return np.array(ys)


def _rel_rms(a, b):
    return np.sqrt(np.mean((a - b) ** 2, axis=0)) / np.sqrt(np.mean(b**2, axis=0))


@pytest.mark.parametrize("effects,tol", [({}, 1e-7), (ALL_EFFECTS, 2e-3)])
def test_simulation_matches_solve_ivp(effects, tol):
    xg, z = _piecewise_road(0, n=601)
    speed = 20.0
    model = quarter_car(P, Effects.from_mapping(effects))
    res = simulate(model, lambda x: np.interp(x, xg, z), speed, duration=0.5, dt=1e-3)
    ref = _reference(model, xg, z, speed, res.time)
    for name in ("body_acc", "susp_defl", "tire_force", "wheel_acc"):
        j = res.output_names.index(name)
        assert _rel_rms(res.outputs[0, :, j], ref[:, j]) < tol, name
    if effects:
        # The effects really were exercised: stops hit and the tyre left the road.
        assert res["susp_defl"].min() < -0.012 and (res["tire_load_ratio"] <= -1 + 1e-9).any()


def test_exact_discretisation_equals_lsim_with_foh():
    # Without tyre damping the road-rate input is unused, so lsim's FOH is the same hold.
    model = quarter_car(load_vehicle("in_wheel_ev_quarter_car").params.replace(tire_damping=0.0))
    ss = model.state_space()
    t = np.arange(0, 1.0 + 1e-12, 2e-3)
    road = 0.01 * np.sin(2 * np.pi * 3 * t) * (t > 0.1)
    sim = Simulator(model, dt=2e-3, substeps=1)
    state = sim.initial_state(1)
    ys = [sim.outputs(state.x, road[:1][None], np.zeros((1, 1)), np.zeros((1, 1)))[0]]
    for k in range(t.size - 1):
        ys.append(sim.step(state, road[k:k + 2][None, :, None])[0])
    assert not ss.B[:, 1].any()
    _, y_ref, _ = lsim((ss.A, ss.B[:, :1], ss.C, ss.D[:, :1]), road, t, interp=True)
    for name in ("susp_defl", "body_acc", "tire_force"):
        j = ss.outputs.index(name)
        np.testing.assert_allclose(np.array(ys)[:, j], y_ref[:, j], atol=1e-9 * np.abs(y_ref[:, j]).max())


def test_batch_rows_equal_single_runs_and_are_deterministic():
    model = quarter_car(P, Effects.from_mapping(ALL_EFFECTS))
    roads = []
    for seed in range(3):
        xg, z = _piecewise_road(seed, n=400)
        roads.append(lambda x, xg=xg, z=z: np.interp(x, xg, z))
    batch = simulate(model, roads, 15.0, duration=0.4, dt=5e-3)
    for i, road in enumerate(roads):
        single = simulate(model, road, 15.0, duration=0.4, dt=5e-3)
        np.testing.assert_allclose(batch.outputs[i], single.outputs[0], rtol=0, atol=1e-12)
    again = simulate(model, roads, 15.0, duration=0.4, dt=5e-3)
    np.testing.assert_array_equal(batch.outputs, again.outputs)


def test_actuator_delay_lag_and_saturation():
    base = load_vehicle("carsim_class_a_quarter_car")
    dt = 1e-3
    cmd = np.zeros((300, 1, 1))
    cmd[50:, 0, 0] = 500.0

    def run(effects):
        model = base.with_effects(effects).build()
        return simulate(model, lambda x: 0 * x, 10.0, duration=0.3, dt=dt, force=cmd)["actuator_force"][0]

    ideal = run({})
    assert ideal[50] == 0 and ideal[51] == 500.0
    delayed = run({"actuator_lag": {"time_constant": 0.0, "delay": 0.02}})
    np.testing.assert_array_equal(delayed[20:], ideal[:-20])
    lagged = run({"actuator_lag": {"time_constant": 0.01}})
    t = np.arange(lagged.size) * dt
    expect = np.where(t > 0.05, 500.0 * (1 - np.exp(-(t - 0.05) / 0.01)), 0.0)
    np.testing.assert_allclose(lagged, expect, atol=1e-9)
    limited = run({"actuator_limits": {"max_force": 300.0, "max_rate": 1e5}})
    assert limited.max() == pytest.approx(300.0)
    assert np.max(np.diff(limited)) <= 1e5 * dt + 1e-9


def test_starts_in_equilibrium_over_a_raised_road():
    model = load_vehicle("ford_ka_ev_half_car").build()
    res = simulate(model, lambda x: 0.05 + 0 * x, 10.0, duration=0.2, dt=1e-2)
    assert np.abs(res["seat_acc_rear"]).max() < 1e-9
    assert res["body_disp"][0, -1] == pytest.approx(0.05)


def test_simulator_pickles_and_rejects_bad_arguments():
    model = quarter_car(P)
    sim = Simulator(model, dt=0.01)
    clone = pickle.loads(pickle.dumps(sim))
    s1, s2 = sim.initial_state(2), clone.initial_state(2)
    road = np.linspace(0, 0.01, sim.substeps + 1)[None, :, None].repeat(2, 0)
    np.testing.assert_array_equal(sim.step(s1, road), clone.step(s2, road))
    with pytest.raises(ValueError, match="dt"):
        Simulator(model, dt=0.0)
    with pytest.raises(ValueError, match="rk4"):
        Simulator(quarter_car(P, Effects.from_mapping({"tire_liftoff": {}})), dt=0.01, method="exact")
    with pytest.raises(ValueError, match="method"):
        Simulator(model, dt=0.01, method="euler")
    with pytest.raises(ValueError, match="no output"):
        sim.output_index("seat_acc")
