"""Run a sweep of training runs, evaluation suites or diagnosis benchmarks on Ray.

CONFIG.yaml describes a grid or random search (see configs/sweeps/ and the module
``suspension_gym.agents.sweep``). Every trial runs as a Ray task in its own directory
OUT/trials/<trial>/, a normal run directory of its kind (``train``: config.json, model.zip,
evaluations.json, checkpoints/ ...; ``evaluate``: results.json, results.md;
``diagnose-benchmark``: benchmark.json, benchmark.md). OUT/trials/<trial>/trial.json marks
a trial done; run the same command again after a crash or Ctrl-C and only the unfinished
trials run (a training trial continues from its newest checkpoint). OUT/summary.md,
OUT/summary.json and OUT/plots/ aggregate the metrics over the replicates (seeds) of each
setting, mean and 95 % interval, and are rewritten as trials finish.

A local Ray instance is started by default (--num-cpus to size it); --address joins a
running cluster (e.g. --address auto on a node of it). On a cluster, OUT and the files the
sweep names (suites, hyperparameter files, run directories) must be on storage every node sees
at the same path, and suspension-gym[scale] must be installed on every node.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import traceback
from pathlib import Path
from typing import Any

CLI_DESCRIPTION = """Grid or random search of training runs, evaluation suites or diagnosis
benchmarks on Ray: one run directory per trial under OUT/trials/, a resumable sweep (run the
same command again), and a summary (Markdown, JSON, plots) over the seeds of each setting with
95 % intervals. Local Ray by default, --address for a cluster."""

PATH_KEYS = ("suite", "config", "vehicle")
"""Settings that may name files: made absolute here, so a worker in another directory finds them."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", metavar="CONFIG.yaml", help="sweep file (see configs/sweeps/)")
    parser.add_argument("--out", default=None, help="sweep directory (default sweeps/<name>)")
    parser.add_argument("--address", default=None,
                        help="Ray cluster to join (e.g. auto, or ray://HEAD:10001); "
                             "default: a local instance")
    parser.add_argument("--num-cpus", type=int, default=None,
                        help="CPUs of the local Ray instance (default: all); ignored with --address")
    parser.add_argument("--dry-run", action="store_true", help="list the trials and exit")
    parser.add_argument("--no-plots", action="store_true", help="summary tables only")


def _absolute_paths(settings: dict[str, Any]) -> dict[str, Any]:
    out = dict(settings)
    for key in PATH_KEYS:
        value = out.get(key)
        if isinstance(value, str) and Path(value).exists():
            out[key] = str(Path(value).resolve())
    return out


def _check_same_sweep(out: Path, listing: list[dict[str, Any]]) -> None:
    manifest = out / "sweep.json"
    if not manifest.is_file():
        return
    before = json.loads(manifest.read_text()).get("trials")
    if before != listing:
        raise ValueError(f"{out} holds another sweep (its trials or settings differ from this file's); "
                         "use another --out or remove it")


def _load_records(out: Path, trials) -> dict[str, dict[str, Any]]:
    records = {}
    for t in trials:
        path = out / "trials" / t.name / "trial.json"
        if path.is_file():
            records[t.name] = json.loads(path.read_text())
    return records


def _init_ray(address: str | None, num_cpus: int | None) -> bool:
    """Connect to (or start) Ray; True when this call started it (and should shut it down)."""
    import ray

    if ray.is_initialized():
        return False
    if address:
        ray.init(address=address, include_dashboard=False)
    else:
        ray.init(num_cpus=num_cpus, include_dashboard=False)
    return True


def run_sweep(config: str, out: str | None = None, address: str | None = None, num_cpus: int | None = None,
              plots: bool = True, echo=print) -> dict[str, Any]:
    """The ``sweep`` command as a function; returns the summary (see :mod:`.sweep_summary`)."""
    from ..envs.io import write_json_atomic
    from .sweep import load_sweep
    from .sweep_summary import write_summary
    from .sweep_trials import run_trial

    cfg = load_sweep(config)
    trials = cfg.trials()
    out_dir = Path(out or f"sweeps/{cfg.name}").resolve()
    # Settings included: a finished trial of an edited base would otherwise pass for this sweep's.
    listing = json.loads(json.dumps([{"name": t.name, "params": t.params, "settings": t.settings}
                                     for t in trials], default=str))
    _check_same_sweep(out_dir, listing)
    write_json_atomic(out_dir / "sweep.json", {"name": cfg.name, "source": str(Path(config).resolve()),
                                               "config": cfg.raw, "trials": listing})
    records = _load_records(out_dir, trials)
    todo = [t for t in trials if records.get(t.name, {}).get("status") != "finished"]
    echo(f"sweep {cfg.name}: {len(trials)} trials, {len(trials) - len(todo)} already finished, "
         f"{len(todo)} to run -> {out_dir}")

    def ordered():
        return [records[t.name] for t in trials if t.name in records]

    if not todo:
        return write_summary(cfg, ordered(), len(trials), out_dir, plots=plots)

    import ray

    started = _init_ray(address, num_cpus)
    remote = ray.remote(run_trial).options(num_cpus=cfg.cpus_per_trial, max_retries=0)
    pending = {}
    try:
        for t in todo:
            ref = remote.remote(cfg.kind, _absolute_paths(t.settings), str(out_dir / "trials" / t.name),
                                f"{config} ({t.name})")
            pending[ref] = (t, time.time())
        while pending:
            [ref], _ = ray.wait(list(pending), num_returns=1)
            t, t0 = pending.pop(ref)
            record = {"name": t.name, "index": t.index, "params": t.params, "settings": t.settings}
            try:
                record.update(ray.get(ref), status="finished")
            except Exception as exc:  # a failed trial is recorded and the sweep goes on
                cause = getattr(exc, "cause", None) or exc
                record.update(status="failed", error=f"{type(cause).__name__}: {cause}",
                              traceback="".join(traceback.format_exception_only(type(exc), exc))[-4000:],
                              metrics={}, wall_time_s=time.time() - t0)
            write_json_atomic(out_dir / "trials" / t.name / "trial.json", record)
            records[t.name] = record
            done = sum(r.get("status") == "finished" for r in records.values())
            echo(f"[{done}/{len(trials)}] {t.name}: {record['status']} in {record['wall_time_s']:.1f} s"
                 + (f" ({record['error']})" if record["status"] == "failed" else ""))
            write_summary(cfg, ordered(), len(trials), out_dir, plots=False)
    except KeyboardInterrupt:
        for ref in pending:
            ray.cancel(ref, force=True)
        write_summary(cfg, ordered(), len(trials), out_dir, plots=False)
        raise
    finally:
        if started:
            ray.shutdown()
    return write_summary(cfg, ordered(), len(trials), out_dir, plots=plots)


def run(args: argparse.Namespace) -> int:
    from .sweep_summary import markdown

    if args.dry_run:
        from .sweep import load_sweep

        cfg = load_sweep(args.config)
        for t in cfg.trials():
            print(f"{t.name}: {json.dumps(t.params)}")
        return 0
    try:
        import ray  # noqa: F401
    except ImportError:
        print("suspension-gym sweep needs Ray: pip install 'suspension-gym[scale]'", file=sys.stderr)
        return 2
    summary = run_sweep(args.config, args.out, args.address, args.num_cpus, plots=not args.no_plots)
    print()
    print(markdown(summary))
    return 0 if not summary["trials_failed"] else 1
