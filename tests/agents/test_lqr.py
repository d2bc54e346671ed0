"""LQR design: noise intensity, optimality, invariance and agreement with the simulator."""

import numpy as np
import pytest

from suspension_gym.agents.lqr import (
    QuadraticObjective,
    augment,
    design_lqr,
    expected_cost,
    road_velocity_intensity,
)
from suspension_gym.agents.passive import frf_rms
from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.roads import iso8608_psd, iso8608_road
from suspension_gym.envs.sim.simulator import Simulator
from suspension_gym.envs.sim.weighting import weighting_filter

SPEED = 20.0
GD_C = 256e-6


@pytest.fixture(scope="module")
def sim() -> Simulator:
    model = load_vehicle("carsim_class_a_quarter_car").build()
    return Simulator(model, 0.01, weightings={"a_w": ("body_acc", weighting_filter("Wk"))})


OBJ = QuadraticObjective({"a_w": 1.0, "tire_load_ratio": 10.0, "susp_defl": 1e4}, [1e-7])


def test_white_road_velocity_intensity_matches_iso_psd(sim):
    """Lyapunov variance with q = 2 pi^2 Gd(n0) n0^2 v equals the PSD integral (wide band)."""
    q = road_velocity_intensity(GD_C, SPEED)
    psd = lambda n: iso8608_psd(n, "C")  # noqa: E731
    wide = frf_rms(sim.system, ["a_w", "tire_load_ratio", "susp_defl"], psd, SPEED,
                   n_min=1e-5, n_max=1e3, n_points=100_000)
    for name, rms in wide.items():
        var = expected_cost(sim.system, QuadraticObjective({name: 1.0}, [0.0]), q)
        assert np.sqrt(var) == pytest.approx(rms, rel=2e-3), name


def test_discrete_design_tends_to_continuous(sim):
    obj = QuadraticObjective({"a_w": 1.0, "tire_load_ratio": 10.0}, [1e-5])
    cont = design_lqr(sim.system, obj, method="continuous")
    fine = design_lqr(sim.system, obj, dt=1e-4)
    coarse = design_lqr(sim.system, obj, dt=2e-2)
    scale = np.abs(cont.K).max()
    assert np.abs(fine.K - cont.K).max() < 0.02 * scale
    assert np.abs(coarse.K - cont.K).max() > np.abs(fine.K - cont.K).max()


def test_discrete_gain_is_a_minimum_of_the_expected_cost(sim):
    q = road_velocity_intensity(GD_C, SPEED)
    d = design_lqr(sim.system, OBJ, q, dt=0.01)
    assert d.expected_cost < 0.8 * d.passive_cost
    assert d.expected_cost == pytest.approx(expected_cost(sim.system, OBJ, q, 0.01, d.K))
    rng = np.random.default_rng(1)
    for _ in range(8):
        delta = rng.normal(size=d.K.shape) * np.abs(d.K) * 0.05
        try:
            perturbed = expected_cost(sim.system, OBJ, q, 0.01, d.K + delta)
        except ValueError:  # destabilised: certainly not better
            continue
        assert perturbed > d.expected_cost


def test_gain_ignores_a_common_road_offset(sim):
    d = design_lqr(sim.system, OBJ, dt=0.01)
    x_static = sim.equilibrium_state(np.array([[0.3]])).x
    assert abs(d.force(x_static, np.array([[0.3]]))[0, 0]) < 1e-6 * np.abs(d.K).max()
    aug = augment(sim.system)
    assert aug.A.shape[0] == sim.n_states  # one road state added, one rigid offset removed


def test_predicted_cost_matches_closed_loop_simulation(sim):
    """Mean per-step cost on ISO C roads agrees with the design's prediction."""
    q = road_velocity_intensity(GD_C, SPEED)
    d = design_lqr(sim.system, OBJ, q, dt=0.01)
    n, steps, s = 3, 6000, sim.substeps
    roads = [iso8608_road("C", SPEED * 0.01 * steps + 5, np.random.default_rng(10 + i)) for i in range(n)]
    idx = [sim.output_index(k) for k in OBJ.outputs]
    w = np.array(list(OBJ.outputs.values()))
    means = []
    for gain in (None, d.K):
        state, total = sim.initial_state(n), []
        for k in range(steps):
            pos = SPEED * 0.01 * (k + np.arange(s + 1) / s)
            road = np.stack([r.elevation(pos) for r in roads])[:, :, None]
            u = np.zeros((n, 1)) if gain is None else d.force(state.x, road[:, 0])
            y = sim.step(state, road, u)
            total.append(y[:, idx] ** 2 @ w + OBJ.effort[0] * u[:, 0] ** 2)
        means.append(float(np.mean(total[300:])))
    assert means[0] == pytest.approx(d.passive_cost, rel=0.08)
    assert means[1] == pytest.approx(d.expected_cost, rel=0.08)
    assert means[1] < 0.8 * means[0]


def test_static_output_feedback_cannot_beat_lqr(sim):
    from suspension_gym.agents.bounds import output_rows, static_feedback_bound

    rows = output_rows(sim.system, ["susp_defl", "body_rate"])
    x = np.random.default_rng(2).normal(size=(1, sim.n_states))
    y = sim.outputs(x, np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)))
    assert rows[0] @ np.r_[x[0], 0.0] == pytest.approx(y[0, sim.output_index("susp_defl")])
    assert rows[1] @ np.r_[x[0], 0.0] == pytest.approx(x[0, sim.system.states.index("body_rate")])
    q = road_velocity_intensity(GD_C, SPEED)
    b = static_feedback_bound(sim.system, OBJ, ["susp_defl", "susp_vel", "tire_defl"], q, 0.01,
                              restarts=0, maxiter=600)
    assert b["lqr"] <= b["static"] <= b["passive"]
    assert 0.3 < b["recovered"] <= 1.0
