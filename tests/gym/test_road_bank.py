"""Road banks: exact ISO 8608 spectrum, a seamless period, the reader's samples, held-out seeds."""

from __future__ import annotations

import itertools
import pickle

import gymnasium as gym
import numpy as np
import pytest
from scipy.signal import welch

from suspension_gym.envs.gym import road_bank
from suspension_gym.envs.gym.episode_roads import GRID, N_MAX, N_MIN
from suspension_gym.envs.gym.road_bank import BankSet, RoadBankConfig, bank_profile, bank_speeds, held_out
from suspension_gym.envs.roads import ISO8608_CLASSES, iso8608_psd
from suspension_gym.envs.sim.run import simulate

QC2, HC2 = "suspension_gym/QuarterCar-v2", "suspension_gym/HalfCar-v2"
SMALL = {"length": 400.0}


def test_bank_is_one_period_with_the_exact_iso_amplitudes():
    """Every harmonic of the band carries Gd(n_k) dn of variance, to rounding; none outside."""
    dx = GRID * 17.0 * 1e-3
    z = bank_profile("C", dx, 2000.0, seed=3)
    n = z.size
    dn = 1.0 / (n * dx)
    k = np.arange(n // 2 + 1)
    power = 2.0 * np.abs(np.fft.rfft(z) / n) ** 2  # A_k^2 / 2: the variance of harmonic k
    band = (k * dn >= N_MIN) & (k * dn <= N_MAX) & (k > 0) & (2 * k < n)
    expect = iso8608_psd(k[band] * dn, "C") * dn
    np.testing.assert_allclose(power[band], expect, rtol=1e-9)
    assert np.max(power[~band]) < 1e-12 * expect.min()


def test_bank_psd_matches_iso_within_the_welch_confidence_band():
    """Welch estimate of a long bank, octave by octave: within 4 standard errors of ISO 8608."""
    dx = GRID * 25.0 * 1e-3
    z = bank_profile("B", dx, 2.0 ** 21 * dx, seed=0)
    nperseg = 8192
    f, psd = welch(z, fs=1.0 / dx, nperseg=nperseg)
    segments = z.size // nperseg  # independent ones (the half-overlapping ones only add some)
    for lo, hi in itertools.pairwise(0.02 * 2.0 ** np.arange(8)):
        sel = (f >= lo) & (f < hi)
        fine = np.linspace(lo, hi, 2001)
        ratio = psd[sel].mean() / (np.trapezoid(iso8608_psd(fine, "B"), fine) / (hi - lo))
        assert abs(ratio - 1.0) < 4.0 / np.sqrt(segments * sel.sum()), (lo, ratio)


def test_the_bank_continues_across_its_seam_as_the_harmonic_sum():
    """Past its end the stored bank is the same cosine sum (a period later): no seam."""
    dx = GRID * 12.0 * 1e-3
    bank = BankSet(("C",), np.array([12.0]), 1e-3, 300.0, 5, 64)
    flat, n = bank.flat[int(bank.starts[0]):], int(bank.sizes[0])
    z = bank_profile("C", dx, 300.0, seed=5)
    spectrum = np.fft.rfft(z) / n
    k = np.flatnonzero(np.abs(spectrum) > 0)
    j = np.arange(n - 20, n + 20)
    direct = 2.0 * np.real(spectrum[k][None, :] * np.exp(2j * np.pi * np.outer(j, k) / n)).sum(axis=1)
    np.testing.assert_allclose(flat[j], direct, rtol=0, atol=1e-12)
    steps = np.abs(np.diff(flat[: n + 64]))
    assert steps[n - 1] < 5 * np.std(np.diff(z))  # the seam's increment is an ordinary one


def test_banks_depend_on_their_key_only_and_pickle_as_it():
    a = BankSet(("B", "C"), np.array([10.0, 11.0]), 1e-3, 300.0, 0, 64)
    b = BankSet(("C",), np.array([11.0]), 1e-3, 300.0, 0, 64)
    ia, ib = 3, 0  # (C, 11 m/s) in each set
    sa, sb = int(a.starts[ia]), int(b.starts[ib])
    np.testing.assert_array_equal(a.flat[sa:sa + a.sizes[ia]], b.flat[sb:sb + b.sizes[ib]])
    road_bank._SETS.clear()
    copy = pickle.loads(pickle.dumps(a))
    assert len(pickle.dumps(a)) < 1000 and copy.key == a.key
    np.testing.assert_array_equal(copy.flat, a.flat)


def test_held_out_bank_has_another_seed_and_other_roads():
    train = RoadBankConfig(seed=4, **SMALL)
    test = held_out(train)
    assert test.seed != train.seed and test.length == train.length
    a, b = (bank_profile("C", 0.04, 400.0, s) for s in (train.seed, test.seed))
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.1


def test_speeds_and_config_checks():
    np.testing.assert_allclose(bank_speeds((10.0, 30.0), 1.0), np.arange(10.0, 31.0))
    np.testing.assert_allclose(bank_speeds((20.0, 20.0), 1.0), [20.0])
    with pytest.raises(ValueError, match="speed_step"):
        bank_speeds((10.0, 30.0), 3.0)
    for bad in ({"seed": -1}, {"seed": 1.5}, {"length": 0.0}, {"speed_step": -1.0}, {"colour": 1}):
        with pytest.raises(ValueError, match="road_bank"):
            gym.make(QC2, road_bank=bad)
    with pytest.raises(ValueError, match="preview"):
        gym.make(QC2, preview=(1.0,))
    with pytest.raises(ValueError, match="ISO"):
        gym.make(QC2, road={"iso_classes": ()})


def test_draws_cover_classes_speeds_and_the_bank():
    env = gym.make_vec(QC2, num_envs=400, road_bank=SMALL, road={"obstacle_probability": 0.5})
    _, info = env.reset(seed=0)
    assert set(info["road_class"]) == {"B", "C"}
    assert set(info["speed"]) <= set(np.arange(10.0, 31.0)) and len(set(info["speed"])) >= 19
    core = env.unwrapped.core
    offsets = np.array([d.bank_offset for d in core.draws])
    assert len(np.unique(offsets)) == 400
    assert 0.4 < np.mean(info["obstacle"] != "none") < 0.6


@pytest.mark.parametrize("env_id", [QC2, HC2])
def test_reader_samples_are_the_episode_road_at_every_wheel(env_id):
    """Every step's window is the rebuilt road (bank window + obstacle) under each wheel."""
    env = gym.make_vec(env_id, num_envs=3, road_bank=SMALL, road={"obstacle_probability": 1.0})
    env.reset(seed=8)
    core = env.unwrapped.core
    ring, h, S = core.ring, core.asm.sim.h, core.asm.sim.substeps
    window = np.empty((sum(S // q + 1 for q in ring.rates), 3))
    for i in range(3):
        ep = env.unwrapped.episode_road(i)
        assert ep.obstacle in ("cosine_bump", "pothole")
        for k in range(0, core.T):
            ring.read(int(core.first_tick[i]) + k, window)
            row = 0
            for off, q in zip(core.asm.model.road_offsets, ring.rates):
                j = k * S + q * np.arange(S // q + 1)
                expect = ep.road.elevation(ep.start + off + ep.speed * (j * h))
                np.testing.assert_allclose(window[row:row + S // q + 1, i], expect, rtol=0, atol=1e-12)
                row += S // q + 1


def test_actuator_off_episode_is_the_core_simulation_over_the_rebuilt_road():
    """The bank on -v0's exact linear physics: the records are simulate() over episode_road()."""
    env = gym.make("suspension_gym/HalfCar-v0", episode_length=3.0, road_bank=SMALL,
                   road={"obstacle_probability": 1.0})
    env.reset(seed=21)
    while True:
        *_, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape, np.float32))
        if terminated or truncated:
            break
    core = env.unwrapped.core
    ep = env.unwrapped.episode_road()
    sim = core.asm.sim
    res = simulate(sim.model, ep.road, ep.speed, 3.0, dt=0.01, weightings=sim.weightings, start=ep.start)
    for name, values in core.signals(np.array([0])).items():
        np.testing.assert_allclose(values[0], res[name][0, 1:], rtol=1e-9, atol=1e-10, err_msg=name)


def test_v2_is_v1_physics_with_the_bank_and_none_switches_it_off():
    v1, v2 = gym.make("suspension_gym/QuarterCar-v1"), gym.make(QC2, road_bank=None)
    a, _ = v1.reset(seed=5)
    b, _ = v2.reset(seed=5)
    np.testing.assert_array_equal(a, b)
    for _ in range(50):
        ra, rb = v1.step(np.array([0.3], np.float32)), v2.step(np.array([0.3], np.float32))
        np.testing.assert_array_equal(ra[0], rb[0])
    assert gym.make(QC2).unwrapped.options.road_bank == RoadBankConfig()
    assert ISO8608_CLASSES  # the bank draws the configured classes (above)


def test_pickled_env_rebuilds_its_bank_and_continues_alike():
    env = gym.make(HC2, road_bank=SMALL)
    env.reset(seed=2)
    for _ in range(10):
        env.step(np.zeros(2, np.float32))
    blob = pickle.dumps(env)
    assert len(blob) < 20_000_000  # the bank is not in the pickle
    road_bank._SETS.clear()
    copy = pickle.loads(blob)
    for _ in range(30):
        ra, rb = env.step(np.full(2, 0.2, np.float32)), copy.step(np.full(2, 0.2, np.float32))
        np.testing.assert_array_equal(ra[0], rb[0])


@pytest.mark.parametrize("env_id, compiled", [(QC2, True), (HC2, True), (HC2, False),
                                               ("suspension_gym/HalfCar-v0", True)])
def test_chunked_read_equals_the_direct_gather_through_resets(env_id, compiled, rng):
    """The row-buffer read (rows copied by the numba kernel or by numpy) is the bank gather
    bit for bit, across chunks and scattered resets."""
    if compiled:
        pytest.importorskip("numba")
    n = 40
    env = gym.make_vec(env_id, num_envs=n, road_bank=SMALL, road={"obstacle_probability": 0.5},
                       termination={"travel_limit": 0.03}, episode_length=0.5)
    env.reset(seed=1)
    core = env.unwrapped.core
    ring = core.ring
    ring.compiled = compiled
    window = np.empty_like(core.plant.window)
    resets = 0
    for _ in range(120):
        tick = core.tick
        ring.direct(tick, window)
        ring.read(tick, core.plant.window)
        np.testing.assert_array_equal(core.plant.window, window)
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, (n, core.na)))
        resets += int(np.count_nonzero(term | trunc))
    assert resets > n


@pytest.mark.parametrize("env_id", [QC2, HC2])
def test_side_buffer_of_a_chunks_resets_is_the_direct_gather(env_id, monkeypatch):
    """Vehicles reset during a chunk are read from the side buffer (their columns of the
    time-major rows overwritten), also when one resets again in the chunk and when more
    resets than vehicles fill it (then they go to the rows): the bank gather bit for bit."""
    pytest.importorskip("numba")
    from suspension_gym.envs.gym.bank_reader import BankReader

    n = 6
    env = gym.make_vec(env_id, num_envs=n, road_bank=SMALL, road={"obstacle_probability": 0.5},
                       termination={"travel_limit": 0.004}, episode_length=0.2)
    env.reset(seed=4)
    core = env.unwrapped.core
    ring = core.ring
    copies = []
    copy = BankReader._copy
    monkeypatch.setattr(BankReader, "_copy", lambda self, cols, tau0: copies.append(
        isinstance(cols, slice)) or copy(self, cols, tau0))
    window = np.empty_like(core.plant.window)
    held = np.where(np.arange(n)[:, None] % 2, 1.0, -1.0) * np.ones((n, core.na))
    side = 0
    for _ in range(96):
        tick = core.tick
        ring.direct(tick, window)
        ring.read(tick, core.plant.window)
        np.testing.assert_array_equal(core.plant.window, window)
        before = ring._n_fresh
        env.step(held)
        side += ring._n_fresh > before
    assert side > 5 and copies.count(False) > 0, (side, copies.count(False))


@pytest.mark.parametrize("count", [40, 900])
def test_side_read_takes_a_vehicles_later_slot_on_one_thread_and_on_several(count):
    """The side buffer's read (serial for a few slots, parallel for many): where a vehicle has
    two slots (reset twice in a chunk), its column gets the later one's samples, as the reads
    one slot after another in reset order give."""
    pytest.importorskip("numba")
    from suspension_gym.envs.gym import bank_kernel

    rng = np.random.default_rng(3)
    n, width, k = 700, 20, 3
    plan = np.array([[0, 1, 0, 4], [4, 2, 1, 3]], dtype=np.int64)  # (start, step, stream, samples)
    side = rng.standard_normal((2, count, width))
    fresh = rng.integers(0, n, count)  # repeats: vehicles with two or more slots
    assert np.unique(fresh).size < count
    dest = rng.standard_normal((10, n))
    expect = dest.copy()
    for m in range(count):  # the reads in reset order
        for start, step, s, p in plan:
            expect[start + np.arange(p) * step, fresh[m]] = side[s, m, k:k + p]
    bank_kernel.read_side(side, k, plan, fresh, count, dest, np.empty(n, dtype=np.int64))
    np.testing.assert_array_equal(dest, expect)


@pytest.mark.parametrize("road", [{"obstacle_probability": 0.5}, {"obstacle_probability": 0.0},
                                  {"obstacle_probability": 0.7, "obstacle_types": ("pothole",)}])
def test_batched_draws_are_the_draws_one_by_one(road, monkeypatch):
    """A reset's first draws in one compiled pass, the obstacles' after them: the same
    episodes as draw() generator by generator over three resets, each generator left where
    draw() leaves it, its buffered half output included (Gymnasium seeding); another bit
    generator than PCG64 is drawn in Python."""
    pytest.importorskip("numba")
    from gymnasium.utils import seeding

    from suspension_gym.envs.gym import bank_kernel

    env = gym.make_vec(QC2, num_envs=2, road_bank=SMALL, road=road)
    ring = env.unwrapped.core.ring
    compiled = []
    uniforms = bank_kernel.uniforms
    monkeypatch.setattr(bank_kernel, "uniforms", lambda *a: compiled.append(uniforms(*a)) or compiled[-1])
    fast = [seeding.np_random(s)[0] for s in range(40)]
    slow = [seeding.np_random(s)[0] for s in range(40)]
    placed = 0
    for _ in range(3):
        got = ring.draws(fast)
        assert got == [ring.draw(rng) for rng in slow]
        placed += sum(d.obstacle is not None for d in got)
    assert compiled[0] is not None
    assert [r.bit_generator.state for r in fast] == [r.bit_generator.state for r in slow]
    assert (placed > 30) == (road["obstacle_probability"] > 0)
    other = [np.random.Generator(np.random.Philox(s)) for s in range(6)]
    expect = [ring.draw(np.random.Generator(np.random.Philox(s))) for s in range(6)]
    assert ring.draws(other) == expect and compiled[-1] is None


def test_evaluation_rollouts_drive_the_held_out_bank(monkeypatch):
    """rollout() (periodic evaluation, benchmarks, suites) reads another bank than training."""
    from suspension_gym.agents import envtools
    from suspension_gym.agents.policy import passive_policy
    from suspension_gym.agents.rollout import rollout

    made = []
    make = envtools.make_env

    def spy(env_id, num_envs=None, **kwargs):
        env = make(env_id, num_envs, **kwargs)
        made.append(env.unwrapped.core.options.road_bank)
        return env

    monkeypatch.setattr(envtools, "make_env", spy)
    train = {"episode_length": 0.2, "road_bank": {"seed": 7, **SMALL}}
    rollout(QC2, passive_policy(), [0, 1], train)
    assert made[-1] == held_out(RoadBankConfig(seed=7, **SMALL)) and made[-1].seed != 7
    rollout(QC2, passive_policy(), [0], {"episode_length": 0.2})  # the registered default bank
    assert made[-1].seed == RoadBankConfig().seed + road_bank.HELD_OUT_SEED_OFFSET
    rollout("suspension_gym/QuarterCar-v1", passive_policy(), [0], {"episode_length": 0.2})
    assert made[-1] is None  # no bank, nothing changed
    assert envtools.held_out_roads("suspension_gym/QuarterCar-v0", {"dt": 0.01}) == {"dt": 0.01}


def test_rendered_road_is_the_episode_road():
    """The side view draws the bank road (and its obstacle) the episode drives."""
    env = gym.make(HC2, road_bank=SMALL, road={"obstacle_probability": 1.0}, render_mode="rgb_array")
    env.reset(seed=3)
    for _ in range(5):
        env.step(np.zeros(2, np.float32))
    frame = env.render()
    assert frame.shape == (320, 480, 3)
    core = env.unwrapped.core
    ring, ep = core.ring, env.unwrapped.episode_road()
    q, S = ring.rates[0], core.asm.sim.substeps
    j = int(core.first_tick[0]) * S // q + np.arange(0, 4000, 7)
    g = core.roads.lead + (j - int(core.first_tick[0]) * S // q) * q // GRID
    dx = GRID * ep.speed * core.asm.sim.h
    np.testing.assert_allclose(ring.front(0, j), ep.road.elevation(g * dx), rtol=0, atol=1e-12)
