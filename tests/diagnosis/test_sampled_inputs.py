"""Sampled inputs: logged road and force measured through the acquisition, not a held command."""

import numpy as np
import pytest

from suspension_gym.envs.diagnosis import family_cases as fc
from suspension_gym.envs.diagnosis.dataset import LogSet
from suspension_gym.envs.diagnosis.diagnose import DiagnosisSettings, diagnose_files
from suspension_gym.envs.diagnosis.logs import read_log
from suspension_gym.envs.diagnosis.reconstruction import sampled_inputs
from suspension_gym.envs.diagnosis.report import build_report, markdown
from suspension_gym.envs.diagnosis.variant import Variant

QUIET = {"white_noise": (0.0, 0.0), "coloured_noise": (0.0, 0.0), "lsb": 0.0, "jitter": 0.0,
         "gain_error": 0.0, "bias": 0.0}
"""Chain overrides: the anti-alias filter alone."""
UNFILTERED = {**QUIET, "cutoff_ratio": 0.0}
"""No filter either: the command is logged exactly as the truth holds it."""


def _family_case(tmp_path, monkeypatch, nominal, chain: dict | None, duration: float, name="none_chain"):
    """Fit and holdout logs of a family case, its measurement chain overridden by ``chain``."""
    if chain is not None:
        original = fc.MeasurementChain
        monkeypatch.setattr(fc, "MeasurementChain", lambda **kw: original(**{**kw, **chain}))
    index = [s.name for s in fc.CASE_PLAN].index(name)
    rec = fc.generate_case(fc.CASE_PLAN[index], nominal, 0, index, tmp_path, duration, 200.0)
    return rec["paths"]["fit"], rec["paths"]["holdout"]


def _gaps(path, nominal) -> tuple[float, float]:
    log = read_log(path)
    ls = LogSet([log], log.channels)
    return tuple(ls.gap(ls.predict_variant(Variant(nominal, sampled_inputs=s)))["overall"]
                 for s in (False, True))


def test_reconstruction_of_sampled_sines_is_band_limited():
    """Interior values against the analytic ones: held values are the in-band staircase
    (half a step ahead over the hold's droop), road nodes undo the straight line's droop, the
    direct terms see the signal at the sample instant, delayed by the dead time."""
    dt, f0, delay = 0.005, 7.0, 0.0123
    t = np.arange(800) * dt
    w = 2 * np.pi * f0
    x = np.column_stack([np.sin(w * t), np.cos(w * t)])
    s = sampled_inputs(x, x, dt, delay)
    mid = slice(200, 600)
    droop = np.sinc(f0 * dt)
    held = np.column_stack([np.sin(w * (t + dt / 2 - delay)), np.cos(w * (t + dt / 2 - delay))]) / droop
    assert s.force[mid] == pytest.approx(held[mid], abs=1e-3)
    assert s.road[mid] == pytest.approx(x[mid] / droop**2, abs=1e-3)
    now = np.column_stack([np.sin(w * (t - delay)), np.cos(w * (t - delay))])
    assert s.force_now[mid] == pytest.approx(now[mid], abs=1e-3)
    assert s.road_now is not None and np.array_equal(s.road_now, x)
    rate = w * np.column_stack([np.cos(w * t), -np.sin(w * t)])
    assert s.rate_now[mid] == pytest.approx(rate[mid], rel=0.01, abs=0.01 * w)
    # The staircase of the held values has the sine's mean over every interval, to O(dt^2).
    exact = (np.cos(w * t[mid]) - np.cos(w * (t[mid] + dt))) / (w * dt)
    plain = sampled_inputs(x[:, :1], x[:, :1], dt)
    assert plain.force[mid, 0] == pytest.approx(exact, abs=0.01)


def test_filtered_inputs_need_the_sampled_reading(tmp_path, monkeypatch, nominal):
    """The family's anti-alias filter acts on road and force too: held, the command is half a
    sample late against the outputs (the gap of a car equal to its nominal model is ~0.05);
    read as samples of band-limited signals the gap falls below a fifth of that. Unfiltered, the
    logged command is the held one, and the held reading is the right one."""
    _, holdout = _family_case(tmp_path / "filtered", monkeypatch, nominal, QUIET, 6.0)
    held, sampled = _gaps(holdout, nominal)
    assert held > 0.03
    assert sampled < 0.2 * held
    monkeypatch.undo()
    _, holdout = _family_case(tmp_path / "exact", monkeypatch, nominal, UNFILTERED, 6.0)
    held, sampled = _gaps(holdout, nominal)
    assert held < 0.5 * sampled


def test_nonlinear_and_delayed_sampled_replays_agree(tmp_path, monkeypatch, nominal):
    """Sampled inputs through each replay path: exact linear, RK4 segmented, RK4 sequential."""
    _, holdout = _family_case(tmp_path, monkeypatch, nominal, QUIET, 5.0)
    log = read_log(holdout)
    ls = LogSet([log], log.channels)
    tiny = nominal.with_effects({"coulomb_friction": {"friction_force": 1e-3}})
    for delay in (0.0, 0.0071):
        ref = ls.predict_variant(Variant(nominal, delay=delay, sampled_inputs=True))
        for mode in ("segmented", "sequential"):
            other = ls.predict_variant(Variant(tiny, delay=delay, sampled_inputs=True), mode=mode)
            for c in log.channels:
                a, b = ls.predicted(ref, c)[0], ls.predicted(other, c)[0]
                assert np.sqrt(np.mean((a - b) ** 2)) < 2e-3 * np.sqrt(np.mean(a**2)), (delay, mode, c)


def test_no_effect_case_is_no_gap_with_sampled_inputs(tmp_path, nominal):
    """A family car equal to its nominal model, full measurement chain: nothing selected, the
    chain's sampled inputs bring the gap to the noise floor, outcome "no gap"."""
    fit, holdout = _family_case(tmp_path, None, nominal, None, 8.0)
    cands = ("sampled_inputs", "measurement_delay", "tire_stiffness_error", "unsprung_mass_error",
             "sprung_mass_error")
    diag = diagnose_files([fit], [holdout], DiagnosisSettings(candidates=cands), progress=False)
    report = build_report(diag)
    assert report["selected"] == []
    assert report["measurement_chain"]["terms"] == ["sampled_inputs"]
    assert report["measurement_chain"]["sampled_inputs"]
    assert report["outcome"] == "no gap", report["verdict"]
    assert diag.gap_after["overall"] < 0.6 * diag.gap_before["overall"]
    assert "sampled" in markdown(report)
    assert diag.augmented.params == nominal.params


def test_held_command_logs_do_not_take_sampled_inputs(tmp_path, nominal, make_pair):
    """Catalogue-style logs (command logged as issued, outputs unfiltered): the sampled reading
    only makes the replay worse and is not selected."""
    fit, holdout = make_pair(tmp_path, nominal, {}, seed=3, duration=6.0)
    diag = diagnose_files([fit], [holdout], DiagnosisSettings(candidates=("sampled_inputs", "damping_error")),
                          progress=False)
    assert diag.chain is None and diag.selected is None
    single = next(s for s in diag.singles if s.names == ("sampled_inputs",))
    assert single.j_holdout > diag.gap_before["overall"] ** 2


def test_control_check_treats_a_chain_only_variant_as_nominal(monkeypatch, nominal):
    """The logs' reading (sampled inputs) is no change of the car: the control check designs no
    augmented controller for it."""
    from suspension_gym.envs.diagnosis import control_check as cc

    designed = []
    monkeypatch.setattr(cc, "design", lambda vehicle, *a, name="nominal", **k: designed.append(name) or name)
    row = {"a_w": 1.0, "tyre_load": 0.1, "stable": True}
    monkeypatch.setattr(cc, "predict", lambda ctrl, vehicle, road: dict(row))
    monkeypatch.setattr(cc, "truth_run", lambda ctrl, truth, road: dict(row))
    cc.control_check(None, nominal, Variant(nominal, sampled_inputs=True), road=object())
    assert designed == ["nominal"]
    cc.control_check(None, nominal, Variant(nominal, gain=-1.0, sampled_inputs=True), road=object())
    assert designed == ["nominal", "nominal", "augmented"]
