"""Road-holding index (seed 003 eq. 14), dynamic tyre-load ratio and suspension travel."""

from __future__ import annotations

import numpy as np
import pytest

from suspension_gym.envs.comfort import (
    dynamic_tyre_load_ratio,
    road_holding_index,
    suspension_travel_stats,
)

T = np.arange(1000) / 100.0  # 10 s at 100 Hz, whole periods of 2 Hz


def test_road_holding_index_of_a_sinusoidal_tyre_deflection():
    k1, W, A = 230e3, 3000.0, 0.004
    z0 = 0.01 * np.sin(2 * np.pi * 0.5 * T)
    z1 = z0 + A * np.sin(2 * np.pi * 2.0 * T)
    assert road_holding_index(z1, z0, k1, W) == pytest.approx(k1 * A / np.sqrt(2) / W)
    # Scalar road, batch of wheels with their own loads.
    batch = np.stack([A * np.sin(2 * np.pi * 2.0 * T), 2 * A * np.sin(2 * np.pi * 2.0 * T)])
    np.testing.assert_allclose(road_holding_index(batch, 0.0, k1, np.array([W, 2 * W])),
                               k1 * A / np.sqrt(2) / W)


def test_dynamic_tyre_load_ratio_matches_road_holding_for_a_linear_tyre():
    k1, W = 200e3, 2500.0
    z1 = 0.003 * np.sin(2 * np.pi * 2.0 * T)
    force = k1 * (0.0 - z1)  # tyre force grows when the wheel moves down into the road
    assert dynamic_tyre_load_ratio(force, W) == pytest.approx(road_holding_index(z1, 0.0, k1, W))
    assert dynamic_tyre_load_ratio(force, W) == pytest.approx(600.0 / np.sqrt(2) / W)


def test_suspension_travel_sign_convention():
    z_sprung = 0.03 * np.sin(2 * np.pi * 2.5 * T) - 0.01  # peaks fall on samples
    z_unsprung = np.zeros_like(T)
    stats = suspension_travel_stats(z_sprung - z_unsprung)  # + = extension
    assert stats.max_rebound == pytest.approx(0.02)
    assert stats.max_compression == pytest.approx(0.04)
    assert stats.max_abs == pytest.approx(0.04)
    assert stats.rms == pytest.approx(np.sqrt(0.03**2 / 2 + 0.01**2))
    assert set(stats.as_dict()) == {"rms", "max_abs", "max_compression", "max_rebound"}
    only_extension = suspension_travel_stats(np.abs(z_sprung))
    assert only_extension.max_compression == 0.0


def test_travel_stats_batched():
    d = np.stack([0.01 * np.sin(2 * np.pi * T), -0.02 * np.ones_like(T)])
    stats = suspension_travel_stats(d)
    np.testing.assert_allclose(stats.max_compression, [0.01, 0.02])
    np.testing.assert_allclose(stats.max_rebound, [0.01, 0.0], atol=1e-12)


def test_bad_inputs():
    with pytest.raises(ValueError, match="static_load"):
        road_holding_index(np.zeros(3), 0.0, 1e5, 0.0)
    with pytest.raises(ValueError, match="k_tyre"):
        road_holding_index(np.zeros(3), 0.0, -1.0, 100.0)
    with pytest.raises(ValueError, match="NaN"):
        dynamic_tyre_load_ratio([0.0, np.nan], 100.0)
    with pytest.raises(ValueError, match="empty"):
        suspension_travel_stats([])
