"""Measurement chain of the truth family: causal filter, noise levels, quantisation, jitter, sensors."""

import numpy as np
import pytest

from suspension_gym.envs.diagnosis.measurement import MeasurementChain, ar1, measure_signals, sample_instants

RATE = 2000.0
QUIET = dict(white_noise=(0.0, 0.0), coloured_noise=(0.0, 0.0), bias=0.0, gain_error=0.0, lsb=0.0, jitter=0.0)


def _signal(duration=20.0, seed=0):
    t = np.arange(round(duration * RATE) + 1) / RATE
    rng = np.random.default_rng(seed)
    return t, sum(np.sin(2 * np.pi * f * t + rng.uniform(0, 6.3)) for f in (0.7, 3.1, 11.0, 37.0))


def test_filter_is_causal():
    t, x = _signal(4.0)
    y = x.copy()
    y[t > 2.0] += 5.0  # differ only after 2 s
    chain = MeasurementChain(**{**QUIET, "cutoff_ratio": 0.35})
    ta, a, _ = measure_signals(chain, RATE, 4.0, {"body_acc": x}, {}, np.random.default_rng(1))
    _, b, _ = measure_signals(chain, RATE, 4.0, {"body_acc": y}, {}, np.random.default_rng(1))
    before = ta <= 2.0
    assert np.array_equal(a["body_acc"][before], b["body_acc"][before])
    assert not np.allclose(a["body_acc"][~before], b["body_acc"][~before])


def test_filter_passes_the_band_and_stops_above_the_corner():
    chain = MeasurementChain(**QUIET)
    t = np.arange(round(10 * RATE) + 1) / RATE
    low, high = np.sin(2 * np.pi * 2.0 * t), np.sin(2 * np.pi * 300.0 * t)
    _, out, _ = measure_signals(chain, RATE, 10.0, {"a": low, "b": high}, {}, np.random.default_rng(0))
    assert np.std(out["a"][400:]) == pytest.approx(np.std(low), rel=0.01)
    assert np.std(out["b"][400:]) < 0.01 * np.std(high)  # 300 Hz, above the 70 Hz corner


def test_white_and_coloured_noise_have_the_requested_rms():
    _t, x = _signal(60.0)
    rms = np.sqrt(np.mean(x**2))
    chain = MeasurementChain(**{**QUIET, "cutoff_ratio": 0.0, "white_noise": (0.02, 0.02)})
    _, _out, info = measure_signals(chain, RATE, 60.0, {"c": x}, {}, np.random.default_rng(3))
    assert info["c"]["noise_rms"] == pytest.approx(0.02 * rms, rel=0.03)
    e = ar1(200_000, 0.5, 0.9, np.random.default_rng(4))
    assert np.std(e) == pytest.approx(0.5, rel=0.03)
    assert np.corrcoef(e[:-1], e[1:])[0, 1] == pytest.approx(0.9, abs=0.01)


def test_quantisation_step_gain_and_offset():
    _t, x = _signal(5.0)
    chain = MeasurementChain(
        **{**QUIET, "cutoff_ratio": 0.0, "lsb": 1e-2},
        gains={"susp_defl": -1.0},
        offsets={"body_acc": 9.80665},
    )
    _, out, info = measure_signals(
        chain, RATE, 5.0, {"susp_defl": x, "body_acc": x}, {}, np.random.default_rng(0)
    )
    clean = x[::10]
    step = 1e-2 * info["susp_defl"]["rms"]
    assert np.allclose(out["susp_defl"] / step, np.round(out["susp_defl"] / step), atol=1e-6)
    assert np.max(np.abs(out["susp_defl"] + clean)) <= 0.5 * step + 1e-12
    assert np.max(np.abs(out["body_acc"] - clean - 9.80665)) <= 0.5 * 1e-2 * info["body_acc"]["rms"] + 1e-9
    assert info["susp_defl"]["gain"] == -1.0 and info["body_acc"]["offset"] == 9.80665


def test_jitter_is_bounded_and_the_log_time_stays_uniform():
    dt = 0.005
    inst = sample_instants(10_000, dt, 0.05, np.random.default_rng(0))
    dev = inst - np.arange(10_000) * dt
    assert np.max(np.abs(dev)) <= 0.05 * dt and np.std(dev) > 0.02 * dt
    _t, x = _signal(5.0)
    tl, _, _ = measure_signals(
        MeasurementChain(jitter=0.05), RATE, 5.0, {"c": x}, {"road": x}, np.random.default_rng(1)
    )
    assert np.allclose(np.diff(tl), dt)


def test_chain_validates_and_is_deterministic():
    with pytest.raises(ValueError, match="filter_kind"):
        MeasurementChain(filter_kind="cheby")
    with pytest.raises(ValueError, match="white_noise"):
        MeasurementChain(white_noise=(0.02, 0.01))
    _t, x = _signal(3.0)
    a = measure_signals(
        MeasurementChain(filter_kind="bessel"), RATE, 3.0, {"c": x}, {"road": x}, np.random.default_rng(7)
    )
    b = measure_signals(
        MeasurementChain(filter_kind="bessel"), RATE, 3.0, {"c": x}, {"road": x}, np.random.default_rng(7)
    )
    assert all(np.array_equal(a[1][k], b[1][k]) for k in a[1])
