"""Evaluation suite, results structure, report and plots."""

import json

import numpy as np
import pytest

from suspension_gym.agents.baselines import LQRPolicy
from suspension_gym.agents.evaluate_cmd import run_evaluation
from suspension_gym.agents.evaluation import evaluate, scenario_kwargs, scenario_seeds
from suspension_gym.agents.policy import passive_policy
from suspension_gym.agents.report import markdown_report, overview_table
from suspension_gym.agents.stats import improvement_recovered, mean_ci, paired_bootstrap_ci
from suspension_gym.agents.suite import load_suite

ENV = "suspension_gym/QuarterCar-v0"


def test_standard_suite_covers_the_issue():
    suite = load_suite()
    names = [s.name for s in suite.scenarios]
    for cls in "BCD":
        assert sum(n.startswith(f"iso_{cls}_") for n in names) == 3
    for obstacle in ("step_up", "step_down", "cosine_bump", "pothole", "speed_bump", "seed000_triangular",
                     "seed000_rectangular"):
        assert obstacle in names
    assert len(suite.seeds) >= 3
    seeds = {s for sc in suite.scenarios for s in scenario_seeds(suite, sc)}
    assert len(seeds) == len(suite.scenarios) * len(suite.seeds)  # no two episodes share a road


def test_suite_rejects_unknown_keys(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("scenarios: {a: {speed: 10, road: {iso_class: C}, colour: red}}\n")
    with pytest.raises(ValueError, match="colour"):
        load_suite(bad)
    bad.write_text("seedz: 3\nscenarios: {a: {speed: 10, road: {iso_class: C}}}\n")
    with pytest.raises(ValueError, match="seedz"):
        load_suite(bad)


def test_mean_ci_is_a_t_interval():
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(400):
        s = mean_ci(rng.normal(1.0, 2.0, size=5))
        hits += s["ci_low"] <= 1.0 <= s["ci_high"]
    assert 0.92 < hits / 400 < 0.98
    assert mean_ci([3.0])["ci_low"] == 3.0
    assert improvement_recovered(-90.0, -100.0, -80.0) == pytest.approx(0.5)


def test_paired_bootstrap_cancels_the_shared_spread_and_matches_the_t_interval():
    rng = np.random.default_rng(3)
    road = rng.lognormal(size=64)
    lo, hi = paired_bootstrap_ci(lambda a, b: a.mean(1) / b.mean(1) - 1, [1.1 * road, road])
    assert lo == pytest.approx(0.1) and hi == pytest.approx(0.1)  # the same 10 % on every road
    x = rng.normal(size=400)
    lo, hi = paired_bootstrap_ci(lambda a: a.mean(1), [x])
    t = mean_ci(x)
    assert lo == pytest.approx(t["ci_low"], abs=0.02) and hi == pytest.approx(t["ci_high"], abs=0.02)
    assert paired_bootstrap_ci(lambda a: a.mean(1), [x]) == (lo, hi)  # seeded
    with pytest.raises(ValueError, match="equal lengths"):
        paired_bootstrap_ci(lambda a, b: a.mean(1), [x, x[:10]])


def test_every_policy_sees_the_same_roads():
    suite = load_suite().subset(["iso_C_20ms", "cosine_bump"]).with_seeds([0, 1])
    kw = scenario_kwargs(suite, suite.scenario("cosine_bump"))
    assert kw["road"]["obstacle_probability"] == 0.0
    results, traces = evaluate(ENV, [passive_policy(), LQRPolicy()], suite, progress=False)
    again, _ = evaluate(ENV, [passive_policy()], suite, progress=False)
    assert results["per_seed"]["passive"] == again["per_seed"]["passive"]
    s = results["summary"]["lqr"]["iso_C_20ms"]
    assert s["reward"]["ci_low"] <= s["reward"]["mean"] <= s["reward"]["ci_high"]
    assert s["reward"]["mean"] > results["summary"]["passive"]["iso_C_20ms"]["reward"]["mean"]
    json.dumps(results)  # JSON-ready
    text = markdown_report(results)
    assert "| iso_C_20ms |" in text and "lqr" in overview_table(results)
    assert set(traces["cosine_bump"]) >= {"passive", "lqr"}


def test_evaluate_writes_results_table_and_plots(tmp_path):
    res = run_evaluation(ENV, "passive,lqr", str(tmp_path), scenarios="iso_C_20ms,pothole", seeds=2,
                         progress=False)
    for name in ("results.json", "results.md", "bars_a_w_rms.png", "tradeoff.png", "psd_iso_C_20ms.png",
                 "time_history_pothole.png"):
        assert (tmp_path / name).is_file(), name
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["policies"] == ["passive", "lqr"] and "damping_sweep" in data
    sweep = res["damping_sweep"]["iso_C_20ms"]
    # The simulated passive sweep and the frequency-response curve agree (same vehicle model).
    np.testing.assert_allclose(sweep["a_w_rms"], sweep["frf_a_w_rms"], rtol=0.2)
