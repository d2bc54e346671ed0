"""ISO 2631-1 Annex C comfort reactions, Annex B VDV zone and comfort_report."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from suspension_gym.envs.comfort import (
    COMFORT_BANDS,
    comfort_band,
    comfort_reactions,
    comfort_report,
    vdv_health_zone,
    weighted,
)

LABELS = [label for _, _, label in COMFORT_BANDS]
NOT, LITTLE, FAIRLY, UNCOMF, VERY, EXTREME = LABELS


@pytest.mark.parametrize("a, expected", [
    (0.0, (NOT,)), (0.3149, (NOT,)), (0.315, (LITTLE,)), (0.45, (LITTLE,)),
    (0.5, (LITTLE, FAIRLY)), (0.63, (LITTLE, FAIRLY)), (0.64, (FAIRLY,)),
    (0.8, (FAIRLY, UNCOMF)), (1.0, (FAIRLY, UNCOMF)), (1.1, (UNCOMF,)),
    (1.25, (UNCOMF, VERY)), (1.6, (UNCOMF, VERY)), (1.7, (VERY,)), (2.0, (VERY,)),
    (2.1, (VERY, EXTREME)), (2.5, (VERY, EXTREME)), (3.0, (EXTREME,)),
])
def test_comfort_reactions_at_and_around_the_annex_c_limits(a, expected):
    assert comfort_reactions(a) == expected
    assert comfort_band(a) == " / ".join(expected)


@given(st.floats(0, 20, allow_nan=False))
def test_every_magnitude_gets_one_or_two_adjacent_labels(a):
    labels = comfort_reactions(a)
    idx = [LABELS.index(label) for label in labels]
    assert 1 <= len(labels) <= 2
    assert idx == sorted(idx) and idx[-1] - idx[0] <= 1


@given(st.floats(0, 20, allow_nan=False), st.floats(0, 20, allow_nan=False))
def test_labels_never_get_milder_as_the_magnitude_grows(a, b):
    lo, hi = sorted((a, b))
    assert LABELS.index(comfort_reactions(lo)[-1]) <= LABELS.index(comfort_reactions(hi)[-1])
    assert LABELS.index(comfort_reactions(lo)[0]) <= LABELS.index(comfort_reactions(hi)[0])


@pytest.mark.parametrize("bad", [-0.1, np.nan, np.inf])
def test_comfort_rejects_bad_magnitudes(bad):
    with pytest.raises(ValueError):
        comfort_reactions(bad)
    with pytest.raises(ValueError):
        vdv_health_zone(bad)


@pytest.mark.parametrize("v, zone", [(0.0, "below"), (8.49, "below"), (8.5, "within"),
                                     (12.0, "within"), (17.0, "within"), (17.01, "above")])
def test_vdv_health_zone(v, zone):
    assert vdv_health_zone(v) == zone


def test_report_keys_and_consistency():
    fs = 100.0
    rng = np.random.default_rng(0)
    x = rng.standard_normal(round(30 * fs))
    rep = comfort_report(x, fs)
    for key in ("rms", "vdv", "mtvv", "crest_factor", "comfort"):
        assert key in rep
    assert rep["comfort"] == comfort_band(rep["rms"])
    assert rep["comfort_labels"] == comfort_reactions(rep["rms"])
    assert rep["vdv_health_zone"] == vdv_health_zone(rep["vdv"])
    assert rep["duration"] == 30.0 and rep["weighting"] == "Wk"
    assert rep["vdv_ratio"] == pytest.approx(rep["vdv"] / (rep["rms"] * 30.0 ** 0.25))
    assert isinstance(rep["rms"], float) and isinstance(rep["additional_methods_advised"], bool)
    pre = comfort_report(weighted(x, fs, "Wk"), fs, weighting=None)
    for key in ("rms", "vdv", "mtvv", "crest_factor"):
        assert pre[key] == pytest.approx(rep[key], rel=1e-12)


def test_report_flags_impulsive_records():
    fs = 100.0
    x = np.zeros(round(60 * fs))
    x[3000] = 50.0
    assert comfort_report(x, fs)["additional_methods_advised"] is True
    t = np.arange(round(60 * fs)) / fs
    assert comfort_report(np.sin(2 * np.pi * 4 * t), fs)["additional_methods_advised"] is False


def test_report_of_a_zero_record_has_nan_ratios_and_no_warning():
    rep = comfort_report(np.zeros(300), 100.0)
    assert rep["rms"] == 0.0 and rep["comfort"] == NOT
    assert np.isnan(rep["crest_factor"]) and np.isnan(rep["mtvv_ratio"])


def test_batched_report():
    fs = 100.0
    t = np.arange(round(20 * fs)) / fs
    x = np.stack([np.sin(2 * np.pi * 5 * t) * a for a in (0.2, 1.0, 4.0)])
    rep = comfort_report(x, fs)
    assert rep["rms"].shape == (3,)
    np.testing.assert_allclose(rep["rms"], rep["rms"][0] * np.array([1, 5, 20]), rtol=1e-10)
    assert list(rep["comfort"]) == [comfort_band(r) for r in rep["rms"]]
    assert rep["comfort_labels"][0] == comfort_reactions(rep["rms"][0])
