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
    first_reading, other = np.array([[0.01, 0.03, 0.06]]), np.array([[0.5, 0.5, 0.5]])
    f = PreviewFusion(np.arange(3), 0.002, 2e-5, latency_steps=2, align=False)
    first = f.reset(first_reading)
    for _ in range(2):  # the env repeats its first measurement for the latency's L steps
        np.testing.assert_array_equal(f(other), first)
    assert not np.allclose(f(other), first)  # step L + 1: a new measurement
    # Realigned, the same estimate moves one element per step towards the wheel, the far end
    # holding the last estimated height.
    g = PreviewFusion(np.arange(3), 0.002, 2e-5, latency_steps=2)
    np.testing.assert_array_equal(g.reset(first_reading), first)
    c = first[0]
    np.testing.assert_allclose(g(other)[0], [c[1] - c[0], c[2] - c[0], c[2] - c[0]], rtol=1e-6)
    np.testing.assert_allclose(g(other)[0], [c[2] - c[1]] * 3, rtol=1e-6)
    with pytest.raises(ValueError, match="sigma"):
        kalman_gains(3, -1.0, 1e-5)
    with pytest.raises(ValueError, match="observation must be one of"):
        check_observation("stacked")


def _run_pair(noisy, clean, n, steps=300, skip=30):
    fusion = fusion_for_env(noisy)
    o_noisy, _ = noisy.reset(seed=TEST_SEED)
    o_clean, _ = clean.reset(seed=TEST_SEED)
    fusion.reset(o_noisy)
    zero = np.zeros((n, 1), dtype=np.float32)
    rows = []
    for t in range(steps):
        o_noisy, *_ = noisy.step(zero)
        o_clean, *_ = clean.step(zero)
        fused = fusion(o_noisy)
        if t >= skip:
            rows.append((o_noisy, o_clean, fused))
    return fusion, [np.array(x) for x in zip(*rows)]


def test_without_noise_it_realigns_a_late_preview_exactly():
    """The 20 ms late preview, realigned, is the current one: the same road read by a sensor
    without latency (same seeds, same roads), the last two elements beyond what it saw."""
    n = 4
    fusion, (raw, clean, fused) = _run_pair(_env(n, preview_sensor={"latency": 0.02}),
                                            _env(n, preview_sensor={}), n, steps=60, skip=2)
    idx = fusion.index
    assert fusion.lag == 2 and not np.allclose(raw[..., idx], clean[..., idx], atol=1e-4)
    np.testing.assert_allclose(fused[..., idx[:-2]], clean[..., idx[:-2]], atol=2e-6)
    np.testing.assert_array_equal(fused[..., idx[-1]], fused[..., idx[-3]])
    assert fusion_for_env(_env(1, preview_sensor={})) is None  # an ideal sensor: nothing to do


def test_on_the_env_sensor_it_cuts_the_preview_error():
    """The default sensor's preview filtered and realigned against a sensor without noise and
    latency (same distance error, same seeds, same roads), and the raw preview realigned as
    lqr-preview does (p_{L+j} - p_L): the noise of the near road, read ~20 times, mostly gone."""
    n = 8
    fusion, (raw, clean, fused) = _run_pair(_env(n, **COMFORT),
                                            _env(n, **COMFORT, preview_sensor={"distance_error": 0.05}), n)
    idx, lag = fusion.index, fusion.lag
    near = idx[:-lag]
    truth = clean[..., near]
    raw_err = (raw[..., idx[lag:]] - raw[..., idx[lag - 1:lag]]) - truth
    rms = [np.sqrt(np.mean(np.square(e), axis=(0, 1))) for e in (raw_err, fused[..., near] - truth)]
    np.testing.assert_allclose(rms[0], 0.002 * np.sqrt(2), rtol=0.15)  # two readings of 2 mm noise
    assert np.all(rms[1][:10] < 0.3 * rms[0][:10])
    assert np.all(rms[1] < rms[0])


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


SHORT = {"full_state": True, "preview_times": tuple(round(0.01 * k, 2) for k in range(1, 7)),
         "preview_sensor": {"height_noise": 0.002, "latency": 0.02}, "episode_length": 1.0}


def test_the_fused_residual_agent_is_fused_preview_in_training_and_after_loading(tmp_path):
    pytest.importorskip("stable_baselines3")
    from suspension_gym.agents.catalog import task_kwargs
    from suspension_gym.agents.learned import load_agent
    from suspension_gym.agents.preview import LQRPreviewPolicy
    from suspension_gym.agents.rollout import rollout
    from suspension_gym.agents.training import Trainer, resolve_config

    hp = resolve_config("sac", ENV, key="QuarterCarPreview-v0-comfort-fused-residual",
                        overrides={"n_timesteps": 200, "n_envs": 2})
    assert hp["action"] == "fused_preview_residual" and hp["observation"] == "fused_preview"
    hp["env_kwargs"] = {**hp["env_kwargs"], **SHORT}  # a short preview: a fast design
    hp.update({"eval_freq": 0, "checkpoint_freq": 0, "learning_starts": 100, "buffer_size": 1000,
               "batch_size": 32})
    with pytest.raises(ValueError, match="needs observation: fused_preview"):
        Trainer("sac", {**hp, "observation": "raw"}, tmp_path / "bad", progress=False)
    trainer = Trainer("sac", hp, tmp_path / "run", progress=False)
    trainer.setup()
    np.testing.assert_array_equal(trainer.model.predict(trainer.venv.reset(), deterministic=True)[0], 0.0)
    trainer.save()
    trainer.write_config()
    agent = load_agent(tmp_path / "run")
    assert agent.action_mode == "fused_preview_residual" and agent.observation == "fused_preview"
    task = task_kwargs(hp["env_kwargs"])
    seeds = [8_000_000, 8_000_001]
    base = FusedPreviewPolicy(LQRPreviewPolicy(horizon=0.06, compensate_latency=False))
    base.env_kwargs = {**base.env_kwargs, **trainer.agent_kwargs}  # the agent's observation set
    ref = rollout(ENV, base, seeds, task)
    for policy in (trainer.policy(), agent):
        got = rollout(ENV, policy, seeds, task)
        np.testing.assert_array_equal(got.reward, ref.reward)
    # Without the filter the same head is another (worse) controller.
    raw = rollout(ENV, LQRPreviewPolicy(horizon=0.06, compensate_latency=False), seeds, task)
    assert np.all(raw.reward != ref.reward)
