"""``suspension-gym``: the command line (subcommand table and dispatch).

Each subcommand lives in its own module exposing ``add_arguments(parser)`` and
``run(args) -> int``; modules are imported only when their subcommand runs, so
``suspension-gym comfort`` never pays for torch or matplotlib start-up it does not use.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys

# name -> (module, one-line help). Order is the order shown by --help.
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("suspension_gym.agents.demo_cmd", "evaluate shipped agents and baselines on defaults"),
    "simulate": ("suspension_gym.envs.sim.cli", "simulate a vehicle over a road, write CSV/JSON"),
    "comfort": ("suspension_gym.envs.comfort.cli", "ISO 2631-1 metrics of acceleration records"),
    "reproduce": ("suspension_gym.envs.reproduce.cli", "reproduce the source papers' numbers"),
    "bench": ("suspension_gym.envs.benchmarks.cli", "accuracy and throughput benchmarks"),
    "train": ("suspension_gym.agents.train_cmd", "train an SB3 agent"),
    "evaluate": ("suspension_gym.agents.evaluate_cmd", "evaluate policies on a scenario suite"),
    "frontier": ("suspension_gym.agents.frontier", "comfort/road-holding frontiers: passive vs optimal"),
    "diagnose": ("suspension_gym.envs.diagnosis.cli", "sim-to-real gap diagnosis from logs"),
    "diagnose-benchmark": (
        "suspension_gym.envs.diagnosis.benchmark_cli",
        "blind benchmark of the diagnosis on synthetic logs",
    ),
    "sweep": ("suspension_gym.agents.sweep_cmd", "grid/random sweeps of runs on Ray (local or cluster)"),
    "results": ("suspension_gym.agents.results_cmd", "every agents' and controllers' results table and plot"),
}


TRAIN_EXTRA = ("stable_baselines3", "torch", "tensorboard")
"""Top-level modules of the optional ``[train]`` dependencies (trained agents, training)."""


def _available() -> dict[str, tuple[str, str]]:
    """Subcommands whose module is installed (lets optional pieces ship independently)."""
    found = {}
    for name, (module, help_) in SUBCOMMANDS.items():
        if importlib.util.find_spec(module) is not None:
            found[name] = (module, help_)
    return found


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, str]]:
    from suspension_gym import __version__

    parser = argparse.ArgumentParser(
        prog="suspension-gym",
        description="Vehicle active-suspension dynamics, roads, comfort metrics and RL environments.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    modules = {}
    for name, (module_name, help_) in _available().items():
        module = importlib.import_module(module_name)
        # A module whose docstring is reference text gives its command a short CLI_DESCRIPTION.
        description = getattr(module, "CLI_DESCRIPTION", None) or module.__doc__ or help_
        p = sub.add_parser(name, help=help_, description=description.strip())
        module.add_arguments(p)
        modules[name] = module_name
    return parser, modules


def main(argv: list[str] | None = None) -> int:
    parser, modules = build_parser()
    args = parser.parse_args(argv)
    if not args.command:
        parser.print_help()
        return 2
    module = importlib.import_module(modules[args.command])
    try:
        return int(module.run(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except (ValueError, FileNotFoundError) as exc:
        print(f"suspension-gym {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ModuleNotFoundError as exc:
        if exc.name not in TRAIN_EXTRA:
            raise
        print(f"suspension-gym {args.command}: error: this needs the [train] extra ({exc.name} is not "
              "installed): pip install 'suspension-gym[train]' (see the README for a CPU-only torch)",
              file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
