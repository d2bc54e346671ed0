"""The simulator's public maps and limits: one exact step is ``x @ PhiT + road @ RT + u @ UT``."""

import math

import numpy as np
import pytest

from suspension_gym.envs.physics.effects import Effects
from suspension_gym.envs.physics.models import quarter_car
from suspension_gym.envs.physics.params import QuarterCarParams
from suspension_gym.envs.sim.simulator import Simulator

P = QuarterCarParams(250.0, 35.0, 16000.0, 1200.0, 160000.0, 150.0)


def test_lifted_maps_reproduce_one_step():
    sim = Simulator(quarter_car(P), 0.01)
    rng = np.random.default_rng(1)
    state = sim.initial_state(3)
    state.x[:] = rng.normal(scale=1e-2, size=state.x.shape)
    x0 = state.x.copy()
    road = rng.normal(scale=1e-3, size=(3, sim.substeps + 1, 1))
    u = rng.normal(scale=100.0, size=(3, 1))
    y = sim.step(state, road, u)
    seq = np.repeat(u[:, None, :], sim.substeps, axis=1)
    x = x0 @ sim.PhiT + road.reshape(3, -1) @ sim.RT + seq.reshape(3, -1) @ sim.UT
    np.testing.assert_allclose(state.x, x, rtol=1e-12, atol=1e-15)
    rate = (road[:, -1] - road[:, -2]) / sim.h
    np.testing.assert_allclose(y, x @ sim.CT + np.concatenate([road[:, -1], rate, u], axis=1) @ sim.DT,
                               rtol=1e-12, atol=1e-12)
    assert sim.PhiT is sim._PhiT and sim.CT is sim._CT  # the old names stay as aliases
    assert sim.max_force == math.inf and sim.max_rate == math.inf and not sim.rate_limits_commands


def test_limits_and_rk4_has_no_lifted_map():
    fx = Effects.from_mapping({"actuator_limits": {"max_force": 800.0, "max_rate": 2e4}})
    sim = Simulator(quarter_car(P, fx), 0.01)
    assert sim.max_force == 800.0 and sim.max_rate == 2e4 and sim.rate_limits_commands
    lagged = Effects.from_mapping({"actuator_limits": {"max_force": 800.0, "max_rate": 2e4},
                                   "actuator_lag": {"time_constant": 0.02}})
    assert not Simulator(quarter_car(P, lagged), 0.01).rate_limits_commands
    rk4 = Simulator(quarter_car(P, Effects.from_mapping({"tire_liftoff": {}})), 0.01)
    with pytest.raises(ValueError, match="exact path only"):
        _ = rk4.PhiT
