"""Digital weighting (SOS, oversampled `weighted`) and state-space simulation vs the analog formula."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal as sps
from scipy.linalg import expm

from suspension_gym.envs.comfort import (
    analog_response,
    digital_sos,
    oversampling_factor,
    weighted,
    weighting_state_space,
)


def steady_gain(y, t, f, start):
    """Complex gain of the steady-state response ``y`` to ``sin(2 pi f t)`` (``t >= start``)."""
    keep = t >= start
    basis = np.c_[np.sin(2 * np.pi * f * t[keep]), np.cos(2 * np.pi * f * t[keep])]
    (c_sin, c_cos), *_ = np.linalg.lstsq(basis, y[keep], rcond=None)
    return c_sin + 1j * c_cos  # |H| sin(wt + phi) = |H| cos(phi) sin + |H| sin(phi) cos


def sine_gains(fs, freqs, weighting, duration=30.0, **kw):
    t = np.arange(round(duration * fs)) / fs
    y = weighted(np.sin(2 * np.pi * np.asarray(freqs)[:, None] * t), fs, weighting, **kw)
    # The 0.4 Hz high-pass (Q = 0.71) decays with a 0.56 s time constant; 15 s is plenty.
    return np.array([steady_gain(yi, t, f, duration / 2) for yi, f in zip(y, freqs)])


@pytest.mark.parametrize("weighting", ["Wk", "Wd", "Wk_seed001", "Wk_seed003"])
@pytest.mark.parametrize("fs", [50.0, 200.0, 256.0, 1000.0])
def test_weighted_sines_match_analog_to_half_a_percent(fs, weighting):
    top = min(0.4 * fs, 100.0)  # 0.8 Nyquist, or the 100 Hz band limit
    freqs = np.geomspace(0.5, top, 12)
    gains = sine_gains(fs, freqs, weighting)
    err = np.abs(gains / analog_response(freqs, weighting) - 1)
    assert err.max() < 5e-3, (freqs[err.argmax()], err.max())


def test_above_100_hz_default_is_small_in_absolute_terms_and_band_hz_restores_1_percent():
    fs = 1000.0
    freqs = np.linspace(100.0, 400.0, 7)
    ref = analog_response(freqs, "Wk")
    default = sine_gains(fs, freqs, "Wk", duration=10.0)
    assert np.max(np.abs(default - ref)) < 1e-3
    wide = sine_gains(fs, freqs, "Wk", duration=10.0, band_hz=0.4 * fs)
    assert np.max(np.abs(wide / ref - 1)) < 1e-2


def test_digital_sos_accuracy_scales_with_rate():
    f = np.linspace(0.5, 80.0, 400)
    ref = analog_response(f, "Wk")
    for fs, tol in ((4000.0, 2e-3), (2000.0, 6e-3)):
        _, h = sps.sosfreqz(digital_sos("Wk", fs), worN=f, fs=fs)
        assert np.max(np.abs(h / ref - 1)) < tol


def test_digital_sos_at_200_hz_without_oversampling_is_far_off_at_80_hz():
    # Why `weighted` oversamples: even prewarped per section, 200 Hz is several dB low at
    # 80 Hz (unprewarped, 18 dB).
    _, h = sps.sosfreqz(digital_sos("Wk", 200.0), worN=[80.0], fs=200.0)
    assert 20 * np.log10(abs(h[0]) / abs(analog_response(80.0, "Wk"))) < -5.0


def test_oversampling_factor():
    assert oversampling_factor(200.0) == 13
    assert oversampling_factor(50.0) == 13
    assert oversampling_factor(1000.0) == 4
    assert oversampling_factor(4000.0) == 1
    assert oversampling_factor(1000.0, band_hz=400.0) == 13


def _foh_simulate(A, B, C, u, h):
    """Exact response of x' = A x + B u to u linear between samples (Van Loan)."""
    n = A.shape[0]
    M = np.zeros((n + 2, n + 2))
    M[:n, :n], M[:n, n:n + 1], M[n, n + 1] = A * h, B * h, 1.0
    E = expm(M)
    Phi, G0, G1 = E[:n, :n], E[:n, n:n + 1], E[:n, n + 1:]
    x = np.zeros((n, 1))
    y = np.empty(u.size)
    for k in range(u.size):
        y[k] = (C @ x)[0, 0]
        if k + 1 < u.size:
            x = Phi @ x + G0 * u[k] + G1 * (u[k + 1] - u[k])
    return y


def test_state_space_simulation_and_weighted_agree_with_analog_steady_state():
    freqs = np.array([0.8, 1.6, 5.0, 12.0, 40.0])
    amps = np.array([1.0, 0.5, 0.8, 0.3, 0.2])

    def multisine(t):
        return np.sum(amps[:, None] * np.sin(2 * np.pi * freqs[:, None] * t), axis=0)

    def exact(t):
        h = analog_response(freqs, "Wk")
        phase = 2 * np.pi * freqs[:, None] * t + np.angle(h)[:, None]
        return np.sum((amps * np.abs(h))[:, None] * np.sin(phase), axis=0)

    A, B, C, _ = weighting_state_space("Wk")
    t_sim = np.arange(0, 20.0, 1 / 2000.0)
    y_ss = _foh_simulate(A, B, C, multisine(t_sim), 1 / 2000.0)
    t_rec = np.arange(0, 20.0, 1 / 200.0)
    y_rec = weighted(multisine(t_rec), 200.0, "Wk")
    scale = np.sqrt(np.mean(exact(t_rec) ** 2))
    late_sim, late_rec = t_sim >= 12.0, t_rec >= 12.0
    assert np.max(np.abs(y_ss[late_sim] - exact(t_sim[late_sim]))) < 1e-3 * scale
    assert np.max(np.abs(y_rec[late_rec] - exact(t_rec[late_rec]))) < 3e-3 * scale


def test_batch_and_axis():
    rng = np.random.default_rng(3)
    x = rng.standard_normal((400, 3))
    batch = weighted(x, 100.0, "Wk", axis=0)
    for j in range(3):
        np.testing.assert_allclose(batch[:, j], weighted(x[:, j], 100.0, "Wk"), atol=1e-12)
    assert weighted(np.zeros((2, 0)), 100.0).shape == (2, 0)


@settings(max_examples=25, deadline=None)
@given(c=st.floats(-10, 10), seed=st.integers(0, 2**32 - 1))
def test_weighting_is_linear(c, seed):
    rng = np.random.default_rng(seed)
    x, y = rng.standard_normal((2, 300))
    lhs = weighted(c * x + y, 100.0)
    rhs = c * weighted(x, 100.0) + weighted(y, 100.0)
    np.testing.assert_allclose(lhs, rhs, atol=1e-9 * (1 + abs(c)))


@pytest.mark.parametrize("kwargs, match", [
    (dict(signal=[0.0, np.nan], fs=100.0), "NaN"),
    (dict(signal=[0.0, 1.0], fs=0.0), "sample rate"),
    (dict(signal=[0.0, 1.0], fs=100.0, oversample=0), "oversample"),
    (dict(signal=[0.0, 1.0], fs=100.0, band_hz=-1.0), "band_hz"),
    (dict(signal=[0.0, 1.0], fs=100.0, weighting="Wz"), "unknown weighting"),
])
def test_weighted_rejects_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        weighted(**kwargs)
