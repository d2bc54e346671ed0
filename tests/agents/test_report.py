"""Overview tables: relative changes and absolute values apart, early ends explained."""

from suspension_gym.agents.report import absolute_table, overview_table


def _stat(mean: float) -> dict[str, float]:
    return {"mean": mean, "ci_low": mean, "ci_high": mean}


def _results() -> dict:
    rows = {
        "passive": {"random": (-1000.0, 1.5, 0.3, 0.02, 0.0, 0.0),
                    "bump": (-100.0, 3.0, 0.5, 0.04, 0.0, 0.0)},
        "lqr": {"random": (-800.0, 1.2, 0.25, 0.03, 500.0, 0.0),
                "bump": (-500.0, 2.0, 0.4, 0.08, 900.0, 1.0)},
    }
    names = ("reward", "a_w_rms", "tire_load_rms", "max_travel", "force_rms", "terminated")
    summary = {p: {sc: {k: _stat(v) for k, v in zip(names, vals)} for sc, vals in per.items()}
               for p, per in rows.items()}
    return {"summary": summary, "policies": {"passive": {}, "lqr": {}}, "scenarios": ["random", "bump"],
            "scenario_info": {"random": {"kind": "random"}, "bump": {"kind": "obstacle"}}}


def test_relative_and_absolute_tables_are_separate():
    res = _results()
    rel, ab = overview_table(res), absolute_table(res)
    assert "actuator RMS force" not in rel and "%" in rel  # passive has no force: no relative change
    assert "actuator RMS force [N]" in ab and "| lqr | -650.0 |" in ab and "| 700.0 |" in ab
    assert "| lqr | -650.0" in ab and "50 %" in ab  # one of the two episodes ended early
    # The cost change: mean of -20 % (random) and +400 % (obstacle, ended early).
    assert "+190.0 %" in rel
    assert "ended early" in rel and "lqr 50 %" in rel and "termination" in rel
    assert "optimum of the linear, unconstrained problem without preview" in rel


def test_no_note_without_early_ends():
    res = _results()
    res["summary"]["lqr"]["bump"]["terminated"] = _stat(0.0)
    assert "ended early" not in overview_table(res)
    assert "ended early" not in overview_table(res, kind="random")
