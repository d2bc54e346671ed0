"""The preview filter (agents/preview_fusion.py): exact Kalman posterior, the env's own sensor,
the training wrapper and the agents' observation head."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from suspension_gym.agents.envtools import make_env
from suspension_gym.agents.preview_fusion import (
    FusedPreviewPolicy,
    PreviewFusion,
    check_observation,
    fusion_for_env,
    kalman_gains,
)
from suspension_gym.agents.training import TEST_SEED

ENV = "suspension_gym/QuarterCarPreview-v0"
COMFORT = {"reward": {"road_holding": 0.1, "effort": 0.3}}


def _env(n, **kw):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        return make_env(ENV, n, **kw)


def _posterior_by_least_squares(ys, n, sigma, var):
    """Posterior mean of every road increment given all measurements, from one stacked
    linear-Gaussian model (no recursion): the reference the filter must equal."""
    steps = len(ys)
    total = n + steps - 1  # increments d_1 .. d_{n + steps - 1}
    rows, obs = [], []
    for t, y in enumerate(ys):  # measurement t: sums of d_{t+1} .. d_{t+k}
        for k in range(1, n + 1):
            row = np.zeros(total)
            row[t:t + k] = 1.0
            rows.append(row)
            obs.append(y[k - 1])
    A, b = np.array(rows), np.array(obs)
    info = A.T @ A / sigma ** 2 + np.eye(total) / var
    mean = np.linalg.solve(info, A.T @ b / sigma ** 2)
    return mean[steps - 1:]  # the window of the last measurement


def test_the_filter_is_the_exact_posterior_of_all_readings_so_far():
    rng = np.random.default_rng(3)
    n, sigma, var, lag = 6, 0.002, 2e-5, 0
    d = rng.normal(0.0, np.sqrt(var), n + 12)
    ys = [np.cumsum(d[t:t + n]) + rng.normal(0.0, sigma, n) for t in range(13)]
    f = PreviewFusion(np.arange(n), sigma, var, lag)
    f.reset(ys[0][None])
    for t in range(1, 13):
        out = f(ys[t][None])
        np.testing.assert_allclose(f.d[0], _posterior_by_least_squares(ys[:t + 1], n, sigma, var),
                                   rtol=1e-8, atol=1e-12)
        np.testing.assert_allclose(out[0], np.cumsum(f.d[0]), rtol=1e-6)


def test_the_gains_converge_and_a_late_sensor_holds_its_first_reading():
    gains = kalman_gains(25, 0.002, 2e-5)
    assert 10 < len(gains) < 400
    np.testing.assert_allclose(gains[-1], gains[-2], atol=1e-9)
    f = PreviewFusion(np.arange(3), 0.002, 2e-5, latency_steps=2)
    first = f.reset(np.array([[0.01, 0.02, 0.03]]))
    other = np.array([[0.5, 0.5, 0.5]])
    for _ in range(2):  # the env repeats its first measurement for the latency's L steps
        np.testing.assert_array_equal(f(other), first)
    assert not np.allclose(f(other), first)  # step L + 1: a new measurement
    with pytest.raises(ValueError, match="sigma"):
        kalman_gains(3, 0.0, 1e-5)
    with pytest.raises(ValueError, match="observation must be one of"):
        check_observation("stacked")


def test_on_the_env_sensor_it_halves_the_preview_error():
    """Same seeds, same roads: the noisy sensor's preview filtered against the same sensor
    without height noise (its latency and distance error kept: those are not noise)."""
    n, steps = 8, 300
    noisy, clean = _env(n, **COMFORT), _env(n, **COMFORT, preview_sensor={"distance_error": 0.05,
                                                                       "latency": 0.02})
    fusion = fusion_for_env(noisy)
    idx = fusion.index
    o_noisy, _ = noisy.reset(seed=TEST_SEED)
    o_clean, _ = clean.reset(seed=TEST_SEED)
    fused = fusion.reset(o_noisy)
    raw_err, fused_err = [], []
    zero = np.zeros((n, 1), dtype=np.float32)
    for t in range(steps):
        o_noisy, *_ = noisy.step(zero)
        o_clean, *_ = clean.step(zero)
        fused = fusion(o_noisy)
        if t > 30:
            raw_err.append(o_noisy[:, idx] - o_clean[:, idx])
            fused_err.append(fused[:, idx] - o_clean[:, idx])
    raw, fz = (np.sqrt(np.mean(np.square(e), axis=(0, 1))) for e in (raw_err, fused_err))
    np.testing.assert_allclose(raw, 0.002, rtol=0.1)  # the sensor's 2 mm
    assert np.all(fz[:10] < 0.4 * raw[:10])  # the near road, read ~15-25 times
    assert np.all(fz < raw)
    assert fusion_for_env(_env(1, preview_sensor={})) is None  # an ideal sensor: nothing to fuse


def test_the_fused_preview_lqr_beats_the_raw_one_on_the_noisy_sensor():
    from suspension_gym.agents.preview import LQRPreviewPolicy
    from suspension_gym.agents.rollout import rollout

    seeds = list(range(TEST_SEED, TEST_SEED + 6))
    raw = rollout(ENV, LQRPreviewPolicy(), seeds, COMFORT)
    fused = rollout(ENV, FusedPreviewPolicy(), seeds, COMFORT)
    assert np.all(fused.reward > raw.reward)
    assert np.mean(fused.metrics["a_w_rms"]) < 0.9 * np.mean(raw.metrics["a_w_rms"])


def test_the_training_wrapper_restarts_a_row_at_its_auto_reset():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import VecEnvWrapper

    from suspension_gym.agents.preview_fusion import observation_filter, wrap_vec_env_observation
    from suspension_gym.agents.training import make_vec_env

    class Tap(VecEnvWrapper):  # the raw observations the wrapper is given
        def reset(self):
            self.obs = self.venv.reset()
            return self.obs

        def step_wait(self):
            obs, rew, dones, infos = self.venv.step_wait()
            self.obs = obs.copy()
            self.last = [np.array(i["terminal_observation"]) if d else None for d, i in zip(dones, infos)]
            return obs, rew, dones, infos

    raw = make_vec_env(ENV, 2, {**COMFORT, "full_state": True, "episode_length": 0.2}, seed=1)
    assert wrap_vec_env_observation(raw, None) is raw
    tap = Tap(raw)
    venv = wrap_vec_env_observation(tap, "fused_preview")
    ref = observation_filter("fused_preview", raw)  # a second filter fed the same raw readings
    obs = venv.reset()
    np.testing.assert_allclose(obs, ref.reset(tap.obs), rtol=1e-6)
    for _ in range(20):  # 0.2 s episodes: the auto-reset comes at step 20
        obs, _, dones, infos = venv.step(np.zeros((2, 1), dtype=np.float32))
        expected = ref(np.array([t if t is not None else o for t, o in zip(tap.last, tap.obs)]))
        if not dones.any():
            np.testing.assert_allclose(obs, expected, rtol=1e-6, atol=1e-9)
    assert dones.all()
    for i in range(2):  # the ended episode's last reading, filtered as its last
        np.testing.assert_allclose(infos[i]["terminal_observation"], expected[i], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(obs, ref.reset(tap.obs), rtol=1e-6)  # the new episode: a restart
    assert not np.allclose(obs[:, ref.index], expected[:, ref.index])
