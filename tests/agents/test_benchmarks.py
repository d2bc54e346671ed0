"""The agent benchmark's claim arithmetic and report (issue 4 section 4)."""

import json

import numpy as np
import pytest

from suspension_gym.agents import benchmarks


def _stat(mean):
    return {"mean": mean, "ci_low": mean - 1.0, "ci_high": mean + 1.0}


def _record(rewards, a_w, tyre, rear=None):
    pols = {}
    for p in rewards:
        pols[p] = {"reward": _stat(rewards[p]), "a_w_rms": _stat(a_w[p]),
                   "tire_load_ratio_rms": _stat(tyre[p]), "max_travel": _stat(0.02), "terminated": 0.0}
        if rear is not None:
            pols[p]["a_w_rms_seat_acc_rear"] = _stat(rear[p])
    return {"env_id": "suspension_gym/QuarterCar-v0", "env_kwargs": {}, "n_test": 4, "policies": pols}


def test_claims_share_of_lqr_gain_and_relative_metrics():
    rec = _record({"passive": -1000.0, "optimised-passive": -900.0, "lqr": -800.0, "agent": -820.0},
                  {"passive": 2.0, "optimised-passive": 1.5, "lqr": 1.4, "agent": 1.6},
                  {"passive": 0.25, "optimised-passive": 0.3, "lqr": 0.24, "agent": 0.24})
    c = benchmarks.claims("quarter", rec)["agent"]
    assert c["lqr_gain_recovered"] == pytest.approx(0.9)
    assert c["reward_minus_lqr"] == pytest.approx(-20.0)
    assert c["a_w_vs_passive"] == pytest.approx(-0.2)
    assert c["a_w_vs_optimised-passive"] == pytest.approx(1.6 / 1.5 - 1)
    assert c["tire_load_vs_optimised-passive"] == pytest.approx(0.24 / 0.3 - 1)
    assert np.isnan(c["a_w_vs_optimised-passive-road-holding"])  # that baseline was not run


def test_paired_difference_uses_the_same_episodes():
    rec = _record({"passive": -1000.0, "lqr": -800.0, "agent": -790.0}, {"passive": 2, "lqr": 1, "agent": 1},
                  {"passive": 1, "lqr": 1, "agent": 1})
    road = np.array([-500.0, -800.0, -1100.0, -800.0])  # the road-to-road spread, common to both
    rec["policies"]["lqr"]["episode_rewards"] = road.tolist()
    rec["policies"]["agent"]["episode_rewards"] = (road + np.array([9.0, 11.0, 10.0, 10.0])).tolist()
    c = benchmarks.claims("limits", rec)["agent"]
    assert c["reward_minus_lqr_ci_low"] > 0  # significant although each interval spans 600
    assert c["reward_minus_lqr_ci_low"] < 10.0 < c["reward_minus_lqr_ci_high"]
    assert "reward_minus_optimised_passive" not in c  # that baseline was not run
    rec["policies"]["optimised-passive"] = {"episode_rewards": (road + 12.0).tolist()}
    c = benchmarks.claims("limits", rec)["agent"]
    assert c["reward_minus_optimised_passive"] == pytest.approx(-2.0)
    assert c["reward_minus_optimised_passive_ci_high"] < 0  # below it on every episode


def test_ev_recovery_is_the_share_of_the_conversion_loss():
    ice = _record({"passive": -1.0, "lqr": -0.5, "agent": -0.8}, {"passive": 1, "lqr": 1, "agent": 1},
                  {"passive": 1, "lqr": 1, "agent": 1}, rear={"passive": 0.30, "lqr": 0.1, "agent": 0.25})
    ev = _record({"passive": -1.0, "lqr": -0.5, "agent": -0.8}, {"passive": 1, "lqr": 1, "agent": 1},
                 {"passive": 1, "lqr": 1, "agent": 1}, rear={"passive": 0.40, "lqr": 0.12, "agent": 0.35})
    out = benchmarks.ev_recovery({"halfcar_ice": ice, "halfcar_ev": ev})
    assert out["ev_comfort_loss_m_s2"] == pytest.approx(0.10)
    assert out["agent_recovered"] == pytest.approx(0.5)
    assert out["lqr_recovered"] == pytest.approx(2.8)
    assert benchmarks.ev_recovery({"halfcar_ev": ev}) == {}


def test_markdown_lists_every_policy_and_claim():
    rec = _record({"passive": -1000.0, "lqr": -800.0, "agent": -850.0},
                  {"passive": 2.0, "lqr": 1.4, "agent": 1.6}, {"passive": 0.25, "lqr": 0.24, "agent": 0.24})
    rec["claims"] = benchmarks.claims("quarter", rec)
    text = benchmarks.markdown({"quarter": rec})
    for p in ("passive", "lqr", "agent"):
        assert f"| {p} |" in text
    assert "lqr_gain_recovered = +75.0 %" in text


def test_unknown_experiment_is_an_error(tmp_path):
    with pytest.raises(SystemExit, match="unknown experiment"):
        benchmarks.main(["--only", "nope", "--out", str(tmp_path)])


@pytest.mark.slow
def test_scores_the_shipped_quarter_agent(tmp_path):
    pytest.importorskip("stable_baselines3")
    benchmarks.main(["--only", "quarter", "--test-episodes", "2", "--out", str(tmp_path), "--runs",
                     str(tmp_path / "runs")])
    rec = json.loads((tmp_path / "experiments" / "quarter.json").read_text())
    assert {"passive", "lqr", "agent"} <= set(rec["policies"])
    assert np.isfinite(rec["claims"]["agent"]["lqr_gain_recovered"])
    assert rec["frontier_gains"]["env_effort"]["reward_optimal_passive"]["gain"] < 0
    assert (tmp_path / "benchmark.md").is_file()


def test_preview_claim_is_the_share_of_the_preview_lqr_gain():
    rec = _record({"passive": -1000.0, "lqr": -800.0, "lqr-preview": -600.0, "agent": -640.0},
                  {"passive": 2.0, "lqr": 1.4, "lqr-preview": 1.0, "agent": 1.1},
                  {"passive": 0.25, "lqr": 0.24, "lqr-preview": 0.2, "agent": 0.21})
    c = benchmarks.claims("preview", rec)["agent"]
    assert c["lqr_preview_gain_recovered"] == pytest.approx(0.9)
    assert c["reward_minus_lqr_preview"] == pytest.approx(-40.0)
    assert c["lqr_gain_recovered"] == pytest.approx(1.8)  # beyond the no-preview bound
    assert "lqr_preview_gain_recovered" not in benchmarks.claims("quarter", _record(
        {"passive": -2.0, "lqr": -1.0, "agent": -1.0}, {p: 1 for p in ("passive", "lqr", "agent")},
        {p: 1 for p in ("passive", "lqr", "agent")}))["agent"]


def test_residual_claims_pair_the_agent_with_its_base_and_bootstrap_the_gain_share():
    names = ("passive", "lqr", "lqr-preview", "noisy-preview", benchmarks.RESIDUAL_BASE, "agent")
    rec = _record(dict(zip(names, (-600.0, -320.0, -250.0, -220.0, -220.0, -215.0))),
                  {p: 1.0 for p in names}, {p: 0.3 for p in names})
    road = np.linspace(-1.0, 1.0, 16)
    ep = {"passive": -600.0 + 300.0 * road, "lqr-preview": -250.0 + 100.0 * road,
          benchmarks.RESIDUAL_BASE: -220.0 + 90.0 * road}
    ep["agent"] = ep[benchmarks.RESIDUAL_BASE] + 5.0 + 0.5 * np.cos(7 * road)  # 5 better on each road
    for k, v in ep.items():
        rec["policies"][k]["episode_rewards"] = v.tolist()
    c = benchmarks.claims("preview_comfort_residual", rec)["agent"]
    assert 4.0 < c["reward_minus_residual_base_ci_low"] < 5.0 < c["reward_minus_residual_base_ci_high"] < 6.0
    share = (-215.0 + 600.0) / (-250.0 + 600.0)
    assert c["lqr_preview_gain_recovered"] == pytest.approx(share, rel=1e-3)
    assert c["lqr_preview_gain_recovered_ci_low"] < share < c["lqr_preview_gain_recovered_ci_high"]
    assert c["lqr_preview_gain_recovered_ci_high"] - c["lqr_preview_gain_recovered_ci_low"] < 0.2
    assert "noisy_preview_gain_recovered_ci_low" not in c  # no episodes of noisy-preview
    ref = benchmarks.DEFAULT_REWARD_PASSIVE
    assert f"a_w_vs_{ref}_ci_low" not in c  # that baseline was not run
    rec["policies"][ref] = {"episodes": {"a_w_rms": (2.0 + road).tolist(), "tire_load_ratio_rms": [0.3] * 16}}
    rec["policies"]["agent"]["episodes"] = {"a_w_rms": (0.6 * (2.0 + road)).tolist(),
                                            "tire_load_ratio_rms": [0.27] * 16}
    c = benchmarks.claims("preview_comfort_residual", rec)["agent"]
    assert c[f"a_w_vs_{ref}_ci_low"] == pytest.approx(-0.4) == c[f"a_w_vs_{ref}_ci_high"]
    assert c[f"tire_load_vs_{ref}_ci_high"] == pytest.approx(-0.1)
    del rec["policies"][benchmarks.RESIDUAL_BASE]
    assert "reward_minus_residual_base" not in benchmarks.claims("preview_comfort", rec)["agent"]


def test_preview_sensitivity_shares_are_of_the_ideal_sensors_gain():
    from suspension_gym.agents import preview_sensitivity as ps

    def row(passive, lqr_p, agent):
        return {"policies": {n: {"reward": _stat(v)} for n, v in
                             (("passive", passive), ("lqr-preview", lqr_p), ("agent", agent))}}

    res = {"env_id": ps.ENV_ID, "n_test": 4, "rows": {"ideal": row(-1000.0, -400.0, -500.0),
                                                      "noisy": row(-900.0, -700.0, -550.0)}}
    ps.add_shares(res["rows"])
    assert res["rows"]["ideal"]["policies"]["lqr-preview"]["share_of_ideal_preview_gain"] == 1.0
    text = ps.markdown(res)
    # shares over the row's own passive car (-900), of the ideal row's gain (600)
    assert "| noisy | -900.0 ±1.0 | -700.0 ±1.0 (33.3 %) | -550.0 ±1.0 (58.3 %) |" in text


def test_preview_sensitivity_scores_the_agents_own_task_and_noisy_preview(monkeypatch, tmp_path):
    from types import SimpleNamespace

    from suspension_gym.agents import learned
    from suspension_gym.agents import preview_sensitivity as ps

    agent = SimpleNamespace(name="agent", env_kwargs={
        "observations": ["body_acc"], "full_state": True, "reward": {"road_holding": 0.1},
        "preview_sensor": {"height_noise": 0.002}})

    seen = []

    def score(env_id, policy, kwargs, n):
        seen.append((policy.name, kwargs))
        return {"reward": _stat(-2.0 if policy.name == "passive" else -1.0)}

    monkeypatch.setattr(learned, "load_agent", lambda path, name=None: agent)
    monkeypatch.setattr(benchmarks, "score", score)
    sensors = {"ideal": {"height_noise": 0.0}, "noisy": {"height_noise": 0.005}}
    res = ps.run(tmp_path, 2, sensors=sensors)
    assert [n for n, _ in seen] == ["passive", "lqr-preview", "noisy-preview", "fused-preview", "agent"] * 2
    # Every policy on the agent's reward; the row's sensor replaces the agent's training sensor.
    assert [k for _, k in seen] == [{"reward": {"road_holding": 0.1}, "preview_sensor": sensors[r]}
                                    for r in sensors for _ in range(5)]
    assert ("| preview sensor | passive | lqr-preview | noisy-preview | fused-preview | agent |"
            in ps.markdown(res))


def test_preview_sensitivity_needs_two_episodes_for_an_interval(tmp_path, capsys):
    from suspension_gym.agents import preview_sensitivity as ps

    with pytest.raises(SystemExit) as err:
        ps.main(["--test-episodes", "1", "--out", str(tmp_path)])
    assert err.value.code == 2 and "at least 2" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_a_reweighted_task_is_compared_with_the_default_rewards_damper():
    ref = benchmarks.DEFAULT_REWARD_PASSIVE
    rec = _record({"passive": -600.0, "lqr": -500.0, "lqr-preview": -250.0, ref: -400.0, "agent": -240.0},
                  {"passive": 1.8, "lqr": 1.4, "lqr-preview": 1.0, ref: 1.4, "agent": 0.84},
                  {"passive": 0.27, "lqr": 0.27, "lqr-preview": 0.27, ref: 0.29, "agent": 0.261})
    c = benchmarks.claims("preview_comfort", rec)["agent"]
    assert c[f"a_w_vs_{ref}"] == pytest.approx(-0.4)
    assert c[f"tire_load_vs_{ref}"] == pytest.approx(-0.1)
    assert "noisy_preview_gain_recovered" not in c
    rec["policies"]["noisy-preview"] = {"reward": _stat(-200.0)}
    c = benchmarks.claims("preview_comfort", rec)["agent"]
    assert c["noisy_preview_gain_recovered"] == pytest.approx(0.9)
    assert c["lqr_preview_gain_recovered"] == pytest.approx(360 / 350)
    del rec["policies"][ref]
    assert f"a_w_vs_{ref}" not in benchmarks.claims("preview_comfort", rec)["agent"]


@pytest.mark.slow
def test_the_default_rewards_damper_ignores_the_reward_weights():
    from suspension_gym.agents.frontier import passive_curve
    from suspension_gym.agents.tuning import optimise_env_passive

    env_id, kwargs = "suspension_gym/QuarterCar-v0", {"reward": {"road_holding": 0.1}}
    pol = benchmarks.default_reward_passive(env_id, kwargs)
    own, _ = optimise_env_passive(env_id, kwargs, "reward")
    damping = pol.env_kwargs["vehicle"].params.damping
    # The frontier's independent search on the default task finds the same damper.
    assert damping == pytest.approx(passive_curve(env_id)["optima"]["reward"]["damping"], rel=1e-3)
    assert own.params.damping < 0.8 * damping  # comfort-weighted: a softer damper
    assert pol.name == benchmarks.DEFAULT_REWARD_PASSIVE


def test_markdown_of_a_record_read_back_from_json_with_a_missing_baseline():
    import json

    from suspension_gym.envs.io import jsonable

    rec = _record({"passive": -1000.0, "lqr": -800.0, "agent": -850.0},
                  {"passive": 2.0, "lqr": 1.4, "agent": 1.6}, {"passive": 0.25, "lqr": 0.24, "agent": 0.24})
    rec["claims"] = benchmarks.claims("limits", rec)  # no road-holding damper: NaN claims
    back = json.loads(json.dumps(jsonable(rec), allow_nan=False))
    assert back["claims"]["agent"]["a_w_vs_optimised-passive-road-holding"] is None
    text = benchmarks.markdown({"limits": back})
    assert "a_w_vs_optimised-passive-road-holding = n/a" in text
