"""Independent truth family: force laws by hand, passivity, simulators against linear references."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.diagnosis.truth_family import (
    Corner,
    G,
    HalfTruth,
    QuarterTruth,
    simulate_half,
    simulate_quarter,
)
from suspension_gym.envs.diagnosis.truth_laws import (
    Damper,
    KneeDamper,
    MaxwellMount,
    ProgressiveStop,
    SecondOrderActuator,
    StribeckFriction,
    StrutLaw,
    Tyre,
)


def test_knee_damper_by_hand():
    side = KneeDamper(2000.0, 500.0, 0.1)
    assert side.magnitude(0.05) == pytest.approx(100.0)
    assert side.magnitude(0.3) == pytest.approx(2000 * 0.1 + 500 * 0.2)
    d = Damper(KneeDamper(3000.0, 1000.0, 0.1), side)
    assert d.force(0.2) == pytest.approx(3000 * 0.1 + 1000 * 0.1)
    assert d.force(-0.3) == pytest.approx(-300.0)
    smooth = KneeDamper(2000.0, 500.0, 0.1, smooth=0.02)
    assert smooth.magnitude(0.0) == 0.0
    ramp = 0.5 * (0.9 + math.hypot(0.9, 0.02)) - 0.5 * (-0.1 + math.hypot(0.1, 0.02))
    assert smooth.magnitude(1.0) == pytest.approx(2000 - 1500 * ramp)
    assert smooth.magnitude(1.0) == pytest.approx(2000 * 0.1 + 500 * 0.9, rel=3e-3)  # near the sharp knee


def test_stribeck_by_hand():
    f = StribeckFriction(100.0, 150.0, 0.02, viscous=10.0, regularization=0.005)
    assert f.force(0.02) == pytest.approx((100 + 50 * math.exp(-1)) * math.tanh(4) + 0.2)
    assert f.force(1.0) == pytest.approx(100 + 10, rel=1e-6)
    assert f.force(-1.0) == pytest.approx(-110, rel=1e-6)
    with pytest.raises(ValueError, match="breakaway"):
        StribeckFriction(100.0, 50.0, 0.02)


def test_progressive_stops_by_hand():
    comp = ProgressiveStop(0.01, 1e5, 1e9, "compression")
    assert comp.force(-0.02) == pytest.approx(-(1e5 * 0.01 + 1e9 * 0.01**3))
    assert comp.force(-0.005) == 0.0 and comp.force(0.05) == 0.0  # one-sided
    reb = ProgressiveStop(0.015, 2e5, 0.0, "rebound")
    assert reb.force(0.02) == pytest.approx(2e5 * 0.005)
    assert reb.force(-0.05) == 0.0


def test_maxwell_mount_by_hand():
    m = MaxwellMount(1e5, ((3e4, 50.0), (2e4, 400.0)))
    assert m.complex_stiffness(1e-9).real == pytest.approx(1e5)
    assert m.complex_stiffness(1e9).real == pytest.approx(1.5e5, rel=1e-6)
    w = 100.0
    expected = 1e5 + 3e4 * 1j * w / (1j * w + 50) + 2e4 * 1j * w / (1j * w + 400)
    assert m.complex_stiffness(w) == pytest.approx(expected)
    assert m.force(0.01, [0.004, 0.0]) == pytest.approx(1e5 * 0.01 + 3e4 * 0.006 + 2e4 * 0.01)
    assert m.rates(0.01, [0.004, 0.0]) == pytest.approx([50 * 0.006, 400 * 0.01])


def test_actuator_and_tyre_by_hand():
    act = SecondOrderActuator(2 * math.pi * 10, 0.7, delay=0.005, gain=-1.2)
    assert act.equivalent_time_constant == pytest.approx(1.4 / (2 * math.pi * 10))
    assert act.acceleration(-1.2 * 50.0, 0.0, 50.0) == 0.0  # steady state f = gain u
    assert SecondOrderActuator(math.inf, 1.0).equivalent_time_constant == 0.0
    tyre = Tyre(2e5, 2000.0, nonlinearity=0.1, liftoff=True)
    assert tyre.dynamic_load(0.0, 0.0) == pytest.approx(0.0, abs=1e-9)
    h = 1e-7
    tangent = (tyre.dynamic_load(h, 0.0) - tyre.dynamic_load(-h, 0.0)) / (2 * h)
    assert tangent == pytest.approx(2e5, rel=1e-6)
    q0 = tyre.static_deflection
    assert q0 == pytest.approx(2000.0 / (2e5 * 0.95))
    assert tyre.dynamic_load(-q0 - 0.01, 0.0) == pytest.approx(-2000.0)  # lifted off: no contact force
    bilateral = Tyre(2e5, 2000.0)
    assert bilateral.dynamic_load(-q0 - 0.01, 0.0) < -2000.0


@pytest.mark.parametrize(
    "law",
    [
        Damper(KneeDamper(3000.0, 900.0, 0.1, 0.02), KneeDamper(1200.0, 500.0, 0.12)),
        StribeckFriction(80.0, 130.0, 0.02, viscous=20.0),
    ],
)
def test_dampers_and_friction_are_passive(law):
    v = np.random.default_rng(0).normal(0.0, 0.5, 2000)
    assert all(law.force(float(x)) * x >= 0 for x in v)


def test_stops_store_energy_and_mount_dissipates():
    rng = np.random.default_rng(1)
    for stop in (ProgressiveStop(0.01, 1e5, 1e9, "compression"), ProgressiveStop(0.02, 5e4, 0.0, "rebound")):
        d = rng.uniform(-0.06, 0.06, 500)
        f = np.array([stop.force(float(x)) for x in d])
        # A stop force is a conservative, restoring tension: it opposes the engagement direction...
        assert np.all(f * d >= 0)
        # ...and the work to reach d (trapezoid) is non-negative.
        grid = np.linspace(0, 0.06, 601) * (1 if stop.side == "rebound" else -1)
        work = np.trapezoid([stop.force(float(x)) for x in grid], grid)
        assert work >= 0
    m = MaxwellMount(1e5, ((3e4, 50.0), (2e4, 400.0)))
    assert np.all(m.complex_stiffness(np.geomspace(0.1, 1e4, 200)).imag > 0)  # loss modulus > 0


QC = dict(ms=187.5, mu=36.35, k=18000.0, c=2388.0, kt=230000.0)


def _road_fn(t, lag=0.0):
    """A smooth road starting at 0 [m] (``lag``: the rear axle's delay [s])."""

    def raw(x):
        return 0.01 * np.sin(2 * np.pi * 1.3 * x) + 0.004 * np.sin(2 * np.pi * 9.0 * x + 0.5)

    return raw(t - lag) - raw(-lag)


def _road_half(t_end: float, rate: float):
    th = np.arange(round(2 * t_end * rate) + 1) * (0.5 / rate)
    return th, _road_fn(th)


def _piecewise_reference(rhs, n_state: int, t_log: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Tight solve_ivp over each log interval; command u[k] acts on (t_k, t_k+1]."""
    y, states = np.zeros(n_state), [np.zeros(n_state)]
    for k in range(t_log.size - 1):
        sol = solve_ivp(
            rhs, (t_log[k], t_log[k + 1]), y, args=(u[k],), method="DOP853", rtol=1e-10, atol=1e-12
        )
        y = sol.y[:, -1]
        states.append(y)
    return np.array(states)


def test_linear_quarter_truth_matches_an_independent_ode():
    ms, mu, k, c, kt = QC.values()
    car = QuarterTruth(ms, Corner(StrutLaw(k, Damper.linear(c)), Tyre(kt, (ms + mu) * G), mu))
    rate, log_dt, t_end = 2000.0, 0.005, 1.5
    _, road = _road_half(t_end, rate)
    t_log = np.arange(round(t_end / log_dt) + 1) * log_dt
    u = np.random.default_rng(2).normal(0.0, 150.0, t_log.size)
    out = simulate_quarter(car, road, u, log_dt, rate)

    def rhs(t, y, uk):
        zs, zw, vs, vw = y
        f = k * (zs - zw) + c * (vs - vw)
        return [vs, vw, (uk - f) / ms, (f - uk + kt * (_road_fn(t) - zw)) / mu]

    ref = _piecewise_reference(rhs, 4, t_log, u)
    every = round(rate * log_dt)
    defl = out["susp_defl"][::every]
    np.testing.assert_allclose(defl, ref[:, 0] - ref[:, 1], atol=1e-6 * np.max(np.abs(defl)) + 1e-9)
    np.testing.assert_allclose(out["wheel_disp"][::every], ref[:, 1], atol=2e-8)


def _seed001_matrices(p):
    """M, C, K and the road-input matrix of seed 001 eqs 3-6 (q = z, theta, y1, y2, s1, s2)."""
    a, b, c, d = p.cg_to_front_axle, p.cg_to_rear_axle, p.front_seat_offset, p.rear_seat_offset
    kfs, krs, kf, kr = (
        p.front_spring_stiffness,
        p.rear_spring_stiffness,
        p.front_seat_stiffness,
        p.rear_seat_stiffness,
    )
    ktf, ktr = p.front_tire_stiffness, p.rear_tire_stiffness

    def mat(sf, sr, f, r, tf, tr):
        return np.array(
            [
                [sf + sr + f + r, -f * c - r * d + sf * a - sr * b, -sf, -sr, -f, -r],
                [
                    -f * c - r * d + sf * a - sr * b,
                    sf * a**2 + sr * b**2 + f * c**2 + r * d**2,
                    -sf * a,
                    sr * b,
                    f * c,
                    r * d,
                ],
                [-sf, -sf * a, sf + tf, 0, 0, 0],
                [-sr, sr * b, 0, sr + tr, 0, 0],
                [-f, f * c, 0, 0, f, 0],
                [-r, r * d, 0, 0, 0, r],
            ]
        )

    K = mat(kfs, krs, kf, kr, ktf, ktr)
    C = mat(p.front_damping, p.rear_damping, p.front_seat_damping, p.rear_seat_damping, 0.0, 0.0)
    M = np.diag(
        [
            p.body_mass,
            p.pitch_inertia,
            p.front_unsprung_mass,
            p.rear_unsprung_mass,
            p.front_seat_mass,
            p.rear_seat_mass,
        ]
    )
    return M, C, K, ktf, ktr


def _half_vehicle():
    for name in ("ford_ka_ev_half_car", "seed001_ev"):
        try:
            return load_vehicle(name)
        except ValueError:
            continue
    raise AssertionError("no seed 001 half car config")


def test_linear_half_truth_matches_seed001_matrix_form():
    p = _half_vehicle().params
    # The family's equations are force-based (eqs 7-12); the reference is the matrix form (2-6).
    ends = []
    for e in ("front", "rear"):
        ends.append(
            Corner(
                StrutLaw(getattr(p, f"{e}_spring_stiffness"), Damper.linear(getattr(p, f"{e}_damping"))),
                Tyre(getattr(p, f"{e}_tire_stiffness"), 3000.0),
                getattr(p, f"{e}_unsprung_mass"),
            )
        )
    car = HalfTruth(
        p.body_mass,
        p.pitch_inertia,
        ends[0],
        ends[1],
        (p.front_seat_mass, p.rear_seat_mass),
        (p.front_seat_stiffness, p.rear_seat_stiffness),
        (p.front_seat_damping, p.rear_seat_damping),
        (p.cg_to_front_axle, p.cg_to_rear_axle, p.front_seat_offset, p.rear_seat_offset),
    )
    rate, log_dt, t_end, lag = 2000.0, 0.005, 1.0, 0.11
    th, front = _road_half(t_end, rate)
    road = np.column_stack([front, _road_fn(th, lag)])
    t_log = np.arange(round(t_end / log_dt) + 1) * log_dt
    out = simulate_half(car, road, np.zeros((t_log.size, 2)), log_dt, rate)
    M, C, K, ktf, ktr = _seed001_matrices(p)
    a, b = p.cg_to_front_axle, p.cg_to_rear_axle
    minv = np.linalg.inv(M)

    def rhs(t, y, _u):
        x1, x2 = _road_fn(t), _road_fn(t, lag)
        g = np.array([0, 0, ktf * x1, ktr * x2, 0, 0])
        return np.concatenate([y[6:], minv @ (g - C @ y[6:] - K @ y[:6])])

    # Start both at rest on the initial road (the truth starts in equilibrium over road(0)).
    y0 = np.zeros(12)
    sol = solve_ivp(rhs, (0, t_end), y0, args=(0.0,), t_eval=t_log, method="DOP853", rtol=1e-10, atol=1e-12)
    q = sol.y[:6].T
    every = round(rate * log_dt)
    np.testing.assert_allclose(out["susp_defl_front"][::every], q[:, 0] + a * q[:, 1] - q[:, 2], atol=2e-7)
    np.testing.assert_allclose(out["susp_defl_rear"][::every], q[:, 0] - b * q[:, 1] - q[:, 3], atol=2e-7)
    acc = np.array([rhs(t, y, 0.0)[6:] for t, y in zip(sol.t, sol.y.T)])
    np.testing.assert_allclose(out["seat_acc_front"][::every], acc[:, 4], atol=1e-4)


def test_half_car_static_loads_balance_moments():
    p = _half_vehicle().params
    car = HalfTruth(
        p.body_mass, p.pitch_inertia, None, None, (80.0, 70.0), (1.0, 1.0), (1.0, 1.0), (1.2, 1.3, 0.3, 1.0)
    )
    f, r = car.axle_static_loads()
    assert f + r == pytest.approx((p.body_mass + 150.0) * G)
    assert f * 1.2 - r * 1.3 + 80.0 * G * 0.3 + 70.0 * G * 1.0 == pytest.approx(0.0, abs=1e-6)


def test_half_car_truth_wheel_loads_match_the_project_model():
    from suspension_gym.envs.diagnosis.family_cases import build_truth
    from suspension_gym.envs.diagnosis.truth_cases import Parts
    from suspension_gym.envs.physics.models import build_model

    vehicle = _half_vehicle()
    truth = build_truth(Parts(), vehicle)
    loads = build_model(vehicle.params).static_tire_loads
    assert [truth.front.tyre.static_load, truth.rear.tyre.static_load] == pytest.approx(list(loads))



def test_internal_rate_doubles_for_stiff_friction_and_converges():
    from suspension_gym.envs.diagnosis.family_cases import build_truth, simulate
    from suspension_gym.envs.diagnosis.family_inputs import make_inputs
    from suspension_gym.envs.diagnosis.truth_cases import Parts
    from suspension_gym.envs.diagnosis.truth_family import truth_rate

    vehicle = _half_vehicle()
    assert truth_rate(build_truth(Parts(), vehicle)) == 2000.0
    stiff = build_truth(Parts(friction=(0.05, 1.6, 0.01, 0.0)), vehicle)
    rate = truth_rate(stiff)
    assert rate == 4000.0
    ex = make_inputs(np.random.default_rng(0), "half", 20.0, 2.0, 200.0, 200.0, vehicle.params.wheelbase)
    a = simulate(stiff, ex, 200.0, rate)["wheel_acc_front"][:: round(rate / 200)]
    b = simulate(stiff, ex, 200.0, 2 * rate)["wheel_acc_front"][:: round(2 * rate / 200)]
    assert np.sqrt(np.mean((a - b) ** 2)) < 0.005 * np.sqrt(np.mean(b**2))
