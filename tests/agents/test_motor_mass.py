"""The in-wheel motor benchmark: its three cars, its rows and its recovery shares."""

import dataclasses
import json

import numpy as np
import pytest

from suspension_gym.agents import motor_mass
from suspension_gym.agents.benchmarks import _test_seeds
from suspension_gym.agents.policy import passive_policy
from suspension_gym.agents.rollout import rollout
from suspension_gym.envs.config import load_vehicle


@pytest.fixture(scope="module")
def passive_rows():
    return motor_mass.evaluate(n_test=4, policies=("passive",))


def test_conventional_car_is_the_shipped_table_1_car():
    # Derived from the in-wheel vehicle by dropping the motor: must be seed 003's Table 1 car.
    env_id, vehicle = motor_mass.cars()["conventional"]
    assert env_id == motor_mass.QUARTER
    assert vehicle == load_vehicle("carsim_class_a_quarter_car").params
    assert motor_mass.cars()["rigid"][1].unsprung_mass == pytest.approx(25.0 + 11.35 + 17.6)


def test_tyre_force_is_the_ratio_times_the_whole_weight(passive_rows):
    g = 9.80665
    assert motor_mass.static_tire_load(motor_mass.SOURCE) == pytest.approx((25.0 + 17.6 + 11.35 + 187.5) * g)
    row = passive_rows["episodes"]["mounted"]["passive"]
    np.testing.assert_allclose(row[motor_mass.TYRE_FORCE],
                               np.multiply(row["tire_load_ratio_rms"], 241.45 * g), rtol=1e-9)


def test_conventional_row_equals_a_direct_simulation_of_the_default_env(passive_rows):
    direct = rollout("suspension_gym/QuarterCar-v0", passive_policy(), _test_seeds(4))
    row = passive_rows["episodes"]["conventional"]["passive"]
    np.testing.assert_allclose(row["a_w_rms"], direct.metrics["a_w_rms"], rtol=1e-12)
    np.testing.assert_allclose(row["tire_load_ratio_rms"], direct.metrics["tire_load_ratio_rms"], rtol=1e-12)
    # The conventional car's own normalisers: its reward is the default env's reward.
    np.testing.assert_allclose(row["reward"], direct.reward, rtol=1e-12)


def test_rigid_motor_raises_the_passive_tyre_load_and_a_w(passive_rows):
    cost = passive_rows["cost"]["rigid"]["passive"]
    for m in ("a_w_rms", "tire_load_ratio_rms"):
        assert cost[m]["change"]["ci_low"] > 0, m


def test_rigid_car_is_the_in_wheel_model_with_rigid_mounts(passive_rows):
    # Independent check of the rigid car: the 10-state in-wheel model with mounts 10^4 times
    # stiffer must ride like the 2-DOF car with the motor added to the unsprung mass.
    p = load_vehicle(motor_mass.SOURCE).params
    stiff = {m: dataclasses.replace(getattr(p, m), E0=1e4 * getattr(p, m).E0)
             for m in ("lower_mount", "upper_mount")}
    kw = {"vehicle": dataclasses.replace(p, **stiff), "reward": passive_rows["reward_refs"]}
    res = rollout(motor_mass.IN_WHEEL, passive_policy(), _test_seeds(4), kw)
    row = passive_rows["episodes"]["rigid"]["passive"]
    np.testing.assert_allclose(res.metrics["a_w_rms"], row["a_w_rms"], rtol=2e-3)
    np.testing.assert_allclose(res.metrics["tire_load_ratio_rms"], row["tire_load_ratio_rms"], rtol=2e-3)


def test_recovery_share_and_its_absence():
    def car(a_w, tyre):
        return {"a_w_rms": [a_w, a_w], "tire_load_ratio_rms": [tyre, tyre],
                motor_mass.TYRE_FORCE: [2000 * tyre, 2000 * tyre]}

    ep = {"conventional": {"passive": car(1.0, 0.2), "lqr": car(0.9, 0.2)},
          "rigid": {"passive": car(1.2, 0.1), "lqr": car(1.05, 0.1)}}
    cost = motor_mass.motor_cost(ep)["rigid"]
    assert cost["lqr"]["a_w_rms"]["recovered"] == pytest.approx(0.75)
    assert cost["passive"]["a_w_rms"]["change"]["relative"] == pytest.approx(0.2)
    # Against the conventional car with the same controller: 1.05 vs 0.9.
    assert cost["lqr"]["a_w_rms"]["same_policy_change"]["relative"] == pytest.approx(0.15 / 0.9)
    # The motor made the tyre load better here: nothing to recover.
    assert cost["lqr"]["tire_load_ratio_rms"]["recovered"] is None


def test_command_writes_table_json_and_chart(tmp_path, capsys):
    assert motor_mass.main(["--test-episodes", "2", "--policies", "passive,lqr", "--out", str(tmp_path)]) == 0
    assert "| mounted | lqr |" in capsys.readouterr().out
    data = json.loads((tmp_path / "motor_mass.json").read_text())
    assert set(data["cars"]) == set(motor_mass.CARS)
    assert (tmp_path / "motor_mass.png").stat().st_size > 0 and (tmp_path / "motor_mass.md").is_file()


def test_unknown_policy_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        motor_mass.main(["--policies", "passive,telepathy"])
    assert exc.value.code == 2 and "telepathy" in capsys.readouterr().err
