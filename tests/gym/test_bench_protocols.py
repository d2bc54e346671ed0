"""The training-like throughput protocols: what each loop feeds the env (rates are not asserted)."""

from __future__ import annotations

import json

import numpy as np
from gymnasium.spaces import Box

from suspension_gym.agents.cli import main
from suspension_gym.envs.gym import bench_protocols as bp

QC = "suspension_gym/QuarterCar-v0"


class Recorder:
    """A vector env stand-in that records its actions and ends vehicle 0's episode every 3 steps."""

    def __init__(self, n: int = 4) -> None:
        self.action_space = Box(-1.0, 1.0, (n, 1), dtype=np.float32)
        self.actions: list[np.ndarray] = []
        self.resets: list = []
        self.n = n

    def reset(self, seed=None):
        self.resets.append(seed)
        self.actions.clear()
        return np.zeros(self.n), {}

    def step(self, action):
        self.actions.append(np.array(action))
        end = np.zeros(self.n, dtype=bool)
        end[0] = len(self.actions) % 3 == 0
        return np.zeros(self.n), np.zeros(self.n), end, np.zeros(self.n, dtype=bool), {}


def test_held_protocol_holds_one_random_action_per_vehicle_and_counts_episode_ends():
    env = Recorder()
    _, ends = bp._held(env, 9, seed=2)
    assert env.resets == [2] and len(env.actions) == 9 and ends == 3
    first = env.actions[0]
    assert len(np.unique(first)) == 4  # a different action per vehicle ...
    assert all(np.array_equal(a, first) for a in env.actions)  # ... held every step
    bp._held(env, 5, seed=2, zero=True)
    assert all(not a.any() for a in env.actions)


def test_fresh_protocol_draws_every_step_or_reads_the_table_in_order():
    env = Recorder()
    _, ends = bp._fresh(env, 7, seed=0, table=None)
    assert ends == 2 and len({a.tobytes() for a in env.actions}) == 7
    table = [np.full((4, 1), k, dtype=np.float32) for k in range(7)]
    bp._fresh(env, 7, seed=0, table=table)
    assert [float(a[0, 0]) for a in env.actions] == list(range(7))


def test_quick_run_reports_both_protocols_per_reset_costs_and_ratios():
    r = bp.run_protocol_benchmark((QC,), quick=True)
    ref = r["reference"]
    assert r["num_envs"] == 64 and set(r["held"]) == {ref, QC}
    assert r["ratios"][QC]["held"] == r["held"][QC]["env_steps_per_s"] / r["held"][ref]["env_steps_per_s"]
    for src in ("sample", "table"):
        assert r["fresh"][QC][src]["env_steps_per_s"] > 0 and r["single"][QC][src]["steps_per_s"] > 0
        assert r["ratios"][QC][f"single_{src}"] == (r["single"][QC][src]["steps_per_s"]
                                                   / r["single"][ref][src]["steps_per_s"])
    assert r["per_reset_us"][QC]["single_reset"] > 0 and "vector_autoreset" in r["per_reset_us"][QC]
    assert r["targets"] == {}  # the targets are for N = 4096 only
    assert "per-reset cost [us]" in r["table"] and "load average" in r["table"]
    try:
        import numba
        threads = numba.get_num_threads()  # the compiled step's threads
    except ImportError:
        threads = None
    assert r["machine"]["kernel_threads"] == threads
    assert (f"on {threads} numba thread(s)" in r["table"]) == (threads is not None)
    json.dumps(r)


def test_bench_cli_runs_the_protocols_beside_the_other_parts(tmp_path, capsys):
    assert main(["bench", "--only", "protocols", "--quick", "--out", str(tmp_path)]) == 0
    assert "training-like protocols" in capsys.readouterr().out
    report = json.loads((tmp_path / "bench.json").read_text())
    assert set(report) == {"protocols"} and "held" in report["protocols"]


def test_bank_entries_run_the_env_with_the_road_bank_and_carry_the_targets():
    assert bp.env_args(QC + "+bank") == (QC, {"road_bank": {}})
    assert bp.env_args("suspension_gym/QuarterCar-v2") == ("suspension_gym/QuarterCar-v2", {})
    for protocol in ("held", "fresh", "single"):
        goal = bp.TARGETS[protocol][QC]
        v2 = bp.TARGETS[protocol]["suspension_gym/QuarterCar-v2"]
        assert bp.TARGETS[protocol][QC + "+bank"] == v2 == goal
    assert bp._vector(QC + "+bank", 2).unwrapped.options.road_bank is not None
    assert bp._vector(QC, 2).unwrapped.options.road_bank is None
