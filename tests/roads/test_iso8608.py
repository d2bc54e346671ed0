"""ISO 8608 generators: spectrum, variance, determinism and argument checks."""

from __future__ import annotations

import doctest
import itertools

import numpy as np
import pytest
from scipy.signal import welch

from suspension_gym.envs.roads import (
    ISO8608_CLASSES,
    ISO8608_N0,
    iso8608,
    iso8608_psd,
    iso8608_road,
    shaping_filter_psd,
    shaping_filter_road,
)

DX = 0.05
LENGTH = 32767 * DX  # 32768 samples: Welch segments of 409.6 m resolve the 0.02 cycles/m octave
OCTAVES = 0.02 * 2.0 ** np.arange(8)  # 0.02 ... 2.56 cycles/m, inside the 2.83 band edge


def _welch_mean(profiles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n, psd = welch(profiles, fs=1.0 / DX, nperseg=8192, axis=-1)
    return n, psd.mean(axis=0)


def _band_ratios(n: np.ndarray, psd: np.ndarray, analytic) -> list[float]:
    ratios = []
    for lo, hi in itertools.pairwise(OCTAVES):
        band = (n >= lo) & (n < hi)
        fine = np.linspace(lo, hi, 2001)
        ratios.append(psd[band].mean() / np.trapezoid(analytic(fine), fine) * (hi - lo))
    return ratios


def test_class_values_are_geometric_means() -> None:
    assert ISO8608_CLASSES["A"] == pytest.approx(16e-6)
    values = list(ISO8608_CLASSES.values())
    assert np.allclose(np.divide(values[1:], values[:-1]), 4.0)
    assert list(ISO8608_CLASSES) == list("ABCDEFGH")


def test_psd_formula_and_lookup() -> None:
    assert iso8608_psd(ISO8608_N0, "c") == pytest.approx(256e-6)
    assert iso8608_psd(0.2, "B") == pytest.approx(64e-6 / 4)
    with pytest.raises(ValueError, match="valid: A, B"):
        iso8608_psd(0.1, "Z")
    with pytest.raises(ValueError, match="positive"):
        iso8608_psd(np.array([0.0, 0.1]), "A")


def test_fft_road_psd_matches_iso_in_every_octave() -> None:
    rng = np.random.default_rng(8608)
    profiles = np.stack([iso8608_road("C", LENGTH, rng, dx=DX).z for _ in range(64)])
    n, psd = _welch_mean(profiles)
    ratios = _band_ratios(n, psd, lambda f: iso8608_psd(f, "C"))
    assert np.allclose(ratios, 1.0, atol=0.10), ratios


def test_fft_road_variance_is_band_integral() -> None:
    road = iso8608_road("D", 20000.0, np.random.default_rng(1))
    expected = 1024e-6 * ISO8608_N0**2 * (1 / 0.011 - 1 / 2.83)
    assert road.z.var() == pytest.approx(expected, rel=0.05)


def test_shaping_filter_psd_matches_its_analytic_form() -> None:
    rng = np.random.default_rng(3)
    profiles = np.stack(
        [shaping_filter_road("C", LENGTH, 46.5 / 3.6, rng, dx=DX).z for _ in range(64)]
    )
    n, psd = _welch_mean(profiles)
    ratios = _band_ratios(n, psd, lambda f: shaping_filter_psd(f, "C"))
    assert np.allclose(ratios, 1.0, atol=0.10), ratios
    # Above a few n00 the first-order form is the ISO spectrum: Gr = Gd(n0) n0^2.
    iso = _band_ratios(n, psd, lambda f: iso8608_psd(f, "C"))
    assert np.allclose(iso[2:], 1.0, atol=0.10), iso


def test_shaping_filter_stationary_variance() -> None:
    road = shaping_filter_road("B", 50000.0, 30.0, np.random.default_rng(5))
    assert road.z.var() == pytest.approx(np.pi * 64e-6 * ISO8608_N0**2 * 100.0 / 2, rel=0.1)


def test_shaping_filter_road_does_not_depend_on_speed() -> None:
    slow = shaping_filter_road("C", 200.0, 5.0, np.random.default_rng(7))
    fast = shaping_filter_road("C", 200.0, 40.0, np.random.default_rng(7))
    assert np.allclose(slow.z, fast.z, rtol=1e-12, atol=1e-15)


def test_shaping_filter_zero_start() -> None:
    road = shaping_filter_road("C", 10.0, 10.0, np.random.default_rng(0), stationary_start=False)
    assert road.z[0] == 0.0


@pytest.mark.parametrize(
    "make",
    [
        lambda rng: iso8608_road("B", 300.0, rng),
        lambda rng: shaping_filter_road("B", 300.0, 20.0, rng),
    ],
)
def test_same_seed_is_bit_identical(make) -> None:
    a = make(np.random.default_rng(42))
    b = make(np.random.default_rng(42))
    c = make(np.random.default_rng(43))
    assert np.array_equal(a.z, b.z)
    assert not np.array_equal(a.z, c.z)


def test_grid_covers_length() -> None:
    road = iso8608_road("A", 100.0, np.random.default_rng(0), dx=0.1)
    assert road.x0 == 0.0 and road.n == 1001 and road.x_end == pytest.approx(100.0)


def test_generators_need_a_generator() -> None:
    with pytest.raises(TypeError, match="Generator"):
        iso8608_road("A", 100.0, 0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="Generator"):
        shaping_filter_road("A", 100.0, 10.0, np.random.RandomState(0))  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"dx": 0.2}, "Nyquist"),
        ({"n_min": 1.0, "n_max": 0.5}, "n_min < n_max"),
        ({"dx": -0.1}, "dx"),
    ],
)
def test_fft_argument_checks(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match):
        iso8608_road("A", 100.0, np.random.default_rng(0), **kwargs)
    with pytest.raises(ValueError, match="length"):
        iso8608_road("A", 0.0, np.random.default_rng(0))


def test_doctests() -> None:
    assert doctest.testmod(iso8608, raise_on_error=True).failed == 0
