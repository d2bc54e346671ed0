"""Analog Wk/Wd: check values, ISO 2631-1 Table 3, sections and state space vs the formula."""

from __future__ import annotations

import numpy as np
import pytest

from suspension_gym.envs.comfort import (
    WEIGHTINGS,
    analog_response,
    analog_sections,
    sections_response,
    weighting_state_space,
)
from suspension_gym.envs.comfort.weighting import SEED_POLYNOMIALS, canonical_name


def iso_reference(f, f3, f4, q4, step=None, band_limited=True, inverted_step=False):
    """ISO 2631-1 Annex A written out independently of the package (s = j 2 pi f)."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w = {k: 2 * np.pi * v for k, v in dict(f1=0.4, f2=100.0, f3=f3, f4=f4).items()}
    q = 1 / np.sqrt(2)
    h = (1 + s / w["f3"]) / (1 + s / (q4 * w["f4"]) + (s / w["f4"]) ** 2)
    if band_limited:
        h *= 1 / (1 + w["f1"] / (q * s) + (w["f1"] / s) ** 2)
        h *= 1 / (1 + s / (q * w["f2"]) + (s / w["f2"]) ** 2)
    if step is not None:
        f5, q5, f6, q6 = step
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        k = (w6 / w5) ** 2 if inverted_step else (w5 / w6) ** 2
        h *= (1 + s / (q5 * w5) + (s / w5) ** 2) / (1 + s / (q6 * w6) + (s / w6) ** 2) * k
    return h


WK_STEP = (2.37, 0.91, 3.35, 0.91)


def wk_ref(f, **kw):
    return iso_reference(f, 12.5, 12.5, 0.63, WK_STEP, **kw)


def wd_ref(f, **kw):
    return iso_reference(f, 2.0, 2.0, 0.63, None, **kw)


# ISO 2631-1:1997 Table 3 (factor x 1000) at nominal one-third-octave frequencies (the
# formula matches them at the nominal, not the exact 10^(n/10), frequencies). Wd at 10 Hz
# is left out: its tabulated 212 disagrees with the formula (201.7) and with its
# neighbours (253 at 8 Hz, 161 at 12.5 Hz, a -20 dB/decade slope).
TABLE3 = {
    0.5: (418, 853), 0.63: (459, 944), 0.8: (477, 992), 1.0: (482, 1011),
    1.25: (484, 1008), 1.6: (494, 968), 2.0: (531, 890), 2.5: (631, 776),
    3.15: (804, 642), 4.0: (967, 512), 5.0: (1039, 409), 6.3: (1054, 323),
    8.0: (1036, 253), 10.0: (988, None), 12.5: (902, 161), 16.0: (768, 125),
    20.0: (636, 100), 25.0: (513, 80.0), 31.5: (405, 63.2), 40.0: (314, 49.4),
    50.0: (246, 38.8), 63.0: (186, 29.5), 80.0: (132, 21.1),
}


def test_check_values_of_full_wk_formula():
    # All three hold for the full formula including band limiting.
    assert abs(analog_response(1.0, "Wk")) == pytest.approx(0.482, abs=5e-4)
    assert abs(analog_response(5.0, "Wk")) == pytest.approx(1.039, abs=5e-4)
    assert abs(analog_response(100 / (2 * np.pi), "Wk")) == pytest.approx(0.7718, abs=5e-5)


def test_check_values_depend_on_band_limiting_and_step_factor():
    # Without band limiting |Wk(1 Hz)| is 0.4886, not 0.482 (the 0.4 Hz high-pass takes
    # 1.3 %); 5 Hz and 100 rad/s barely move (1.0389, 0.7721).
    no_band = lambda f: abs(wk_ref(f, band_limited=False))  # noqa: E731
    assert no_band(1.0) == pytest.approx(0.4886, abs=1e-4)
    assert no_band(5.0) == pytest.approx(1.0389, abs=1e-4)
    assert no_band(100 / (2 * np.pi)) == pytest.approx(0.7721, abs=1e-4)
    # The (w6/w5)^2 trap of STYLE.md is a factor (3.35/2.37)^4 ~ 4 off.
    assert abs(wk_ref(1.0, inverted_step=True)) == pytest.approx(1.93, abs=0.01)


def _table_tolerance(value):
    # Table 3 gives integers above 100 and one decimal below. One unit, not half: at 16 Hz
    # the table says 768 where the formula gives 768.7.
    return 1.0 if value >= 100 else 0.1


@pytest.mark.parametrize("f", sorted(TABLE3))
def test_iso_table3(f):
    wk, wd = TABLE3[f]
    assert abs(analog_response(f, "Wk")) * 1000 == pytest.approx(wk, abs=_table_tolerance(wk))
    if wd is not None:
        got = abs(analog_response(f, "Wd")) * 1000
        assert got == pytest.approx(wd, abs=_table_tolerance(wd))


def test_table3_rejects_the_common_mistakes():
    # Dropping the band limiting or inverting the step factor fails the 1 Hz table value.
    assert abs(abs(wk_ref(1.0, band_limited=False)) * 1000 - 482) > 5
    assert abs(abs(wk_ref(1.0, inverted_step=True)) * 1000 - 482) > 500


def test_analog_response_matches_independent_formula():
    f = np.geomspace(0.05, 500, 400)
    np.testing.assert_allclose(analog_response(f, "Wk"), wk_ref(f), rtol=1e-12)
    np.testing.assert_allclose(analog_response(f, "Wd"), wd_ref(f), rtol=1e-12)


@pytest.mark.parametrize("name", WEIGHTINGS)
def test_sections_and_state_space_match_analog(name):
    f = np.r_[np.geomspace(0.5, 80, 200), 0.1, 100.0, 300.0]
    ref = analog_response(f, name)
    np.testing.assert_allclose(sections_response(analog_sections(name), f), ref, rtol=1e-10)
    np.testing.assert_allclose(weighting_state_space(name).frequency_response(f), ref,
                               rtol=1e-9)


@pytest.mark.parametrize("name", sorted(SEED_POLYNOMIALS))
def test_seed_sections_multiply_back_to_published_polynomials(name):
    num, den = SEED_POLYNOMIALS[name]
    rows = analog_sections(name)
    n = np.array([1.0])
    d = np.array([1.0])
    for row in rows:
        n, d = np.polymul(n, row[:3]), np.polymul(d, row[3:])
    n, d = np.trim_zeros(n, "f"), np.trim_zeros(d, "f")
    np.testing.assert_allclose(n / d[0], num, rtol=1e-9)
    np.testing.assert_allclose(d / d[0], den, rtol=1e-9)
    # Every section proper, so the state space exists section by section.
    for row in rows:
        assert np.trim_zeros(row[:3], "f").size <= np.trim_zeros(row[3:], "f").size


def test_seed_approximations_are_close_to_wk_in_the_body_band():
    f = np.geomspace(1.0, 20.0, 50)
    wk = abs(analog_response(f, "Wk"))
    # seed 001 is the better fit (5th order), seed 003 (3rd order) is within ~15 %.
    assert np.max(abs(abs(analog_response(f, "Wk_seed001")) / wk - 1)) < 0.06
    assert np.max(abs(abs(analog_response(f, "Wk_seed003")) / wk - 1)) < 0.15


@pytest.mark.parametrize("name, n_states", [("Wk", 8), ("Wd", 6), ("Wk_seed001", 5),
                                            ("Wk_seed003", 3)])
def test_state_space_structure(name, n_states):
    ss = weighting_state_space(name)
    A, B, C, D = ss
    assert A.shape == (n_states, n_states) and B.shape == (n_states, 1)
    assert C.shape == (1, n_states) and D.shape == (1, 1)
    assert D[0, 0] == 0.0  # strictly proper: a_w is a pure state output
    assert np.all(np.linalg.eigvals(A).real < 0)
    with pytest.raises(ValueError):
        A[0, 0] = 1.0  # read-only
    # Scaled sections: no companion-form w0^2 entries (3.9e5 for the 100 Hz low-pass).
    assert np.max(np.abs(A)) < 2 * 2 * np.pi * 100


def test_state_space_is_block_lower_triangular_in_section_order():
    A = weighting_state_space("Wk").A
    assert np.all(np.triu(A, 2) == 0.0)


def test_names_are_validated_case_insensitively():
    assert canonical_name("wk") == "Wk"
    assert canonical_name("WK_SEED003") == "Wk_seed003"
    with pytest.raises(ValueError, match="unknown weighting"):
        analog_sections("Wb")
