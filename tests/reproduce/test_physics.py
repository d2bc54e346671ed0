"""Physics checks of the reproductions: against the papers' numbers, closed forms and invariants.

These compute from the models; none compares against a stored output of the reproduction
code itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from suspension_gym.envs.physics.params import GRAVITY
from suspension_gym.envs.reproduce import seed001, seed002, seed003, seed003_model, seed003_mounts
from suspension_gym.envs.reproduce.processing import (
    dominant_frequency,
    measured_derivatives,
    rigid_wheel_envelope,
)
from suspension_gym.envs.reproduce.spectral import peak_in_band
from suspension_gym.envs.roads import Step

F = np.geomspace(0.01, 200.0, 600)


@pytest.mark.parametrize(("m2", "paper"), [(0.0, 13.15), (17.6, 10.8), (40.0, 9.07)])
def test_seed003_unsprung_frequency_matches_paper(m2, paper):
    _, f_u = seed003.modal_frequencies(m2)
    assert f_u == pytest.approx(paper, rel=0.02)


def test_seed003_sprung_frequency_is_spring_in_series_with_tyre():
    # Coupled body mode ~ sqrt(k_series / m4): below eq 28's sqrt(k4 / m4) = 1.559 Hz.
    f_s, _ = seed003.modal_frequencies(17.6)
    k = 18e3 * 230e3 / (18e3 + 230e3)
    assert f_s == pytest.approx(np.sqrt(k / 187.5) / (2 * np.pi), rel=0.01)
    assert f_s < seed003.approx_frequencies(17.6)[0]


def test_seed003_comfort_damping_below_holding_damping():
    c_com, aw = seed003.optimal_damping(17.6, F, 0)
    c_hold, eta = seed003.optimal_damping(17.6, F, 1)
    assert 150 < c_com < 1000 < c_hold < 5000
    # Each optimum is a minimum of its own metric.
    for c in (0.7 * c_com, 1.4 * c_com):
        assert seed003_model.ride_rms(seed003_model.rigid_params(17.6, c), F)[0] > aw
    for c in (0.7 * c_hold, 1.4 * c_hold):
        assert seed003_model.ride_rms(seed003_model.rigid_params(17.6, c), F)[1] > eta


def test_seed003_closed_form_matches_time_domain():
    # Same road PSD convention (one-sided, eq 12 filter) in the generator and the closed
    # form: the mean of 10 s runs must straddle the expectation.
    params = seed003_model.rigid_params(17.6, 1000.0)
    aw_cf, eta_cf = seed003_model.ride_rms(params, F)
    aw, eta = seed003_model.simulate_ride(params, seed003_model.roads(8, 11), dt=2e-3)
    assert np.mean(aw) == pytest.approx(aw_cf, rel=0.12)
    assert np.mean(eta) == pytest.approx(eta_cf, rel=0.12)


def test_seed003_mounts_optimum_and_power():
    a_opt, eta_opt = seed003_mounts.optimal_alpha(F)
    assert 0.02 < a_opt < 0.12  # paper: 48.94 mm, inside its 10 mm - 1 m sweep
    rigid = seed003_model.base_params().replace(lower_mount=None, upper_mount=None)
    aw_r, eta_r = seed003_model.ride_rms(rigid, F)
    aw_o, _ = seed003_model.ride_rms(seed003_model.mounted_params(a_opt, a_opt), F)
    assert eta_opt < eta_r and aw_o < aw_r  # mounts improve both, as the paper finds
    # Very stiff mounts reduce to the rigid model.
    aw_s, eta_s = seed003_model.ride_rms(seed003_model.mounted_params(100.0, 100.0), F)
    assert aw_s == pytest.approx(aw_r, rel=2e-3) and eta_s == pytest.approx(eta_r, rel=2e-3)
    # Closed-form dashpot power against the time-domain energy balance.
    params = seed003_model.mounted_params(a_opt, a_opt)
    power = seed003_mounts.mount_power(params, F)
    td = seed003_mounts.mount_forces_time_domain(params, seed003_model.roads(6, 5), dt=2e-3)
    for m in ("lower_mount", "upper_mount"):
        assert 0.3 < power[m] < 10.0
        assert np.mean(td[f"{m}_power"]) == pytest.approx(power[m], rel=0.2)


def test_seed002_psd_peak_grows_and_moves_down_with_unsprung_mass():
    f = np.linspace(0.2, 40.0, 2000)
    ana = seed002._analytic(f)
    peaks = [peak_in_band(f, ana[m]["body_acc"], seed002.WHEEL_BAND) for m in seed002.UNSPRUNG_MASSES]
    freqs, values = zip(*peaks)
    assert np.all(np.diff(values) > 0) and np.all(np.diff(freqs) < 0)
    # The peak is the wheel-hop mode: near sqrt((k1 + k2) / m_u) / 2 pi.
    assert freqs[0] == pytest.approx(np.sqrt(208e3 / 45.0) / (2 * np.pi), rel=0.2)


def test_seed001_linear_model_is_symmetric_bilinear_is_not():
    sym = seed001.simulate_cases("ice", "sym", window=4.0)
    for seat in ("front", "rear"):
        up, down = seed001._metrics(sym["step_up"][seat]), seed001._metrics(sym["step_down"][seat])
        assert up[1] == pytest.approx(down[1], rel=1e-9)
        # Rear seat (1.03 m behind the CG) feels the pitch more than the front (0.26 m).
    for case in seed001.CASES:
        assert seed001._metrics(sym[case]["rear"])[1] > seed001._metrics(sym[case]["front"])[1]
    bil = seed001.simulate_cases("ice", "bilinear", window=1.5)
    up, down = seed001._metrics(bil["step_up"]["front"]), seed001._metrics(bil["step_down"]["front"])
    # Hitting a step up compresses the strut (soft 650 N s/m), a step down extends it (2200).
    assert down[1] > 1.5 * up[1]


def test_measurement_processing_recovers_derivatives():
    t = np.arange(0.0, 4.0, 1e-3)
    f0, amp = 3.0, 0.01
    tp, _, v, a = measured_derivatives(t, amp * np.sin(2 * np.pi * f0 * t))
    mid = (tp > 0.5) & (tp < 3.0)  # away from the filter's end transients
    w = 2 * np.pi * f0
    assert np.max(np.abs(v[mid])) == pytest.approx(w * amp, rel=0.02)
    assert np.max(np.abs(a[mid])) == pytest.approx(w * w * amp, rel=0.03)
    assert dominant_frequency(tp[mid], v[mid]) == pytest.approx(f0, abs=0.05)
    # Content well above the 16 Hz cut-off is removed.
    _, _, _, a_hi = measured_derivatives(t, 1e-4 * np.sin(2 * np.pi * 40.0 * t))
    assert np.max(np.abs(a_hi[mid])) < 0.02 * (2 * np.pi * 40.0) ** 2 * 1e-4


def test_rigid_wheel_envelope_of_a_step():
    radius, h = 0.29, 0.044
    env = rigid_wheel_envelope(Step(height=h, position=1.0, ramp=0.0), radius, 0.0, 2.0, dx=5e-4)
    x = env.x
    reach = np.sqrt(2 * radius * h - h * h)  # the rim touches the edge this far ahead of it
    assert np.all(env.z[x < 1.0 - reach - 1e-3] == 0.0)
    assert env.z[np.searchsorted(x, 1.0)] == pytest.approx(h, abs=1e-6)
    xm = 1.0 - reach / 2
    expect = np.sqrt(radius ** 2 - (1.0 - xm) ** 2) - radius + h  # on the arc around the edge
    assert np.interp(xm, x, env.z) == pytest.approx(expect, abs=5e-4)
    assert np.all(np.diff(env.z) >= -1e-12)


def test_seed000_contact_is_unilateral_and_static_load_consistent():
    from suspension_gym.envs.config import load_vehicle

    for name, mass in (("fiat_panda_rear_quarter_car", 214.6),
                       ("fiat_panda_rear_in_wheel_motor_quarter_car", 250.6)):
        v = load_vehicle(name)
        model = v.build()
        assert model.static_tire_loads[0] == pytest.approx(mass * GRAVITY)
        tc = v.effects.tire_contact
        delta0 = (mass * GRAVITY / tc.stiffness) ** (1 / tc.exponent)
        # The linear tyre stiffness of the file is the contact law's tangent at static load.
        tangent = tc.exponent * tc.stiffness * delta0 ** (tc.exponent - 1)
        assert v.params.tire_stiffness == pytest.approx(tangent, rel=1e-6)
