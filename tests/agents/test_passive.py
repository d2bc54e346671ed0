"""Optimised passive damping: seed 003 reference values and the optimiser itself."""

import pytest

from suspension_gym.agents.passive import (
    damping_fields,
    frf_cost_function,
    optimise_passive,
    seed003_damping_study,
    stiffness_fields,
)
from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.physics.models import build_model
from suspension_gym.envs.roads import iso8608_psd


def test_seed003_section_3_2_optima():
    """Comfort and road-holding optima near the paper's 461 and 2388 N s/m.

    The paper's values come from 10-s random-road simulations (its Figure 7 curves are
    flat near the comfort optimum), ours from the exact frequency-domain expectation, so
    the tolerance is wider for comfort.
    """
    out = seed003_damping_study()
    assert 0.75 * 461 < out["comfort_damping"] < 1.25 * 461
    assert 0.9 * 2388 < out["road_holding_damping"] < 1.1 * 2388
    # Figure 7 ranges at the comfort optimum: a_w 1.15-1.43 m/s^2; road holding ~0.33-0.38.
    assert 1.1 < out["comfort_rms"] < 1.45
    assert 0.3 < out["road_holding_rms"] < 0.4


def test_optimiser_finds_a_minimum_of_the_frf_cost():
    params = load_vehicle("carsim_class_a_quarter_car").params

    def system_of(p):
        return build_model(p).state_space()

    cost = frf_cost_function(system_of, {"body_acc": 1.0, "tire_load_ratio": 30.0},
                             lambda n: iso8608_psd(n, "C"), 20.0, n_points=600)
    opt = optimise_passive(params, cost)
    c = opt.values["damping"]
    assert opt.params.damping == c
    assert cost(params.replace(damping=0.9 * c)) > opt.cost
    assert cost(params.replace(damping=1.1 * c)) > opt.cost
    assert opt.cost <= min(opt.grid[1]) + 1e-12


def test_two_parameter_search_beats_damping_only():
    params = load_vehicle("carsim_class_a_quarter_car").params

    def system_of(p):
        return build_model(p).state_space()

    cost = frf_cost_function(system_of, {"body_acc": 1.0}, lambda n: iso8608_psd(n, "B"), 15.0,
                             n_points=400)
    damping_only = optimise_passive(params, cost, target="comfort")
    both = optimise_passive(params, cost, target="comfort", tune_stiffness=True)
    assert set(both.values) == {"damping", "spring_stiffness"}
    assert both.cost <= damping_only.cost * (1 + 1e-6)


def test_field_names_of_each_model():
    assert damping_fields(load_vehicle("ford_ka_ice_half_car").params) == ("front_damping", "rear_damping")
    assert stiffness_fields(load_vehicle("carsim_class_a_quarter_car").params) == ("spring_stiffness",)
    with pytest.raises(ValueError):
        optimise_passive(load_vehicle("carsim_class_a_quarter_car").params, lambda p: 0.0, target="x")
