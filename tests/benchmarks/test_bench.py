"""The benchmark code itself, on short runs with looser bounds (the full run is `suspension-gym bench`)."""

import json

from suspension_gym.agents.cli import main
from suspension_gym.envs.benchmarks.accuracy import CASES, run_accuracy
from suspension_gym.envs.benchmarks.throughput import run_throughput


def test_accuracy_benchmark_short_run():
    results = run_accuracy(duration=0.3, cases=(CASES[0], CASES[2], CASES[3], CASES[6]), progress=False)
    for r in results:
        assert r.rel_rms_error < (1e-8 if r.linear else 1e-3), (r.case, r.rel_rms_error)
    assert {r.method for r in results} == {"exact", "rk4"}


def test_bench_cli_writes_json(tmp_path, capsys):
    assert main(["bench", "--quick", "--only", "throughput", "--json", "--out", str(tmp_path)]) == 0
    printed = json.loads(capsys.readouterr().out)
    saved = json.loads((tmp_path / "bench.json").read_text())
    assert printed == saved
    assert all(row["vehicle_seconds_per_second"] > 0 for row in saved["throughput"])
    assert main(["bench", "--only", "nonsense"]) == 2


def test_throughput_rows():
    rows = run_throughput(batch_sizes=(2,), min_time=0.01, progress=False)
    assert {r["method"] for r in rows} == {"exact", "rk4"}
