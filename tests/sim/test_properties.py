"""Invariants over random vehicles (hypothesis): passivity, energy decay, linearity."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from suspension_gym.envs.physics.effects import Effects
from suspension_gym.envs.physics.models import quarter_car
from suspension_gym.envs.physics.params import QuarterCarParams
from suspension_gym.envs.sim.simulator import Simulator

params = st.builds(
    QuarterCarParams,
    sprung_mass=st.floats(150, 600), unsprung_mass=st.floats(20, 80),
    spring_stiffness=st.floats(1e4, 6e4), damping=st.floats(200, 5000),
    tire_stiffness=st.floats(1.2e5, 3e5), tire_damping=st.floats(0, 500),
)


def _energy(model, x):
    """Kinetic + elastic energy measured from static equilibrium [J]."""
    n = model.n_coords
    q, v = x[:, :n], x[:, n:2 * n]
    d = q @ model.G.T
    return 0.5 * (v**2 * model.mass).sum(1) + 0.5 * (d**2 * model.k).sum(1)


@settings(max_examples=25, deadline=None)
@given(params, st.floats(-0.05, 0.05), st.floats(-1.0, 1.0), st.booleans())
def test_free_response_energy_never_increases(p, q0, v0, nonlinear):
    effects = Effects.from_mapping(
        {"damper_asymmetry": {"rebound_damping": p.damping * 1.5, "compression_damping": p.damping * 0.5},
         "coulomb_friction": {"friction_force": 40.0}} if nonlinear else {})
    model = quarter_car(p, effects)
    sim = Simulator(model, dt=2e-3)
    state = sim.initial_state(1)
    state.x[0, :4] = [q0, 0.0, v0, -v0]
    road = np.zeros((1, sim.substeps + 1, 1))
    e = [_energy(model, state.x)[0]]
    for _ in range(300):
        sim.step(state, road)
        e.append(_energy(model, state.x)[0])
    e = np.array(e)
    assert np.all(np.diff(e) <= 1e-9 * max(e[0], 1e-12) + 1e-12)
    assert e[-1] < e[0] or e[0] == 0


@settings(max_examples=15, deadline=None)
@given(params, st.floats(0.1, 3.0), st.floats(-2.0, 2.0))
def test_linear_model_is_linear_in_the_road(p, a, b):
    model = quarter_car(p)
    sim = Simulator(model, dt=5e-3)
    rng = np.random.default_rng(0)
    r1 = np.cumsum(rng.normal(size=(1, 200 * sim.substeps + 1, 1)), axis=1) * 1e-3
    r2 = np.cumsum(rng.normal(size=r1.shape), axis=1) * 1e-3
    r1 -= r1[:, :1]
    r2 -= r2[:, :1]
    roads = np.concatenate([r1, r2, a * r1 + b * r2])
    state = sim.initial_state(3)
    S = sim.substeps
    for k in range(200):
        y = sim.step(state, roads[:, k * S:(k + 1) * S + 1])
    np.testing.assert_allclose(y[2], a * y[0] + b * y[1], rtol=1e-8, atol=1e-12)


@settings(max_examples=15, deadline=None)
@given(params, st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_passive_damper_absorbs_power(p, v_body, v_wheel):
    """The strut force of a passive damper always opposes the relative velocity."""
    model = quarter_car(p, Effects.from_mapping({"damper_asymmetry": {"rebound_damping": 2000.0,
                                                                      "compression_damping": 500.0}}))
    x = np.array([[0.0, 0.0, v_body, v_wheel]])
    z = np.zeros((1, 1))
    acc = model.rhs(x, z, z)[0, 2]
    # Spring force is zero at equilibrium, so the body force is the damper force alone.
    power = acc * p.sprung_mass * (v_body - v_wheel)
    assert power <= 1e-12
