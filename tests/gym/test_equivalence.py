"""One implementation: vector == single envs, fast path == Simulator.step, env == simulate()."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from suspension_gym.envs.comfort import dynamic_tyre_load_ratio, rms, suspension_travel_stats, vdv
from suspension_gym.envs.gym.config import parse_options
from suspension_gym.envs.gym.core import BatchedSuspension
from suspension_gym.envs.gym.quarter_car import QUARTER_CAR, QuarterCarEnv
from suspension_gym.envs.roads import road_from_spec
from suspension_gym.envs.sim.run import simulate

QC, IW, HC = ("suspension_gym/QuarterCar-v0", "suspension_gym/InWheelQuarterCar-v0",
              "suspension_gym/HalfCar-v0")
SHORT = {"episode_length": 0.4, "max_episode_steps": 40}
ROUGH = {"iso_classes": "E", "speed": 30.0}

VARIANTS = [
    (QC, {}),
    (HC, {"preview": (0.5, 3.0), "sensor_noise": {"seat_acc_front": 0.1}, "sensor_delay": 0.02}),
    (IW, {"actuator": "semi_active", "termination": {"travel_limit": 0.01, "liftoff": "terminate"}}),
    (QC, {"actuator": "lagged", "domain_randomization": {"sprung_mass": (150.0, 250.0)}}),
    (QC, {"effects": {"bump_stop": {"clearance": 0.01, "stiffness": 1e5}, "tire_liftoff": {}},
          "road": {"iso_classes": "D", "speed": 25.0}}),
    # -v1 on roads where tyres leave the road: vehicles in different contact modes in a step.
    ("suspension_gym/QuarterCar-v1", {"road": {**ROUGH, "obstacle_probability": 1.0}}),
    ("suspension_gym/HalfCar-v1", {"road": ROUGH, "preview": (1.0,)}),
    ("suspension_gym/InWheelQuarterCar-v1", {"actuator": "semi_active", "road": ROUGH}),
    # -v2: roads read from the bank (obstacle patches; the half car's rear wheel interpolated).
    ("suspension_gym/QuarterCar-v2", {"road": {**ROUGH, "obstacle_probability": 1.0}}),
    ("suspension_gym/HalfCar-v2", {"road": {"obstacle_probability": 1.0}, "road_bank": {"length": 400.0}}),
    (HC, {"road_bank": {"seed": 3, "length": 400.0}, "actuator": "semi_active"}),
]


@pytest.mark.parametrize("env_id, kwargs", VARIANTS)
def test_native_vector_env_matches_sync_vector_of_single_envs(env_id, kwargs, tracker, rng):
    """Sub-env i seeded seed + i equals the single env with that seed, autoresets included."""
    n = 3
    native = gym.make_vec(env_id, num_envs=n, **SHORT, **kwargs)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", **SHORT, **kwargs)
    oa, ia = native.reset(seed=11)
    ob, ib = sync.reset(seed=11)
    tracker.add(oa, ob, "reset obs")
    tracker.info(ia, ib)
    shape = (n, native.single_action_space.shape[0])
    tracker.step_both(native, sync, rng.uniform(-1.3, 1.3, (100, *shape)))


def test_same_step_autoreset_matches_sync(tracker, rng):
    native = gym.make_vec(QC, num_envs=2, autoreset_mode="same_step", **SHORT)
    sync = gym.make_vec(QC, num_envs=2, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP}, **SHORT)
    native.reset(seed=3)
    sync.reset(seed=3)
    ended = False
    for t, a in enumerate(rng.uniform(-1, 1, (90, 2, 1))):
        ra, rb = native.step(a), sync.step(a)
        tracker.add(ra[0], rb[0], "obs")
        if "final_obs" in rb[4]:
            ended = True
            for i in np.flatnonzero(rb[4]["_final_obs"]):
                tracker.add(ra[4]["final_obs"][i], rb[4]["final_obs"][i], "final obs")
        ra[4].pop("final_obs", None), rb[4].pop("final_obs", None)
        tracker.info(ra[4], rb[4], where=f"step {t}")
    assert ended
    tracker.check(1e-12)


@pytest.mark.parametrize("mode, env_id, kwargs", [
    (AutoresetMode.NEXT_STEP, QC, {}), (AutoresetMode.SAME_STEP, QC, {}),
    (AutoresetMode.NEXT_STEP, "suspension_gym/HalfCar-v2",
     {"road_bank": {"length": 400.0}, "road": {"obstacle_probability": 0.5}})])
def test_large_batch_with_scattered_episode_ends_matches_sync(mode, env_id, kwargs, tracker, rng):
    """Many vehicles ending together, with holes where some were reset mid-episode: their
    metrics come from the running sums, and equal the single envs' (from their records)."""
    n = 80
    kw = {"autoreset_mode": mode} if mode == AutoresetMode.SAME_STEP else {}
    native = gym.make_vec(env_id, num_envs=n, **SHORT, **kw, **kwargs)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": mode}, **SHORT, **kwargs)
    native.reset(seed=5)
    sync.reset(seed=5)
    mask = np.zeros(n, dtype=bool)
    mask[[3, 40, 41, 79]] = True
    ended = 0
    na = native.single_action_space.shape[0]
    for t, a in enumerate(rng.uniform(-1, 1, (130, n, na))):
        if t == 17:
            ra, rb = native.reset(options={"reset_mask": mask}), sync.reset(options={"reset_mask": mask})
            tracker.add(ra[0], rb[0], "reset obs")
            tracker.info(ra[1], rb[1], where="masked reset")
        ra, rb = native.step(a), sync.step(a)
        tracker.add(ra[0], rb[0], "obs")
        tracker.add(ra[1], rb[1], "reward")
        ia, ib = ra[4], rb[4]
        if mode == AutoresetMode.SAME_STEP:
            ia, ib = ia.get("final_info", {}), ib.get("final_info", {})
        if "episode_metrics" in ib:
            ended += int(ib["_episode_metrics"].sum())
            tracker.info(ia["episode_metrics"], ib["episode_metrics"], where=f"metrics, step {t}")
    assert ended >= 3 * n - 4
    tracker.check(1e-12)


def test_same_seed_same_trajectory_and_pickle_round_trip(rng):
    actions = rng.uniform(-1, 1, (300, 2)).astype(np.float32)
    noise = {"sensor_noise": {"body_acc_front": 0.2}}
    a, b = gym.make(HC, **noise), gym.make(HC, **noise)
    a.reset(seed=9)
    b.reset(seed=9)
    for act in actions[:100]:
        ra, rb = a.step(act), b.step(act)
        assert np.array_equal(ra[0], rb[0]) and ra[1:] == rb[1:]  # bit-identical, info included
    clone = pickle.loads(pickle.dumps(a))
    for act in actions[100:]:
        ra, rc, rb = a.step(act), clone.step(act), b.step(act)
        assert np.array_equal(ra[0], rc[0]) and ra[1] == rc[1] and ra[4] == rc[4]
        assert np.array_equal(ra[0], rb[0]) and ra[1] == rb[1]
        if ra[2] or ra[3]:
            assert a.reset()[0].tobytes() == clone.reset()[0].tobytes() == b.reset()[0].tobytes()
    # Pickled right at a reset: the clone's road ring and state buffers are its own.
    fresh = pickle.loads(pickle.dumps(a))
    for env in (a, fresh):
        env.reset(seed=5)
    for act in actions[:150]:
        ra, rc = a.step(act), fresh.step(act)
        assert np.array_equal(ra[0], rc[0]) and ra[1] == rc[1]
    envs = gym.make_vec(QC, num_envs=4, **SHORT)
    envs.reset(seed=1)
    for act in rng.uniform(-1, 1, (25, 4, 1)):
        envs.step(act)
    twin = pickle.loads(pickle.dumps(envs))
    for act in rng.uniform(-1, 1, (40, 4, 1)):
        ra, rb = envs.step(act), twin.step(act)
        assert np.array_equal(ra[0], rb[0]) and np.array_equal(ra[1], rb[1])


@pytest.mark.parametrize("kwargs", [{}, {"actuator": "semi_active"}, {"full_state": True, "preview": (1.0,)}])
def test_lifted_linear_map_equals_simulator_step(kwargs, rng):
    options = parse_options(QUARTER_CAR, {**kwargs, "episode_length": 0.5})
    fast = BatchedSuspension(QUARTER_CAR, options, 4)
    slow = BatchedSuspension(QUARTER_CAR, options, 4, plant="simulator")
    assert type(fast.plant).__name__ == "LinearPlant" and type(slow.plant).__name__ == "SimulatorPlant"
    cols = np.arange(4)
    ga = [np.random.default_rng(i) for i in range(4)]
    gb = [np.random.default_rng(i) for i in range(4)]
    np.testing.assert_allclose(fast.reset(cols, ga, 0)[0], slow.reset(cols, gb, 0)[0], atol=1e-12)
    for a in rng.uniform(-1, 1, (49, 4, 1)):
        ra, rb = fast.step(a), slow.step(a)
        np.testing.assert_allclose(fast.plant.out, slow.plant.out, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(ra.reward, rb.reward, rtol=1e-9, atol=1e-12)


FIXED_ROAD = road_from_spec({"iso_class": "B", "length": 120.0, "obstacles": [
    {"type": "seed001_step_up", "position": 20.0}, {"type": "pothole", "depth": 0.03, "length": 0.4,
                                                    "position": 30.0}]}, np.random.default_rng(3))


@pytest.mark.parametrize("env_id, road", [
    *((env_id, {"obstacle_probability": 1.0}) for env_id in (QC, IW, HC)),
    (HC, {"profile": FIXED_ROAD, "start": 5.0, "speed": 16.0}),  # a configured road, evaluated exactly
])
def test_actuator_off_metrics_equal_the_core_simulation(env_id, road):
    """Same road, zero force: episode metrics are simulate() + the comfort functions."""
    env = gym.make(env_id, episode_length=3.0, road=road)
    env.reset(seed=21)
    while True:
        *_, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, np.float32))
        if terminated or truncated:
            break
    core = env.unwrapped.core
    ep = env.unwrapped.episode_road()
    assert ep.obstacle in ("cosine_bump", "pothole") or ep.road is FIXED_ROAD
    sim = core.asm.sim
    res = simulate(sim.model, ep.road, ep.speed, 3.0, dt=env.unwrapped.options.dt, weightings=sim.weightings,
                   start=ep.start)
    recorded = core.signals(np.array([0]))
    for name, values in recorded.items():  # the records are the simulation, sample by sample
        np.testing.assert_allclose(values[0], res[name][0, 1:], rtol=1e-9, atol=1e-10, err_msg=name)
    m = info["episode_metrics"]
    comfort, corners = core.asm.comfort_outputs, core.asm.corners
    loads = sim.model.static_tire_loads
    expect = {
        "a_w_rms": np.sqrt(np.mean([rms(res[s][0, 1:]) ** 2 for s in comfort])),
        "vdv": max(vdv(res[s][0, 1:], 1.0 / env.unwrapped.options.dt) for s in comfort),
        "tire_load_ratio_rms": np.sqrt(np.mean([dynamic_tyre_load_ratio(res[f"tire_force{c}"][0, 1:], w) ** 2
                                                for c, w in zip(corners, loads)])),
        "max_travel": max(suspension_travel_stats(res[f"susp_defl{c}"][0, 1:]).max_abs for c in corners),
    }
    for key, value in expect.items():
        assert m[key] == pytest.approx(float(value), rel=1e-9), key


def test_episode_road_is_the_roads_module_road():
    """The env's ring holds the rebuilt road (iso8608_road + obstacle) at every wheel."""
    env = gym.make(HC, road={"obstacle_probability": 1.0})
    env.reset(seed=4)
    core = env.unwrapped.core
    ep = env.unwrapped.episode_road()
    h, ring = core.asm.sim.h, core.ring
    assert ring.rates == (2, 1)  # the front road is stored on its grid, the rear at every step
    for k, (off, q) in enumerate(zip(core.asm.model.road_offsets, ring.rates)):
        j = np.arange(0, ring.samples, 7 * q)
        stored = ring.row(k, 0)[(ring.column(core.first_tick[0], k) + j // q) % (ring.L // q)]
        expect = ep.road.elevation(ep.start + off + ep.speed * (j * h))
        np.testing.assert_allclose(stored, expect, rtol=0, atol=1e-12)


def test_single_env_is_a_batch_of_one():
    env = QuarterCarEnv()
    assert isinstance(env.core, BatchedSuspension) and env.core.n == 1
