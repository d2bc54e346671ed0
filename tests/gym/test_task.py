"""The task module: its quadratic objective is the reward the env pays, its ramps and rules."""

import math

import gymnasium as gym
import numpy as np
import pytest

import suspension_gym  # noqa: F401  (registers the ids)
from suspension_gym.envs.gym.task import QUADRATIC_TERMS, LinearProblem, QuadraticObjective
from suspension_gym.envs.roads import ISO8608_CLASSES


@pytest.mark.parametrize("env_id", ["suspension_gym/QuarterCar-v0", "suspension_gym/HalfCar-v0"])
def test_quadratic_objective_is_the_reward_paid(env_id):
    env = gym.make(env_id)
    task = env.unwrapped.task
    obj = task.quadratic_objective()
    assert isinstance(obj, QuadraticObjective) and all(w > 0 for w in obj.outputs.values())
    assert set(obj.outputs) <= set(task.system.outputs)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(20):
        _, _, _, _, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        paid = -sum(info[f"reward_{t}"] for t in QUADRATIC_TERMS)
        # info holds each recorded signal as a scalar (quarter car) or by corner name
        cost = sum(w * float(np.asarray(info[name])) ** 2 for name, w in obj.outputs.items())
        assert cost == pytest.approx(paid, rel=1e-9, abs=1e-15)


def test_quadratic_weights_follow_the_reward_config():
    env = gym.make("suspension_gym/QuarterCar-v0", reward={"comfort": 2.0, "road_holding": 0.0,
                                                           "comfort_ref": 0.5, "effort": 0.3})
    task = env.unwrapped.task
    obj = task.quadratic_objective()
    assert obj.outputs["body_acc_w"] == pytest.approx(2.0 / 0.5 ** 2)
    assert "tire_load_ratio" not in obj.outputs  # weight 0 is left out
    assert obj.outputs["actuator_force"] == pytest.approx(0.3 / task.effort_scale ** 2)
    assert task.effort_scale == env.unwrapped.options.actuator.max_force


def test_travel_ramp_is_zero_at_the_margin_and_one_at_the_limit():
    env = gym.make("suspension_gym/QuarterCar-v0", termination={"travel_limit": 0.08, "rebound_limit": 0.1},
                   reward={"travel_margin": 0.25})
    task = env.unwrapped.task
    assert task.travel_limits == (0.08, 0.1)
    (s_reb, o_reb), (s_comp, o_comp) = task.travel_ramps()
    assert s_reb * 0.75 * 0.1 + o_reb == pytest.approx(0.0, abs=1e-12)
    assert s_reb * 0.1 + o_reb == pytest.approx(1.0)
    assert s_comp * -0.75 * 0.08 + o_comp == pytest.approx(0.0, abs=1e-12)
    assert s_comp * -0.08 + o_comp == pytest.approx(1.0)


def test_end_rules_and_penalties():
    task = gym.make("suspension_gym/QuarterCar-v0",
                    termination={"liftoff": "penalize", "liftoff_penalty": 2.0,
                                 "termination_penalty": 3.0}).unwrapped.task
    zero, false = np.zeros(2), np.zeros(2, dtype=bool)
    remaining = np.array([10, 4])
    terminated, pen = task.end(np.array([True, False]), np.array([False, True]), remaining, zero, false)
    assert terminated.tolist() == [True, False]
    assert pen["termination"].tolist() == [-30.0, 0.0]
    assert pen["liftoff"].tolist() == [0.0, -2.0]
    stops = gym.make("suspension_gym/QuarterCar-v0", termination={"liftoff": "terminate"}).unwrapped.task
    terminated, pen = stops.end(np.array([False, False]), np.array([False, True]), remaining, zero, false)
    assert terminated.tolist() == [False, True] and pen["liftoff"] is zero


def test_linear_problem_documents_inputs_and_road_intensity():
    env = gym.make("suspension_gym/HalfCar-v0")
    task = env.unwrapped.task
    prob = task.problem
    assert isinstance(prob, LinearProblem) and prob.objective == task.quadratic_objective()
    assert prob.road_inputs == ("road_front", "road_rear")
    assert prob.road_offsets[0] == 0.0 and prob.road_offsets[1] < 0.0
    assert prob.dt == env.unwrapped.options.dt and prob.max_force == env.unwrapped.options.actuator.max_force
    nr = len(prob.road_inputs)
    assert prob.system.inputs[:nr] == prob.road_inputs
    assert all(n.endswith("_rate") for n in prob.system.inputs[nr:2 * nr])
    q = prob.road_velocity_intensity("C", 20.0)
    assert q == pytest.approx(2 * math.pi ** 2 * ISO8608_CLASSES["C"] * 0.1 ** 2 * 20.0)
    with pytest.raises(ValueError, match="ISO 8608 class"):
        prob.road_velocity_intensity("Z", 20.0)


def test_linear_system_of_other_parameters():
    env = gym.make("suspension_gym/QuarterCar-v0")
    task = env.unwrapped.task
    params = env.unwrapped.core.asm.vehicle.params
    assert task.linear_system() is task.system
    soft = task.linear_system(params.replace(damping=0.5 * params.damping))
    assert soft.states == task.system.states and soft.outputs == task.system.outputs
    assert not np.allclose(soft.A, task.system.A)
