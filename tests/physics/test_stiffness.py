"""The replay's step-size rate bounds the Jacobian of the nonlinear laws wherever the state is."""

import numpy as np
import pytest

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.sim.simulator import _fastest_rate
from suspension_gym.envs.sim.stiffness import stiffest_rate

EFFECTS = [
    {"coulomb_friction": {"friction_force": 140.0}},
    {"bump_stop": {"clearance": 0.01, "stiffness": 2e5, "rebound_clearance": 0.02, "rebound_stiffness": 1e5}},
    {"damper_asymmetry": {"rebound_damping": 4000.0, "compression_damping": 900.0}},
    {"damper_knee": {"knee_velocity": 0.08, "high_speed_ratio": 2.5},
     "coulomb_friction": {"friction_force": 60.0}},
]


def _jacobian_rate(model, x):
    """Largest eigenvalue magnitude of the central-difference Jacobian of the rhs at ``x``."""
    n = x.size
    r, rd = np.zeros((1, model.n_road)), np.zeros((1, model.n_road))
    u = np.zeros((1, model.n_actuators))
    jac = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1e-7 * max(1.0, abs(x[j]))
        jac[:, j] = (model.rhs((x + e)[None], r, rd, u) - model.rhs((x - e)[None], r, rd, u))[0] / (2 * e[j])
    return float(np.max(np.abs(np.linalg.eigvals(jac))))


@pytest.mark.parametrize("vehicle", ["carsim_class_a_quarter_car", "ford_ka_ev_half_car"])
@pytest.mark.parametrize("effects", EFFECTS)
def test_rate_bounds_the_jacobian_and_is_reached(vehicle, effects):
    model = load_vehicle(vehicle).with_effects(effects).build()
    bound = stiffest_rate(model)
    g = model.G[model._struts]
    rng = np.random.default_rng(1)
    rates = []
    for _ in range(40):
        # States around every regime: strut speeds near zero (stick), deflections in the stops.
        x = np.zeros(model.n_states)
        n = model.n_coords
        q = np.linalg.lstsq(g, rng.choice([-0.03, 0.0, 0.03], size=g.shape[0]), rcond=None)[0]
        v = np.linalg.lstsq(g, rng.choice([-0.3, 0.0, 0.3], size=g.shape[0]), rcond=None)[0]
        x[:n], x[n:2 * n] = q, v
        rates.append(_jacobian_rate(model, x))
    assert max(rates) <= bound * (1 + 1e-4)
    assert max(rates) >= 0.9 * bound  # the bound is where the laws go, not a safety factor
    assert bound <= _fastest_rate(model, model.state_space().A)
