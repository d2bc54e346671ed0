"""Models against analytic and independently written references."""

import numpy as np
import pytest

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.physics.effects import Effects, MountViscoelasticity
from suspension_gym.envs.physics.frf import road_frf
from suspension_gym.envs.physics.modal import modal_analysis
from suspension_gym.envs.physics.models import build_model, in_wheel_quarter_car, quarter_car
from suspension_gym.envs.physics.params import QuarterCarParams, ZenerMount


def test_quarter_car_undamped_frequencies_match_closed_form():
    p = QuarterCarParams(250.0, 35.0, 16000.0, 0.0, 160000.0)
    ms, mu, ks, kt = p.sprung_mass, p.unsprung_mass, p.spring_stiffness, p.tire_stiffness
    # det(K - w^2 M) = 0 for the 2-DOF chain: ms mu w^4 - (ks mu + (ks + kt) ms) w^2 + ks kt = 0
    a, b, c = ms * mu, -(ks * mu + (ks + kt) * ms), ks * kt
    w2 = np.sort(np.roots([a, b, c]).real)
    res = modal_analysis(quarter_car(p))
    np.testing.assert_allclose(res.undamped_frequencies, np.sqrt(w2) / (2 * np.pi), rtol=1e-12)
    # Undamped: the damped analysis sees the same frequencies with zero damping.
    np.testing.assert_allclose([m.natural_frequency for m in res.modes], np.sqrt(w2) / (2 * np.pi), rtol=1e-9)
    assert all(abs(m.damping_ratio) < 1e-9 for m in res.modes)
    assert res.undamped_dominant() == ["body", "wheel"]


def test_quarter_car_static_frf_limits():
    p = load_vehicle("carsim_class_a_quarter_car").params
    frf = road_frf(quarter_car(p), np.array([1e-4]))
    # A very slow road lifts the whole car: no deflection, no dynamic load, tiny acceleration.
    assert abs(frf["susp_defl/road"][0]) < 1e-6
    assert abs(frf["body_acc/road"][0]) < 1e-6
    assert abs(frf["tire_force/road"][0]) < 1e-3


def test_half_car_matrices_match_seed001_expressions():
    """K and C from the paper's K11..K66 / C11..C66 (seed 001, eqs 4-5), written out here."""
    p = load_vehicle("ford_ka_ice_half_car").params
    a, b, c, d = p.cg_to_front_axle, p.cg_to_rear_axle, p.front_seat_offset, p.rear_seat_offset
    kfs, krs = p.front_spring_stiffness, p.rear_spring_stiffness
    kf, kr = p.front_seat_stiffness, p.rear_seat_stiffness
    ktf, ktr = p.front_tire_stiffness, p.rear_tire_stiffness
    K = np.array([
        [kfs + krs + kf + kr, -kf * c - kr * d + kfs * a - krs * b, -kfs, -krs, -kf, -kr],
        [0, kfs * a**2 + krs * b**2 + kf * c**2 + kr * d**2, -kfs * a, krs * b, kf * c, kr * d],
        [0, 0, kfs + ktf, 0, 0, 0],
        [0, 0, 0, krs + ktr, 0, 0],
        [0, 0, 0, 0, kf, 0],
        [0, 0, 0, 0, 0, kr],
    ])
    K = np.triu(K) + np.triu(K, 1).T
    model = build_model(p)
    M = np.diag([p.body_mass, p.pitch_inertia, p.front_unsprung_mass, p.rear_unsprung_mass,
                 p.front_seat_mass, p.rear_seat_mass])
    A = model.state_space().A
    np.testing.assert_allclose(A[6:, :6], -np.linalg.solve(M, K), rtol=1e-12, atol=1e-9)
    cfs, crs, cf, cr = p.front_damping, p.rear_damping, p.front_seat_damping, p.rear_seat_damping
    C = np.array([
        [cfs + crs + cf + cr, -cf * c - cr * d + cfs * a - crs * b, -cfs, -crs, -cf, -cr],
        [0, cfs * a**2 + crs * b**2 + cf * c**2 + cr * d**2, -cfs * a, crs * b, cf * c, cr * d],
        [0, 0, cfs, 0, 0, 0], [0, 0, 0, crs, 0, 0], [0, 0, 0, 0, cf, 0], [0, 0, 0, 0, 0, cr],
    ])
    C = np.triu(C) + np.triu(C, 1).T
    np.testing.assert_allclose(A[6:, 6:], -np.linalg.solve(M, C), rtol=1e-12, atol=1e-9)
    # Road excitation vector G(t) (eq 6): k_tf X1 on the front wheel only.
    B = model.state_space().B
    assert B[8, 0] == pytest.approx(ktf / p.front_unsprung_mass)
    assert B[9, 1] == pytest.approx(ktr / p.rear_unsprung_mass)


def _seed003_A(p):
    """Seed 003 eqs (5)-(10) in the paper's state order {z1 z21 z2 z31 z3 z4 z1' z2' z3' z4'}."""
    m1, m2, m3, m4 = p.wheel_mass, p.motor_mass, p.arm_mass, p.chassis_mass
    k1, k4, c4 = p.tire_stiffness, p.spring_stiffness, p.damping
    lo, up = p.lower_mount, p.upper_mount
    k20, k21, c21 = lo.static_stiffness, lo.branch_stiffness, lo.branch_damping
    k30, k31, c31 = up.static_stiffness, up.branch_stiffness, up.branch_damping
    A = np.zeros((10, 10))
    z1, z21, z2, z31, z3, z4, v1, v2, v3, v4 = range(10)
    A[z1, v1] = 1
    A[z21, [z1, z21, v2]] = [k21 / c21, -k21 / c21, 1]       # eq (6)
    A[z2, v2] = 1
    A[z31, [z2, z31, v3]] = [k31 / c31, -k31 / c31, 1]       # eq (8)
    A[z3, v3] = 1
    A[z4, v4] = 1
    A[v1, [z1, z21, z2]] = [-(k1 + k20 + k21) / m1, k21 / m1, k20 / m1]          # eq (5)
    # eq (7) with eq (6): c21 (z2' - z21') = k21 (z21 - z1)
    A[v2, [z1, z21, z2, z31, z3]] = [(k20 + k21) / m2, -k21 / m2, -(k20 + k30 + k31) / m2, k31 / m2, k30 / m2]
    # eq (9) with eq (8): c31 (z3' - z31') = k31 (z31 - z2)
    A[v3, [z2, z31, z3, z4, v3, v4]] = [(k30 + k31) / m3, -k31 / m3, -(k30 + k4) / m3, k4 / m3, -c4 / m3,
                                        c4 / m3]
    A[v4, [z3, z4, v3, v4]] = [k4 / m4, -k4 / m4, c4 / m4, -c4 / m4]
    return A


def test_in_wheel_model_eigenvalues_match_seed003_equations():
    p = load_vehicle("carsim_class_a_in_wheel_s400").params
    ours = np.sort_complex(np.linalg.eigvals(in_wheel_quarter_car(p).state_space().A))
    paper = np.sort_complex(np.linalg.eigvals(_seed003_A(p)))
    np.testing.assert_allclose(ours, paper, rtol=1e-9, atol=1e-9)


def test_rigid_mounts_reduce_exactly_to_quarter_car():
    p = load_vehicle("carsim_class_a_in_wheel_s400").params
    rigid = p.replace(lower_mount=None, upper_mount=None)
    a = in_wheel_quarter_car(rigid).state_space()
    b = quarter_car(rigid.rigid_equivalent()).state_space()
    for m1, m2 in ((a.A, b.A), (a.B, b.B), (a.C, b.C), (a.D, b.D)):
        np.testing.assert_array_equal(m1, m2)
    assert a.outputs == b.outputs


def test_stiff_mounts_converge_to_rigid_quarter_car():
    p = load_vehicle("carsim_class_a_in_wheel_s400").params
    target = modal_analysis(quarter_car(p.rigid_equivalent().replace(damping=0.0))).undamped_frequencies
    errs = []
    for alpha in (1.0, 100.0, 1e4):
        m = ZenerMount(alpha=alpha)
        stiff = p.replace(lower_mount=m, upper_mount=m, damping=0.0)
        f = modal_analysis(in_wheel_quarter_car(stiff)).undamped_frequencies[:2]
        errs.append(np.max(np.abs(f / target - 1)))
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-5


def test_seed003_rigid_wheel_hop_drops_with_motor_mass():
    base = load_vehicle("carsim_class_a_in_wheel_s400").params
    base = base.replace(lower_mount=None, upper_mount=None, damping=0.0)
    f_u = []
    for m2 in (17.6, 23.0, 34.8, 40.0):
        f_u.append(modal_analysis(in_wheel_quarter_car(base.replace(motor_mass=m2))).undamped_frequencies[1])
    assert np.all(np.diff(f_u) < 0)
    assert f_u[0] == pytest.approx(10.8, rel=0.02) and f_u[-1] == pytest.approx(9.07, rel=0.02)


def test_mount_viscoelasticity_moves_mass_out_of_unsprung_mass():
    p = load_vehicle("in_wheel_ev_quarter_car").params
    model = quarter_car(p, Effects(mount_viscoelasticity=MountViscoelasticity(mounted_mass=20.0)))
    assert model.coords == ("body", "wheel", "motor")
    assert model.mass.sum() == pytest.approx(p.sprung_mass + p.unsprung_mass)
    assert model.n_states == 7 and "motor_acc" in model.output_names
    with pytest.raises(ValueError, match="mounted_mass"):
        quarter_car(p, Effects(mount_viscoelasticity=MountViscoelasticity(mounted_mass=60.0)))


def test_static_preloads_balance_gravity():
    v = load_vehicle("ford_ka_ev_half_car")
    model = v.build()
    assert model.static_tire_loads.sum() == pytest.approx(v.params.total_mass * 9.80665, rel=1e-12)
    # Moment balance about the CG: front load * a = rear load * b for the body-borne part.
    qc = load_vehicle("carsim_class_a_quarter_car").build()
    np.testing.assert_allclose(qc.preload, [-187.5 * 9.80665, -(187.5 + 36.35) * 9.80665])


def test_rhs_with_effects_off_equals_state_space():
    rng = np.random.default_rng(1)
    for name in ("ford_ka_ice_half_car", "carsim_class_a_in_wheel_s400", "in_wheel_ev_quarter_car"):
        model = load_vehicle(name).with_effects({"actuator_lag": {"time_constant": 0.02}}).build()
        ss = model.state_space()
        x = rng.normal(size=(5, model.n_states))
        r, rd, u = (rng.normal(size=(5, k)) for k in (model.n_road, model.n_road, model.n_actuators))
        w = np.concatenate([r, rd, u], axis=1)
        np.testing.assert_allclose(model.rhs(x, r, rd, u), x @ ss.A.T + w @ ss.B.T, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(model.outputs(x, r, rd, u), x @ ss.C.T + w @ ss.D.T, rtol=1e-12, atol=1e-9)


def test_second_order_actuator_lag_transfer():
    # m tau^2 F'' + tau F' + F = u: the command-to-force response of the states is exactly that.
    tau, m = 0.015, 0.5
    model = load_vehicle("carsim_class_a_quarter_car").with_effects(
        {"actuator_lag": {"time_constant": tau, "second_order": m}}).build()
    ss = model.state_space()
    assert ss.states[-2:] == ("actuator_force", "actuator_force_rate")
    i_f, i_u = ss.states.index("actuator_force"), ss.inputs.index("actuator_command")
    for w in (3.0, 60.0, 400.0):
        x = np.linalg.solve(1j * w * np.eye(len(ss.states)) - ss.A, ss.B[:, i_u])
        assert x[i_f] == pytest.approx(1.0 / (m * tau**2 * (1j * w) ** 2 + tau * 1j * w + 1.0), rel=1e-10)
    poles = np.linalg.eigvals(ss.A)
    wn, zeta = 1 / (tau * np.sqrt(m)), 1 / (2 * np.sqrt(m))
    assert np.min(np.abs(poles - wn * (-zeta + 1j * np.sqrt(1 - zeta**2)))) < 1e-6 * wn
    with pytest.raises(ValueError, match="second_order"):
        load_vehicle("carsim_class_a_quarter_car").with_effects({"actuator_lag": {"time_constant": 0.0,
                                                                                   "second_order": 0.5}})


def test_frf_matches_simulated_sine_steady_state():
    from suspension_gym.envs.sim.run import simulate

    model = load_vehicle("ford_ka_ice_half_car").build()
    speed, wavelength = 10.0, 2.0
    f = speed / wavelength
    amp = 0.005
    res = simulate(model, lambda x: amp * np.sin(2 * np.pi * x / wavelength) * (x >= 0), speed, 12.0, dt=1e-3)
    frf = road_frf(model, np.array([f]), speed=speed)
    tail = slice(-4000, None)  # last 4 s: transients of the slowest mode (~1 Hz, zeta 0.2) are gone
    for name in ("seat_acc_rear", "tire_force_front", "susp_defl_rear"):
        measured = np.sqrt(2) * np.sqrt(np.mean(res[name][0, tail] ** 2))
        assert measured == pytest.approx(amp * abs(frf[name][0]), rel=2e-3), name


def test_one_model_registry_and_one_list_of_strut_dampers():
    from suspension_gym.envs.config import list_vehicles, load_vehicle
    from suspension_gym.envs.physics.models import BUILDERS
    from suspension_gym.envs.physics.params import PARAMS_BY_MODEL, strut_damping_fields

    missing = sorted(set(PARAMS_BY_MODEL) - set(BUILDERS))
    assert not missing, f"models without a builder in physics.models.BUILDERS: {missing}"
    for name, (cls, _builder) in BUILDERS.items():
        assert PARAMS_BY_MODEL[name] is cls and cls.model == name
    for vname in list_vehicles():
        vehicle = load_vehicle(vname)
        model = vehicle.build()
        assert model.name == vehicle.model == type(vehicle.params).model
        fields = strut_damping_fields(vehicle.params)
        # one damper coefficient per strut, each a field of the parameter class
        assert len(fields) == model.n_road and all(hasattr(vehicle.params, f) for f in fields)
    with pytest.raises(ValueError, match="no damping field"):
        strut_damping_fields(object())
