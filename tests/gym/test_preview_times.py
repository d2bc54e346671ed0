"""``preview_times``: the road a fixed time ahead, at each episode's own speed."""

import numpy as np
import pytest

from suspension_gym.envs.gym.quarter_car import QuarterCarEnv


def test_preview_times_are_the_road_speed_times_t_ahead():
    env = QuarterCarEnv(preview=(1.0,), preview_times=(0.01, 0.25), road={"obstacle_probability": 1.0})
    assert env.observation_names[-3:] == ("preview_1m", "preview_0.01s", "preview_0.25s")
    for seed in (5, 6):  # two episodes, two speeds
        obs, _ = env.reset(seed=seed)
        ep = env.episode_road()
        for k in range(40):
            x = ep.start + ep.speed * k * env.options.dt
            ahead = np.array([x + 1.0, x + ep.speed * 0.01, x + ep.speed * 0.25])
            expect = ep.road.elevation(ahead) - ep.road.elevation(np.array([x]))
            np.testing.assert_allclose(obs[-3:], expect, atol=1e-6)
            obs, *_ = env.step(env.action_space.sample())


@pytest.mark.parametrize("bad", [(0.0,), (-0.1,), (6.0,), (float("nan"),)])
def test_bad_preview_times(bad):
    with pytest.raises(ValueError, match="preview_times"):
        QuarterCarEnv(preview_times=bad)


def _previews(seed: int, steps: int, **kwargs) -> np.ndarray:
    env = QuarterCarEnv(preview_times=(0.01, 0.1, 0.25), **kwargs)
    obs, _ = env.reset(seed=seed)
    rows = [obs[-3:]]
    for _ in range(steps):
        obs, *_ = env.step(np.zeros(1, dtype=np.float32))
        rows.append(obs[-3:])
    return np.array(rows)


def test_preview_latency_delays_the_preview_only():
    ideal = _previews(7, 30)
    late = _previews(7, 30, preview_sensor={"latency": 0.03})
    np.testing.assert_array_equal(late[3:], ideal[:-3])  # three steps old
    np.testing.assert_array_equal(late[:3], np.repeat(ideal[:1], 3, axis=0))  # the first, held
    env = QuarterCarEnv(preview_times=(0.1,), preview_sensor={"latency": 0.03})
    ref = QuarterCarEnv(preview_times=(0.1,))
    a, _ = env.reset(seed=1)
    b, _ = ref.reset(seed=1)
    for _ in range(5):
        a, *_ = env.step(np.zeros(1, dtype=np.float32))
        b, *_ = ref.step(np.zeros(1, dtype=np.float32))
    np.testing.assert_array_equal(a[:-1], b[:-1])  # the other sensors are not delayed


def test_preview_distance_error_shifts_the_measured_points():
    env = QuarterCarEnv(preview_times=(0.05,), preview_sensor={"distance_error": 0.3})
    obs, _ = env.reset(seed=2)
    ep = env.episode_road()
    for k in range(20):
        x = ep.start + ep.speed * k * env.options.dt
        expect = ep.road.elevation(np.array([x + ep.speed * 0.05 + 0.3])) - ep.road.elevation(np.array([x]))
        np.testing.assert_allclose(obs[-1:], expect, atol=1e-6)
        obs, *_ = env.step(np.zeros(1, dtype=np.float32))


def test_preview_height_noise_is_white_with_the_set_std():
    ideal = _previews(3, 400)
    noisy = _previews(3, 400, preview_sensor={"height_noise": 0.002})
    err = noisy - ideal
    assert np.std(err) == pytest.approx(0.002, rel=0.1)
    assert abs(np.corrcoef(err[1:, 1], err[:-1, 1])[0, 1]) < 0.15


@pytest.mark.parametrize("bad", [{"latency": 0.015}, {"height_noise": -1.0}, {"distance_error": -5.0},
                                 {"typo": 1.0}])
def test_bad_preview_sensor(bad):
    with pytest.raises(ValueError, match="preview_sensor"):
        QuarterCarEnv(preview_times=(0.1,), preview_sensor=bad)


def test_registered_preview_task_passes_the_checkers():
    import warnings

    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    import suspension_gym  # noqa: F401  (registers the ids)

    env = gym.make("suspension_gym/QuarterCarPreview-v0")
    core = env.unwrapped.core
    assert core.options.preview_times[-1] == 0.25 and len(core.options.preview_times) == 25
    assert core.options.preview_sensor.latency == 0.02 and core.options.preview_sensor.height_noise == 0.002
    assert env.unwrapped.observation_names[-1] == "preview_0.25s"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)  # -v1 exists
        check_env(gym.make("suspension_gym/QuarterCarPreview-v0").unwrapped)
    ideal = gym.make("suspension_gym/QuarterCarPreview-v0", preview_sensor={}).unwrapped
    assert ideal.core.options.preview_sensor.latency == 0.0  # the user's keyword wins
