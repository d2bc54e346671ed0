"""Parallel fits and the nonlinear replay cache change the wall time of a diagnosis, nothing else."""

import pytest

from suspension_gym.envs.diagnosis import replay as replay_mod
from suspension_gym.envs.diagnosis.diagnose import DiagnosisSettings, diagnose_files
from suspension_gym.envs.diagnosis.parallel import FitPool, default_workers

CANDS = ("coulomb_friction", "damping_error", "sensor_offset.wheel_acc")
"""A nonlinear effect (its replays are cached, its score tests run in the pool), a linear
parameter error and a sensor map (scored and fitted on top of friction from its cached replay)."""


def _summary(diag):
    sel = None if diag.selected is None else [(t.name, t.values) for t in diag.selected.terms]
    return (sel, diag.gap_after, diag.evaluations, [(s.names, s.j_fit, s.j_holdout) for s in diag.singles],
            diag.steps)


def test_workers_and_cache_change_nothing_but_the_work(tmp_path, nominal, make_pair, monkeypatch):
    hidden = {"coulomb_friction": {"friction_force": 150.0}, "damping_error": {"damping": 1800.0}}
    fit, hold = make_pair(tmp_path, nominal, hidden, seed=7, duration=4.0)
    calls = {"n": 0}

    def counting(original):
        def wrapped(self, *args, **kwargs):
            calls["n"] += 1
            return original(self, *args, **kwargs)
        return wrapped

    # A nonlinear replay is one whole-log pass with numba, segments without it: count both.
    for name in ("_sequential_step", "_segmented"):
        monkeypatch.setattr(replay_mod.Replayer, name, counting(getattr(replay_mod.Replayer, name)))
    serial = diagnose_files([fit], [hold], DiagnosisSettings(candidates=CANDS), progress=False)
    with_cache, calls["n"] = calls["n"], 0
    assert serial.selected is not None and set(serial.selected.names) >= {"coulomb_friction", "damping_error"}
    assert any(s["step"] == "screen" for s in serial.steps)  # a forward step ran its score test
    parallel = diagnose_files([fit], [hold], DiagnosisSettings(candidates=CANDS, workers=2), progress=False)
    assert _summary(parallel) == _summary(serial)
    calls["n"] = 0
    monkeypatch.setattr(replay_mod, "NONLINEAR_CACHE", 0)
    uncached = diagnose_files([fit], [hold], DiagnosisSettings(candidates=CANDS), progress=False)
    assert _summary(uncached) == _summary(serial)
    assert with_cache < calls["n"]  # the sensor map on top of friction reused its replay


def test_settings_and_pool_refuse_bad_worker_counts():
    with pytest.raises(ValueError, match="workers"):
        DiagnosisSettings(workers=0)
    with pytest.raises(ValueError, match="at least 2"):
        FitPool(None, 1)
    assert 1 <= default_workers() <= 4
