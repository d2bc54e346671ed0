"""The single environment's contract: spaces, keywords, actions, rewards, episode ends."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded

from suspension_gym.envs.gym.config import OPTION_NAMES
from suspension_gym.envs.gym.half_car import HalfCarEnv
from suspension_gym.envs.gym.quarter_car import InWheelQuarterCarEnv, QuarterCarEnv
from suspension_gym.envs.physics.params import GRAVITY

QC, HC = "suspension_gym/QuarterCar-v0", "suspension_gym/HalfCar-v0"
TERMS = ("comfort", "road_holding", "effort", "travel", "liftoff", "termination")


def run(env, actions, seed=0):
    env.reset(seed=seed)
    out = []
    for a in actions:
        out.append(env.step(np.asarray(a, dtype=np.float32)))
        if out[-1][2] or out[-1][3]:
            break
    return out


@pytest.mark.parametrize("cls, n_act, n_obs", [(QuarterCarEnv, 1, 4), (InWheelQuarterCarEnv, 1, 4),
                                               (HalfCarEnv, 2, 10)])
def test_spaces_and_return_types(cls, n_act, n_obs):
    env = cls(episode_length=0.2)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (n_act,), np.float32)
    assert env.observation_space.shape == (n_obs,) and env.observation_space.dtype == np.float32
    assert np.all(np.isfinite(env.observation_space.low)) and np.all(np.isfinite(env.observation_space.high))
    assert len(env.observation_names) == len(env.observation_units) == n_obs
    obs, info = env.reset(seed=3)
    assert obs in env.observation_space and isinstance(info["speed"], float)
    for step in run(env, [env.action_space.sample() for _ in range(30)], seed=3):
        obs, reward, terminated, truncated, info = step
        assert obs.dtype == np.float32 and obs in env.observation_space
        assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
        assert reward == pytest.approx(sum(info[f"reward_{t}"] for t in TERMS), rel=1e-12, abs=1e-12)
        assert all(info[f"reward_{t}"] <= 0.0 for t in TERMS)


def test_unknown_keyword_lists_the_valid_ones():
    with pytest.raises(ValueError, match="valid keywords") as err:
        QuarterCarEnv(episode_lenght=5.0)
    assert all(name in str(err.value) for name in OPTION_NAMES)
    with pytest.raises(ValueError, match=r"valid: \[.*'comfort'"):
        QuarterCarEnv(reward={"comfrt": 1.0})
    with pytest.raises(ValueError, match="valid"):
        gym.make(QC, actuator={"kind": "force"})


@pytest.mark.parametrize("kwargs, match", [
    ({"dt": -0.01}, "dt"), ({"episode_length": 0.015}, "whole number"), ({"actuator": "turbo"}, "preset"),
    ({"road": "Z"}, "iso_classes"), ({"road": {"speed": (20, 10)}}, "speed"),
    ({"observations": ["nope"]}, "unknown signal"), ({"sensor_noise": {"nope": 1.0}}, "sensor_noise"),
    ({"sensor_delay": 0.015}, "sensor_delay"), ({"preview": (-1.0,)}, "preview"),
    ({"domain_randomization": {"nope": (1, 2)}}, "unknown parameter"),
    ({"domain_randomization": {"bump_stop.stiffness": (1, 2)}}, "active effect"),
    ({"termination": {"travel": "explode"}}, "terminate"), ({"reward": {"comfort": -1}}, "non-negative"),
    ({"vehicle": "no_such_car"}, "unknown vehicle"), ({"effects": {"warp_drive": {}}}, "unknown effect"),
    ({"actuator": "semi_active", "effects": {"damper_asymmetry": {"rebound_damping": 1.0,
                                                                  "compression_damping": 1.0}}}, "semi"),
])
def test_invalid_values_raise_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        QuarterCarEnv(**kwargs)


def test_non_finite_actions_raise_and_leave_the_state_alone():
    env, twin = QuarterCarEnv(), QuarterCarEnv()
    env.reset(seed=1)
    twin.reset(seed=1)
    for bad in ([np.nan], [np.inf], [-np.inf]):
        with pytest.raises(ValueError, match="finite"):
            env.step(np.array(bad, dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(2, dtype=np.float32))
    a = np.array([0.3], dtype=np.float32)
    assert np.array_equal(env.step(a)[0], twin.step(a)[0])


def test_out_of_range_actions_are_clipped_and_counted():
    env, twin = HalfCarEnv(), HalfCarEnv()
    env.reset(seed=2)
    twin.reset(seed=2)
    obs, _, _, _, info = env.step(np.array([3.0, -0.5], dtype=np.float32))
    obs_twin, _, _, _, info_twin = twin.step(np.array([1.0, -0.5], dtype=np.float32))
    assert info["action_clipped"] == 1 and info_twin["action_clipped"] == 0
    assert np.array_equal(obs, obs_twin)
    assert info["actuator_force_front"] == pytest.approx(2000.0)


def test_truncation_at_episode_length_with_metrics():
    env = QuarterCarEnv(episode_length=0.3)
    steps = run(env, [[0.0]] * 100)
    assert len(steps) == 30
    assert all(not s[3] and "episode_metrics" not in s[4] for s in steps[:-1])
    *_, terminated, truncated, info = steps[-1]
    assert truncated and not terminated
    m = info["episode_metrics"]
    assert m["episode_steps"] == 30 and m["actuator_energy"] == 0.0 and m["a_w_rms"] > 0
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(1, dtype=np.float32))


def test_travel_limit_terminates_with_a_penalty_for_the_remaining_steps():
    env = QuarterCarEnv(episode_length=2.0, termination={"travel_limit": 0.005, "termination_penalty": 3.0})
    steps = run(env, [[1.0]] * 200)
    *_, terminated, truncated, info = steps[-1]
    assert terminated and not truncated and len(steps) < 200
    assert abs(info["susp_defl"]) > 0.005
    assert info["reward_termination"] == pytest.approx(-3.0 * (200 - len(steps)))
    assert info["episode_metrics"]["max_travel"] > 0.005
    penalized = QuarterCarEnv(episode_length=2.0, termination={"travel_limit": 0.005, "travel": "penalize"})
    steps = run(penalized, [[1.0]] * 200)
    assert len(steps) == 200 and not any(s[2] for s in steps)
    assert min(s[4]["reward_travel"] for s in steps) < -1.0  # past the stop the ramp exceeds 1


def test_tyre_liftoff_terminates_or_is_penalized():
    rough = {"iso_classes": "D", "speed": 30.0, "obstacle_probability": 0.0}
    env = QuarterCarEnv(road=rough, termination={"liftoff": "terminate", "travel_limit": 1.0})
    steps = run(env, [[0.0]] * 1000)
    assert steps[-1][2] and steps[-1][4]["tire_load_ratio"] <= -1.0
    env = QuarterCarEnv(road=rough, termination={"travel_limit": 1.0, "liftoff_penalty": 2.5})
    steps = run(env, [[0.0]] * 1000)
    lifted = [s[4] for s in steps if s[4]["tire_load_ratio"] <= -1.0]
    assert lifted and all(i["reward_liftoff"] == -2.5 for i in lifted)
    assert not any(s[2] for s in steps)
    assert all(s[4]["reward_liftoff"] == 0.0 for s in steps if s[4]["tire_load_ratio"] > -1.0 + 1e-9)


def test_semi_active_damper_is_dissipative_within_its_range():
    env = QuarterCarEnv(actuator={"type": "semi_active", "min_damping": 300.0, "max_damping": 5000.0})
    assert env.core.asm.vehicle.params.damping == 0.0  # the damper *is* the actuator
    env.reset(seed=4)
    rng = np.random.default_rng(0)
    v_prev = 0.0
    for _ in range(200):
        a = rng.uniform(-1, 1, 1).astype(np.float32)
        *_, info = env.step(a)
        c = 300.0 + (float(a[0]) + 1.0) / 2.0 * 4700.0
        assert info["actuator_force"] == pytest.approx(-c * v_prev, rel=1e-9, abs=1e-9)
        assert info["actuator_force"] * v_prev <= 0.0
        v_prev = info["susp_vel"]


def test_preview_is_the_road_ahead_relative_to_the_wheel():
    env = QuarterCarEnv(preview=(0.5, 2.0), road={"obstacle_probability": 1.0})
    obs, _ = env.reset(seed=5)
    ep = env.episode_road()
    assert env.observation_names[-2:] == ("preview_0.5m", "preview_2m")
    for k in range(60):
        x = ep.start + ep.speed * k * env.options.dt
        expect = ep.road.elevation(np.array([x + 0.5, x + 2.0])) - ep.road.elevation(np.array([x]))
        np.testing.assert_allclose(obs[-2:], expect, atol=2e-6)  # float32 observations
        obs, *_ = env.step(np.zeros(1, dtype=np.float32))


def test_sensor_delay_and_noise():
    plain, delayed = QuarterCarEnv(), QuarterCarEnv(sensor_delay=0.03)
    first, _ = plain.reset(seed=6)
    assert np.array_equal(delayed.reset(seed=6)[0], first)
    clean = [plain.step(np.zeros(1, np.float32))[0] for _ in range(10)]
    late = [delayed.step(np.zeros(1, np.float32))[0] for _ in range(10)]
    assert all(np.array_equal(late[k], first) for k in range(3))
    assert all(np.array_equal(late[k], clean[k - 3]) for k in range(3, 10))
    noisy = QuarterCarEnv(sensor_noise={"body_acc": 0.5})
    noisy.reset(seed=6)
    diff = np.array([noisy.step(np.zeros(1, np.float32))[0] - clean[k] for k in range(10)])
    assert np.all(diff[:, 1:] == 0.0) and 0.05 < diff[:, 0].std() < 2.0
    again = QuarterCarEnv(sensor_noise={"body_acc": 0.5})
    again.reset(seed=6)
    assert np.array_equal(again.step(np.zeros(1, np.float32))[0] - clean[0], diff[0])


def test_full_state_and_custom_observations():
    env = HalfCarEnv(full_state=True, observations=["speed", "road_front", "pitch", "seat_acc_rear_w"])
    names = env.observation_names
    assert names[:4] == ("speed", "road_front", "pitch", "seat_acc_rear_w")
    assert "x_body" in names and "x_seat_acc_front_w_filter_7" in names and "road_rear" in names
    assert env.observation_units[:4] == ("speed", "m", "rad", "m/s^2")
    obs, info = env.reset(seed=7)
    assert obs[0] == pytest.approx(info["speed"])
    obs, *_ = env.step(np.zeros(2, np.float32))
    nx = env.core.layout.nx
    np.testing.assert_allclose(obs[4:4 + nx], env.core.plant.out[:nx, 0], rtol=1e-6, atol=1e-7)


def test_domain_randomization_draws_within_the_ranges():
    env = QuarterCarEnv(domain_randomization={"sprung_mass": (150.0, 250.0), "tire_stiffness": (2e5, 3e5)})
    masses = set()
    for seed in range(5):
        env.reset(seed=seed)
        load = float(env.core.static_loads[0, 0])
        masses.add(round(load / GRAVITY - 36.35, 9))
    assert len(masses) == 5 and all(150.0 <= m <= 250.0 for m in masses)


def test_lagged_actuator_and_nonlinear_effects_use_the_simulator():
    lagged = QuarterCarEnv(actuator={"time_constant": 0.05, "delay": 0.002})
    assert not lagged.core.asm.fast and lagged.core.asm.vehicle.effects.actuator_lag.delay == 0.002
    lagged.reset(seed=0)
    forces = [lagged.step(np.ones(1, np.float32))[4]["actuator_force"] for _ in range(30)]
    assert 0 < forces[0] < forces[10] < forces[29] < 1500.0  # first-order rise towards 1500 N
    stops = QuarterCarEnv(effects={"bump_stop": {"clearance": 0.02, "stiffness": 2e5}})
    assert not stops.core.asm.fast and stops.core.asm.travel_limits == (0.02, 0.02)
