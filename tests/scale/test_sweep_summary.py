"""Sweep summary: grouping over replicates, Student-t intervals, Markdown, JSON and plots."""

import json
import math

import numpy as np

from suspension_gym.agents.sweep import parse_sweep
from suspension_gym.agents.sweep_summary import markdown, summarize, write_summary

# Student t quantile of 2 degrees of freedom in closed form: t_p = (2p - 1) sqrt(2 / (4 p (1 - p))).
T_975_DF2 = 0.95 * math.sqrt(2 / (4 * 0.975 * 0.025))


def _cfg(**kw):
    return parse_sweep({"kind": "train", "parameters": {"hyperparams.learning_rate": [1e-3, 3e-4],
                                                        "seed": [0, 1, 2]}, **kw})


def _records(cfg, values):
    out = []
    for t, v in zip(cfg.trials(), values):
        out.append({"name": t.name, "params": t.params, "status": "finished", "wall_time_s": 1.0,
                    "metrics": {"reward": v, "improvement": v / 10}})
    return out


def test_groups_average_over_seeds_with_a_student_t_interval():
    cfg = _cfg(metrics=["reward"])
    values = [1.0, 2.0, 6.0, -3.0, -3.0, -3.0]
    s = summarize(cfg, _records(cfg, values), 6)
    assert s["columns"] == ["reward"] and s["trials_finished"] == 6
    first, second = s["groups"]
    assert first["params"] == {"hyperparams.learning_rate": 1e-3} and first["n"] == 3
    r = first["metrics"]["reward"]
    sd = math.sqrt(((1 - 3) ** 2 + (2 - 3) ** 2 + (6 - 3) ** 2) / 2)
    assert r["mean"] == 3.0 and math.isclose(r["std"], sd)
    assert math.isclose(r["ci_high"] - r["mean"], T_975_DF2 * sd / math.sqrt(3), rel_tol=1e-12)
    assert second["metrics"]["reward"] == {"mean": -3.0, "std": 0.0, "ci_low": -3.0, "ci_high": -3.0,
                                           "n": 3, "n_invalid": 0}


def test_without_replicates_every_trial_is_its_own_group_and_pending_trials_are_left_out():
    cfg = _cfg(replicates=[])
    recs = _records(cfg, [1, 2, 3, 4, 5, 6])
    recs[5]["status"] = "failed"
    recs[5]["error"] = "ValueError: boom"
    s = summarize(cfg, recs[:4] + recs[5:], 6)
    assert [g["n"] for g in s["groups"]] == [1, 1, 1, 1]
    assert s["trials_failed"] == [{"name": recs[5]["name"], "error": "ValueError: boom"}]
    text = markdown(s)
    assert "4 of 6 trials finished" in text and "ValueError: boom" in text
    assert text.count("\n| ") == 5  # header + four groups


def test_a_bare_metric_name_stands_for_every_policy_that_reports_it():
    cfg = parse_sweep({"kind": "evaluate", "metrics": ["a_w_rms"], "parameters": {"seeds": [1, 2]}})
    recs = [{"name": t.name, "params": t.params, "status": "finished",
             "metrics": {"passive:a_w_rms": 1.0 + i, "lqr:a_w_rms": 0.5, "passive:reward": -1.0}}
            for i, t in enumerate(cfg.trials())]
    s = summarize(cfg, recs, 2)
    assert s["columns"] == ["passive:a_w_rms", "lqr:a_w_rms"]


def test_write_summary_writes_json_markdown_and_one_plot_per_metric(tmp_path):
    cfg = _cfg(metrics=["reward", "improvement"])
    rng = np.random.default_rng(0)
    s = write_summary(cfg, _records(cfg, rng.normal(size=6).tolist()), 6, tmp_path)
    assert json.loads((tmp_path / "summary.json").read_text())["groups"] == s["groups"]
    assert (tmp_path / "summary.md").read_text() == markdown(s)
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == ["improvement.png", "reward.png"]
    assert s["plots"] == ["reward.png", "improvement.png"]
