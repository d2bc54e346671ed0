"""RMS, VDV, running RMS / MTVV, crest factor and PSD on closed-form signals and invariants."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from suspension_gym.envs.comfort import (
    analog_response,
    comfort_report,
    crest_factor,
    metrics,
    mtvv,
    psd,
    rms,
    running_rms,
    vdv,
    weighted,
)

FS = 200.0


def sine(f, amplitude, duration, fs=FS):
    t = np.arange(round(duration * fs)) / fs
    return amplitude * np.sin(2 * np.pi * f * t)


def test_rms_and_vdv_of_a_sine_over_whole_periods():
    A, T = 1.7, 8.0
    x = sine(2.5, A, T)
    assert rms(x) == pytest.approx(A / np.sqrt(2), rel=1e-12)
    assert vdv(x, FS) == pytest.approx(A * (3 * T / 8) ** 0.25, rel=1e-12)


@pytest.mark.parametrize("f", [1.0, 5.0, 16.0])
def test_weighted_sine_metrics_follow_the_weighting_magnitude(f):
    A, T = 2.0, 60.0
    gain = abs(analog_response(f, "Wk"))
    rep = comfort_report(sine(f, A, T), FS, "Wk")
    # 0.5 %: the filter's 0.3 % accuracy plus its start-up transient.
    assert rep["rms"] == pytest.approx(A * gain / np.sqrt(2), rel=5e-3)
    assert rep["vdv"] == pytest.approx(A * gain * (3 * T / 8) ** 0.25, rel=5e-3)
    # MTVV and crest factor see the start-up transient of the filter (a sine switched on
    # at t = 0), so the closed forms hold on the steady part only.
    steady = weighted(sine(f, A, T), FS, "Wk")[round(10 * FS):]
    assert mtvv(steady, FS) == pytest.approx(A * gain / np.sqrt(2), rel=5e-3)
    assert crest_factor(steady) == pytest.approx(np.sqrt(2), rel=5e-3)
    assert rep["mtvv"] >= mtvv(steady, FS) * (1 - 5e-3)


def test_mtvv_of_a_stationary_sine_is_its_rms():
    x = sine(2.0, 1.3, 10.0)  # 1 s windows hold two whole periods
    r = running_rms(x, FS)
    assert r.shape == (x.size - round(FS) + 1,)
    np.testing.assert_allclose(r, 1.3 / np.sqrt(2), rtol=1e-10)
    assert mtvv(x, FS) == pytest.approx(1.3 / np.sqrt(2), rel=1e-10)


def test_mtvv_of_a_one_second_burst_is_the_burst_rms():
    quiet = np.zeros(round(3 * FS))
    x = np.r_[quiet, sine(5.0, 2.0, 1.0), quiet]
    assert mtvv(x, FS) == pytest.approx(2.0 / np.sqrt(2), rel=1e-10)
    assert rms(x) == pytest.approx(2.0 / np.sqrt(2) / np.sqrt(7), rel=1e-10)
    assert mtvv(x, FS) / rms(x) > 1.5  # ISO 6.3.3: RMS alone would underestimate


def test_exponential_running_rms_of_a_step():
    x = np.full(round(5 * FS), 0.8)
    r = running_rms(x, FS, tau=1.0, method="exponential")
    k = np.arange(x.size)
    alpha = np.exp(-1 / FS)
    np.testing.assert_allclose(r, 0.8 * np.sqrt(1 - alpha ** (k + 1)), rtol=1e-10)
    assert mtvv(x, FS, method="exponential") == pytest.approx(0.8 * np.sqrt(1 - alpha ** x.size))


def test_crest_factor():
    x = sine(5.0, 3.0, 2.0)  # fs = 40 f samples the peaks exactly
    assert crest_factor(x) == pytest.approx(np.sqrt(2), rel=1e-12)
    assert crest_factor(np.sign(x + 1e-9)) == pytest.approx(1.0)
    assert np.isnan(crest_factor(np.zeros(10)))  # and no RuntimeWarning


def test_batched_along_leading_axes():
    rng = np.random.default_rng(0)
    x = rng.standard_normal((2, 3, 500))
    for fn in (rms, crest_factor, lambda a: vdv(a, FS), lambda a: mtvv(a, FS)):
        out = fn(x)
        assert out.shape == (2, 3)
        assert out[1, 2] == pytest.approx(fn(x[1, 2]))
    np.testing.assert_allclose(rms(np.moveaxis(x, -1, 0), axis=0), rms(x))


def test_bad_records():
    with pytest.raises(ValueError, match="empty"):
        rms([])
    with pytest.raises(ValueError, match="NaN"):
        vdv([0.0, np.nan], FS)
    with pytest.raises(ValueError, match="shorter than tau"):
        mtvv(np.zeros(150), FS)
    with pytest.raises(ValueError, match="method"):
        running_rms(np.zeros(300), FS, method="peak")
    with pytest.raises(ValueError, match="sample rate"):
        vdv(np.zeros(3), -1.0)


records = arrays(np.float64, st.integers(200, 800),
                 elements=st.floats(-50, 50, allow_nan=False, allow_subnormal=False))


@settings(max_examples=60, deadline=None)
@given(x=records, c=st.floats(-20, 20, allow_subnormal=False))
def test_rms_and_vdv_scale_linearly(x, c):
    assert rms(c * x) == pytest.approx(abs(c) * rms(x), rel=1e-9, abs=1e-12)
    assert vdv(c * x, FS) == pytest.approx(abs(c) * vdv(x, FS), rel=1e-9, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(x=records)
def test_vdv_bounds_rms(x):
    # Cauchy-Schwarz: (sum a^2)^2 <= n sum a^4, i.e. VDV >= rms T^(1/4) with T = n / fs.
    T = x.size / FS
    assert vdv(x, FS) >= rms(x) * T ** 0.25 * (1 - 1e-12)


@settings(max_examples=60, deadline=None)
@given(x=records, y=records)
def test_vdv_of_consecutive_records_adds_in_fourth_power(x, y):
    combined = vdv(np.r_[x, y], FS) ** 4
    assert combined == pytest.approx(vdv(x, FS) ** 4 + vdv(y, FS) ** 4, rel=1e-9, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(x=records)
def test_mtvv_between_rms_and_peak(x):
    x = x[: x.size - x.size % 200]  # whole 1 s windows tile the record
    m = mtvv(x, FS)
    assert m >= rms(x) * (1 - 1e-9) - 1e-12
    assert m <= np.max(np.abs(x)) * (1 + 1e-9) + 1e-12
    cf = crest_factor(x)
    if np.any(x != 0):
        assert 1 - 1e-12 <= cf <= np.sqrt(x.size) * (1 + 1e-12)


def test_psd_of_white_noise_and_parseval():
    rng = np.random.default_rng(1)
    sigma, fs = 2.0, 100.0
    x = sigma * rng.standard_normal(round(600 * fs))
    f, p = psd(x, fs)
    assert f[1] - f[0] == pytest.approx(fs / 1024)  # ~0.1 Hz default resolution
    assert np.mean(p[1:-1]) == pytest.approx(2 * sigma**2 / fs, rel=0.03)  # one-sided
    assert np.sum(p) * (f[1] - f[0]) == pytest.approx(np.var(x), rel=0.03)


def test_psd_of_a_sine_and_short_record_default():
    x = sine(5.0, 3.0, 10.0, fs=100.0)
    f, p = psd(x, 100.0)
    assert f.size > 1 and p.shape == f.shape
    assert f[np.argmax(p)] == pytest.approx(5.0, abs=f[1] - f[0])
    assert np.sum(p) * (f[1] - f[0]) == pytest.approx(3.0**2 / 2, rel=0.02)
    _, pb = psd(np.vstack([x, 2 * x]), 100.0)
    np.testing.assert_allclose(pb[1], 4 * pb[0])


def test_doctests():
    from suspension_gym.envs.comfort import assessment

    for module in (metrics, assessment):
        assert doctest.testmod(module).failed == 0


@pytest.mark.parametrize("scale", [2.0 ** -1000, 1e-250, 1e-100, 1.0, 1e100, 1e250])
def test_metrics_at_any_scale(scale):
    # Records far from 1 are rescaled by powers of two inside: no underflow of x^4 at
    # 1e-250, no overflow at 1e250, and the ratios between the metrics stay exact.
    x = np.random.default_rng(3).standard_normal(600)
    ref_rms, ref_vdv, ref_crest = rms(x), vdv(x, FS), crest_factor(x)
    assert rms(scale * x) == pytest.approx(scale * ref_rms, rel=1e-13)
    assert vdv(scale * x, FS) == pytest.approx(scale * ref_vdv, rel=1e-13)
    assert crest_factor(scale * x) == pytest.approx(ref_crest, rel=1e-13)
    assert mtvv(scale * x, FS) == pytest.approx(scale * mtvv(x, FS), rel=1e-12)


def test_metrics_of_strided_views_equal_those_of_copies():
    rec = np.random.default_rng(4).standard_normal((700, 3, 50))
    view = rec[:, 1]  # (time, batch), rows 3 x 50 apart
    for fn in (rms, crest_factor, lambda a, axis: vdv(a, FS, axis=axis)):
        np.testing.assert_allclose(fn(view, axis=0), fn(np.ascontiguousarray(view.T), axis=-1),
                                   rtol=1e-13)
