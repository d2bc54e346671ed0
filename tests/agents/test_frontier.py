"""Comfort / road-holding frontiers: agreement with the env, optimality and dominance."""

import numpy as np
import pytest

from suspension_gym.agents.baselines import LQRPolicy
from suspension_gym.agents.frontier import (
    TINY_EFFORT,
    active_frontier,
    comfort_gain_at_equal_road_holding,
    gains_table,
    min_a_w,
    passive_curve,
)
from suspension_gym.agents.policy import ConstantPolicy
from suspension_gym.agents.rollout import rollout

ENV = "suspension_gym/QuarterCar-v0"
SPEED = 20.0
"""The env's mean speed [m/s]: the design road of the curves."""
LONG_C = {"road": {"iso_classes": ("C",), "speed": (SPEED, SPEED), "obstacle_probability": 0.0},
          "episode_length": 60.0}
FACTORS = np.geomspace(0.1, 5.0, 13)
RATIOS = np.geomspace(1e-3, 1e3, 25)


@pytest.fixture(scope="module")
def curve():
    return passive_curve(ENV, factors=FACTORS)


@pytest.fixture(scope="module")
def fronts():
    return {"env": active_frontier(ENV, ratios=RATIOS),
            "tiny": active_frontier(ENV, ratios=RATIOS, effort_scale=TINY_EFFORT)}


@pytest.fixture(scope="module")
def simulated():
    """Metrics of 4 seeded 60-s class-C episodes at 20 m/s without obstacles, per policy."""
    seeds = [11, 12, 13, 14]
    return {name: rollout(ENV, policy, seeds, LONG_C).metrics
            for name, policy in (("passive", ConstantPolicy(0.0, name="passive")),
                                 ("lqr", LQRPolicy(speed=SPEED)))}


def test_analytic_rms_matches_simulation(curve, fronts, simulated):
    """Nominal passive and the reward's LQR: analytic RMS vs the simulated env.

    Sampling error is negligible: across the 4 episodes the standard error of the mean RMS
    is below 0.1 % (the ISO generator has random phases but fixed amplitudes, so long
    episodes barely vary). What remains is a model difference: the generated roads stop at
    2.83 cycles/m (57 Hz at 20 m/s) while the white road velocity of the analysis goes on.
    The tyre force follows the road above wheel hop, so the model's tyre RMS is ~3.5 %
    higher (the env's own band-limited FRF reference gives 0.381 vs 0.394 for the passive
    car); the Wk filter removes that band from a_w (0.1 % passive, ~1 % with the LQR, whose
    force reacts to it). Hence 2 % on a_w and 5 % on the tyre, and 1.5 % on the
    LQR / passive ratios, which is what the frontier is used for (the offset is common).
    """
    analytic = {"passive": curve["nominal"], "lqr": fronts["env"]["env_point"]}
    for name, point in analytic.items():
        sim = simulated[name]
        assert not np.isnan(sim["a_w_rms"]).any()
        se = np.std(sim["a_w_rms"], ddof=1) / np.sqrt(sim["a_w_rms"].size)
        assert se < 1e-3 * np.mean(sim["a_w_rms"]), name
        assert np.mean(sim["a_w_rms"]) == pytest.approx(point["a_w_rms"], rel=0.02), name
        assert np.mean(sim["tire_load_ratio_rms"]) == pytest.approx(point["tire_load_rms"], rel=0.05), name
    for key, sim_key in (("a_w_rms", "a_w_rms"), ("tire_load_rms", "tire_load_ratio_rms")):
        ratio_sim = np.mean(simulated["lqr"][sim_key]) / np.mean(simulated["passive"][sim_key])
        assert ratio_sim == pytest.approx(analytic["lqr"][key] / analytic["passive"][key], rel=0.015), key


def test_reward_lqr_has_the_lowest_reward_cost(curve, fronts):
    """The LQR of the env's own weights beats every other design and every damping."""
    best = fronts["env"]["env_point"]["reward_cost"]
    assert best == pytest.approx(fronts["env"]["env_point"]["design_cost"], rel=1e-9)
    others = [*curve["reward_cost"], curve["nominal"]["reward_cost"],
              *(p["reward_cost"] for p in curve["optima"].values()),
              *fronts["env"]["reward_cost"], *fronts["tiny"]["reward_cost"]]
    assert best <= min(others) * (1 + 1e-9)
    # ~5 % below the reward-optimised damping, ~18 % below the nominal one.
    assert best < 0.97 * curve["optima"]["reward"]["reward_cost"]
    assert best < 0.85 * curve["nominal"]["reward_cost"]


def test_every_passive_damping_is_dominated_by_the_frontier(curve, fronts):
    """A passive damper is a state feedback too (force = -(c - c_nominal) v_rel), so no
    damping can lie below the nearly effort-free frontier; 0.1 % covers the chord
    interpolation between 25 designs (which errs on the high side)."""
    points = [*zip(curve["tire_load_rms"], curve["a_w_rms"]),
              *((p["tire_load_rms"], p["a_w_rms"]) for p in curve["optima"].values())]
    for tyre, a_w in points:
        best = min_a_w(fronts["tiny"], tyre)
        assert np.isfinite(best) and best <= a_w * (1 + 1e-3), (tyre, a_w, best)
    # Less force penalty can only help (1 %: the tiny-effort designs reach 1.8x the tyre
    # range of the others, so their 25 points, and chords, are sparser there).
    for tyre in curve["tire_load_rms"]:
        assert min_a_w(fronts["tiny"], tyre) <= min_a_w(fronts["env"], tyre) * (1 + 1e-2)


def test_gains_at_equal_road_holding(curve, fronts):
    """Issue 4's 20 % at no worse tyre load is out of reach against the reward-optimised damping."""
    table = gains_table(curve, fronts["tiny"])
    assert -0.12 < table["reward_optimal_passive"]["gain"] < -0.03
    assert table["nominal_passive"]["gain"] < -0.2
    assert table["best_passive_per_tyre_level"]["gain"] <= min(
        row["gain"] for name, row in table.items() if name != "nominal_passive") + 1e-12
    opt = curve["optima"]
    assert opt["comfort"]["damping"] < opt["reward"]["damping"] < opt["road_holding"]["damping"]


def test_min_a_w_interpolates_in_mean_square():
    line = {"tire_load_rms": [1.0, 2.0, 3.0], "a_w_rms": [3.0, 2.0, 1.0]}
    assert np.isnan(min_a_w(line, 0.5))
    assert min_a_w(line, 10.0) == pytest.approx(1.0)
    # Halfway in tyre^2 between 1 and 4 -> halfway in a_w^2 between 9 and 4.
    assert min_a_w(line, np.sqrt(2.5)) == pytest.approx(np.sqrt(6.5))
    dominated = {"tire_load_rms": [1.0, 1.5, 2.0], "a_w_rms": [3.0, 3.5, 2.0]}
    # The dominated middle point is skipped: the chord from (1, 9) to (4, 4) in squares.
    assert min_a_w(dominated, 1.5) == pytest.approx(np.sqrt(9 + (4 - 9) * (2.25 - 1) / 3))
    assert comfort_gain_at_equal_road_holding(line, line, 2.0) == pytest.approx(0.0)


def test_frontier_refuses_models_it_cannot_bound():
    from suspension_gym.agents.frontier import passive_curve

    with pytest.raises(ValueError, match="linear"):
        stops = {"bump_stop": {"clearance": 0.05, "stiffness": 1e5}}
        passive_curve("suspension_gym/QuarterCar-v0", {"effects": stops})
    with pytest.raises(ValueError, match="force"):
        passive_curve("suspension_gym/QuarterCar-v0", {"actuator": "semi_active"})
