"""``python -m suspension_gym.agents.benchmarks``: the trained agents against passive, LQR and
the frontier, claim by claim.

Experiments (each a config key in configs/agents/sac.yaml):

============  =============================================  ==============================
name          environment                                    claim checked
============  =============================================  ==============================
quarter       QuarterCar-v0 defaults, full-state agent       >= 90 % of LQR's reward gain;
                                                             a_w >= 20 % below best passive
                                                             at no worse tyre load
quarter_      QuarterCar-v0 defaults, sensor-like            the same, for the record
sensors       observations only
limits        QuarterCar-v0 + actuator_limits, bump_stop,    agent reward > clipped LQR and
              tire_liftoff                                   > optimised passive (paired
                                                             95 % intervals)
halfcar_ice   HalfCar-v0, vehicle ford_ka_ice_half_car       rear-seat a_w below passive
halfcar_ev    HalfCar-v0, vehicle ford_ka_ev_half_car        share of the EV comfort loss
                                                             recovered
in_wheel      InWheelQuarterCar-v0 defaults (seed 003 S400   >= 90 % of LQR's reward gain
              motor on rubber mounts), full-state agent
preview       QuarterCarPreview-v0 defaults (0.25 s road     >= 90 % of lqr-preview's reward
              preview through its noisy, late sensor),       gain; a_w >= 35 % below the
              full-state agent                               reward-optimal passive damper
                                                             at no worse tyre load
preview_      QuarterCarPreview-v0, reward road_holding      the same, the damper being the
comfort       0.1, effort 0.3 (comfort-weighted)             default task's reward optimum
preview_      the same on the ideal preview sensor           the same
comfort_      (preview_sensor {})
ideal
preview_      preview_comfort as a residual                  the same; against its base
comfort_      on noisy-preview (default sensor)              (paired interval)
residual
preview_      preview_comfort reading the fused preview      the same; against fused-preview
comfort_      (observation: fused_preview, default sensor)   (paired interval)
fused
preview_      the same as a residual on fused-preview        the same; against fused-preview
comfort_      (action: fused_preview_residual)               (paired interval)
fused_
residual
============  =============================================  ==============================

The preview experiments also score ``noisy-preview`` (:mod:`.preview_noise`): the best
memoryless linear controller on the task's noisy, late preview sensor, i.e. the best a
linear actor on the same observations can do (the preview LQR is optimal only for an ideal
sensor).
They also score ``fused-preview`` (:mod:`.preview_fusion`): ``lqr-preview`` reading the
preview filtered over the episode (a Kalman filter of the sensor's repeated readings), on the
agent's own observation set (the same sensor noise draws as the agent: paired).

``--train`` trains the agents (the same code as ``suspension-gym train``) into
``--runs``; otherwise existing run directories there (or the shipped models) are used.
Every policy is then scored on held-out test episodes of the training distribution
(reset seeds from :data:`~.training.TEST_SEED`, disjoint from training, tuning and the
periodic evaluations) and the results go to ``--out/benchmark.json`` and ``benchmark.md``.
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

EXPERIMENTS: dict[str, str] = {
    "quarter": "suspension_gym/QuarterCar-v0",
    "quarter_sensors": "QuarterCar-v0-sensors",
    "limits": "QuarterCar-v0-limits",
    "halfcar_ice": "HalfCar-v0-ice",
    "halfcar_ev": "suspension_gym/HalfCar-v0",
    "in_wheel": "suspension_gym/InWheelQuarterCar-v0",
    "preview": "suspension_gym/QuarterCarPreview-v0",
    "preview_comfort": "QuarterCarPreview-v0-comfort",
    "preview_comfort_ideal": "QuarterCarPreview-v0-comfort-ideal",
    "preview_comfort_residual": "QuarterCarPreview-v0-comfort-residual",
    "preview_comfort_fused": "QuarterCarPreview-v0-comfort-fused",
    "preview_comfort_fused_residual": "QuarterCarPreview-v0-comfort-fused-residual",
}
"""Experiment name -> key in configs/agents/sac.yaml."""
BASELINES = ("passive", "optimised-passive", "optimised-passive-comfort", "optimised-passive-road-holding",
             "skyhook", "lqr")
NONLINEAR_BASELINES = ("passive", "optimised-passive", "lqr")
"""For the RK4 (nonlinear) experiment: simulation-based tuning of every baseline would take
longer than training the agent on two cores."""
DEFAULT_REWARD_PASSIVE = "optimised-passive-default-reward"
"""The damper that minimises the reward of the task's defaults (``reward`` keyword left out):
the comparator of an experiment whose reward is weighted differently, since its own
``optimised-passive`` is the optimum of its own weights."""
RESIDUAL_BASE = "residual-base"
"""A residual agent's base controller, scored on the agent's observations (paired with it)."""
METRICS = ("a_w_rms", "tire_load_ratio_rms", "max_travel", "actuator_rms_force", "mtvv")
EPISODE_METRICS = ("a_w_rms", "tire_load_ratio_rms")
"""Metrics kept per episode (paired intervals of the a_w and tyre-load claims)."""


def _test_seeds(n: int) -> list[int]:
    from .training import TEST_SEED

    return list(range(TEST_SEED, TEST_SEED + n))


def score(env_id: str, policy, env_kwargs: dict, n: int) -> dict[str, Any]:
    """Mean and 95 % interval of reward and metrics over ``n`` held-out test episodes."""
    from .rollout import rollout
    from .stats import mean_ci

    res = rollout(env_id, policy, _test_seeds(n), env_kwargs)
    out = {"reward": mean_ci(res.reward), "terminated": float(np.mean(res.terminated)),
           "episode_rewards": [float(r) for r in res.reward],
           "episodes": {k: [float(x) for x in res.metrics[k]] for k in EPISODE_METRICS if k in res.metrics}}
    for k, v in res.metrics.items():
        if k.startswith(METRICS):
            out[k] = mean_ci(v)
    return out


def resolve_env(name: str) -> str:
    """Environment id of an experiment."""
    from .hyperparams import load_hyperparams

    return load_hyperparams("sac", EXPERIMENTS[name])["env"]


def run_experiment(name: str, runs: Path, train: bool, n_test: int, seed: int = 0) -> dict[str, Any]:
    """Train (optionally) and score one experiment; returns its JSON-ready record."""
    from .catalog import make_policies, models_dir
    from .learned import load_agent
    from .training import Trainer, resolve_config

    key = EXPERIMENTS[name]
    hp = resolve_config("sac", key.split(":")[0], key=None if key.startswith("suspension_gym/") else key)
    env_id, kwargs = hp["env"], dict(hp.get("env_kwargs") or {})
    run_dir = runs / f"sac_{name}_s{seed}"
    t0 = time.time()
    if train:
        trainer = Trainer("sac", hp, run_dir, seed, command=f"benchmarks --train ({name})",
                          progress=sys.stderr.isatty())
        trainer.setup(resume=(run_dir / "config.json").is_file())
        trainer.learn()
    if not (run_dir / "model.zip").is_file():
        shipped = models_dir() / env_id.split("/")[-1] / name
        run_dir = shipped if (shipped / "model.zip").is_file() else run_dir
    task_kwargs = {k: v for k, v in kwargs.items() if k not in ("observations", "full_state")}
    baselines = NONLINEAR_BASELINES if "effects" in task_kwargs else BASELINES
    if name.startswith("preview"):
        baselines = (*baselines, "lqr-preview")
    policies = make_policies(",".join(baselines), env_id, task_kwargs)
    if "reward" in task_kwargs:
        policies.append(default_reward_passive(env_id, task_kwargs))
    if name.startswith("preview"):
        from .preview_noise import NoisyPreviewPolicy

        policies.append(NoisyPreviewPolicy())  # what a linear actor on this sensor can do
        if hp.get("action") == "noisy_preview_residual":
            # The residual agent's base on the agent's own observation set: the sensor noise is
            # drawn per observed element, so only then do both see the same noise (paired).
            base = NoisyPreviewPolicy(name=RESIDUAL_BASE)
            base.env_kwargs = {**base.env_kwargs, **kwargs}
            policies.append(base)
        from .preview_fusion import FusedPreviewPolicy

        fused = FusedPreviewPolicy()  # the classical controller on the filtered preview
        fused.env_kwargs = {**fused.env_kwargs, **kwargs}
        policies.append(fused)
    record: dict[str, Any] = {"env_id": env_id, "env_kwargs": task_kwargs, "n_test": n_test, "policies": {}}
    if (run_dir / "model.zip").is_file():
        for label, file in (("agent", None), ("agent-best", "best_model.zip")):
            if file is None or (run_dir / file).is_file():
                agent = load_agent(run_dir if file is None else run_dir / file, name=label)
                if file is not None:
                    _best_stats(agent, run_dir)
                policies.append(agent)
        log = run_dir / "train_log.json"
        record["training"] = json.loads(log.read_text()) if log.is_file() else None
        record["run_dir"] = str(run_dir)
    for p in policies:
        record["policies"][p.name] = score(env_id, p, task_kwargs, n_test)
        record["policies"][p.name]["details"] = repr(p)
    if not name.startswith("halfcar") and "effects" not in task_kwargs:
        # What any controller without preview could give at all (bounds the a_w claim).
        record["frontier_gains"] = _frontier_gains(env_id, json.dumps(task_kwargs, sort_keys=True))
    record["wall_time_s"] = time.time() - t0
    record["claims"] = claims(name, record)
    return record


def default_reward_passive(env_id: str, task_kwargs: dict):
    """The passive damper optimal for the reward of the task's defaults (the ``reward`` keyword
    left out), as a policy named :data:`DEFAULT_REWARD_PASSIVE`. The reward normalisers do not
    depend on the weights, so the policy scores on ``task_kwargs``' own reward like the others."""
    from .tuning import optimise_env_passive

    defaults = {k: v for k, v in task_kwargs.items() if k != "reward"}
    _, policy = optimise_env_passive(env_id, defaults, "reward")
    policy.name = DEFAULT_REWARD_PASSIVE
    return policy


@functools.cache
def _frontier_gains(env_id: str, task_kwargs_json: str) -> dict[str, Any]:
    """Frontier gain tables of a task, once per task (the quarter experiments share theirs)."""
    from .frontier import frontier_report

    return frontier_report(env_id, json.loads(task_kwargs_json))["gains"]


def ship(run_dir: Path, dest: Path, best: bool = True) -> Path:
    """Copy a run's model (the best periodic evaluation by default) into ``dest`` for shipping.

    Only what :func:`~.learned.load_agent` needs plus the provenance: ``model.zip``,
    ``obs_stats.json``, ``config.json``, ``train_log.json``, ``evaluations.json``, ``command.txt``.
    """
    import shutil

    from ..envs.io import write_json_atomic

    dest.mkdir(parents=True, exist_ok=True)
    model, stats = "model.zip", "obs_stats.json"
    if best and (run_dir / "best_model.zip").is_file():
        model, stats = "best_model.zip", "best_obs_stats.json"
    shutil.copyfile(run_dir / model, dest / "model.zip")
    if (run_dir / stats).is_file():
        shutil.copyfile(run_dir / stats, dest / "obs_stats.json")
    for name in ("config.json", "train_log.json", "evaluations.json", "command.txt"):
        if (run_dir / name).is_file():
            shutil.copyfile(run_dir / name, dest / name)
    cfg = json.loads((dest / "config.json").read_text())
    cfg["shipped_from"] = {"model": model, "run": run_dir.name}
    write_json_atomic(dest / "config.json", cfg)
    return dest


def _best_stats(agent, run_dir: Path) -> None:
    stats = run_dir / "best_obs_stats.json"
    if stats.is_file():
        s = json.loads(stats.read_text())
        agent.obs_mean, agent.obs_var = np.asarray(s["mean"]), np.asarray(s["var"])


def _m(record: dict, policy: str, metric: str) -> float:
    p = record["policies"].get(policy)
    return float("nan") if p is None or metric not in p else float(p[metric]["mean"])


def _paired(rec: dict, a: str, b: str) -> dict[str, float] | None:
    """Mean and 95 % interval of the per-episode reward difference ``a - b`` (None if unavailable)."""
    from .stats import mean_ci

    ea = rec["policies"].get(a, {}).get("episode_rewards")
    eb = rec["policies"].get(b, {}).get("episode_rewards")
    if not ea or not eb or len(ea) != len(eb):
        return None
    return mean_ci(np.subtract(ea, eb))


def _paired_into(c: dict, rec: dict, a: str, b: str, key: str) -> None:
    """``c[key]``, ``c[key_ci_low]``, ``c[key_ci_high]``: the paired reward difference ``a - b``."""
    paired = _paired(rec, a, b)
    if paired is not None:
        c[key], c[f"{key}_ci_low"], c[f"{key}_ci_high"] = paired["mean"], paired["ci_low"], paired["ci_high"]


def _paired_ci(rec: dict, policies: tuple[str, ...], metric: str, statistic, key: str) -> dict[str, float]:
    """``{key}_ci_low/high``: 95 % paired bootstrap interval of ``statistic`` of the policies'
    per-episode ``metric`` (``reward`` or an :data:`EPISODE_METRICS` entry); empty if missing."""
    from .stats import paired_bootstrap_ci

    pols = [rec["policies"].get(p, {}) for p in policies]
    eps = [q.get("episode_rewards") if metric == "reward" else q.get("episodes", {}).get(metric)
           for q in pols]
    if not all(eps) or len({len(e) for e in eps}) != 1:
        return {}
    return dict(zip((f"{key}_ci_low", f"{key}_ci_high"), paired_bootstrap_ci(statistic, eps)))


def _share(a, b, p):  # a's share of b's mean gain over p, per bootstrap row
    return (a.mean(1) - p.mean(1)) / (b.mean(1) - p.mean(1))


def claims(name: str, rec: dict) -> dict[str, Any]:
    """The claims of the module docstring's table for one experiment (NaN where a policy is missing)."""
    out: dict[str, Any] = {}
    for agent in ("agent", "agent-best"):
        if agent not in rec["policies"]:
            continue
        r = {p: _m(rec, p, "reward") for p in rec["policies"]}
        gain = r["lqr"] - r["passive"]
        c = {"lqr_gain_recovered": (r[agent] - r["passive"]) / gain if gain else float("nan"),
             "reward_minus_lqr": r[agent] - r["lqr"]}
        if "lqr-preview" in r:
            preview_gain = r["lqr-preview"] - r["passive"]
            c["lqr_preview_gain_recovered"] = (r[agent] - r["passive"]) / preview_gain
            c["reward_minus_lqr_preview"] = r[agent] - r["lqr-preview"]
            if "noisy-preview" in r:
                noisy_gain = r["noisy-preview"] - r["passive"]
                c["noisy_preview_gain_recovered"] = (r[agent] - r["passive"]) / noisy_gain
                c.update(_paired_ci(rec, (agent, "noisy-preview", "passive"), "reward", _share,
                                    "noisy_preview_gain_recovered"))
            c.update(_paired_ci(rec, (agent, "lqr-preview", "passive"), "reward", _share,
                                "lqr_preview_gain_recovered"))
            paired_preview = _paired(rec, agent, "lqr-preview")
            if paired_preview is not None:
                c["reward_minus_lqr_preview_ci_low"] = paired_preview["ci_low"]
                c["reward_minus_lqr_preview_ci_high"] = paired_preview["ci_high"]
            if "fused-preview" in r:  # the classical controller on the same filtered preview
                fused_gain = r["fused-preview"] - r["passive"]
                c["fused_preview_gain_recovered"] = (r[agent] - r["passive"]) / fused_gain
                c.update(_paired_ci(rec, (agent, "fused-preview", "passive"), "reward", _share,
                                    "fused_preview_gain_recovered"))
                _paired_into(c, rec, agent, "fused-preview", "reward_minus_fused_preview")
        _paired_into(c, rec, agent, RESIDUAL_BASE, "reward_minus_residual_base")  # what learning adds
        paired = _paired(rec, agent, "lqr")
        if paired is not None:
            # Same test episodes for both: the per-episode difference removes the road-to-road
            # spread that dominates each policy's own interval.
            c["reward_minus_lqr_ci_low"], c["reward_minus_lqr_ci_high"] = paired["ci_low"], paired["ci_high"]
        # The limits claim: above the best passive damper too.
        _paired_into(c, rec, agent, "optimised-passive", "reward_minus_optimised_passive")
        aw, tl = _m(rec, agent, "a_w_rms"), _m(rec, agent, "tire_load_ratio_rms")
        refs = ["passive", "optimised-passive", "optimised-passive-road-holding"]
        refs += [DEFAULT_REWARD_PASSIVE] if DEFAULT_REWARD_PASSIVE in rec["policies"] else []
        for ref in refs:
            c[f"a_w_vs_{ref}"] = aw / _m(rec, ref, "a_w_rms") - 1
            c[f"tire_load_vs_{ref}"] = tl / _m(rec, ref, "tire_load_ratio_rms") - 1
        ref = DEFAULT_REWARD_PASSIVE  # the reweighted tasks' comparator: paired intervals
        for metric, short in (("a_w_rms", "a_w"), ("tire_load_ratio_rms", "tire_load")):
            c.update(_paired_ci(rec, (agent, ref), metric, lambda a, b: a.mean(1) / b.mean(1) - 1,
                                f"{short}_vs_{ref}"))
        if name.startswith("halfcar"):
            rear = "a_w_rms_seat_acc_rear"
            c["rear_seat_a_w_vs_passive"] = _m(rec, agent, rear) / _m(rec, "passive", rear) - 1
        out[agent] = c
    return out


def ev_recovery(results: dict[str, Any]) -> dict[str, float]:
    """Share of the EV conversion's rear-seat comfort loss (EV vs ICE passive) an agent recovers."""
    if not {"halfcar_ice", "halfcar_ev"} <= set(results):
        return {}
    rear = "a_w_rms_seat_acc_rear"
    ice, ev = results["halfcar_ice"], results["halfcar_ev"]
    loss = _m(ev, "passive", rear) - _m(ice, "passive", rear)
    out = {"ev_comfort_loss_m_s2": loss}
    for agent in ("agent", "agent-best", "lqr"):
        if agent in ev["policies"]:
            gain = _m(ev, "passive", rear) - _m(ev, agent, rear)
            out[f"{agent}_recovered"] = gain / loss if loss else float("nan")
    return out


def markdown(results: dict[str, Any]) -> str:
    """Tables of the benchmark (reward, a_w, tyre load per policy and experiment)."""
    lines = ["# Agent benchmark (held-out test episodes)", ""]
    for name, rec in results.items():
        if not isinstance(rec, dict) or "policies" not in rec:
            continue
        lines += [f"## {name}: {rec['env_id']} {rec['env_kwargs'] or ''}", "",
                  f"{rec['n_test']} test episodes; mean ± 95 % half-width.", "",
                  "| policy | reward | a_w RMS [m/s^2] | RMS tyre-load ratio | max travel [m] | terminated |",
                  "|---|---|---|---|---|---|"]
        for p, s in rec["policies"].items():
            cells = []
            for k in ("reward", "a_w_rms", "tire_load_ratio_rms", "max_travel"):
                v = s.get(k)
                half = None if v is None else 0.5 * (v["ci_high"] - v["ci_low"])
                cells.append("n/a" if v is None else f"{v['mean']:.4g} ±{half:.2g}")
            lines.append(f"| {p} | " + " | ".join(cells) + f" | {100 * s['terminated']:.0f} % |")
        for agent, c in rec.get("claims", {}).items():
            # A claim of a baseline that was not run is NaN, read back from JSON as None.
            lines += ["", f"**{agent}**: " + ", ".join(f"{k} = n/a" if v is None else
                                                       f"{k} = {100 * v:+.1f} %" if "minus" not in k else
                                                       f"{k} = {v:+.1f}" for k, v in c.items())]
        for front, rows in rec.get("frontier_gains", {}).items():
            lines += ["", f"Best a_w change of any controller without preview at no worse tyre load "
                      f"(LQR frontier, {front.replace('_', ' ')}): " + ", ".join(
                          f"vs {ref.replace('_', ' ')} {100 * r['gain']:+.1f} %" for ref, r in rows.items())]
        if rec.get("training"):
            t = rec["training"]
            lines += ["", f"training: {t['timesteps']} steps, {t['wall_time_s'] / 60:.1f} min "
                      f"({t['steps_per_s']:.0f} steps/s), seed {t['seed']}"]
        lines.append("")
    if results.get("ev_recovery"):
        ev = results["ev_recovery"]
        lines += ["## EV conversion", "", ", ".join(f"{k} = {v:.3g}" for k, v in ev.items()), ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from ..envs.io import write_json_atomic, write_text_atomic

    parser = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    parser.add_argument("--out", default="benchmark_results")
    parser.add_argument("--runs", default="runs", help="run directories (trained into with --train)")
    parser.add_argument("--train", action="store_true", help="train the agents first")
    parser.add_argument("--only", default=",".join(EXPERIMENTS), help="comma-separated experiments")
    parser.add_argument("--test-episodes", type=int, default=64)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--ship", action="store_true",
                        help="copy each trained agent (best evaluation) to agents/models/<env>/<experiment>")
    args = parser.parse_args(argv)
    out = Path(args.out)
    for name in [n.strip() for n in args.only.split(",") if n.strip()]:
        if name not in EXPERIMENTS:
            raise SystemExit(f"unknown experiment {name!r}; valid: {', '.join(EXPERIMENTS)}")
        if args.ship:
            from .catalog import models_dir

            env_id = resolve_env(name)
            ship(Path(args.runs) / f"sac_{name}_s{args.seed}", models_dir() / env_id.split("/")[-1] / name)
            continue
        record = run_experiment(name, Path(args.runs), args.train, args.test_episodes, args.seed)
        # One file per experiment, so experiments can run as parallel processes.
        write_json_atomic(out / "experiments" / f"{name}.json", record)
        print(markdown({name: record}))
    results = {p.stem: json.loads(p.read_text()) for p in sorted((out / "experiments").glob("*.json"))}
    results["ev_recovery"] = ev_recovery(results)
    write_json_atomic(out / "benchmark.json", results)
    write_text_atomic(out / "benchmark.md", markdown(results))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
