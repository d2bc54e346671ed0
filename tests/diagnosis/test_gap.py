"""Gap measures and the differencing noise-floor estimator."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from suspension_gym.envs.diagnosis.gap import gap_dict, noise_floor, noise_sigma, pooled_nrmse, shrink


@settings(max_examples=30, deadline=None)
@given(st.floats(0.01, 0.5), st.floats(0.5, 15.0), st.integers(0, 2 ** 20))
def test_noise_sigma_recovers_white_noise_under_smooth_signal(sigma, freq, seed):
    """Noise of 1-50 % of a vehicle-band residual (<= 15 Hz at 200 Hz) is found within 10 %."""
    rng = np.random.default_rng(seed)
    t = np.arange(8000) * 0.005
    smooth = np.sin(2 * np.pi * freq * t) + 0.5 * np.sin(2 * np.pi * 0.37 * freq * t + 1.0)
    est = noise_sigma([smooth + rng.normal(0, sigma, t.size)])
    assert est == pytest.approx(sigma, rel=0.10)


def test_noise_sigma_is_small_without_noise_and_pools_logs():
    t = np.arange(4000) * 0.005
    assert noise_sigma([np.sin(2 * np.pi * 2 * t)]) < 1e-4
    rng = np.random.default_rng(1)
    pooled = noise_sigma([rng.normal(0, 0.1, 3000), rng.normal(0, 0.1, 5000)])
    assert pooled == pytest.approx(0.1, rel=0.05)


def test_gap_measures():
    g = gap_dict({"a": 0.3, "b": 0.4})
    assert g["overall"] == pytest.approx(np.sqrt((0.09 + 0.16) / 2))
    assert pooled_nrmse([np.ones(4)], [2 * np.ones(4)]) == pytest.approx(0.5)
    assert shrink(0.2, 0.05) == pytest.approx(0.75)
    assert shrink(0.0, 0.0) == 0.0
    rng = np.random.default_rng(2)
    meas = {"x": [rng.normal(0, 2.0, 5000)]}
    floor = noise_floor({"x": [rng.normal(0, 0.2, 5000)]}, meas)
    assert floor["channels"]["x"] == pytest.approx(0.1, rel=0.06)
