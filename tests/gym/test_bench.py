"""The env-throughput benchmark runs end to end (rates are measured, not asserted)."""

from __future__ import annotations

import argparse
import json

from suspension_gym.envs.gym.bench import add_arguments, format_table, run, run_env_benchmark

QC = "suspension_gym/QuarterCar-v0"


def test_benchmark_reports_rates_and_ratios():
    result = run_env_benchmark((QC,), sizes=(1, 8), min_time=0.02, min_episodes=0.01)
    assert result["single"][QC]["steps_per_s"] > 0 and result["single"]["CartPole-v1"]["steps_per_s"] > 0
    for n in ("1", "8"):
        assert result["vector"][QC][n]["env_steps_per_s"] > 0
        cartpole = result["vector"]["CartPole-v1"][n]["env_steps_per_s"]
        ratio = result["vector"][QC][n]["env_steps_per_s"] / cartpole
        assert result["ratios"][QC][n] == ratio
    assert any("single" in k for k in result["targets"])
    table = format_table(result)
    assert table == result["table"]
    assert QC in table and "CartPole-v1" in table and ("PASS" in table or "FAIL" in table)
    quick = run_env_benchmark((QC,), quick=True, min_time=0.01)
    assert set(quick["vector"][QC]) == {"1", "64"}


def test_cli_entry_writes_json(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    path = tmp_path / "bench.json"
    args = parser.parse_args(["--envs", QC, "--sizes", "2", "--min-time", "0.01", "--json", str(path)])
    assert run(args) == 0
    assert QC in capsys.readouterr().out
    assert json.loads(path.read_text())["vector"][QC]["2"]["env_steps_per_s"] > 0


def test_v1_is_reported_next_to_v0():
    from suspension_gym.envs.gym.bench import DEFAULT_ENVS

    assert {"suspension_gym/QuarterCar-v1", "suspension_gym/HalfCar-v1"} <= set(DEFAULT_ENVS)
    v1 = "suspension_gym/QuarterCar-v1"
    result = run_env_benchmark((QC, v1), sizes=(4,), min_time=0.02, min_episodes=0.01)
    ratio = result["v1_vs_v0"][v1]
    rates = [result["vector"][e]["4"]["env_steps_per_s"] for e in (v1, QC)]
    assert ratio["4"] == rates[0] / rates[1]
    assert "QuarterCar-v1 / -v0" in result["table"]
