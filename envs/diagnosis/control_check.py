"""Does the corrected model predict control performance? The env's LQR, predicted and in the truth car.

For one case of the truth family, the ``lqr`` baseline of ``suspension_gym/QuarterCar-v0``
(:class:`~suspension_gym.agents.baselines.LQRPolicy`: the sampled-data LQR of the env's own
quadratic objective, full state, unclipped) is designed

* (a) on the nominal vehicle, and
* (b) on the diagnosis' augmented vehicle: its linear part (:func:`.replay.linear_part`, the
  fitted actuator lag a state), the command divided by the fitted actuator gain so the force
  the controller intends is delivered; sensor maps are ignored (the controller sees true states).

Both designs optimise the same cost: (b)'s env takes the nominal env's reward normalisers.

*Predicted* cost: each controller in closed loop on its own design model in the project's
:class:`~suspension_gym.envs.sim.simulator.Simulator`, built as the env builds it (nominal for
(a); for (b) the augmented vehicle with its nonlinear effects and dead time). *True* cost: the
same controller in the truth car, integrated by the independent truth simulator in closed loop
(:func:`.truth_family.simulate_quarter` with a ``controller``): at every 10 ms control step it
receives the truth's physical states (body and wheel displacement and velocity, the actuator's
force, the road under the tyre), runs its own copy of the ISO 2631 Wk filter (the LQR's state
includes it) driven by the truth's body acceleration, and returns a force command that passes
through the truth's actuator law (gain, dead time, second-order dynamics).

Costs on one held-out road (:func:`held_out_road`: ISO 8608 class C at 20 m/s, 30 s, enveloped
over the tyre patch like the family's logs), the first :data:`SKIP` seconds dropped, sampled at
the control steps: RMS of ``body_acc_w`` (Wk-weighted body acceleration [m/s^2]) and RMS of the
dynamic tyre-load ratio [-]. A closed loop whose deflection passes :data:`DIVERGED_TRAVEL` is
reported unstable (costs ``None``); so is a truth car with a displacement beyond it.

Half cars (``HalfCar-v0``, comfort on both seats, two tyres) run the same way: costs are the
RMS over both seats and both tyres (the env's mean of squares).

The LQR lives in the agents layer; it is imported inside :func:`design` only.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..comfort.metrics import rms
from ..config import Vehicle
from .family_inputs import Inputs
from .replay import linear_part
from .truth_family import HalfTruth, QuarterTruth, simulate_half, simulate_quarter, truth_rate
from .variant import Variant

ENV_IDS = {"quarter_car": "suspension_gym/QuarterCar-v0", "half_car": "suspension_gym/HalfCar-v0"}
"""The env whose ``lqr`` baseline is designed, per model."""
ROAD = ("C", 20.0)
"""ISO 8608 class and speed [m/s] of the held-out road (also the LQR's design road)."""
DURATION = 30.0
"""Held-out road length in time [s]."""
SKIP = 2.0
"""Start-up seconds left out of the costs [s]."""
CONTROL_ROAD_SEED = 2631
"""Seed of the held-out road (one road for every case and every run)."""
TOLERANCE = 0.05
"""Relative prediction error the augmented model must meet where the nominal one misses [-]."""
DIVERGED_TRAVEL = 1.0
"""Suspension deflection [m] beyond which a closed loop counts as unstable."""
METRICS = ("a_w", "tyre_load")
TRUTH_SIGNALS = {"body": "body_disp", "wheel": "wheel_disp", "body_rate": "body_vel",
                 "wheel_rate": "wheel_vel", "actuator_force": "actuator_force",
                 "actuator_force_rate": "actuator_force_rate"}
"""Model state -> truth signal of :func:`.truth_family.simulate_quarter`'s closed loop."""
HALF_TRUTH_SIGNALS = {
    "body": "body_disp", "pitch": "pitch", "body_rate": "body_vel", "pitch_rate": "pitch_rate",
    **{f"{m}_{e}{r}": f"{m}_{'vel' if r else 'disp'}_{e}"
       for m in ("wheel", "seat") for e in ("front", "rear") for r in ("", "_rate")},
    **{f"actuator_{e}_force": f"actuator_force_{e}" for e in ("front", "rear")},
    **{f"actuator_{e}_force_rate": f"actuator_force_rate_{e}" for e in ("front", "rear")},
}
"""Model state -> truth signal of :func:`.truth_family.simulate_half`'s closed loop."""
MOUNT_STATES = {"motor": "wheel_disp", "motor_rate": "wheel_vel", "mount_branch_deflection": None} | {
    k: v for e in ("front", "rear") for k, v in ((f"motor_{e}", f"wheel_disp_{e}"),
                                                 (f"motor_{e}_rate", f"wheel_vel_{e}"),
                                                 (f"mount_{e}_branch_deflection", None))}
"""A fitted mount's states (the controller cannot measure a rubber mount's inner motion): the
mounted mass is taken to move with the wheel, the branch relaxed (``None``: 0)."""


class Diverged(RuntimeError):
    """The closed loop left the physical range (:data:`DIVERGED_TRAVEL`)."""


def held_out_road(duration: float = DURATION, seed: int = CONTROL_ROAD_SEED,
                  wheelbase: float = 0.0) -> Inputs:
    """The held-out road: ISO class :data:`ROAD` at its speed, ``duration`` [s], no obstacles.

    ``wheelbase`` [m] > 0: a half car's two tyres on it (the rear one follows the front one).
    """
    from ..roads import iso8608_road

    speed = ROAD[1]
    length = speed * duration + wheelbase + 10.0
    road = iso8608_road(ROAD[0], length, np.random.default_rng(seed), dx=0.05)
    steps = round(duration / 0.01)
    command = np.zeros((steps + 1, 2)) if wheelbase > 0 else np.zeros(steps + 1)
    return Inputs(road, command, speed, duration, wheelbase)


@dataclass(frozen=True, eq=False)
class Controller:
    """Full-state LQR ``F = -K [x, r]`` [N] of one design model; command ``u = F / gain``."""

    name: str
    K: np.ndarray
    """(n_act, n_states + n_road): model states (vehicle, then Wk filters), then the road under
    each tyre [m]."""
    states: tuple[str, ...]
    gain: float
    """Fitted actuator gain the command is divided by (1 for the nominal design)."""
    options: Any
    """The env's :class:`~suspension_gym.envs.gym.config.EnvOptions` (dt, weighting)."""
    comfort_ref: float
    road_holding_ref: float
    comfort: tuple[str, ...] = ("body_acc_w",)
    """Weighted comfort outputs (``body_acc_w``; the half car: both seats)."""
    corners: tuple[str, ...] = ("",)
    """Output suffix of each tyre."""

    @property
    def dt(self) -> float:
        return float(self.options.dt)

    def force(self, x: np.ndarray, road) -> np.ndarray:
        """Intended forces [N] (n_act,) at model states ``x`` and road elevations ``road`` [m]."""
        return -(self.K @ np.concatenate([x, np.atleast_1d(road)]))


def design(vehicle: Vehicle, gain: float = 1.0, reference: Controller | None = None,
           name: str = "nominal") -> Controller:
    """The env's ``lqr`` baseline for ``vehicle``'s linear part (``reference``: share its normalisers)."""
    import gymnasium as gym

    from ...agents.baselines import LQRPolicy
    from ...agents.envtools import core_of

    if not (math.isfinite(gain) and gain != 0):
        raise ValueError(f"actuator gain must be finite and non-zero, got {gain!r}")
    if vehicle.model not in ENV_IDS:
        raise ValueError(f"the control check runs {' and '.join(ENV_IDS)} models, got {vehicle.model}")
    reward = {} if reference is None else {"comfort_ref": reference.comfort_ref,
                                           "road_holding_ref": reference.road_holding_ref}
    env = gym.make(ENV_IDS[vehicle.model], vehicle=linear_part(vehicle), full_state=True, reward=reward)
    try:
        policy = LQRPolicy(road_class=ROAD[0], speed=ROAD[1])
        policy.reset(env)
        core = core_of(env)
        task = core.task
        return Controller(name, np.asarray(policy.design.K), tuple(task.system.states), float(gain),
                          core.options, float(task.comfort_ref), float(task.road_holding_ref),
                          tuple(task.comfort_outputs), tuple(task.corners))
    finally:
        env.close()


def _costs(aw: np.ndarray, tyre: np.ndarray, dt: float) -> dict[str, float]:
    """RMS over the kept samples of ``(n,)`` or ``(n, k)`` signals, mean square over the ``k``
    (the env's averaging over seats and tyres)."""
    keep = slice(round(SKIP / dt), None)

    def pooled(x):
        return float(np.sqrt(np.mean(np.square(rms(np.asarray(x).reshape(len(x), -1)[keep], axis=0)))))

    return {"a_w": pooled(aw), "tyre_load": pooled(tyre), "stable": True}


UNSTABLE = {"a_w": None, "tyre_load": None, "stable": False}


def predict(ctrl: Controller, vehicle: Vehicle, road: Inputs) -> dict[str, Any]:
    """Closed-loop costs of ``ctrl`` on ``vehicle`` (full model) in the project's simulator.

    The model receives ``gain * u = F``: the fitted gain cancels, the fitted dead time and
    lag act (``vehicle``'s ``actuator_lag``). Samples ``1..n`` (end of each step).
    """
    from ..gym.assembly import make_simulator, simulated_vehicle

    sim = make_simulator(simulated_vehicle(vehicle, ctrl.options), ctrl.options)
    if tuple(sim.system.states) != ctrl.states:
        raise ValueError(f"design states {ctrl.states} differ from the simulated {sim.system.states}")
    s = sim.substeps
    r = road.road_half(0.5 / sim.h)
    r = r.reshape(r.shape[0], -1)
    n = round(road.duration / ctrl.dt)
    iw = [sim.output_index(o) for o in ctrl.comfort]
    it = [sim.output_index(f"tire_load_ratio{c}") for c in ctrl.corners]
    idf = [sim.output_index(f"susp_defl{c}") for c in ctrl.corners]
    state = sim.initial_state(1)
    aw, tyre = np.zeros((n, len(iw))), np.zeros((n, len(it)))
    for k in range(n):
        seg = r[k * s:(k + 1) * s + 1]
        f = ctrl.force(state.x[0], seg[0])
        y = sim.step(state, seg[None], f[None])[0]
        if not (np.all(np.isfinite(y)) and np.all(np.abs(y[idf]) < DIVERGED_TRAVEL)):
            return dict(UNSTABLE)
        # Sample k+1 of the road grid; aligned with the truth's samples below.
        if k + 1 < n:
            aw[k + 1], tyre[k + 1] = y[iw], y[it]
    return _costs(aw, tyre, ctrl.dt)


class TruthController:
    """``ctrl`` as the truth simulator's closed-loop controller (its hook protocol).

    Maps the truth's physical signals onto the design model's states by name
    (:data:`TRUTH_SIGNALS`, :data:`HALF_TRUTH_SIGNALS`), keeps its own Wk filter per comfort
    output (the model's ``*_w_filter_*`` states, same realisation) and logs the weighted
    accelerations at every sample.
    """

    def __init__(self, ctrl: Controller) -> None:
        from ..sim.weighting import weighting_filter

        filt = weighting_filter(ctrl.options.reward.weighting)
        self.A, self.B = np.asarray(filt.A), np.asarray(filt.B)[:, 0]
        self.C, self.D = np.asarray(filt.C)[0], float(np.asarray(filt.D)[0, 0])
        nf = self.A.shape[0]
        self.n_filter = nf * len(ctrl.comfort)
        self.ctrl = ctrl
        half = len(ctrl.corners) == 2
        table = HALF_TRUTH_SIGNALS if half else TRUTH_SIGNALS
        self._inputs = [o.removesuffix("_w") for o in ctrl.comfort]
        self._roads = [f"road{c}" for c in ctrl.corners]
        self._source: list[tuple[str, Any]] = []
        for name in ctrl.states:
            head, _, idx = name.rpartition("_filter_")
            if head in ctrl.comfort:
                self._source.append(("filter", ctrl.comfort.index(head) * nf + int(idx)))
            elif name in table:
                self._source.append(("signal", table[name]))
            elif name in MOUNT_STATES:
                ref = MOUNT_STATES[name]
                self._source.append(("signal", ref) if ref else ("zero", None))
            else:
                raise ValueError(f"the truth has no signal for model state {name!r}")
        self._disp = [v for v in table.values() if "_disp" in v]
        self.a_w: list[list[float]] = []

    def filter_rates(self, z, accs) -> list[float]:
        z, nf = np.asarray(z), self.A.shape[0]
        parts = [self.A @ z[j * nf:(j + 1) * nf] + self.B * a for j, a in enumerate(accs)]
        return np.concatenate(parts).tolist()

    def command(self, k: int, signals: dict[str, float], z):
        if not all(abs(signals[d]) < DIVERGED_TRAVEL for d in self._disp):
            raise Diverged(f"a displacement beyond {DIVERGED_TRAVEL} m at sample {k}")
        z, nf = np.asarray(z), self.A.shape[0]
        self.a_w.append([float(self.C @ z[j * nf:(j + 1) * nf] + self.D * signals[s])
                         for j, s in enumerate(self._inputs)])
        x = np.array([z[ref] if kind == "filter" else signals[ref] if kind == "signal" else 0.0
                      for kind, ref in self._source])
        u = self.ctrl.force(x, [signals[r] for r in self._roads]) / self.ctrl.gain
        return u.tolist() if len(self.ctrl.corners) == 2 else float(u[0])


def truth_run(ctrl: Controller, truth: QuarterTruth | HalfTruth, road: Inputs) -> dict[str, Any]:
    """Closed-loop costs of ``ctrl`` in the truth car (samples ``0..n-1``, before each command)."""
    half = isinstance(truth, HalfTruth)
    if half != (len(ctrl.corners) == 2):
        raise ValueError("the controller and the truth car are different models")
    rate = truth_rate(truth)
    tc = TruthController(ctrl)
    run = simulate_half if half else simulate_quarter
    try:
        with np.errstate(over="raise", invalid="raise"):
            sig = run(truth, road.road_half(rate), None, ctrl.dt, rate, controller=tc)
    except (Diverged, OverflowError, FloatingPointError):
        return dict(UNSTABLE)
    every = round(rate * ctrl.dt)
    n = len(tc.a_w)
    corners = [("tire_force_front", truth.front), ("tire_force_rear", truth.rear)] if half else [
        ("tire_force", truth.corner)]
    tyre = np.column_stack([sig[k][: n * every : every] / cn.tyre.static_load for k, cn in corners])
    return _costs(np.asarray(tc.a_w), tyre, ctrl.dt)


def _error(pred: dict, true: dict, key: str) -> float | None:
    """Relative error of the prediction; 0 when both are unstable (the instability is predicted),
    None when only one is."""
    p, t = pred[key], true[key]
    if p is None and t is None:
        return 0.0
    return None if p is None or t is None or t == 0 else (p - t) / t


def control_check(truth: QuarterTruth | HalfTruth, nominal: Vehicle, variant: Variant | None,
                  road: Inputs | None = None) -> dict[str, Any]:
    """Predicted vs true closed-loop costs of the nominal and the augmented LQR on ``truth``.

    ``variant``: the diagnosis' :attr:`~.diagnose.Diagnosis.variant` (``None``: nothing
    selected, the augmented model is the nominal one). Returns ``{"nominal": row,
    "augmented": row, "augmented_within", "nominal_misses", "verdict"}``, each row
    ``{"predicted", "true", "error"}`` with :data:`METRICS` (errors relative to the truth; a
    loop unstable in both counts as predicted, error 0).
    """
    if road is None:
        half = nominal.model == "half_car"
        road = held_out_road(wheelbase=float(nominal.params.wheelbase) if half else 0.0)
    variant = variant or Variant(nominal)
    augmented = variant.augmented_vehicle()
    a = design(nominal)
    runs = [("nominal", a, nominal)]
    # Nothing selected (the measurement chain's reading of the logs is no car change): the
    # augmented row is the nominal one.
    if variant.replace(sampled_inputs=False).key != Variant(nominal).key:
        runs.append(("augmented", design(augmented, variant.gain, reference=a, name="augmented"), augmented))
    out: dict[str, Any] = {}
    for label, ctrl, model in runs:
        pred, true = predict(ctrl, model, road), truth_run(ctrl, truth, road)
        out[label] = {"predicted": pred, "true": true,
                      "error": {m: _error(pred, true, m) for m in METRICS}}
    out.setdefault("augmented", out["nominal"])
    out |= judge(out["nominal"]["error"], out["augmented"]["error"], not out["augmented"]["true"]["stable"])
    return out


def _worst(err: dict[str, float | None]) -> float:
    vals = list(err.values())
    return math.inf if any(v is None for v in vals) else max(abs(v) for v in vals)


def judge(nominal_error: dict, augmented_error: dict, augmented_unstable: bool = False) -> dict[str, Any]:
    """Whether the augmented model predicts within :data:`TOLERANCE` where the nominal one misses
    (``augmented_unstable``: its loop is unstable in prediction and truth; the verdict says so)."""
    aug_ok = _worst(augmented_error) <= TOLERANCE
    nom_miss = _worst(nominal_error) > TOLERANCE
    verdict = ("yes" if aug_ok and nom_miss else "both within" if aug_ok else
               "no (nominal within)" if not nom_miss else "no")
    if aug_ok and augmented_unstable:
        verdict += " (instability predicted)"
    return {"augmented_within": bool(aug_ok), "nominal_misses": bool(nom_miss), "verdict": verdict}


def variant_from_selected(nominal: Vehicle, selected: dict[str, dict]) -> Variant:
    """The augmented :class:`Variant` of a report's selected effects (``{effect: parameters}``).

    The inverse of :meth:`.candidates.Candidate.report` for the vehicle and actuator
    candidates; sensor candidates are left out (the controller sees true states).
    """
    from .candidates import build_candidates
    from .mount_specs import mount_values

    cands, _ = build_candidates(nominal, np.array([-0.05, 0.05]), True)
    by_name = {c.name: c for c in cands}
    variant = Variant(nominal)
    for name, params in selected.items():
        if name.startswith("sensor_"):
            continue
        if name not in by_name:
            raise ValueError(f"unknown selected effect {name!r}")
        cand = by_name[name]
        if cand.kind == "parameter":
            values = {cand.specs[0].name: float(params[cand.fields[0]])}
        elif name == "mount_viscoelasticity":
            values = {"mounted_mass": params["mounted_mass"], **mount_values(params["mount"])}
        else:
            values = dict(params)
        variant = cand.apply(variant, values, nominal)
    return variant


def case_truth(result: dict[str, Any], nominal: Vehicle, duration: float = 40.0,
               log_rate: float = 200.0) -> QuarterTruth | HalfTruth:
    """The truth car of a finished benchmark case (regenerated from its seed and index)."""
    from .family_cases import CASE_PLAN, generate_case

    spec = CASE_PLAN[result["case"]]
    if spec.name != result["name"]:
        raise ValueError(f"case {result['case']} is {spec.name!r} now, the result says {result['name']!r}")
    with tempfile.TemporaryDirectory(prefix="control-check-") as tmp:
        record = generate_case(spec, nominal, result["seed"], result["case"], Path(tmp), duration, log_rate)
    return record["truth"]


def check_result(result: dict[str, Any], nominal: Vehicle, duration: float = 40.0,
                 log_rate: float = 200.0, road: Inputs | None = None) -> dict[str, Any]:
    """:func:`control_check` of a finished case of ``benchmark.json`` (its truth regenerated,
    its augmented model rebuilt from ``selected_parameters``)."""
    truth = case_truth(result, nominal, duration, log_rate)
    return control_check(truth, nominal, variant_from_selected(nominal, result["selected_parameters"]), road)


def _cell(row: dict, metric: str) -> str:
    p, t, e = row["predicted"][metric], row["true"][metric], row["error"][metric]
    err = "-" if e is None else f"{100 * e:+.1f} %"
    return f"{_fmt(p)} / {_fmt(t)} ({err})"


def _fmt(v: float | None) -> str:
    return "unstable" if v is None else f"{v:.4g}"


def control_table(results: list[dict]) -> list[str]:
    """Markdown rows of the control prediction (cases with a ``control`` entry)."""
    lines = [
        "| seed | case | selected | nominal a_w pred / true [m/s^2] (err) | nominal tyre pred / true (err) "
        "| augmented a_w pred / true (err) | augmented tyre pred / true (err) | augmented within 5 % "
        "where nominal misses |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        c = r.get("control")
        if not c:
            continue
        if "error" in c and "nominal" not in c:
            lines.append(f"| {r['seed']} | {r['name']} | {' + '.join(r['selected']) or 'none'} | "
                         f"{c['error']} | | | | n/a |")
            continue
        n, a = c["nominal"], c["augmented"]
        lines.append(
            f"| {r['seed']} | {r['name']} | {' + '.join(r['selected']) or 'none'} | {_cell(n, 'a_w')} | "
            f"{_cell(n, 'tyre_load')} | {_cell(a, 'a_w')} | {_cell(a, 'tyre_load')} | {c['verdict']} |"
        )
    return lines


def control_summary(results: list[dict]) -> str:
    """One line: cases checked, where the nominal model misses, where the augmented one holds."""
    checked = [r["control"] for r in results if r.get("control") and "nominal" in r["control"]]
    misses = [c for c in checked if c["nominal_misses"]]
    held = sum(c["augmented_within"] for c in misses)
    within = sum(c["augmented_within"] for c in checked)
    return (f"- ISO {ROAD[0]} at {ROAD[1]:g} m/s, {DURATION:g} s held-out road; predicted / true (error of "
            f"the prediction): augmented model within {100 * TOLERANCE:.0f} % where the nominal misses by "
            f"more: **{held}/{len(misses)}**; augmented within {100 * TOLERANCE:.0f} % overall: "
            f"{within}/{len(checked)} case(s)")
