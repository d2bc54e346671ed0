"""The memoryless linear design for a noisy, late preview sensor (agents/preview_noise.py)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from suspension_gym.agents import envtools
from suspension_gym.agents.preview import LQRPreviewPolicy, PreviewProblem, env_objective
from suspension_gym.agents.preview_noise import NoisyPreviewPolicy, design_intensity, design_noisy_preview
from suspension_gym.agents.rollout import rollout

ENV = "suspension_gym/QuarterCar-v0"
TIMES = tuple(round(0.01 * k, 2) for k in range(1, 7))


def _env(**sensor):
    return envtools.make_env(ENV, 1, full_state=True, preview_times=TIMES, preview_sensor=sensor)


def test_without_noise_the_compensated_preview_lqr_is_already_optimal():
    """Latency 20 ms, no noise: the start (the preview LQR of the 4 steps that remain, reading
    p_{2+j} - p_2) costs what the Riccati solution of that horizon predicts, and nothing
    memoryless does better."""
    env = _env(latency=0.02)
    d = design_noisy_preview(env, road_intensity=1e-4)
    task = envtools.task_of(env)
    obj = env_objective(env)
    problem = PreviewProblem(task.system, list(obj.outputs), 1e-4, 0.01, len(TIMES) - 2)
    assert d.start_cost == pytest.approx(problem.cost(obj, problem.gain(obj)), rel=1e-9)
    assert d.cost == pytest.approx(d.start_cost, rel=1e-6)


def test_with_noise_it_leans_less_on_the_preview_and_costs_less():
    clean = design_noisy_preview(_env(), road_intensity=1e-4)
    noisy = design_noisy_preview(_env(height_noise=0.004), road_intensity=1e-4)
    assert noisy.start_cost > 1.2 * clean.start_cost  # the ideal gain reads the noise
    assert noisy.cost < 0.97 * noisy.start_cost
    assert np.linalg.norm(noisy.K_preview) < 0.8 * np.linalg.norm(clean.K_preview)


def test_the_design_intensity_is_the_mean_over_the_road_distribution():
    from suspension_gym.agents.lqr import road_velocity_intensity
    from suspension_gym.envs.roads import ISO8608_CLASSES

    env = envtools.make_env(ENV, 1, road={"iso_classes": ["B", "C"], "speed": [10.0, 30.0]})
    q = [road_velocity_intensity(ISO8608_CLASSES[c], 20.0) for c in "BC"]
    assert design_intensity(env) == pytest.approx(np.mean(q))
    assert q[0] == pytest.approx(q[1] / 4)  # class B: a quarter of C's PSD


@pytest.mark.slow
def test_it_beats_the_ideal_design_on_the_noisy_sensor_in_simulation():
    seeds = list(range(8_000_000, 8_000_006))
    kwargs = {"preview_sensor": {"height_noise": 0.004, "latency": 0.02}, "preview_times": TIMES}
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        noisy = rollout(ENV, NoisyPreviewPolicy(horizon=0.06), seeds, kwargs).reward
        ideal = rollout(ENV, LQRPreviewPolicy(horizon=0.06), seeds, kwargs).reward
    assert np.mean(noisy) > np.mean(ideal)


def test_the_design_is_made_once_per_configuration(monkeypatch):
    from suspension_gym.agents import preview_noise

    calls = []
    real = preview_noise.design_noisy_preview
    monkeypatch.setattr(preview_noise, "design_noisy_preview",
                        lambda env, q=None: calls.append(q) or real(env, q))
    monkeypatch.setattr(preview_noise, "_DESIGNS", {})
    policies = []
    for sensor, reward in (({"height_noise": 0.002}, None), ({"height_noise": 0.002}, None),
                           ({"height_noise": 0.004}, None), ({"height_noise": 0.002}, {"road_holding": 0.1})):
        env = envtools.make_env(ENV, 1, full_state=True, preview_times=TIMES, preview_sensor=sensor,
                                **({"reward": reward} if reward else {}))
        policies.append(NoisyPreviewPolicy(horizon=0.06))
        policies[-1].reset(env)
    assert len(calls) == 3  # the same sensor and reward on a second env: the first design
    assert policies[1].noisy is policies[0].noisy
    assert not np.allclose(policies[2].noisy.K_preview, policies[0].noisy.K_preview)
    assert not np.allclose(policies[3].noisy.K_preview, policies[0].noisy.K_preview)
