"""Localisation finds an injected gap in the right band, window and regime."""

import numpy as np
import pytest

from suspension_gym.envs.diagnosis import synthetic as syn
from suspension_gym.envs.diagnosis.dataset import LogSet
from suspension_gym.envs.diagnosis.localize import bands, regimes, third_octave_bands, windows
from suspension_gym.envs.diagnosis.logs import MeasuredLog
from suspension_gym.envs.diagnosis.replay import Replayer

CHANNELS = ("body_acc", "wheel_acc", "susp_defl")


def _logset(nominal, inject):
    """A holdout set whose measurement is the nominal replay plus ``inject(t, name, clean)``."""
    exc = syn.excitation(np.random.default_rng(4), 16.0, 0.005, 14.0, syn.static_weight(nominal))
    bare = MeasuredLog("bare.csv", nominal, exc.time, exc.road[:, None], exc.force[:, None], {}, True)
    rep = Replayer([bare]).run(nominal)
    outputs = {c: rep.channel(0, c) + inject(exc.time, c, rep.channel(0, c)) for c in CHANNELS}
    log = MeasuredLog("hold.csv", nominal, exc.time, exc.road[:, None], exc.force[:, None], outputs, True)
    hold = LogSet([log], CHANNELS)
    return hold, hold.predict(nominal)


def test_third_octave_bands():
    b = third_octave_bands(0.5, 90.0)
    centres = [c for c, _, _ in b]
    assert centres[0] == pytest.approx(10 ** -0.2) and centres[-1] == pytest.approx(10 ** 1.9)
    assert all(lo >= 0.5 and hi <= 90.0 and lo < c < hi for c, lo, hi in b)
    np.testing.assert_allclose(np.diff(np.log10(centres)), 0.1)


def test_sinusoidal_gap_lands_in_its_band(nominal):
    def inject(t, c, clean):
        return 0.2 * np.std(clean) * np.sin(2 * np.pi * 8.0 * t) if c == "body_acc" else 0.0 * t

    hold, nom = _logset(nominal, inject)
    out = bands(hold, nom, nom)
    top = max(out, key=lambda b: b["channels"]["body_acc"]["residual_share"])
    assert top["low_hz"] <= 8.0 <= top["high_hz"]
    assert top["channels"]["body_acc"]["residual_share"] > 0.8
    assert out[0]["channels"]["wheel_acc"]["gap"] == pytest.approx(0.0, abs=1e-9)
    ratio = top["channels"]["body_acc"]["road_frf_ratio"]
    assert ratio is not None and np.isfinite(ratio)


def test_burst_is_the_worst_window(nominal):
    def inject(t, c, clean):
        return np.where((t > 9.0) & (t < 10.0), 0.5 * np.std(clean), 0.0)

    hold, nom = _logset(nominal, inject)
    worst = windows(hold, nom, nom)
    assert worst[0]["start"] <= 9.0 + 0.5 and worst[0]["end"] >= 10.0 - 0.5
    assert worst[0]["share"] > 0.5
    spans = [(w["start"], w["end"]) for w in worst]
    assert all(a2 >= b1 or a1 >= b2 for i, (a1, b1) in enumerate(spans) for a2, b2 in spans[i + 1:])


def test_regimes_partition_and_concentrate(nominal):
    def inject(t, c, clean):
        return 0.0 * t

    hold, nom = _logset(nominal, inject)
    v = nom.channel(0, "susp_vel")[hold.start[0]:]
    v_low = 0.25 * np.sqrt(np.mean(v ** 2))
    # Gap only while compressing: the compression regime must concentrate it.
    comp = np.concatenate([np.zeros(hold.start[0], bool), v < -v_low])

    def inject_comp(t, c, clean):
        return np.where(comp, 0.3 * np.std(clean), 0.0)

    hold, nom = _logset(nominal, inject_comp)
    regs = {r["regime"]: r for r in regimes(hold, nom, nom)}
    assert set(regs) == {"compression", "rebound", "low_relative_velocity", "large_deflection",
                         "tire_load_near_zero", "actuator_active"}
    total = sum(regs[r]["fraction"] for r in ("compression", "rebound", "low_relative_velocity"))
    assert total == pytest.approx(1.0)
    assert regs["compression"]["concentration"] > 2.0
    assert regs["rebound"]["gap"]["overall"] == pytest.approx(0.0, abs=1e-9)
