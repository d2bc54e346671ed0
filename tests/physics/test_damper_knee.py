"""The knee-shaped damper: its force law on the linear and the asymmetric damper, and validation."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.physics.effects import DamperKnee, Effects
from suspension_gym.envs.physics.models import half_car, quarter_car
from suspension_gym.envs.physics.params import QuarterCarParams

P = QuarterCarParams(300.0, 40.0, 20000.0, 1500.0, 200000.0, 0.0)
SPEEDS = np.array([-0.6, -0.2, -0.1, -0.05, 0.0, 0.03, 0.1, 0.25, 0.7])


def _knee(knee, ratio):
    return Effects.from_mapping({"damper_knee": {"knee_velocity": knee, "high_speed_ratio": ratio}})


def _strut_force(model, speeds):
    """Strut tension [N] at zero deflection and the given rates (body moving, wheel at rest)."""
    x = np.zeros((speeds.size, model.n_states))
    x[:, 2] = speeds
    z = np.zeros((speeds.size, 1))
    return -model.rhs(x, z, z)[:, 2] * P.sprung_mass


def _expected(c, speeds, knee, ratio):
    s = np.abs(speeds)
    return np.sign(speeds) * c * np.where(s <= knee, s, knee + ratio * (s - knee))


@pytest.mark.parametrize("ratio", [0.0, 0.4, 1.0, 2.5])
def test_knee_on_the_linear_damper(ratio):
    model = quarter_car(P, _knee(0.1, ratio))
    np.testing.assert_allclose(_strut_force(model, SPEEDS), _expected(1500.0, SPEEDS, 0.1, ratio), atol=1e-9)


def test_knee_shapes_each_side_of_an_asymmetric_damper():
    fx = Effects.from_mapping({"damper_asymmetry": {"rebound_damping": 3000.0, "compression_damping": 800.0},
                               "damper_knee": {"knee_velocity": 0.08, "high_speed_ratio": 0.3}})
    f = _strut_force(quarter_car(P, fx), SPEEDS)
    c = np.where(SPEEDS > 0, 3000.0, 800.0)
    np.testing.assert_allclose(f, _expected(c, SPEEDS, 0.08, 0.3), atol=1e-9)


def test_knee_acts_on_both_half_car_struts_with_their_own_damping():
    hp = load_vehicle("ford_ka_ice_half_car").params
    plain = half_car(hp)
    knee = half_car(hp, _knee(0.05, 0.5))
    x = np.zeros((1, plain.n_states))
    n = plain.n_coords
    x[0, n] = 0.4  # body heave rate: both struts extend at 0.4 m/s
    z = np.zeros((1, 2))
    d_plain, d_knee = plain.rhs(x, z, z), knee.rhs(x, z, z)
    # Above the knee the force drops by (1 - r) c (|v| - knee) on each strut.
    lost = 0.5 * (hp.front_damping + hp.rear_damping) * (0.4 - 0.05)
    heave_gain = (d_knee - d_plain)[0, n] * hp.body_mass
    assert heave_gain == pytest.approx(lost, rel=1e-9)


@settings(max_examples=25, deadline=None)
@given(st.floats(-2.0, 2.0), st.floats(0.01, 0.5), st.floats(0.0, 3.0))
def test_knee_damper_stays_passive_and_continuous(v, knee, ratio):
    model = quarter_car(P, _knee(knee, ratio))
    f = _strut_force(model, np.array([v, knee * (1 - 1e-9), knee * (1 + 1e-9)]))
    assert f[0] * v >= 0.0  # a tension-positive damper force pulls against extension: power absorbed
    assert abs(f[1] - f[2]) < 1e-6 * (1 + 1500.0 * knee)


@pytest.mark.parametrize("field,value", [("knee_velocity", 0.0), ("knee_velocity", -0.1),
                                         ("high_speed_ratio", -0.5), ("knee_velocity", float("nan"))])
def test_invalid_knee_names_the_field(field, value):
    kwargs = {"knee_velocity": 0.1, "high_speed_ratio": 0.5} | {field: value}
    with pytest.raises(ValueError, match=field):
        DamperKnee(**kwargs)
