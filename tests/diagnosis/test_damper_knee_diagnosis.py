"""The damper knee as a diagnosis candidate and in the independent family's answer key."""

import numpy as np
import pytest

from suspension_gym.envs.diagnosis.candidates import build_candidates
from suspension_gym.envs.diagnosis.diagnose import DiagnosisSettings, diagnose_files
from suspension_gym.envs.diagnosis.truth_cases import knee_equivalent
from suspension_gym.envs.diagnosis.truth_laws import KneeDamper


def _sides(law_reb, law_comp, v):
    out = []
    for law, sel in ((law_reb, v > 0), (law_comp, v < 0)):
        s = np.abs(v[sel])
        out.append((s, np.array([law.magnitude(float(x)) for x in s])))
    return out


def test_answer_key_recovers_a_sharp_knee_and_its_sides():
    v = np.random.default_rng(0).normal(0.0, 0.12, 6000)
    sides = _sides(KneeDamper(3000.0, 1200.0, 0.1), KneeDamper(900.0, 360.0, 0.1), v)
    c_reb, c_comp, knee, ratio = knee_equivalent(*sides)
    assert (c_reb, c_comp, knee, ratio) == pytest.approx((3000.0, 900.0, 0.1, 0.4), rel=1e-4)


def test_answer_key_has_no_knee_when_linear_or_out_of_reach():
    v = np.random.default_rng(1).normal(0.0, 0.12, 6000)
    nearly_linear = KneeDamper(2000.0, 1900.0, 0.1)
    assert knee_equivalent(*_sides(nearly_linear, nearly_linear, v)) is None
    beyond = KneeDamper(2000.0, 500.0, 0.6)  # 5 sigma: almost no sample above the knee
    assert knee_equivalent(*_sides(beyond, beyond, v)) is None


def test_knee_candidate_relevance(nominal):
    defl = 0.02 * np.sin(np.linspace(0.0, 60.0, 4000))  # rates up to ~0.06 m/s at dt 5 ms
    cands, _ = build_candidates(nominal, defl, has_force=True, dt=0.005)
    knee = next(c for c in cands if c.name == "damper_knee")
    assert 0.05 < knee.scale < 0.07
    assert "linear damper" in knee.irrelevance({"knee_velocity": 0.03, "high_speed_ratio": 0.9}, nominal)
    assert "95th percentile" in knee.irrelevance({"knee_velocity": 0.08, "high_speed_ratio": 0.4}, nominal)
    assert knee.irrelevance({"knee_velocity": 0.03, "high_speed_ratio": 0.4}, nominal) is None
    ci = {"high_speed_ratio": (0.3, 1.2), "knee_velocity": (0.02, 0.04)}
    assert "contains 1" in knee.irrelevance({"knee_velocity": 0.03, "high_speed_ratio": 0.4}, nominal, ci)
    # Below the strut speeds' lower quartile a knee is a force step at rest (friction's shape):
    # the fit may not go there, and a bound retry may not widen it.
    speed = np.abs(np.diff(defl)) / 0.005
    spec = knee.specs[0]
    assert spec.name == "knee_velocity" and spec.hard == (True, False)
    assert spec.lower == pytest.approx(np.quantile(speed, 0.25))
    assert spec.at_bound(spec.lower) is None and spec.at_bound(spec.upper) == "upper"


def test_a_digressive_damper_is_named_a_knee_not_friction(tmp_path, nominal, make_pair):
    c = nominal.params.damping
    hidden = {"damper_knee": {"knee_velocity": 0.12, "high_speed_ratio": 0.4},
              "damping_error": {"damping": 1.4 * c}}
    fit, hold = make_pair(tmp_path, nominal, hidden, seed=21)
    cands = ("damper_knee", "coulomb_friction", "damping_error", "damper_asymmetry")
    diag = diagnose_files([fit], [hold], DiagnosisSettings(candidates=cands), progress=False)
    assert diag.selected is not None and set(diag.selected.names) == {"damper_knee", "damping_error"}
    values = {t.name: t.values for t in diag.selected.terms}
    assert values["damper_knee"]["knee_velocity"] == pytest.approx(0.12, rel=0.15)
    assert values["damper_knee"]["high_speed_ratio"] == pytest.approx(0.4, rel=0.15)
    assert diag.augmented.params.damping == pytest.approx(1.4 * c, rel=0.15)
