"""Candidates: the issue's list, catalogue names and units, and applying them to any model."""

import numpy as np
import pytest

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.diagnosis.candidates import CANDIDATE_NAMES, build_candidates
from suspension_gym.envs.diagnosis.variant import Variant
from suspension_gym.envs.physics.effects import EFFECT_TYPES, make_effect
from suspension_gym.envs.physics.params import ZenerMount

ISSUE_CANDIDATES = {"damper_asymmetry", "damper_knee", "coulomb_friction", "bump_stop", "rebound_stop",
                    "tire_liftoff", "actuator_lag", "mount_viscoelasticity", "unsprung_mass_error",
                    "sprung_mass_error",
                    "spring_stiffness_error", "damping_error", "tire_stiffness_error", "actuator_gain"}


def _lag_candidate(vehicle):
    cands, _ = build_candidates(vehicle, np.linspace(-0.03, 0.03, 100), has_force=True)
    return next(c for c in cands if c.name == "actuator_lag")


def test_every_issue_candidate_is_built(nominal):
    cands, skipped = build_candidates(nominal, np.linspace(-0.03, 0.03, 100), has_force=True)
    assert {c.name for c in cands} == ISSUE_CANDIDATES == set(CANDIDATE_NAMES)
    assert not skipped
    _, skipped = build_candidates(nominal, np.zeros(10), has_force=False)
    assert set(skipped) == {"actuator_lag", "actuator_gain"}


def test_known_effects_are_not_candidates(nominal):
    known = nominal.with_effects({"bump_stop": {"clearance": 0.05, "stiffness": 1e5}})
    cands, skipped = build_candidates(known, np.zeros(10), has_force=True)
    assert "bump_stop" not in {c.name for c in cands} and "bump_stop" in skipped


@pytest.mark.parametrize("vehicle", ["carsim_class_a_quarter_car", "ford_ka_ice_half_car",
                                     "carsim_class_a_in_wheel_s400"])
def test_grid_values_apply_and_build(vehicle):
    nominal = load_vehicle(vehicle)
    cands, _ = build_candidates(nominal, np.linspace(-0.04, 0.04, 200), has_force=True)
    for cand in cands:
        for start in cand.starts():
            for s in cand.specs:
                assert s.lower <= start[s.name] <= s.upper
            variant = cand.apply(Variant(nominal), start, nominal)
            variant.augmented_vehicle().build()
            gain = variant.gain
            report = cand.report(start, nominal)
            if cand.kind == "effect":
                catalogue = "bump_stop" if cand.name == "rebound_stop" else cand.name
                if cand.name in ("bump_stop", "rebound_stop"):
                    report = variant.vehicle.effects.bump_stop.__dict__
                elif cand.name == "actuator_lag":
                    report = variant.augmented_vehicle().effects.to_mapping().get("actuator_lag", {})
                make_effect(catalogue, report)  # catalogue names and form
                assert catalogue in EFFECT_TYPES
            elif cand.kind == "parameter":
                assert set(report) <= set(vars(nominal.params))
            else:
                assert gain == start["gain"]


def test_half_car_parameter_error_scales_both_axles():
    nominal = load_vehicle("ford_ka_ice_half_car")
    cands, _ = build_candidates(nominal, np.zeros(10), has_force=True)
    cand = next(c for c in cands if c.name == "unsprung_mass_error")
    p = nominal.params
    values = {cand.specs[0].name: 1.2 * p.front_unsprung_mass}
    report = cand.report(values, nominal)
    assert report == pytest.approx({"front_unsprung_mass": 1.2 * p.front_unsprung_mass,
                                    "rear_unsprung_mass": 1.2 * p.rear_unsprung_mass})


def test_mount_candidate_fits_the_rubber_branch(nominal):
    # The branch's modulus E1 [Pa] is fitted with the geometric factor; C1 keeps the catalogue
    # rubber's relaxation rate.
    cands, _ = build_candidates(nominal, np.linspace(-0.03, 0.03, 100), has_force=True)
    mount = next(c for c in cands if c.name == "mount_viscoelasticity")
    assert [s.name for s in mount.specs] == ["mounted_mass", "mount.alpha", "mount.E1"]
    values = {"mounted_mass": 12.0, "mount.alpha": 0.04, "mount.E1": 2.4e6}
    rate = ZenerMount(alpha=1.0).relaxation_rate
    assert mount.report(values, nominal) == {"mounted_mass": 12.0,
                                             "mount": {"alpha": 0.04, "E1": 2.4e6, "C1": 2.4e6 / rate}}
    z = mount.apply(Variant(nominal), values, nominal).vehicle.effects.mount_viscoelasticity.mount
    assert (z.alpha, z.E1) == (0.04, 2.4e6) and z.relaxation_rate == pytest.approx(rate)


def test_actuator_lag_candidate_is_first_or_second_order(nominal):
    lag = _lag_candidate(nominal)
    assert [s.name for s in lag.specs] == ["time_constant", "delay", "second_order"]
    floor = {"time_constant": 0.01, "delay": 0.004, "second_order": lag.specs[2].lower}
    first = lag.apply(Variant(nominal), floor, nominal)
    assert first.vehicle.effects.actuator_lag.order == 1 and first.delay == pytest.approx(0.004)
    second = lag.apply(Variant(nominal), {**floor, "second_order": 0.6}, nominal)
    assert second.vehicle.effects.actuator_lag.second_order == 0.6
    assert second.augmented_vehicle().effects.actuator_lag.second_order == 0.6
    assert second.vehicle.build().state_names[-1] == "actuator_force_rate"


def test_step_sizing_near_a_floor_keeps_the_law(nominal):
    # m = 0.06 sizes the step for m just above the 0.05 floor (a fast second-order pole), not at
    # the floor, which reports m = 0 (a first-order lag, far less stiff).
    lag = _lag_candidate(nominal)
    stiff = lag.stiff_values({"time_constant": 0.01, "delay": 0.0, "second_order": 0.06})
    assert lag.report(stiff, nominal)["second_order"] > 0
    assert stiff["second_order"] == pytest.approx(lag.specs[2].lower, rel=1e-4)


@pytest.mark.parametrize("tau", [2.02e-4, 3.0e-4, 1e-3, 0.003, 0.01, 0.1])
@pytest.mark.parametrize("m", [0.0501, 0.06, 0.2, 0.6, 2.0])
def test_second_order_lag_poles_never_beat_the_lag_floor(nominal, tau, m):
    # The replayed law's poles, from the vehicle it builds (not from the clamp's own formula):
    # the faster time constant stays at the floor or above (half the floor where both poles meet),
    # the mean delay (sum of time constants) is the fitted tau, and a law already slower is kept.
    lag = _lag_candidate(nominal)
    floor = lag.specs[0].lower
    law = lag.apply(Variant(nominal), {"time_constant": tau, "delay": 1e-4, "second_order": m},
                    nominal).vehicle.effects.actuator_lag
    poles = np.roots([law.second_order * law.time_constant**2, law.time_constant, 1.0])
    assert law.time_constant == tau
    assert np.sum(-1 / poles).real == pytest.approx(tau, rel=1e-9)
    # (a double root splits by ~1e-8 relative in np.roots)
    assert min(-1 / poles.real) >= (floor if tau >= 2 * floor else tau / 2) * (1 - 1e-6)
    fast = (1 - np.sqrt(max(0.0, 1 - 4 * m))) * tau / 2  # faster time constant of m as fitted
    if m > 0.25 or fast >= floor:
        assert law.second_order == m


def test_lag_at_its_floors_keeps_the_half_car_step_near_a_first_order_lag():
    # With time constant and m at their floors the fast pole once sized a 16 us RK4 step.
    from suspension_gym.envs.diagnosis.replay import rk4_step

    half = load_vehicle("ford_ka_ev_half_car").with_effects({"coulomb_friction": {"friction_force": 50.0}})
    lag = _lag_candidate(half)
    floors = {s.name: s.lower for s in lag.specs}
    stiff = lag.apply(Variant(half), lag.stiff_values(floors), half).vehicle
    assert stiff.effects.actuator_lag.second_order > 0
    assert rk4_step(stiff) >= 1.4e-4
