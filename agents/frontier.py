"""Comfort / road-holding Pareto frontiers: passive damping against the best causal controller.

Both curves are exact stationary expectations of the environment's own sampled-data problem
(:class:`~.lqr.SampledProblem`: the simulator's linear system with its Wk filter states,
force held over the control step ``dt``, outputs sampled at the end of each step, as the
env's metrics and reward are), on an ISO 8608 road seen as white road velocity.

* :func:`passive_curve` scales every damper of the vehicle by a common factor and reports
  the RMS Wk-weighted acceleration ``a_w`` [m/s^2] and RMS dynamic tyre-load ratio [-]
  (the env's ``a_w_rms`` and ``tire_load_ratio_rms``: root mean square over comfort signals
  and over tyres), plus the nominal and the comfort-, road-holding- and reward-optimal
  dampings of this same problem.
* :func:`active_frontier` designs the LQR of ``w_c a_w^2 + w_r tyre^2 + effort`` for a log
  range of weight ratios. For a linear plant driven by independent zero-mean noise, full-
  state LQR minimises the weighted sum over *all* causal (non-anticipative, possibly
  nonlinear) policies, and the set of achievable (mean-square a_w, mean-square tyre) pairs
  is convex (policies can be time-shared), so the sweep over ``w_r / w_c`` traces the
  Pareto frontier of every controller without road preview; with the effort weight made
  tiny it bounds what any force, however large, can give.
* :func:`comfort_gain_at_equal_road_holding` reads off the smallest ``a_w`` the frontier
  allows at a tyre level no worse than a reference, relative to the reference ``a_w``.

Every mean square is proportional to the road intensity ``q ~ Gd(n0) v`` (white road
velocity), so all ratios are the same for every class and speed; the curves are computed
once, for class C at the env's mean speed.

Limits:

* The env's generated roads stop at 2.83 cycles/m (57 Hz at 20 m/s), white road velocity
  does not: the tyre force follows the road above wheel hop, so the model's RMS tyre ratio
  is ~3.5 % above the simulated one at 20 m/s (more at lower speed), a_w 0.1-1 % (Wk removes
  that band). The offset is nearly common to all controllers; simulated LQR / passive ratios
  agree with the analytic ones to ~1 % (see the tests).
* The half car's rear wheel sees the front road delayed by ``wheelbase / v``; the design
  model treats the two wheel roads as independent, so for the half car both curves are
  those of independent wheel roads (its passive a_w is ~14 % below the simulated one), and a
  controller that uses the front wheel as preview for the rear could beat that frontier.
  For the quarter car the frontier is a bound on every controller without road preview.
* Transients (obstacles, episode starts) and the force limit are not modelled; the
  frontiers report the RMS force [N] each design needs.

``python -m suspension_gym.agents.frontier --env ID --out DIR`` prints the table and writes
``DIR/frontier.json`` and ``DIR/frontier.png``.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from . import envtools
from .lqr import QuadraticObjective, SampledProblem, design_lqr, road_velocity_intensity

ROAD_CLASS = "C"
"""ISO 8608 class of the design road (ratios do not depend on it)."""
DEFAULT_FACTORS = np.geomspace(0.1, 5.0, 45)
"""Damping scale factors [-] of the passive sweep."""
DEFAULT_RATIOS = np.geomspace(1e-3, 1e3, 121)
"""Road-holding / comfort weight ratios, relative to the env's own (1 = the reward)."""
TINY_EFFORT = 1e-4
"""Effort-weight factor of the "unconstrained force" frontier. On the quarter car the gains
move by 0.6, then 0.2 percentage points from 1e-2 to 1e-4 to 1e-6 (about 0.3 from here to
the limit, all in the direction of larger gains); 1e-6 is too ill-conditioned for the half
car's Riccati equation, 1e-9 for the quarter car's."""


@dataclass(frozen=True, eq=False)
class _Setup:
    """What both curves read from one environment: system, objective and output groups."""

    env: Any
    objective: QuadraticObjective
    q: float
    """Road-velocity intensity per wheel [m^2/s]."""
    dt: float
    comfort: tuple[str, ...]
    tyres: tuple[str, ...]
    travel: tuple[str, ...]
    forces: tuple[str, ...]

    @property
    def measured(self) -> tuple[str, ...]:
        return (*self.comfort, *self.tyres, *self.travel, *self.forces)


def _setup(env_id: str, env_kwargs: Mapping[str, Any] | None) -> _Setup:
    from ..envs.roads import ISO8608_CLASSES

    env = envtools.make_env(env_id, 1, **dict(env_kwargs or {}))
    core = envtools.core_of(env)
    if core.options.actuator.type != "force":
        raise ValueError("the frontier is defined for the force-actuator env")
    if not envtools.linear_design(core):
        raise ValueError("the analytic frontier needs a linear vehicle model")
    _, (v_lo, v_hi) = envtools.road_distribution(env)
    corners = tuple(core.asm.corners)
    return _Setup(env=env, objective=envtools.objective_of(env),
                  q=road_velocity_intensity(ISO8608_CLASSES[ROAD_CLASS], 0.5 * (v_lo + v_hi)),
                  dt=float(core.options.dt), comfort=tuple(core.asm.comfort_outputs),
                  tyres=tuple(f"tire_load_ratio{c}" for c in corners),
                  travel=tuple(f"susp_defl{c}" for c in corners),
                  forces=tuple(f"actuator_force{c}" for c in corners))


def _problem(system, setup: _Setup, objective: QuadraticObjective | None = None) -> SampledProblem:
    # Every measured output gets a row (weight 1); the cost weights are applied afterwards.
    return SampledProblem(system, QuadraticObjective({o: 1.0 for o in setup.measured},
                                                     (objective or setup.objective).effort),
                          setup.q, setup.dt)


def mean_squares(problem: SampledProblem, gain: np.ndarray | None) -> np.ndarray:
    """Stationary mean square of each objective output of ``problem`` under ``u = -gain [x, r]``
    (:meth:`~.lqr.SampledProblem.output_mean_squares`; ``gain=None`` is the passive vehicle)."""
    return problem.output_mean_squares(gain)


def _point(problem: SampledProblem, setup: _Setup, gain: np.ndarray | None) -> dict[str, float]:
    """RMS metrics [m/s^2, -, m, N] and the env's quadratic per-step cost of one controller."""
    ms = dict(zip(setup.measured, mean_squares(problem, gain)))
    cost = sum(w * ms[o] for o, w in setup.objective.outputs.items())
    out = {"a_w_rms": float(np.sqrt(np.mean([ms[o] for o in setup.comfort]))),
           "tire_load_rms": float(np.sqrt(np.mean([ms[o] for o in setup.tyres]))),
           "travel_rms": float(np.sqrt(np.mean([ms[o] for o in setup.travel]))),
           "force_rms": float(np.sqrt(np.mean([ms[o] for o in setup.forces]))),
           "reward_cost": float(cost)}
    if len(setup.comfort) > 1 or len(setup.tyres) > 1:
        out.update({f"rms_{o}": float(np.sqrt(ms[o])) for o in (*setup.comfort, *setup.tyres)})
    return out


def passive_curve(env_id: str, env_kwargs: Mapping[str, Any] | None = None,
                  factors: Sequence[float] | None = None) -> dict[str, Any]:
    """Passive trade-off: all dampers scaled by each of ``factors`` [-] (default 0.1-5, 45).

    Returns lists ``factor``, ``damping`` [N s/m, mean over struts], ``a_w_rms`` [m/s^2],
    ``tire_load_rms`` [-], ``travel_rms`` [m], ``reward_cost`` [-] (the env's quadratic
    per-step cost), the ``nominal`` point and ``optima`` (comfort, road_holding, reward:
    the best common factor for each, found by a bounded scalar search on this problem),
    with the design road (``road_class``, ``speed`` [m/s], ``q`` [m^2/s], ``dt`` [s]).
    """
    from .passive import damping_fields

    setup = _setup(env_id, env_kwargs)
    core = envtools.core_of(setup.env)
    vehicle = core.asm.vehicle
    fields = damping_fields(vehicle.params)
    nominal = np.array([getattr(vehicle.params, f) for f in fields], dtype=float)

    def at(factor: float) -> dict[str, float]:
        params = vehicle.params.replace(**dict(zip(fields, (nominal * factor).tolist())))
        system = envtools.system_of(setup.env, params)
        return {"factor": float(factor), "damping": float(np.mean(nominal * factor)),
                **_point(_problem(system, setup), setup, None)}

    factors = DEFAULT_FACTORS if factors is None else np.asarray(factors, dtype=float)
    points = [at(f) for f in factors]
    optima = {}
    for target, key in (("comfort", "a_w_rms"), ("road_holding", "tire_load_rms"),
                        ("reward", "reward_cost")):
        res = minimize_scalar(lambda z, k=key: at(np.exp(z))[k], bounds=(np.log(0.05), np.log(10.0)),
                              method="bounded", options={"xatol": 1e-4})
        optima[target] = at(float(np.exp(res.x)))
    _, (v_lo, v_hi) = envtools.road_distribution(setup.env)
    out: dict[str, Any] = {key: [p[key] for p in points] for key in points[0]}
    out.update(nominal=at(1.0), optima=optima, road_class=ROAD_CLASS, speed=0.5 * (v_lo + v_hi),
               q=setup.q, dt=setup.dt)
    return out


def _scaled_objective(setup: _Setup, ratio: float, effort_scale: float) -> QuadraticObjective:
    """The env's weights with comfort x 2/(1+ratio), tyres x 2 ratio/(1+ratio), force x scale."""
    a, b = 2.0 / (1.0 + ratio), 2.0 * ratio / (1.0 + ratio)
    scale = {**{o: a for o in setup.comfort}, **{o: b for o in setup.tyres},
             **{o: effort_scale for o in setup.forces}}
    outputs = {o: w * scale.get(o, 1.0) for o, w in setup.objective.outputs.items()}
    return QuadraticObjective(outputs, [e * effort_scale for e in setup.objective.effort])


def active_frontier(env_id: str, env_kwargs: Mapping[str, Any] | None = None,
                    ratios: Sequence[float] | None = None, effort_scale: float = 1.0) -> dict[str, Any]:
    """Sampled-data LQR designs along the comfort / road-holding trade-off.

    ``ratios`` (default 1e-3..1e3, 121 points) multiply the env's road-holding / comfort
    weight ratio (``ratio=1`` with ``effort_scale=1`` is the env's own reward); the
    effort (actuator-force) weight is the env's times ``effort_scale`` (use
    :data:`TINY_EFFORT` for the unconstrained-force frontier). Returns lists ``ratio``,
    ``a_w_rms`` [m/s^2], ``tire_load_rms`` [-], ``travel_rms`` [m], ``force_rms`` [N],
    ``reward_cost`` (the env's own quadratic cost of each design) and ``env_point``: the
    LQR of the env's reward (``gain``: its ``K``).
    """
    setup = _setup(env_id, env_kwargs)
    system = envtools.system_of(setup.env)
    problem = _problem(system, setup)
    ratios = DEFAULT_RATIOS if ratios is None else np.asarray(ratios, dtype=float)
    points = []
    for r in ratios:
        design = design_lqr(system, _scaled_objective(setup, float(r), effort_scale), setup.q, setup.dt)
        points.append({"ratio": float(r), **_point(problem, setup, design.K)})
    env_design = design_lqr(system, setup.objective, setup.q, setup.dt)
    out: dict[str, Any] = {key: [p[key] for p in points] for key in points[0]}
    out.update(effort_scale=float(effort_scale), q=setup.q, dt=setup.dt,
               env_point={**_point(problem, setup, env_design.K), "gain": env_design.K.tolist(),
                          "design_cost": env_design.expected_cost})
    return out


def _envelope(tyre: Sequence[float], a_w: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pareto envelope in mean-square coordinates: (tyre^2 rising, a_w^2 falling, point indices)."""
    x, y = np.asarray(tyre, dtype=float) ** 2, np.asarray(a_w, dtype=float) ** 2
    keep: list[int] = []
    for i in np.lexsort((y, x)):
        if not keep or y[i] < y[keep[-1]]:
            keep.append(int(i))
    return x[keep], y[keep], np.array(keep)


def min_a_w(curve: Mapping[str, Any], tyre_limit: float) -> float:
    """Smallest ``a_w_rms`` [m/s^2] on ``curve`` with ``tire_load_rms <= tyre_limit`` (NaN: none).

    Linear interpolation between neighbouring points in mean-square coordinates: a time-
    shared mix of two controllers achieves exactly that chord, so the value is achievable
    (an upper bound on the exact frontier, converging with the density of the points).
    """
    x, y, _ = _envelope(curve["tire_load_rms"], curve["a_w_rms"])
    t = float(tyre_limit) ** 2
    if t < x[0] * (1 - 1e-9):
        return float("nan")
    if t >= x[-1]:
        return float(np.sqrt(y[-1]))
    return float(np.sqrt(np.interp(t, x, y)))


def comfort_gain_at_equal_road_holding(curve: Mapping[str, Any], frontier: Mapping[str, Any],
                                       reference_tyre: float, reference_a_w: float | None = None) -> float:
    """``min a_w(frontier | tyre <= reference_tyre) / reference_a_w - 1`` [-] (-0.2: 20 % less).

    ``reference_a_w`` defaults to the best passive a_w at that tyre level
    (:func:`min_a_w` of ``curve``), i.e. the reference is the efficient passive damping.
    """
    ref = min_a_w(curve, reference_tyre) if reference_a_w is None else float(reference_a_w)
    return min_a_w(frontier, reference_tyre) / ref - 1.0


def gains_table(curve: Mapping[str, Any], frontier: Mapping[str, Any]) -> dict[str, dict[str, float]]:
    """Achievable a_w change at no worse tyre load, for the named passive references.

    ``best_passive_per_tyre_level``: the largest reduction over the passive Pareto envelope
    (each of its points is the best passive damping at its own tyre level).
    """
    refs = {"nominal_passive": curve["nominal"],
            **{f"{k}_optimal_passive": v for k, v in curve["optima"].items()}}
    rows = {}
    for name, p in refs.items():
        rows[name] = {"damping": p["damping"], "a_w_rms": p["a_w_rms"], "tire_load_rms": p["tire_load_rms"],
                      "frontier_a_w_rms": min_a_w(frontier, p["tire_load_rms"]),
                      "gain": comfort_gain_at_equal_road_holding(curve, frontier, p["tire_load_rms"],
                                                                 p["a_w_rms"])}
    # Candidates: the swept points on the passive envelope and the exact optima (the
    # comfort optimum is the envelope's end and usually falls between sweep points).
    _, _, idx = _envelope(curve["tire_load_rms"], curve["a_w_rms"])
    candidates = [{k: curve[k][i] for k in ("damping", "a_w_rms", "tire_load_rms")} for i in idx]
    candidates += [p for name, p in refs.items() if name != "nominal_passive"]
    gains = [comfort_gain_at_equal_road_holding(curve, frontier, p["tire_load_rms"], p["a_w_rms"])
             for p in candidates]
    k = int(np.nanargmin(gains))
    best = candidates[k]
    rows["best_passive_per_tyre_level"] = {
        "damping": best["damping"], "a_w_rms": best["a_w_rms"], "tire_load_rms": best["tire_load_rms"],
        "frontier_a_w_rms": min_a_w(frontier, best["tire_load_rms"]), "gain": float(gains[k])}
    return rows


def sweep_keys(frontier: Mapping[str, Any], road_class: str, speed: float) -> dict[str, list[float]]:
    """``frontier_tire_load_rms`` / ``frontier_a_w_rms`` of ``frontier`` on another ISO road.

    Every RMS scales with the square root of the road intensity ``Gd(n0) v``; the result can
    be merged into a :func:`.evaluation.damping_sweep` entry for :func:`.plots.tradeoff`.
    """
    from ..envs.roads import ISO8608_CLASSES

    scale = np.sqrt(road_velocity_intensity(ISO8608_CLASSES[road_class], speed) / frontier["q"])
    return {"frontier_tire_load_rms": (scale * np.asarray(frontier["tire_load_rms"])).tolist(),
            "frontier_a_w_rms": (scale * np.asarray(frontier["a_w_rms"])).tolist()}


def frontier_report(env_id: str, env_kwargs: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Passive curve, the frontiers at the env's and at a tiny effort weight, and both gain tables."""
    curve = passive_curve(env_id, env_kwargs)
    fronts = {"env_effort": active_frontier(env_id, env_kwargs),
              "tiny_effort": active_frontier(env_id, env_kwargs, effort_scale=TINY_EFFORT)}
    env = envtools.make_env(env_id, 1, **dict(env_kwargs or {}))
    return {"env_id": env_id, "env_kwargs": {k: repr(v) for k, v in (env_kwargs or {}).items()},
            "max_force": envtools.actuator_info(env)["max_force"], "passive": curve, "frontiers": fronts,
            "gains": {k: gains_table(curve, f) for k, f in fronts.items()}}


def format_table(report: Mapping[str, Any]) -> str:
    """Plain-text table of the gains (a_w change at no worse tyre load) per frontier."""
    p = report["passive"]
    lines = [f"{report['env_id']}: ISO {p['road_class']} at {p['speed']:.1f} m/s, dt = {p['dt']} s "
             "(ratios hold for every class and speed)"]
    env_pt = report["frontiers"]["env_effort"]["env_point"]
    lines.append(f"LQR of the env reward: a_w {env_pt['a_w_rms']:.4g} m/s^2, "
                 f"tyre {env_pt['tire_load_rms']:.4g}, "
                 f"travel {1e3 * env_pt['travel_rms']:.3g} mm, force {env_pt['force_rms']:.4g} N RMS, "
                 f"cost {env_pt['reward_cost']:.4g} (nominal passive {p['nominal']['reward_cost']:.4g})")
    head = f"{'reference':32s} {'c [Ns/m]':>9s} {'a_w':>8s} {'tyre':>8s}"
    for name, g in report["gains"].items():
        lines += ["", f"frontier: {name} (max force {report['max_force']:.0f} N; RMS force on the frontier "
                      f"{min(report['frontiers'][name]['force_rms']):.0f}-"
                      f"{max(report['frontiers'][name]['force_rms']):.0f} N)",
                  f"{head} {'best a_w':>9s} {'change':>8s}"]
        for ref, row in g.items():
            lines.append(f"{ref:32s} {row['damping']:9.0f} {row['a_w_rms']:8.4f} {row['tire_load_rms']:8.4f} "
                         f"{row['frontier_a_w_rms']:9.4f} {100 * row['gain']:7.1f}%")
    return "\n".join(lines)


def plot(report: Mapping[str, Any], path) -> Any:
    """Tyre-load ratio vs a_w: passive sweep (damping labels), frontiers and reference points."""
    from ..envs.io import agg_pyplot, save_figure_atomic

    plt = agg_pyplot()

    p = report["passive"]
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    ax.plot(p["tire_load_rms"], p["a_w_rms"], "k.-", lw=1, ms=3, label="passive damping sweep")
    for c, t, a in list(zip(p["damping"], p["tire_load_rms"], p["a_w_rms"]))[::5]:
        ax.annotate(f"{c:.0f}", (t, a), fontsize=6, alpha=0.7)
    styles = {"env_effort": ("C0-", "LQR frontier (env effort weight)"),
              "tiny_effort": ("C3--", f"LQR frontier (effort weight x {TINY_EFFORT:g})")}
    for name, f in report["frontiers"].items():
        ax.plot(f["tire_load_rms"], f["a_w_rms"], styles[name][0], lw=1.3, label=styles[name][1])
    for k, (T, h) in enumerate(report.get("preview", {}).get("horizons", {}).items()):
        if float(T) > 0:  # preview frontiers (env effort weight), beside the no-preview one
            f = h["frontier"]
            ax.plot(f["tire_load_rms"], f["a_w_rms"], f"C{k + 3}-.", lw=1.1,
                    label=f"preview LQR frontier, T = {T} s")
    env_pt = report["frontiers"]["env_effort"]["env_point"]
    ax.plot(env_pt["tire_load_rms"], env_pt["a_w_rms"], "C0*", ms=11, label="LQR of the env reward")
    for (name, pt), m in zip([("nominal", p["nominal"]), *p["optima"].items()], "osD^"):
        ax.plot(pt["tire_load_rms"], pt["a_w_rms"], m, mfc="none", ms=8, label=f"passive: {name}")
    t = np.asarray(p["tire_load_rms"])
    ax.set_xlim(0.8 * t.min(), 1.05 * t.max())
    ax.set_ylim(0.0, 1.05 * max(p["a_w_rms"]))
    ax.set_xlabel("RMS dynamic tyre-load ratio [-]")
    ax.set_ylabel("a_w RMS [m/s^2]")
    ax.set_title(f"{report['env_id']}: ISO {p['road_class']}, {p['speed']:.0f} m/s (damping in N s/m)",
                 fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return save_figure_atomic(fig, path)


CLI_DESCRIPTION = """Comfort / road-holding Pareto frontiers of an environment: the passive damping
sweep and the LQR over all comfort / road-holding weightings (for a linear model, the best
any controller without road preview can do), exact stationary values on ISO class C at the
env's mean speed (ratios hold for every class and speed). Prints, per passive reference
damper, the smallest a_w [m/s^2] the frontier allows at no worse RMS tyre-load ratio;
--out DIR also writes DIR/frontier.json and DIR/frontier.png. Needs a linear vehicle
model and the force actuator."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--env", default="suspension_gym/QuarterCar-v0", help="environment id")
    parser.add_argument("--out", default=None, help="output folder (nothing written without it)")
    parser.add_argument("--preview", type=float, nargs="+", default=None, metavar="T",
                        help="also the frontiers of preview controllers seeing the road T seconds "
                             "ahead (multiples of the control step), free and under RMS limits")


def run(args: argparse.Namespace) -> int:
    """``suspension-gym frontier``: print the gains table, write ``frontier.json`` / ``.png``."""
    from pathlib import Path

    from ..envs.io import write_json_atomic

    if args.preview:  # bad horizons are usage errors before minutes of work
        from .preview import preview_steps

        dt = float(envtools.core_of(envtools.make_env(args.env, 1)).options.dt)
        for T in args.preview:
            preview_steps(T, dt)
    report = frontier_report(args.env)
    print(format_table(report))
    if args.preview:
        from .preview_frontier import format_preview_table, preview_report

        report["preview"] = preview_report(args.env, args.preview, curve=report["passive"])
        print(format_preview_table(report["preview"]))
    if args.out:
        out = Path(args.out)
        write_json_atomic(out / "frontier.json", report)
        plot(report, out / "frontier.png")
        print(f"wrote {out / 'frontier.json'} and {out / 'frontier.png'}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    _parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_arguments(_parser)
    raise SystemExit(run(_parser.parse_args()))
