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


def test_own_clipping_column_when_a_policy_reports_it():
    res = _results()
    for sc in ("random", "bump"):
        res["summary"]["lqr"][sc]["own_clipped_share"] = _stat(0.1 if sc == "bump" else 0.0)
    ab = absolute_table(res)
    assert "force commands the policy clipped" in ab
    assert ab.splitlines()[-1].endswith("| 5.0 % |") and ab.splitlines()[-2].endswith("| - |")


def test_clipping_baselines_count_their_own_clipped_commands():
    import numpy as np

    from suspension_gym.agents import envtools
    from suspension_gym.agents.baselines import LQRPolicy

    env = envtools.make_env("suspension_gym/QuarterCar-v0", 4, full_state=True)
    obs, _ = env.reset(seed=0)
    pol = LQRPolicy()
    pol.reset(env)
    assert pol.clip_share is None  # nothing acted yet
    rng = np.random.default_rng(0)
    batches = [obs * s for s in (1.0, 30.0, 300.0)] + [obs + rng.normal(0, 0.05, obs.shape) for _ in range(3)]
    expect = 0
    for o in batches:
        a = pol.act(o.astype(np.float32))
        expect += int(np.count_nonzero(np.abs(pol.force(o.astype(np.float32))) > 1500.0))
        assert np.all(np.abs(a) <= 1.0)
    assert expect > 0 and pol.clip_count == expect and pol.act_count == 4 * len(batches)
    assert pol.clip_share == expect / (4 * len(batches))
