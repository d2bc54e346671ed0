"""Train a Stable-Baselines3 agent (SAC, TD3 or PPO) on a suspension environment.

Hyperparameters come from configs/agents/<algo>.yaml keyed by environment id (or by an
experiment name given with --experiment), rl-baselines3-zoo style; --config points to
another file of the same layout. Training runs on the native vector environment through
its SB3 adapter, with VecNormalize. The run directory gets the model, normalisation
statistics, resolved config, exact command, TensorBoard logs, periodic evaluations against
the passive vehicle and atomic checkpoints. --resume DIR continues a run; Ctrl-C saves
before exiting.
"""

from __future__ import annotations

import argparse
import shlex
import sys


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1 (a usage error otherwise)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {value}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--algo", choices=("sac", "td3", "ppo"), default="sac",
                        help="algorithm (default sac)")
    parser.add_argument("--env", default=None,
                        help="environment id, e.g. suspension_gym/QuarterCar-v0 (required unless --resume)")
    parser.add_argument("--config", default=None,
                        help="hyperparameter YAML (default configs/agents/<algo>.yaml)")
    parser.add_argument("--experiment", default=None,
                        help="config key to use instead of the env id (a named variant)")
    parser.add_argument("--seed", type=int, default=0, help="training seed (default 0)")
    parser.add_argument("--timesteps", type=positive_int, default=None,
                        help="total environment steps (default: the config's n_timesteps, e.g. 200000 "
                             "for SAC on QuarterCar-v0). SB3 trains whole rollouts, so the count is "
                             "rounded up to a multiple of one rollout, which is also the minimum: "
                             "n_steps x n_envs for PPO (8192 with the shipped config), "
                             "train_freq x n_envs for SAC/TD3 (4); the plan line and the progress "
                             "bar show the steps that will run")
    parser.add_argument("--n-envs", type=positive_int, default=None,
                        help="sub-environments of the vector env (default: the config's n_envs)")
    parser.add_argument("--out", default=None, help="run directory (default runs/<algo>_<env>_s<seed>)")
    parser.add_argument("--resume", default=None, metavar="DIR",
                        help="continue the run in DIR (appends to its command.txt and tb/progress.csv)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def require_training_extra() -> None:
    """Fail before anything is written when the ``[train]`` dependencies are missing (the
    command line reports the extra to install, exit 2)."""
    import importlib.util

    for module in ("stable_baselines3", "torch"):
        if importlib.util.find_spec(module) is None:
            raise ModuleNotFoundError(f"No module named {module!r}", name=module)


def default_run_dir(algo: str, key: str, seed: int) -> str:
    slug = key.split("/")[-1].replace(":", "_")
    return f"runs/{algo}_{slug}_s{seed}"


def run(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from .learned import CONFIG_FILE
    from .training import Trainer, resolve_config

    command = "suspension-gym train " + " ".join(shlex.quote(a) for a in sys.argv[2:]) if len(
        sys.argv) > 1 else "suspension-gym train"
    require_training_extra()
    if args.resume:
        run_dir = Path(args.resume)
        cfg_file = run_dir / CONFIG_FILE
        if not cfg_file.is_file():
            raise FileNotFoundError(f"{run_dir} has no {CONFIG_FILE}: not a run directory")
        cfg = json.loads(cfg_file.read_text())
        hp = dict(cfg["hyperparams"])
        if args.timesteps is not None:
            hp["n_timesteps"] = args.timesteps
        trainer = Trainer(cfg["algo"], hp, run_dir, cfg["seed"], command=command,
                          progress=not args.no_progress)
        trainer.setup(resume=True)
    else:
        if args.env is None:
            raise ValueError("--env is required (e.g. --env suspension_gym/QuarterCar-v0), or --resume DIR")
        key = args.experiment or args.env
        hp = resolve_config(args.algo, args.env, args.config, args.experiment,
                            {"n_timesteps": args.timesteps, "n_envs": args.n_envs})
        run_dir = Path(args.out or default_run_dir(args.algo, key, args.seed))
        if (run_dir / "model.zip").exists():
            raise ValueError(f"{run_dir} already holds a trained model; "
                             f"use --resume {run_dir} or another --out")
        trainer = Trainer(args.algo, hp, run_dir, args.seed, command=command, progress=not args.no_progress)
        trainer.setup()
    done, planned = int(trainer.model.num_timesteps), trainer.planned_total()
    print(f"training {trainer.algo} on {trainer.env_id} (seed {trainer.seed}, n_envs "
          f"{trainer.hp.get('n_envs', 1)}): {planned - done} steps to {planned}"
          + (f" (asked {trainer.total}: rounded up to whole rollouts of {trainer.rollout_steps()})"
             if planned != max(trainer.total, done) else "") + f", run directory {run_dir}", flush=True)
    status = trainer.learn()
    last = trainer.history[-1] if trainer.history else None
    print(f"{status}: {trainer.model.num_timesteps} steps, run directory {run_dir}")
    if last:
        print(f"last evaluation: reward {last['reward']:.1f} (passive {last['passive_reward']:.1f}, "
              f"{100 * last['improvement']:+.1f} %)")
    return 130 if status == "interrupted" else 0
