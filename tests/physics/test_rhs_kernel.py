"""The compiled right-hand side and RK4 step equal the numpy laws to rounding, for every effect."""

import numpy as np
import pytest

from suspension_gym.envs.benchmarks.accuracy import ALL_EFFECTS, WITH_CONTACT
from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.physics import rhs_kernel
from suspension_gym.envs.sim.simulator import Simulator

pytestmark = pytest.mark.skipif(not rhs_kernel.AVAILABLE, reason="numba not installed (extra [fast])")

LIMITED = {**ALL_EFFECTS, "actuator_limits": {"max_force": 600.0, "max_rate": 2.0e3}}
CASES = [
    ("carsim_class_a_quarter_car", ALL_EFFECTS),
    ("carsim_class_a_quarter_car", WITH_CONTACT),
    ("carsim_class_a_quarter_car", LIMITED),
    ("carsim_class_a_quarter_car", {"damper_knee": {"knee_velocity": 0.05, "high_speed_ratio": 1.8}}),
    ("carsim_class_a_quarter_car", {}),
    ("ford_ka_ice_half_car", {k: v for k, v in ALL_EFFECTS.items() if k != "mount_viscoelasticity"}),
    ("carsim_class_a_in_wheel_s400", {k: v for k, v in ALL_EFFECTS.items() if k != "mount_viscoelasticity"}),
]

SECOND_ORDER = {**LIMITED, "actuator_lag": {"time_constant": 0.012, "delay": 0.004, "second_order": 0.6}}
"""A second-order actuator (force and force-rate states) under the slew limit."""
CASES += [("carsim_class_a_quarter_car", SECOND_ORDER),
          ("ford_ka_ice_half_car", {k: v for k, v in SECOND_ORDER.items() if k != "mount_viscoelasticity"})]


def _random_inputs(model, n, seed):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, model.n_states)) * np.r_[np.full(model.n_coords, 0.03),
                                                      np.full(model.n_states - model.n_coords, 0.5)]
    lag = model.n_states - 2 * model.n_coords - len(model.zener_names)
    if lag:
        x[:, -lag:] *= 800.0  # actuator forces [N]
    r = rng.normal(size=(n, model.n_road)) * 0.02
    rd = rng.normal(size=(n, model.n_road)) * 0.5
    u = rng.normal(size=(n, model.n_actuators)) * 500.0
    return x, r, rd, u


@pytest.mark.parametrize("vehicle,effects", CASES)
def test_compiled_rhs_equals_numpy(vehicle, effects, monkeypatch):
    model = load_vehicle(vehicle).with_effects(effects).build()
    x, r, rd, u = _random_inputs(model, 64, 3)
    compiled = model.rhs(x, r, rd, u)
    monkeypatch.setattr(rhs_kernel, "AVAILABLE", False)
    plain = model.rhs(x, r, rd, u)
    scale = np.max(np.abs(plain), axis=0) + 1e-300
    np.testing.assert_allclose(compiled / scale, plain / scale, rtol=0, atol=1e-13)


@pytest.mark.parametrize("vehicle,effects", [*CASES[:4], CASES[7]])
def test_compiled_rk4_step_equals_numpy(vehicle, effects, monkeypatch):
    model = load_vehicle(vehicle).with_effects(effects).build()
    sim = Simulator(model, 0.01, method="rk4")
    x, _, _, _ = _random_inputs(model, 16, 4)
    rng = np.random.default_rng(5)
    road = np.cumsum(rng.normal(size=(16, sim.substeps + 1, model.n_road)) * 2e-3, axis=1)
    command = rng.normal(size=(16, model.n_actuators)) * 400.0
    results = []
    for available in (True, False):
        monkeypatch.setattr(rhs_kernel, "AVAILABLE", available)
        state = sim.initial_state(16, x)
        outs = [sim.step(state, road, command) for _ in range(5)]
        results.append((state.x, np.stack(outs)))
    for a, b in zip(*results):
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11 * np.max(np.abs(b)))


DELAYED = {**LIMITED, "actuator_lag": {"time_constant": 0.0, "delay": 0.007}}
"""A dead time without a lag state: the slew limit then acts on the per-substep commands."""


@pytest.mark.parametrize("vehicle,effects",
                         [*CASES[:4], ("carsim_class_a_quarter_car", DELAYED), CASES[5], *CASES[7:]])
def test_compiled_trajectory_equals_step_loop(vehicle, effects, monkeypatch):
    """One compiled loop over a whole log = the same steps one call at a time in numpy (delay
    history, slew limit, applied force and the state carried out included)."""
    model = load_vehicle(vehicle).with_effects(effects).build()
    sim = Simulator(model, 0.005, substeps=3, method="rk4")
    rng = np.random.default_rng(6)
    n, n_t = 3, 120
    road = np.cumsum(rng.normal(size=(n, n_t, model.n_road)) * 1e-3, axis=1)
    commands = rng.normal(size=(n, n_t - 1, model.n_actuators)) * 700.0
    results = []
    for available in (True, False):
        monkeypatch.setattr(rhs_kernel, "AVAILABLE", available)
        state = sim.equilibrium_state(road[:, 0])
        xs, applied = sim.trajectory(state, road, commands)
        results.append((xs, applied, state.x, state.force, state.commands))
    assert results[1][1].std() > 0
    for a, b in zip(*results):
        assert a.shape == b.shape
        if b.size:
            np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11 * max(np.max(np.abs(b)), 1e-300))


def test_trajectory_refuses_inputs_of_the_wrong_shape():
    model = load_vehicle("carsim_class_a_quarter_car").with_effects(ALL_EFFECTS).build()
    sim = Simulator(model, 0.005, method="rk4")
    state = sim.initial_state(2)
    with pytest.raises(ValueError, match="road must be"):
        sim.trajectory(state, np.zeros((2, 10)), np.zeros((2, 9, 1)))
    with pytest.raises(ValueError, match="commands must be"):
        sim.trajectory(state, np.zeros((2, 10, 1)), np.zeros((2, 10, 1)))
