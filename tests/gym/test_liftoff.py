"""The -v1 ids: unilateral tyre contact on by default, exact per-mode maps, located mode changes."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.gym.registration import ENV_IDS
from suspension_gym.envs.roads import road_from_spec

QC0, QC1 = "suspension_gym/QuarterCar-v0", "suspension_gym/QuarterCar-v1"
HC1, IW1 = "suspension_gym/HalfCar-v1", "suspension_gym/InWheelQuarterCar-v1"
V1_IDS = tuple(i for i in ENV_IDS if i.endswith("-v1"))
ROUGH = {"road": {"iso_classes": "E", "speed": 30.0, "obstacle_probability": 1.0}}
"""Roads on which tyres leave the road many times an episode."""


def _step_down(start: float = 8.0, speed: float = 16.6667) -> dict:
    """seed 001's 75 mm step down 2 m ahead of the front wheel: the wheels fly off it."""
    road = road_from_spec({"length": 40.0, "obstacles": [{"type": "seed001_step_down", "position": 10.0}]},
                          np.random.default_rng(0))
    return {"profile": road, "speed": speed, "start": start}


def _make(env_id, **kwargs):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r".*is out of date.*", DeprecationWarning)
        return gym.make(env_id, **kwargs)


def _total_forces(info: dict, core) -> np.ndarray:
    names = [f"tire_force{c}" for c in core.asm.corners]
    return np.array([info[n] for n in names]) + core.asm.model.static_tire_loads


def test_v1_ids_registered_with_liftoff_and_v0_without():
    assert len(V1_IDS) == 4
    for env_id in V1_IDS:
        env = _make(env_id)
        old = _make(env_id.replace("-v1", "-v0"))
        assert env.unwrapped.core.asm.vehicle.effects.tire_liftoff is not None
        assert old.unwrapped.core.asm.vehicle.effects.tire_liftoff is None
        assert type(env.unwrapped.core.plant).__name__ == "ContactPlant"
        assert type(old.unwrapped.core.plant).__name__ == "LinearPlant"
        # The spaces are -v0's, so agents trained on -v0 run on -v1.
        assert env.observation_space == old.observation_space and env.action_space == old.action_space
        assert env.unwrapped.observation_names == old.unwrapped.observation_names
        assert "## Version History" in type(env.unwrapped).__doc__ and "- v1:" in type(env.unwrapped).__doc__
    off = _make(QC1, effects={"tire_liftoff": None})
    assert off.unwrapped.core.asm.vehicle.effects.tire_liftoff is None
    both = _make(QC1, effects={"bump_stop": {"clearance": 0.05, "stiffness": 1e5}})
    assert both.unwrapped.core.asm.vehicle.effects.active == ("bump_stop", "tire_liftoff")
    assert type(both.unwrapped.core.plant).__name__ == "SimulatorPlant"  # another nonlinearity: RK4


def test_v0_with_the_liftoff_keyword_keeps_its_rk4_path():
    env = _make(QC0, effects={"tire_liftoff": {}})
    core = env.unwrapped.core
    assert core.asm.contact is None and type(core.plant).__name__ == "SimulatorPlant"


def _reference(core, actions: np.ndarray) -> np.ndarray:
    """solve_ivp (DOP853, rtol 1e-10) of the nonlinear right-hand side (the model's own
    ``tire_liftoff`` law: min of the linear tyre force and the static load) with the Wk states,
    restarted at every substep (the road is linear between its samples) and at every event
    where a tyre's linear-law force crosses its static load; outputs at the step ends."""
    sim, model = core.asm.sim, core.asm.model
    ep = core.episode_road(0)
    h, S = sim.h, sim.substeps
    t = np.arange(len(actions) * S + 1) * h
    road = np.stack([ep.road.elevation(ep.start + off + ep.speed * t) for off in model.road_offsets], axis=1)
    x = sim.equilibrium_state(road[:1]).x[0]
    nxp, tyres = model.n_states, [model.output_index(n) for n in model.tire_ratio_outputs]
    zero_u = np.zeros((1, model.n_actuators))

    def mu(xx, r, rd):  # 1 + the linear law's tyre load ratio: negative in flight
        return 1.0 + model.outputs(xx[None, :nxp], r[None], rd[None], zero_u, linear=True)[0, tyres]

    out = []
    for k, a in enumerate(actions):
        u = np.asarray(a, dtype=float)[None] * core.options.actuator.max_force
        for j in range(S):
            r0, rd = road[k * S + j], (road[k * S + j + 1] - road[k * S + j]) / h

            def f(tt, xx, r0=r0, rd=rd, u=u):
                return sim._deriv(xx[None], (r0 + rd * tt)[None], rd[None], u)[0]

            events = []
            for i in range(len(tyres)):
                def ev(tt, xx, i=i, r0=r0, rd=rd):
                    return mu(xx, r0 + rd * tt, rd)[i]
                ev.terminal = True
                events.append(ev)
            t0 = 0.0
            while t0 < h:
                sol = solve_ivp(f, (t0, h), x, method="DOP853", rtol=1e-10, atol=1e-13, events=events)
                x, t0 = sol.y[:, -1], sol.t[-1]
                if sol.status == 1 and h - t0 > 1e-12:  # past the event, then on in the new mode
                    sol = solve_ivp(f, (t0, min(h, t0 + 1e-9)), x, method="DOP853", rtol=1e-10, atol=1e-13)
                    x, t0 = sol.y[:, -1], sol.t[-1]
                elif sol.status == 1:
                    t0 = h
        i = (k + 1) * S
        out.append(sim.outputs(x[None], road[i][None], ((road[i] - road[i - 1]) / h)[None], u)[0])
    return np.array(out)


def _damped_tyre():
    vehicle = load_vehicle("carsim_class_a_quarter_car")
    return {"vehicle": vehicle.replace(params=vehicle.params.replace(tire_damping=400.0))}


@pytest.mark.parametrize("env_id, steps, kwargs, tol", [
    (QC1, 35, {}, 5e-5), (HC1, 45, {}, 5e-5),
    # Tyre damping: mu also depends on the road rate, which jumps at every substep boundary.
    (QC1, 35, _damped_tyre(), 1e-3)])
def test_fast_path_matches_solve_ivp_with_contact_events(env_id, steps, kwargs, tol, rng):
    """Wheels flying off a 75 mm step under random forces: every recorded signal agrees with
    the event-located reference to ``tol`` of its range, and no tyre force is ever negative.
    The mode changes are located on a grid of h / 128: about 1e-5 of the range for undamped
    tyres, 5e-4 with tyre damping (the force then rises faster after a landing)."""
    env = _make(env_id, road=_step_down(), episode_length=steps * 0.01, **kwargs)
    env.reset(seed=0)
    core = env.unwrapped.core
    calls = []
    fine = core.plant.modes.step
    core.plant.modes.step = lambda *a: calls.append(a[0].shape[0]) or fine(*a)
    actions = rng.uniform(-1, 1, (steps, core.na))
    for a in actions:
        env.step(a.astype(np.float32))
    assert calls, "no step changed a tyre's mode: the scenario does not test the located switch"
    signals = core.signals(np.array([0]))
    ref = _reference(core, actions)
    names = core.asm.sim.output_names
    loads = core.asm.model.static_tire_loads
    flying = 0
    for c, w in zip(core.asm.corners, loads):
        total = signals[f"tire_force{c}"][0] + w
        assert total.min() >= -1e-9 * w
        assert ref[:, names.index(f"tire_force{c}")].min() + w >= -1e-6 * w
        flying += int(np.sum(total <= 1e-9 * w))
    assert flying >= 3
    for name, values in signals.items():
        expect = ref[:, names.index(name)]
        scale = max(1.0, float(np.abs(expect).max()))
        assert np.abs(values[0] - expect).max() <= tol * scale, name


@pytest.mark.parametrize("env_id", V1_IDS)
def test_tyre_force_never_negative_and_liftoff_happens(env_id, rng):
    envs = gym.make_vec(env_id, num_envs=8, episode_length=1.0, **ROUGH)
    envs.reset(seed=2)
    core = envs.core
    loads = core.asm.model.static_tire_loads[:, None]
    rows = [core.layout.row(f"tire_force{c}") for c in core.asm.corners]
    lifted, mixed = 0, False
    for a in rng.uniform(-1, 1, (150, 8, core.na)):
        envs.step(a)
        total = core.plant.out[rows] + loads
        assert total.min() >= -1e-9 * loads.max()
        ratio = core.plant.out[[core.layout.row(f"tire_load_ratio{c}") for c in core.asm.corners]]
        assert ratio.min() >= -1.0 - 1e-12
        lifted += int(np.sum(total <= 1e-9 * loads))
        mixed |= bool(core.plant.mode.any() and not core.plant.mode.all())
    assert lifted >= 10 and mixed  # tyres off the road, and vehicles in different modes at once


def test_v1_equals_v0_until_a_tyre_leaves_the_road(rng):
    """Same seed and actions: -v1 is -v0 (1e-12) while every tyre stays on the road; after
    lift-off -v0's tyre pulls (ratio < -1) and -v1's is at -1."""
    kw = {"road": _step_down(start=0.0), "episode_length": 1.5}
    new, old = _make(QC1, **kw), _make(QC0, **kw)
    o1, _ = new.reset(seed=4)
    o0, _ = old.reset(seed=4)
    np.testing.assert_array_equal(o1, o0)
    before, after = 0, False
    for a in rng.uniform(-0.3, 0.3, (150, 1)).astype(np.float32):
        r1, r0 = new.step(a), old.step(a)
        if r0[4]["tire_load_ratio"] < -1.0 or after:
            after = True
            assert r1[4]["tire_load_ratio"] >= -1.0 - 1e-12
            continue
        before += 1
        np.testing.assert_allclose(r1[0], r0[0], rtol=1e-9, atol=1e-9)
        assert r1[1] == pytest.approx(r0[1], rel=1e-9, abs=1e-12)
    assert after and before > 50


def test_v1_same_seed_same_trajectory_and_pickle_in_flight(rng):
    actions = rng.uniform(-1, 1, (200, 1)).astype(np.float32)
    a, b = _make(QC1, **ROUGH), _make(QC1, **ROUGH)
    a.reset(seed=7)
    b.reset(seed=7)
    clone = None
    for k, act in enumerate(actions):
        ra, rb = a.step(act), b.step(act)
        assert np.array_equal(ra[0], rb[0]) and ra[1:] == rb[1:]
        if clone is None and k > 20 and a.unwrapped.core.plant.mode[0]:
            clone = pickle.loads(pickle.dumps(a))  # a tyre in flight right now
            rest = actions[k + 1:]
            break
    assert clone is not None, "no step ended with the tyre off the road"
    for act in rest:
        ra, rc = a.step(act), clone.step(act)
        assert np.array_equal(ra[0], rc[0]) and ra[1] == rc[1] and ra[4] == rc[4]
        if ra[2] or ra[3]:
            break


def test_contact_modes_are_the_liftoff_law():
    """Each mode's affine system is the nonlinear right-hand side where that mode holds."""
    model = load_vehicle("ford_ka_ev_half_car").with_effects({"tire_liftoff": {}}).build()
    linear = model.state_space()
    contact = model.contact_mode_space([False, False])
    np.testing.assert_array_equal(contact.A, linear.A)
    np.testing.assert_array_equal(contact.B[:, :-1], linear.B)
    assert not contact.B[:, -1].any()
    gen = np.random.default_rng(0)
    n = model.n_states
    for flight in ([True, False], [False, True], [True, True]):
        ss = model.contact_mode_space(flight)
        x = gen.normal(size=(20, n)) * 1e-4
        r, rd = gen.normal(size=(20, 2)) * 1e-3, gen.normal(size=(20, 2))
        wheels = [model.coords.index(c) for c in ("wheel_front", "wheel_rear")]
        x[:, wheels] += 0.3 * np.array(flight)  # the flying wheels well above the road
        u = gen.normal(size=(20, 2)) * 500
        tyres = [model.output_index(o) for o in model.tire_ratio_outputs]
        ratio = model.outputs(x, r, rd, u, linear=True)[:, tyres]
        assert np.array_equal(ratio < -1.0, np.broadcast_to(flight, ratio.shape))  # the mode holds there
        w = np.hstack([r, rd, u, np.ones((20, 1))])
        np.testing.assert_allclose(model.rhs(x, r, rd, u), x @ ss.A.T + w @ ss.B.T, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(model.outputs(x, r, rd, u), x @ ss.C.T + w @ ss.D.T, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("env_id", [QC1, HC1])
def test_vector_env_with_vehicles_in_different_modes_equals_single_envs(env_id, tracker, rng):
    """Sub-env i == the single env seeded 11 + i (1e-12) on roads where tyres lift off, with
    steps in which some vehicles are on the road, some in flight and some change mode."""
    n = 4
    kw = {"episode_length": 0.5, "max_episode_steps": 50, **ROUGH}
    native = gym.make_vec(env_id, num_envs=n, **kw)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", **kw)
    tracker.add(native.reset(seed=11)[0], sync.reset(seed=11)[0], "reset obs")
    mixed = 0
    for a in rng.uniform(-1, 1, (120, n, native.single_action_space.shape[0])):
        ra, rb = native.step(a), sync.step(a)
        tracker.add(ra[0], rb[0], "obs")
        tracker.add(ra[1], rb[1], "reward")
        assert np.array_equal(ra[2], rb[2]) and np.array_equal(ra[3], rb[3])
        tracker.info(ra[4], rb[4])
        mode = native.core.plant.mode
        mixed += bool(mode.any() and not mode.all())
    assert mixed >= 5
    tracker.check(1e-12)
