import math

import pytest

from suspension_gym.envs.config import Vehicle, list_vehicles, load_vehicle
from suspension_gym.envs.physics.effects import Effects, make_effect
from suspension_gym.envs.physics.params import HalfCarParams, InWheelParams, QuarterCarParams, ZenerMount

QC = dict(sprung_mass=250.0, unsprung_mass=35.0, spring_stiffness=16000.0, damping=1000.0,
          tire_stiffness=160000.0)


@pytest.mark.parametrize("field", ["sprung_mass", "unsprung_mass", "spring_stiffness", "tire_stiffness"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_non_positive_quarter_car_field_names_the_field(field, bad):
    with pytest.raises(ValueError, match=field):
        QuarterCarParams(**{**QC, field: bad})


def test_zero_damping_is_allowed_negative_is_not():
    QuarterCarParams(**{**QC, "damping": 0.0})
    with pytest.raises(ValueError, match="damping"):
        QuarterCarParams(**{**QC, "damping": -5.0})


def test_params_are_frozen_and_replace_revalidates():
    p = QuarterCarParams(**QC)
    with pytest.raises(AttributeError):
        p.sprung_mass = 1.0
    assert p.replace(damping=2000.0).damping == 2000.0
    with pytest.raises(ValueError, match="sprung_mass"):
        p.replace(sprung_mass=-1.0)


def test_numeric_strings_from_yaml_are_coerced_and_garbage_rejected():
    assert ZenerMount(alpha="0.05", E0="5.9814e6").E0 == 5.9814e6
    with pytest.raises(ValueError, match="E1"):
        ZenerMount(alpha=0.05, E1="soft")


def test_derived_values_are_properties():
    p = QuarterCarParams(**QC)
    assert p.static_tire_load == pytest.approx(285.0 * 9.80665)
    p2 = p.replace(sprung_mass=500.0)
    assert p2.static_tire_load == pytest.approx(535.0 * 9.80665)
    iw = InWheelParams(25.0, 17.6, 11.35, 187.5, 230e3, 18e3, 2388.0)
    assert iw.unsprung_mass == pytest.approx(53.95)
    assert iw.lower_mount.static_stiffness == pytest.approx(0.04894 * 5.9814e6)


def test_half_car_validation_names_field():
    v = load_vehicle("ford_ka_ice_half_car")
    assert isinstance(v.params, HalfCarParams)
    assert v.params.wheelbase == pytest.approx(2.42)
    with pytest.raises(ValueError, match="pitch_inertia"):
        v.params.replace(pitch_inertia=0.0)


def test_effect_mapping_rejects_unknown_names_listing_valid_ones():
    with pytest.raises(ValueError, match="valid effects: damper_asymmetry"):
        Effects.from_mapping({"magic_damper": {}})
    valid = "valid: \\['clearance', 'stiffness', 'rebound_clearance', 'rebound_stiffness'\\]"
    with pytest.raises(ValueError, match=valid):
        Effects.from_mapping({"bump_stop": {"clearance": 0.05, "stifness": 1e5}})
    with pytest.raises(ValueError, match="friction_force"):
        make_effect("coulomb_friction", {"friction_force": -1.0})
    fx = Effects.from_mapping({"tire_liftoff": True, "bump_stop": {"clearance": 0.05, "stiffness": 1e5}})
    assert fx.active == ("bump_stop", "tire_liftoff")
    assert Effects.from_mapping(fx.to_mapping()) == fx


def test_every_shipped_vehicle_loads_builds_and_cites_its_source():
    names = list_vehicles()
    assert {"ford_ka_ice_half_car", "ford_ka_ev_half_car", "in_wheel_ev_quarter_car",
            "carsim_class_a_quarter_car", "carsim_class_a_in_wheel_s400"} <= set(names)
    for name in names:
        v = load_vehicle(name)
        assert v.source, name
        assert v.build().n_states >= 4


def test_vehicle_yaml_round_trip_and_unknown_keys(tmp_path):
    stops = {"bump_stop": {"clearance": 0.06, "stiffness": 2e5}}
    v = load_vehicle("carsim_class_a_in_wheel_s400").with_effects(stops)
    path = v.save(tmp_path / "veh.yaml")
    back = load_vehicle(path)
    assert back.params == v.params and back.effects == v.effects
    bad = tmp_path / "bad.yaml"
    bad.write_text("model: quarter_car\nparameters: {}\nwheels: 4\n")
    with pytest.raises(ValueError, match="unknown key"):
        load_vehicle(bad)
    bad.write_text("model: quarter_car\nparameters: {sprung_mass: 1}\n")
    with pytest.raises(ValueError, match="missing parameter"):
        load_vehicle(bad)
    with pytest.raises(ValueError, match="unknown vehicle"):
        load_vehicle("no_such_car")
    with pytest.raises(ValueError, match="needs QuarterCarParams"):
        Vehicle(model="quarter_car", params=v.params)
