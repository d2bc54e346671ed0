"""What an in-wheel motor costs in comfort and road holding, and what control gives back:
``python -m suspension_gym.agents.motor_mass``.

Three quarter cars built from one vehicle, the seed 003 car with the Elaphe S400 motor
(``carsim_class_a_in_wheel_s400``, 003_16a51ce0f608854a.txt Tables 1-3):

* ``conventional``: no motor, unsprung mass = wheel + arm (36.35 kg), seed 003's Table 1 car
  (equal to ``carsim_class_a_quarter_car``), on ``QuarterCar-v0``;
* ``rigid``: the motor bolted to the wheel, unsprung mass = wheel + arm + motor (53.95 kg),
  on ``QuarterCar-v0``;
* ``mounted``: the motor hung between wheel and arm on two Zener rubber mounts (alpha 48.94
  mm, seed 003 section 3.4), the default vehicle of ``InWheelQuarterCar-v0``.

Chassis, spring, damper (2388 N s/m) and tyre are the same in all three. Every car drives
the same held-out roads of the env's defaults (ISO B/C, 10-30 m/s, random obstacles; reset
seeds from :data:`~.training.TEST_SEED`, as :mod:`.benchmarks` does; the road of a seed does
not depend on the vehicle), and every car is scored and controlled with the conventional
car's reward normalisers, so rewards and the LQR objectives are the same physical trade-off
for all three. Policies: the nominal passive damper, the reward-optimal passive damper of
each car, the LQR without preview and the H2 preview LQR (:mod:`.preview`, 0.1 s by
default), each designed for its own car.

Metrics: RMS a_w [m/s^2], RMS dynamic tyre-load ratio [-] and RMS dynamic tyre force [N]
(the ratio times the car's static load). The motor's cost is a car's passive value minus the
conventional car's (paired over the same episodes, mean and 95 % interval); a controller
*recovers* ``(passive - controlled) / (passive - conventional passive)`` of it (1 = back to
the conventional passive car, above 1 = better than it; none where the motor car is
passively no worse); the change against the conventional car under the same controller is
what the motor still costs once both cars are controlled. Results go to ``--out``:
``motor_mass.json``, ``motor_mass.md`` and ``motor_mass.png`` (a_w and tyre-load bars), each
written atomically.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

QUARTER, IN_WHEEL = "suspension_gym/QuarterCar-v0", "suspension_gym/InWheelQuarterCar-v0"
SOURCE = "carsim_class_a_in_wheel_s400"
CARS = ("conventional", "rigid", "mounted")
POLICIES = ("passive", "optimised-passive", "lqr", "lqr-preview")
METRICS = ("a_w_rms", "tire_load_ratio_rms", "max_travel", "actuator_rms_force")
TYRE_FORCE = "dynamic_tire_force_rms"
"""RMS dynamic tyre force [N]: the ratio times the car's static tyre load (the motor cars are
8 % heavier, so their ratio understates their force against the conventional car's)."""
COST_METRICS = ("a_w_rms", "tire_load_ratio_rms", TYRE_FORCE)
PREVIEW = 0.1
"""Default preview horizon [s] of the ``lqr-preview`` row."""


def cars(source: str = SOURCE) -> dict[str, tuple[str, Any]]:
    """``car -> (env id, vehicle)`` of the three cars, all derived from the in-wheel ``source``."""
    import dataclasses

    from ..envs.config import load_vehicle

    p = load_vehicle(source).params
    rigid = p.rigid_equivalent()
    return {"conventional": (QUARTER, dataclasses.replace(rigid, unsprung_mass=p.wheel_mass + p.arm_mass)),
            "rigid": (QUARTER, rigid), "mounted": (IN_WHEEL, source)}


def static_tire_load(vehicle: Any) -> float:
    """Static tyre load [N] of a quarter car (what its tyre-load ratio is relative to)."""
    from ..envs.config import load_vehicle

    return float(load_vehicle(vehicle).build().static_tire_loads[0])


def _policies(names: tuple[str, ...], env_id: str, kw: dict[str, Any], preview: float, dt: float) -> list:
    from .catalog import make_policy
    from .preview import LQRPreviewPolicy

    out = []
    for name in names:
        if name == "lqr-preview":
            out.append(LQRPreviewPolicy(horizon=preview, dt=dt, name="lqr-preview"))
        else:
            out.extend(make_policy(name, env_id, kw))
    return out


def evaluate(n_test: int = 64, policies: tuple[str, ...] = POLICIES, preview: float = PREVIEW,
             env_kwargs: dict[str, Any] | None = None, source: str = SOURCE) -> dict[str, Any]:
    """Scores of every (car, policy) on the same ``n_test`` held-out episodes, the motor's
    passive cost and the share of it each controller recovers (JSON-ready)."""
    from . import envtools
    from .benchmarks import _test_seeds
    from .rollout import rollout
    from .stats import mean_ci

    unknown = sorted(set(policies) - set(POLICIES))
    if unknown:
        raise ValueError(f"unknown policies {unknown}; valid: {', '.join(POLICIES)}")
    if "passive" not in policies:
        raise ValueError("the motor's cost is measured on the passive car: keep 'passive' in the policies")
    task = dict(env_kwargs or {})
    spec = cars(source)
    base = envtools.make_env(QUARTER, 1, **envtools.merge_kwargs(task, {"vehicle": spec["conventional"][1]}))
    refs = envtools.reward_refs(base)
    dt = float(envtools.core_of(base).options.dt)
    base.close()
    seeds = _test_seeds(n_test)
    out: dict[str, Any] = {"source": source, "env_kwargs": task, "reward_refs": refs, "n_test": n_test,
                           "preview": preview, "cars": {}, "episodes": {}}
    for car, (env_id, vehicle) in spec.items():
        kw = envtools.merge_kwargs(task, {"vehicle": vehicle, "reward": refs})
        static = static_tire_load(vehicle)
        out["cars"][car] = {"env_id": env_id, "vehicle": repr(vehicle), "static_tire_load": static,
                            "policies": {}}
        out["episodes"][car] = {}
        for p in _policies(tuple(policies), env_id, kw, preview, dt):
            t0 = time.time()
            res = rollout(env_id, p, seeds, kw)
            per = {"reward": res.reward, **{k: res.metrics[k] for k in METRICS if k in res.metrics},
                   TYRE_FORCE: static * np.asarray(res.metrics["tire_load_ratio_rms"])}
            out["episodes"][car][p.name] = {k: np.asarray(v, dtype=float).tolist() for k, v in per.items()}
            out["cars"][car]["policies"][p.name] = {
                **{k: mean_ci(v) for k, v in per.items()}, "terminated": float(np.mean(res.terminated)),
                "wall_s": time.time() - t0, "details": repr(p)}
    out["cost"] = motor_cost(out["episodes"])
    return out


def motor_cost(episodes: dict[str, dict[str, dict[str, list[float]]]]) -> dict[str, Any]:
    """Per car, policy and metric: the change against the conventional passive car and against
    the conventional car with the same policy (paired over the episodes: mean and 95 % interval,
    absolute and relative to the reference's mean), and for a controller on a motor car the
    share of that car's passive loss it recovers."""

    conv = episodes["conventional"]
    out: dict[str, Any] = {}
    for car, pols in episodes.items():
        out[car] = {}
        for name, per in pols.items():
            row = {}
            for m in COST_METRICS:
                ref, passive_mean = conv["passive"][m], float(np.mean(pols["passive"][m]))
                loss = passive_mean - float(np.mean(ref))
                row[m] = {"change": _paired(per[m], ref),
                          "same_policy_change": _paired(per[m], conv[name][m]) if name in conv else None,
                          # Only a loss can be recovered: a car the motor made better has none.
                          "recovered": ((passive_mean - float(np.mean(per[m]))) / loss
                                        if car != "conventional" and name != "passive" and loss > 0
                                        else None)}
            out[car][name] = row
    return out


def _paired(values: list[float], reference: list[float]) -> dict[str, float]:
    from .stats import mean_ci

    d = mean_ci(np.subtract(values, reference))
    scale = float(np.mean(reference))
    return {**d, "relative": d["mean"] / scale, "relative_ci_low": d["ci_low"] / scale,
            "relative_ci_high": d["ci_high"] / scale}


def _rel(d: dict[str, float] | None) -> str:
    if d is None:
        return "-"
    return (f"{100 * d['relative']:+.1f} % ({100 * d['relative_ci_low']:+.1f} to "
            f"{100 * d['relative_ci_high']:+.1f})")


def format_table(res: dict[str, Any]) -> str:
    """Markdown: the scores of every (car, policy), then the motor's cost and its recovery."""
    task = f"the task {res['env_kwargs']}" if res["env_kwargs"] else "the defaults"
    lines = [f"{res['n_test']} held-out episodes of {task} (mean; reward ± 95 % half-width); the "
             f"conventional car's reward normalisers; preview {res['preview']:g} s", "",
             "| car | policy | episode reward | a_w RMS [m/s^2] | RMS tyre-load ratio | "
             "RMS dynamic tyre force [N] | max travel [mm] | RMS force [N] |",
             "|---|---|---|---|---|---|---|---|"]
    for car, c in res["cars"].items():
        for name, r in c["policies"].items():
            rw = r["reward"]
            force = r.get("actuator_rms_force", {}).get("mean", float("nan"))
            lines.append(f"| {car} | {name} | {rw['mean']:.1f} ± {rw['ci_high'] - rw['mean']:.1f} | "
                         f"{r['a_w_rms']['mean']:.3f} | {r['tire_load_ratio_rms']['mean']:.4f} | "
                         f"{r[TYRE_FORCE]['mean']:.0f} | {1e3 * r['max_travel']['mean']:.1f} | {force:.0f} |")
    heads = {"a_w_rms": "a_w", "tire_load_ratio_rms": "tyre-load ratio", TYRE_FORCE: "tyre force"}
    lines += ["", "Motor cars against the conventional car, paired over the same episodes (mean change, "
              "95 % interval, relative to the conventional car's mean): A = vs the conventional passive "
              "car, S = vs the conventional car with the same policy, R = share of the car's passive "
              "loss A the policy recovers (- where there is no loss):", "",
              "| car | policy | " + " | ".join(f"{heads[m]} {k}" for m in COST_METRICS for k in "ASR") + " |",
              "|---|---|" + "---|" * (3 * len(COST_METRICS))]
    for car, pols in res["cost"].items():
        if car == "conventional":
            continue
        for name, row in pols.items():
            cells = []
            for m in COST_METRICS:
                d = row[m]
                cells += [_rel(d["change"]), "-" if name == "passive" else _rel(d["same_policy_change"]),
                          "-" if d["recovered"] is None else f"{100 * d['recovered']:.0f} %"]
            lines.append(f"| {car} | {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot(res: dict[str, Any], path: Path) -> Path:
    """Bars of a_w RMS and RMS tyre-load ratio per car and policy (95 % intervals), atomically."""
    from ..envs.io import agg_pyplot, save_figure_atomic

    plt = agg_pyplot()
    car_names = list(res["cars"])
    pols = list(res["cars"][car_names[0]]["policies"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    width = 0.8 / len(pols)
    for ax, (metric, label) in zip(axes, (("a_w_rms", "a_w RMS [m/s$^2$]"),
                                          ("tire_load_ratio_rms", "RMS dynamic tyre-load ratio [-]")),
                                   strict=True):
        for j, name in enumerate(pols):
            stats = [res["cars"][c]["policies"][name][metric] for c in car_names]
            mean = np.array([s["mean"] for s in stats])
            err = np.array([[s["mean"] - s["ci_low"] for s in stats],
                            [s["ci_high"] - s["mean"] for s in stats]])
            ax.bar(np.arange(len(car_names)) + (j - (len(pols) - 1) / 2) * width, mean, width, yerr=err,
                   capsize=2, label=name)
        ax.set_xticks(np.arange(len(car_names)), car_names)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"In-wheel motor ({res['source']}): {res['n_test']} held-out episodes")
    return save_figure_atomic(fig, path)


def main(argv: list[str] | None = None) -> int:
    from ..envs.io import write_json_atomic, write_text_atomic
    from .evaluate_cmd import parse_env_kwargs

    parser = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    parser.add_argument("--test-episodes", type=int, default=64, help="held-out episodes (default 64)")
    parser.add_argument("--policies", default=",".join(POLICIES), help=f"subset of {','.join(POLICIES)}")
    parser.add_argument("--preview", type=float, default=PREVIEW,
                        help=f"preview horizon of lqr-preview [s] (default {PREVIEW})")
    parser.add_argument("--env-kwargs", default=None,
                        help="task keywords (YAML mapping or file) for all cars")
    parser.add_argument("--out", default=None,
                        help="folder for motor_mass.json/.md/.png (nothing written without it)")
    args = parser.parse_args(argv)
    if args.test_episodes < 2:
        parser.error("--test-episodes must be at least 2")
    try:
        res = evaluate(args.test_episodes, tuple(p.strip() for p in args.policies.split(",") if p.strip()),
                       args.preview, parse_env_kwargs(args.env_kwargs))
    except ValueError as exc:
        parser.error(str(exc))
    table = format_table(res)
    print(table)
    if args.out:
        out = Path(args.out)
        write_json_atomic(out / "motor_mass.json", res)
        write_text_atomic(out / "motor_mass.md", f"# In-wheel motor mass: cost and recovery\n\n{table}\n")
        plot(res, out / "motor_mass.png")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
