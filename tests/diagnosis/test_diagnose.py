"""End to end on short synthetic logs: the right explanation, or none when the holdout says so."""

import pytest

from suspension_gym.envs.diagnosis.diagnose import DiagnosisSettings, diagnose_files, load_logs
from suspension_gym.envs.diagnosis.report import build_report, markdown

FEW = ("damping_error", "spring_stiffness_error", "damper_asymmetry")


def test_parameter_error_is_found_and_fitted(tmp_path, nominal, make_pair):
    fit, hold = make_pair(tmp_path, nominal, {"damping_error": {"damping": 1800.0}}, seed=1)
    diag = diagnose_files([fit], [hold], DiagnosisSettings(candidates=FEW), progress=False)
    assert diag.selected is not None and diag.selected.names == ("damping_error",)
    assert diag.selected.terms[0].values["damping"] == pytest.approx(1800.0, rel=0.03)
    holdout_j = [s.j_holdout for s in diag.singles]
    assert holdout_j == sorted(holdout_j)  # best first
    # An asymmetric damper with equal coefficients is the same model: it may tie, not win.
    assert "damping_error" in {s.names[0] for s in diag.singles[:2]}
    assert diag.gap_after["overall"] < 1.1 * diag.noise["overall"]
    assert diag.gap_before["overall"] > 3 * diag.noise["overall"]
    assert diag.augmented.params.damping == pytest.approx(1800.0, rel=0.03)


def test_no_effect_means_no_selection(tmp_path, nominal, make_pair):
    fit, hold = make_pair(tmp_path, nominal, {}, seed=2)
    cands = ("tire_liftoff", "damping_error", "actuator_gain")
    diag = diagnose_files([fit], [hold], DiagnosisSettings(candidates=cands), progress=False)
    assert diag.selected is None
    assert diag.gap_before["overall"] < 1.1 * diag.noise["overall"]
    assert {s.names[0] for s in diag.singles} == set(cands)


def test_effect_absent_from_holdout_is_not_selected(tmp_path, nominal, make_pair):
    """Friction in the fit logs only: its fit explains them, but the holdout must veto it."""
    fit, hold = make_pair(tmp_path, nominal, {"coulomb_friction": {"friction_force": 150.0}}, seed=3,
                          hidden_holdout={}, duration=6.0)
    diag = diagnose_files([fit], [hold], DiagnosisSettings(candidates=("coulomb_friction",)), progress=False)
    friction = next(s for s in diag.singles if s.names == ("coulomb_friction",))
    assert friction.terms[0].values["friction_force"] == pytest.approx(150.0, rel=0.1)
    assert friction.j_fit < 0.5 * diag.gap_before["overall"] ** 2 or friction.gap_fit["overall"] < 0.05
    assert diag.selected is None


def test_bad_log_stops_before_any_work(tmp_path, nominal, make_pair):
    fit, hold = make_pair(tmp_path, nominal, {}, seed=4, duration=4.0)
    lines = hold.read_text().splitlines()
    lines[5] = lines[5].replace(lines[5].split(",")[3], "nan", 1)
    hold.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"holdout\.csv: column 'body_acc', row 5"):
        load_logs([fit], [hold])
    with pytest.raises(ValueError, match="both a fit and a holdout"):
        load_logs([fit], [fit])


def test_pair_of_mass_errors(tmp_path, nominal, make_pair):
    """Heavier body and wheel look like a softer tyre to a one-at-a-time search; the pair wins."""
    hidden = {"unsprung_mass_error": {"unsprung_mass": 47.0}, "sprung_mass_error": {"sprung_mass": 225.0}}
    fit, hold = make_pair(tmp_path, nominal, hidden, seed=35)
    cands = ("unsprung_mass_error", "sprung_mass_error", "tire_stiffness_error", "spring_stiffness_error",
             "damping_error")
    diag = diagnose_files([fit], [hold], DiagnosisSettings(candidates=cands), progress=False)
    assert diag.selected is not None
    assert set(diag.selected.names) == {"unsprung_mass_error", "sprung_mass_error"}
    assert diag.augmented.params.unsprung_mass == pytest.approx(47.0, rel=0.03)
    assert diag.augmented.params.sprung_mass == pytest.approx(225.0, rel=0.03)
    steps = {st["step"] for st in diag.steps}
    assert "screen" in steps and "remove" in steps
    md = markdown(build_report(diag))
    assert "| screen |" in md and "unsprung_mass_error" in md


def test_a_candidate_without_a_valid_start_is_skipped_not_fatal(tmp_path, nominal, make_pair, monkeypatch):
    from suspension_gym.envs.diagnosis import attribution

    fit, hold = make_pair(tmp_path, nominal, {"damping_error": {"damping": 1800.0}}, seed=1, duration=6.0)
    real = attribution.Attributor._objective

    def diverging(self, terms, logset, max_step):  # every replay with friction blows up
        if any(t.name == "coulomb_friction" for t in terms):
            return None
        return real(self, terms, logset, max_step)

    monkeypatch.setattr(attribution.Attributor, "_objective", diverging)
    cands = ("damping_error", "coulomb_friction")
    diag = diagnose_files([fit], [hold], DiagnosisSettings(candidates=cands), progress=False)
    assert diag.selected is not None and diag.selected.names == ("damping_error",)
    assert [s.names[0] for s in diag.singles] == ["damping_error"]
    assert diag.skipped["coulomb_friction"].startswith("fit failed: no start gave a finite replay")
    assert "coulomb_friction" in markdown(build_report(diag))
