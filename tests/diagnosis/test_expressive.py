"""What real logs need: one-sided stops, signed gains, dead time, sensor maps, intervals, tolerance."""

import numpy as np
import pytest

from suspension_gym.envs.diagnosis import synthetic as syn
from suspension_gym.envs.diagnosis.candidates import ParamSpec, build_candidates
from suspension_gym.envs.diagnosis.dataset import LogSet
from suspension_gym.envs.diagnosis.diagnose import DiagnosisSettings, diagnose_files
from suspension_gym.envs.diagnosis.logs import read_log
from suspension_gym.envs.diagnosis.report import build_report, markdown
from suspension_gym.envs.diagnosis.uncertainty import intervals
from suspension_gym.envs.diagnosis.variant import Variant, delayed_command
from suspension_gym.envs.physics.effects import BumpStop, Effects


def test_one_sided_stop_acts_on_its_side_only(nominal):
    stop = {"clearance": 0.01, "stiffness": 1e5, "rebound_stiffness": 0.0}
    model = nominal.with_effects({"bump_stop": stop}).build()
    free = nominal.build()
    x = np.zeros((2, model.n_states))
    x[0, 0], x[1, 0] = 0.03, -0.03  # body up (rebound 30 mm), body down (compression 30 mm)
    zero = np.zeros((2, 1))
    extra = model.rhs(x, zero, zero, zero) - free.rhs(x, zero, zero, zero)
    assert np.allclose(extra[0], 0.0)  # rebound: no stop
    body_acc = extra[1, model.n_states // 2]
    assert body_acc == pytest.approx(1e5 * 0.02 / nominal.params.sprung_mass, rel=1e-9)
    with pytest.raises(ValueError, match="both 0"):
        BumpStop(clearance=0.01, stiffness=0.0, rebound_stiffness=0.0)
    assert (
        Effects.from_mapping(
            {"bump_stop": {"clearance": 0.02, "stiffness": 1e5}}
        ).bump_stop.rebound_stiffness
        == 1e5
    )


def test_delayed_command_is_the_interval_mean_of_the_delayed_hold():
    rng = np.random.default_rng(0)
    u = rng.normal(size=(50, 1))
    dt, delay = 0.01, 0.0237
    out = delayed_command(u, delay, dt)
    fine = 1000
    t = (np.arange(49 * fine) + 0.5) * dt / fine
    idx = np.floor((t - delay) / dt).astype(int)
    held = np.where(idx >= 0, u[np.clip(idx, 0, None), 0], 0.0)
    assert out[:49, 0] == pytest.approx(held.reshape(49, fine).mean(axis=1), abs=2e-3)
    assert np.array_equal(delayed_command(u, 3 * dt, dt)[3:], u[:-3])
    assert delayed_command(u, 0.0, dt) is u


def test_replay_delay_matches_the_core_dead_time(tmp_path, nominal, make_pair):
    fit, _ = make_pair(tmp_path, nominal, {}, seed=5, duration=4.0)
    log = read_log(fit)
    ls = LogSet([log], log.channels)
    delay = 2 * log.dt
    ours = ls.predict_variant(Variant(nominal, delay=delay))
    core = ls.predict(nominal.with_effects({"actuator_lag": {"time_constant": 0.0, "delay": delay}}))
    for c in log.channels:
        a, b = ls.predicted(ours, c)[0], ls.predicted(core, c)[0]
        assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(b))


def test_sensor_map_applies_to_its_channel(tmp_path, nominal, make_pair):
    fit, _ = make_pair(tmp_path, nominal, {}, seed=6, duration=4.0)
    log = read_log(fit)
    ls = LogSet([log], log.channels)
    base = ls.predict_variant(Variant(nominal))
    mapped = ls.predict_variant(Variant(nominal).with_sensor("body_acc", gain=-2.0, offset=9.81))
    assert np.allclose(mapped.channel(0, "body_acc"), -2.0 * base.channel(0, "body_acc") + 9.81)
    assert np.array_equal(mapped.channel(0, "wheel_acc"), base.channel(0, "wheel_acc"))


def test_clustered_intervals_cover_under_coloured_noise():
    """Least squares with AR(1) residuals: the window-clustered interval keeps close to 95 %
    coverage (sandwich estimators run a little low with 40 clusters) where the white-noise
    formula covers about a third of the time."""
    from scipy.signal import lfilter

    rng = np.random.default_rng(1)
    n, win, trials = 4000, 100, 300
    ids = np.arange(n) // win
    x = np.sin(np.linspace(0, 60, n))
    spec = [(0, ParamSpec("a", -10, 10, (0.0,), log=False))]
    hits, naive_hits = 0, 0
    for _ in range(trials):
        e = lfilter([1.0], [1.0, -0.9], rng.normal(size=n))
        a_hat = float(x @ (2.0 * x + e) / (x @ x))
        r = a_hat * x - (2.0 * x + e)
        lo, hi = intervals(x[:, None], r, ids, spec, np.array([a_hat]), ["t"])["t"]["a"]
        hits += lo <= 2.0 <= hi
        sd = np.sqrt(r @ r / (n - 1) / (x @ x))
        naive_hits += abs(a_hat - 2.0) <= 1.96 * sd
    assert hits >= 0.87 * trials
    assert naive_hits <= 0.5 * trials


def test_tolerance_and_bounds(nominal):
    cands, _ = build_candidates(
        nominal, np.linspace(-0.04, 0.04, 400), has_force=True, channels={"body_acc": 1.5}
    )
    by = {c.name: c for c in cands}
    k = nominal.params.tire_stiffness
    tyre = by["tire_stiffness_error"]
    assert "tolerance" in tyre.irrelevance({"tire_stiffness": 1.008 * k}, nominal)
    assert (
        tyre.irrelevance({"tire_stiffness": 1.2 * k}, nominal, {"tire_stiffness": (1.1 * k, 1.3 * k)})
        is None
    )
    assert "uncertainty" in tyre.irrelevance(
        {"tire_stiffness": 1.2 * k}, nominal, {"tire_stiffness": (0.9 * k, 1.5 * k)}
    )
    asym = by["damper_asymmetry"]
    assert "symmetric" in asym.irrelevance(
        {"rebound_damping": 2000.0, "compression_damping": 1900.0}, nominal
    )
    assert by["actuator_gain"].irrelevance({"gain": -0.9}, nominal) is None
    assert by["sensor_offset.body_acc"].irrelevance({"offset": 9.81}, nominal) is None
    # A sensor gain a few per cent off is a calibration tolerance, not an effect.
    assert "tolerance" in by["sensor_gain.body_acc"].irrelevance({"gain": 0.969}, nominal)
    assert by["sensor_gain.body_acc"].irrelevance({"gain": 0.88}, nominal) is None
    assert by["sensor_offset.body_acc"].irrelevance({"offset": 0.01}, nominal) is not None
    assert by["rebound_stop"].irrelevance({"clearance": 0.5, "stiffness": 1e5}, nominal) is not None
    spec = by["actuator_gain"].specs[0]
    assert spec.at_bound(9.999) == "upper" and spec.widened("upper").upper > 10
    lag = by["actuator_lag"].specs[0]
    assert lag.at_bound(lag.lower) is None  # a lag at its floor is no lag, not a bound hit
    assert (
        by["actuator_lag"].report({"time_constant": lag.lower, "delay": 0.01}, nominal)["time_constant"]
        == 0
    )


def _logs_with(tmp_path, nominal, seed, gain=1.0, offset=0.0, hidden=None, duration=10.0):
    rng = np.random.default_rng(seed)
    weight = syn.static_weight(nominal)
    paths = []
    for name, speeds in (("fit", syn.FIT_SPEEDS), ("holdout", syn.HOLDOUT_SPEEDS)):
        exc = syn.excitation(rng, duration, 0.005, float(rng.uniform(*speeds)), weight)
        car = syn.truth_car(nominal, [syn.Hidden(k, v) for k, v in (hidden or {}).items()])
        car = syn.TruthCar(car.params, car.effects, gain)
        measured, _ = syn.measure(car, exc, rng, noise=(0.015, 0.02))
        measured["body_acc"] = measured["body_acc"] + offset
        paths.append(syn.write_case_log(tmp_path / f"{name}.csv", nominal, exc, measured))
    return paths


def test_reversed_command_is_a_signed_gain(tmp_path, nominal):
    fit, hold = _logs_with(tmp_path, nominal, seed=7, gain=-0.8)
    cands = ("actuator_gain", "actuator_lag", "damping_error")
    diag = diagnose_files([fit], [hold], DiagnosisSettings(candidates=cands), progress=False)
    assert diag.selected is not None and diag.selected.names == ("actuator_gain",)
    assert diag.gain == pytest.approx(-0.8, rel=0.03)
    report = build_report(diag)
    assert "reversed" in report["augmented"]["note"]
    lo, hi = report["selected"][0]["intervals_95"]["gain"]
    assert lo < -0.8 < hi and hi - lo < 0.1


def test_gravity_in_the_accelerometer_is_a_sensor_offset(tmp_path, nominal):
    fit, hold = _logs_with(tmp_path, nominal, seed=8, offset=9.81)
    cands = ("sensor_offset", "sensor_gain", "sprung_mass_error", "damping_error")
    diag = diagnose_files([fit], [hold], DiagnosisSettings(candidates=cands), progress=False)
    assert diag.selected is not None and diag.selected.names == ("sensor_offset.body_acc",)
    assert diag.variant.sensor("body_acc")[1] == pytest.approx(9.81, rel=0.02)
    assert diag.augmented.params == nominal.params
    report = build_report(diag)
    assert report["outcome"] == "explained" and report["verdict"].startswith("explained")
    assert "correct the measurement" in report["augmented"]["note"]


def test_tiny_parameter_change_is_nominal_within_tolerance(tmp_path, nominal):
    """A 1 % tyre-stiffness error improves the holdout a little; it is reported, not selected."""
    k = nominal.params.tire_stiffness
    fit, hold = _logs_with(
        tmp_path, nominal, seed=9, hidden={"tire_stiffness_error": {"tire_stiffness": 1.01 * k}}
    )
    cands = ("tire_stiffness_error", "damping_error")
    diag = diagnose_files([fit], [hold], DiagnosisSettings(candidates=cands), progress=False)
    assert diag.selected is None
    report = build_report(diag)
    tyre = next(c for c in report["candidates"] if c["effect"] == "tire_stiffness_error")
    assert not tyre["supported"] and "tolerance" in tyre["nominal_within_tolerance"]
    assert "tolerance" in markdown(report)


def test_anti_alias_filter_is_the_measurement_chain_not_the_vehicle(tmp_path, nominal):
    """A causal 4th-order Butterworth at 70 Hz before 200 Hz sampling delays every output by
    about 5.9 ms at low frequency: the chain explains it, no vehicle parameter is changed."""
    from scipy.signal import butter, sosfilt

    rng = np.random.default_rng(11)
    sos = butter(4, 70.0, fs=1000.0, output="sos")
    paths = []
    for name, speeds in (("fit", syn.FIT_SPEEDS), ("holdout", syn.HOLDOUT_SPEEDS)):
        exc = syn.excitation(rng, 8.0, 0.001, float(rng.uniform(*speeds)), syn.static_weight(nominal))
        # The command is held at the log rate, as the log says.
        force = np.repeat(exc.force[::5], 5)[: exc.time.size]
        clean = syn.simulate_truth(syn.truth_car(nominal, []), exc.time, exc.road, force)
        measured = {}
        for c in syn.BENCHMARK_CHANNELS:
            y = sosfilt(sos, clean[c])[::5]
            measured[c] = y + rng.normal(0.0, 0.015 * np.sqrt(np.mean(y**2)), y.size)
        logged = syn.Excitation(exc.time[::5], exc.road[::5], exc.force[::5], exc.speed)
        paths.append(syn.write_case_log(tmp_path / f"{name}.csv", nominal, logged, measured))
    cands = ("measurement_delay", "damping_error", "sprung_mass_error", "unsprung_mass_error")
    diag = diagnose_files(paths[:1], paths[1:], DiagnosisSettings(candidates=cands), progress=False)
    assert diag.selected is None and diag.chain is not None
    report = build_report(diag)
    chain = report["measurement_chain"]
    lag = chain["output_delay_s"] + (2.6131 / (2 * np.pi * chain["anti_alias_cutoff_hz"])
                                     if chain["anti_alias_cutoff_hz"] else 0.0)
    # Cut-off and delay trade against each other over the band the logs excite: the low-frequency
    # group delay is what is identified, to within a third.
    assert lag == pytest.approx(2.6131 / (2 * np.pi * 70.0), rel=0.3)
    assert report["outcome"] in ("no gap", "partly unexplained")
    assert diag.gap_after["overall"] < 0.3 * diag.gap_before["overall"]
    assert diag.augmented.params == nominal.params
