"""``suspension-gym results``: every results table and plot of the agents, from ``configs/``.

One command for what the README reports of the learned and classical controllers, each
part the module that makes it, run in order into one folder:

- ``agents``: every experiment of ``configs/agents/sac.yaml`` (:mod:`.benchmarks`: the
  agents against passive, optimised passive, skyhook, LQR and, with preview, the preview
  controllers, on held-out episodes), with ``--train`` trained first into ``OUT/runs/``;
- ``frontier``: the comfort / road-holding frontiers of ``QuarterCar-v0`` without and with
  road preview (:mod:`.frontier`, ``frontier.png``);
- ``limits``: the constrained MPC and the ``limits`` agent on the real-actuator task
  (:mod:`.limits_eval`);
- ``preview_sensitivity``: the preview agent and controllers on worse preview sensors
  (:mod:`.preview_sensitivity`);
- ``motor_mass``: what an in-wheel motor's mass costs and what control recovers
  (:mod:`.motor_mass`).

It needs the ``[train]`` extra (the agents) and ``[mpc]`` (the limits part's MPC); a part
whose dependency is missing fails with that reason. The agents scored are the shipped ones
(the limits part the ``limits`` agent, the preview sensitivity ``preview_comfort_fused``),
or with ``--train`` the runs' best evaluations (copied to ``OUT/models/`` as
:func:`.benchmarks.ship` ships them). A part that fails is reported and the others still run
(exit status 1); ``OUT/results.md`` and ``OUT/results.json`` index every part: status,
agents and episodes, wall time, the equivalent command, files. A later run into the same
folder (``--only`` a part) redoes that part and keeps the others' entries.
"""

from __future__ import annotations

import argparse
import sys
import time
import traceback
from pathlib import Path
from typing import Any

CLI_DESCRIPTION = """Every results table and plot of the agents and classical controllers, from
configs/: the agent benchmarks (optionally trained first), the frontiers with and without road
preview, the constrained MPC on the limits task, the preview-sensor sensitivity and the
in-wheel motor mass study, into one folder indexed by results.md / results.json."""

PARTS = ("agents", "frontier", "limits", "preview_sensitivity", "motor_mass")
"""The parts, in the order they run."""
PREVIEW_HORIZONS = ("0.05", "0.1", "0.25")
"""Preview horizons of the frontier part [s]."""
SHIPPED_BY = {"limits": "limits", "preview_sensitivity": "preview_comfort_fused"}
"""The experiment whose agent each part scores."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="results", help="output folder (default results/)")
    parser.add_argument("--train", action="store_true",
                        help="train every experiment's agent first (hours on two cores), into OUT/runs/")
    parser.add_argument("--only", default=",".join(PARTS), help=f"comma-separated parts of {','.join(PARTS)}")
    parser.add_argument("--experiments", default=None,
                        help="comma-separated experiments of the agents part (default: all)")
    parser.add_argument("--test-episodes", type=int, default=64,
                        help="held-out episodes per score (default 64)")
    parser.add_argument("--seed", type=int, default=0, help="training seed (with --train)")


def _listed(text: str, valid, what: str) -> list[str]:
    """The comma-separated names in ``text``, each one of ``valid`` (else a ``ValueError``)."""
    names = [p.strip() for p in text.split(",") if p.strip()]
    unknown = [p for p in names if p not in valid]
    if unknown or not names:
        given = ", ".join(unknown) or "(none given)"
        raise ValueError(f"unknown {what}(s) {given}; valid: {', '.join(valid)}")
    return names


def _agent_dir(args: argparse.Namespace, part: str) -> Path:
    """The run directory of the agent ``part`` scores: the shipped one, or with ``--train`` the
    trained run's best evaluation (shipped into ``OUT/models/``)."""
    from .benchmarks import resolve_env, ship
    from .catalog import models_dir

    name = SHIPPED_BY[part]
    env = resolve_env(name).split("/")[-1]
    if not args.train:
        return models_dir() / env / name
    run = Path(args.out) / "runs" / f"sac_{name}_s{args.seed}"
    if not (run / "model.zip").is_file():
        raise FileNotFoundError(f"no trained {name} agent in {run} (run the agents part with --train first)")
    return ship(run, Path(args.out) / "models" / env / name)


def _commands(args: argparse.Namespace, part: str) -> list[str]:
    """The part's command line (module arguments, or the ``suspension-gym`` subcommand's)."""
    out = str(Path(args.out) / part)
    n = str(args.test_episodes)
    if part == "agents":
        argv = ["--out", out, "--runs", str(Path(args.out) / "runs"), "--test-episodes", n,
                "--seed", str(args.seed)]
        if args.experiments:
            argv += ["--only", args.experiments]
        return argv + (["--train"] if args.train else [])
    if part == "frontier":
        return ["frontier", "--env", "suspension_gym/QuarterCar-v0", "--preview", *PREVIEW_HORIZONS,
                "--out", out]
    argv = ["--test-episodes", n, "--out", out]
    if part in SHIPPED_BY:
        argv += ["--agents" if part == "limits" else "--agent", str(_agent_dir(args, part))]
    return argv


MODULES = {"agents": "benchmarks", "limits": "limits_eval", "preview_sensitivity": "preview_sensitivity",
           "motor_mass": "motor_mass"}
"""The ``python -m suspension_gym.agents.<module>`` of each part but the frontier (a subcommand)."""


def _run_part(part: str, argv: list[str]) -> int:
    import importlib

    if part == "frontier":
        from .cli import main
    else:
        main = importlib.import_module(f"suspension_gym.agents.{MODULES[part]}").main
    try:
        return int(main(argv) or 0)
    except SystemExit as exc:  # argparse's errors and the modules' usage errors
        return exc.code if isinstance(exc.code, int) else 2


def _shown(part: str, argv: list[str]) -> str:
    if part == "frontier":
        return "suspension-gym " + " ".join(argv)
    return f"python -m suspension_gym.agents.{MODULES[part]} " + " ".join(argv)


def run(args: argparse.Namespace) -> int:
    """Run the parts, index them in ``OUT/results.md`` / ``.json``; 1 if any part failed."""
    from tqdm.auto import tqdm

    from ..envs.io import write_json_atomic, write_text_atomic

    if args.test_episodes < 2:
        raise ValueError("--test-episodes must be at least 2 (for an interval)")
    only = _listed(args.only, PARTS, "part")
    parts = [p for p in PARTS if p in only]
    if args.experiments:  # a usage error now, not a failed part an hour in
        from .benchmarks import EXPERIMENTS

        _listed(args.experiments, EXPERIMENTS, "experiment")
    out = Path(args.out)
    index: dict[str, Any] = {"out": str(out), "parts": _earlier_parts(out / "results.json")}
    failed = False
    bar = tqdm(parts, desc="results", unit="part", disable=not sys.stderr.isatty())
    for part in bar:
        bar.set_postfix_str(part)
        t0 = time.time()
        rec: dict[str, Any] = {"agents": "trained" if args.train else "shipped",
                               "test_episodes": args.test_episodes, "seed": args.seed}
        try:
            argv = _commands(args, part)
            rec["command"] = _shown(part, argv)
            status = _run_part(part, argv)
            rec["status"] = "ok" if status == 0 else f"exit status {status}"
        except Exception as exc:  # a failing part is reported; the others still run
            rec["status"] = f"error: {type(exc).__name__}: {exc}"
            rec["traceback"] = traceback.format_exc()
        rec["wall_s"] = round(time.time() - t0, 1)
        rec["finished"] = time.strftime("%Y-%m-%d %H:%M:%S")
        folder = out / part
        rec["files"] = sorted(str(p.relative_to(out)) for p in folder.rglob("*") if p.is_file())
        failed |= rec["status"] != "ok"
        index["parts"][part] = rec
        index["parts"] = {p: index["parts"][p] for p in PARTS if p in index["parts"]}
        write_json_atomic(out / "results.json", index)  # rewritten as parts finish
        write_text_atomic(out / "results.md", markdown(index))
    print(markdown(index))
    return 1 if failed else 0


def _earlier_parts(path: Path) -> dict[str, Any]:
    """The parts an earlier run into the same folder indexed (kept where this run does not
    redo them), or none."""
    import json

    try:
        parts = json.loads(path.read_text())["parts"]
    except (OSError, ValueError, KeyError, TypeError):
        return {}
    return {p: rec for p, rec in parts.items() if p in PARTS and isinstance(rec, dict)}


def markdown(index: dict[str, Any]) -> str:
    """The index of the parts: status, agents and episodes, wall time, command, files."""
    head = ("part", "status", "agents", "held-out episodes", "wall time [s]", "finished", "command", "files")
    lines = ["# Results", "", "| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for part, rec in index["parts"].items():
        shown = [f"`{f}`" for f in rec.get("files", ()) if f.endswith((".md", ".png", ".json"))]
        files = ", ".join(shown) or "-"
        cells = [part, rec.get("status", "-"), rec.get("agents", "-"), rec.get("test_episodes", "-"),
                 rec.get("wall_s", "-"), rec.get("finished", "-"), f"`{rec.get('command', '-')}`", files]
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"
