"""The independent truth family's case plan and the generation of one case's fit and holdout logs.

Every case draws its laws from :mod:`.truth_cases`, simulates the quarter car or the seed 001
half car of :mod:`.truth_family` on two excitations (fit: 9-13 m/s, holdout: 16-22 m/s, other
road realisations; the design of :mod:`.synthetic`), passes the signals through a
:class:`~.measurement.MeasurementChain` and writes two logs whose manifests name only the
nominal vehicle. Case ``i`` of seed ``s`` draws everything from ``default_rng([s, i])``, so
a subset, a rerun or a parallel worker produces the same logs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..config import Vehicle
from .family_inputs import Inputs, make_inputs
from .logs import write_log
from .measurement import MeasurementChain, measure_signals
from .synthetic import FIT_SPEEDS, HOLDOUT_SPEEDS
from .truth_cases import Parts, answer, apply_ingredient, friction_law, mount_law, stop_laws
from .truth_family import (
    INTERNAL_RATE,
    Corner,
    G,
    HalfTruth,
    QuarterTruth,
    simulate_half,
    simulate_quarter,
    truth_rate,
)
from .truth_laws import Damper, KneeDamper, SecondOrderActuator, StrutLaw, Tyre


@dataclass(frozen=True)
class CaseSpec:
    """One planned case: name, kind, model (``"quarter"``/``"half"``) and truth ingredients."""

    name: str
    kind: str
    """``none``, ``single``, ``pair``, ``sensor`` or ``unexplained``."""
    model: str
    ingredients: tuple[str, ...]


def _c(name: str, kind: str, *ingredients: str, model: str = "quarter") -> CaseSpec:
    return CaseSpec(name, kind, model, ingredients or ("chain",))


CASE_PLAN: tuple[CaseSpec, ...] = (
    _c("none_chain", "none"),
    _c("none_bessel", "none", "chain_bessel"),
    _c("none_rough_clock", "none", "chain_rough"),
    _c("none_quiet", "none", "chain_quiet"),
    _c("none_tyre_nonlinear", "none", "tyre_nonlinear"),
    _c("none_kt_small", "none", "tire_stiffness_small"),
    _c("none_ms_small", "none", "sprung_mass_small"),
    _c("none_c_small", "none", "damping_small"),
    _c("none_gain_small", "none", "gain_small"),
    _c("none_k_small", "none", "spring_stiffness_small"),
    _c("half_none", "none", model="half"),
    _c("half_none_ms_small", "none", "sprung_mass_small", model="half"),
    _c("knee_asym", "single", "knee_asym"),
    _c("asym_linear", "single", "asym_linear"),
    _c("digressive", "single", "digressive"),
    _c("stribeck", "single", "stribeck"),
    _c("comp_stop_prog", "single", "comp_stop_prog"),
    _c("comp_stop_linear", "single", "comp_stop_linear"),
    _c("rebound_stop", "single", "rebound_stop"),
    _c("liftoff", "single", "liftoff"),
    _c("act_2nd_order", "single", "act2"),
    _c("act_2nd_order_delay", "single", "act2_delay"),
    _c("act_reversed", "single", "reversed"),
    _c("act_rescaled", "single", "rescaled"),
    _c("mount_maxwell", "single", "mount"),
    _c("ms_error", "single", "sprung_mass_error"),
    _c("mu_error", "single", "unsprung_mass_error"),
    _c("k_error", "single", "spring_stiffness_error"),
    _c("kt_error", "single", "tire_stiffness_error"),
    _c("c_error", "single", "damping_error"),
    _c("gravity_body_acc", "sensor", "gravity"),
    _c("reversed_defl", "sensor", "reversed_defl"),
    _c("wheel_acc_gain", "sensor", "wheel_gain"),
    _c("knee_asym+stribeck", "pair", "knee_asym", "stribeck"),
    _c("lag+gain", "pair", "act2", "rescaled"),
    _c("stop+liftoff", "pair", "comp_stop_prog", "liftoff"),
    _c("digressive+stop", "pair", "digressive", "comp_stop_prog"),
    _c("both_stops", "pair", "comp_stop_prog", "rebound_stop"),
    _c("ms_error+reversed", "pair", "sprung_mass_error", "reversed"),
    _c("body_resonance", "unexplained", "appendage"),
    _c("position_damper", "unexplained", "position_damping"),
    _c("half_knee_asym", "single", "knee_asym", model="half"),
    _c("half_stribeck", "single", "stribeck", model="half"),
    _c("half_ms_error", "single", "sprung_mass_error", model="half"),
    _c("half_act_reversed", "single", "reversed", model="half"),
)
"""45 cases per seed: 12 no-effect (8 quarter-car chain/model-form, 2 below the relevance
threshold, 2 half car), 18 singles, 3 sensor, 6 pairs, 2 unexplained, 4 half-car effects."""
KINDS = ("none", "single", "pair", "sensor", "unexplained", "half")
"""Filters of ``--kinds`` (``half``: every half-car case)."""
QUARTER_CHANNELS = ("body_acc", "wheel_acc", "susp_defl")
HALF_CHANNELS = (
    "seat_acc_front",
    "seat_acc_rear",
    "wheel_acc_front",
    "wheel_acc_rear",
    "susp_defl_front",
    "susp_defl_rear",
)
MIN_LIFTOFF_SHARE = 0.002
"""Share of samples without contact below which a hidden lift-off is not in the expected answer."""
HALF_FIELDS = {
    "sprung_mass": ("body_mass", "pitch_inertia"),
    "unsprung_mass": ("front_unsprung_mass",),
    "spring_stiffness": ("front_spring_stiffness",),
    "damping": ("front_damping",),
    "tire_stiffness": ("front_tire_stiffness",),
}
"""Half-car field(s) reported by each parameter-error candidate (first: the value compared)."""


def _corner(parts: Parts, m_u: float, k: float, c: float, kt: float, static: float, weight: float) -> Corner:
    s = parts.scale
    c_true = c * s["damping"]
    sides = [
        KneeDamper(x[0] * c_true, x[1] * c_true, x[2], 0.02 if x[0] != x[1] else 0.0)
        if x
        else KneeDamper(c_true, c_true, 1.0)
        for x in (parts.rebound, parts.compression)
    ]
    strut = StrutLaw(
        k * s["spring_stiffness"],
        Damper(*sides),
        friction_law(parts, weight, c),
        stop_laws(parts, k * s["spring_stiffness"]),
        parts.position_damping * c,
    )
    tyre = Tyre(kt * s["tire_stiffness"], static, nonlinearity=parts.tyre_nonlinearity, liftoff=parts.liftoff)
    wn, zeta, delay, gain = parts.actuator
    mm = parts.mount[0] * m_u * s["unsprung_mass"] if parts.mount else 0.0
    return Corner(
        strut,
        tyre,
        m_u * s["unsprung_mass"],
        SecondOrderActuator(wn, zeta, delay, gain),
        mount_law(parts),
        mm,
    )


def build_truth(parts: Parts, nominal: Vehicle) -> QuarterTruth | HalfTruth:
    """The truth car of ``parts`` around ``nominal`` (quarter or half car)."""
    p, s = nominal.params, parts.scale
    if nominal.model == "quarter_car":
        ms, mu = p.sprung_mass * s["sprung_mass"], p.unsprung_mass * s["unsprung_mass"]
        w = (ms + mu) * G
        w_nominal = (p.sprung_mass + p.unsprung_mass) * G  # friction levels: fractions of the nominal load
        corner = _corner(
            parts, p.unsprung_mass, p.spring_stiffness, p.damping, p.tire_stiffness, w, w_nominal
        )
        app = None
        if parts.appendage:
            ma = parts.appendage[0] * ms
            om = 2 * math.pi * parts.appendage[1]
            app = (ma, ma * om**2, 2 * parts.appendage[2] * ma * om)
        return QuarterTruth(ms, corner, app)
    half = HalfTruth(
        p.body_mass * s["sprung_mass"],
        p.pitch_inertia * s["sprung_mass"],
        None,
        None,
        (p.front_seat_mass, p.rear_seat_mass),
        (p.front_seat_stiffness, p.rear_seat_stiffness),
        (p.front_seat_damping, p.rear_seat_damping),
        (p.cg_to_front_axle, p.cg_to_rear_axle, p.front_seat_offset, p.rear_seat_offset),
    )
    corners = []
    loads = half.axle_static_loads()
    # Friction levels are fractions of the nominal front wheel load on both axles (one level fitted).
    reference = _front_wheel_load(p)
    for end, strut_load in zip(("front", "rear"), loads):
        mu = getattr(p, f"{end}_unsprung_mass")
        static = strut_load + mu * s["unsprung_mass"] * G
        corners.append(
            _corner(
                parts,
                mu,
                getattr(p, f"{end}_spring_stiffness"),
                getattr(p, f"{end}_damping"),
                getattr(p, f"{end}_tire_stiffness"),
                static,
                reference,
            )
        )
    return HalfTruth(
        half.body_mass,
        half.pitch_inertia,
        corners[0],
        corners[1],
        *(getattr(half, f) for f in ("seat_mass", "seat_stiffness", "seat_damping", "geometry")),
    )


def simulate(truth, inputs: Inputs, log_rate: float, rate: float = INTERNAL_RATE) -> dict[str, np.ndarray]:
    """Internal-rate signals of ``truth`` under ``inputs``."""
    fn = simulate_quarter if isinstance(truth, QuarterTruth) else simulate_half
    return fn(truth, inputs.road_half(rate), inputs.command, 1.0 / log_rate, rate)


def axle_signals(sig: dict[str, np.ndarray], model: str) -> list[dict[str, np.ndarray]]:
    """Per-axle ``susp_defl``/``susp_vel``/``tire_total`` views of a simulation."""
    if model == "quarter":
        return [sig]
    return [{k: sig[f"{k}_{e}"] for k in ("susp_defl", "susp_vel", "tire_total")} for e in ("front", "rear")]


def nominal_values(nominal: Vehicle) -> tuple[dict[str, float], float]:
    """Quarter-car-named nominal values (front axle for the half car) and the static wheel load [N]."""
    p = nominal.params
    if nominal.model == "quarter_car":
        vals = {
            k: float(getattr(p, k))
            for k in ("sprung_mass", "unsprung_mass", "spring_stiffness", "damping", "tire_stiffness")
        }
        return vals, (p.sprung_mass + p.unsprung_mass) * G
    vals = {k: float(getattr(p, HALF_FIELDS[k][0])) for k in HALF_FIELDS}
    return vals, _front_wheel_load(p)


def _front_wheel_load(p) -> float:
    """Static front tyre load of the nominal half car [N]."""
    body = HalfTruth(
        p.body_mass,
        p.pitch_inertia,
        None,
        None,
        (p.front_seat_mass, p.rear_seat_mass),
        (1.0, 1.0),
        (1.0, 1.0),
        (p.cg_to_front_axle, p.cg_to_rear_axle, p.front_seat_offset, p.rear_seat_offset),
    )
    return body.axle_static_loads()[0] + p.front_unsprung_mass * G


def generate_case(
    spec: CaseSpec,
    nominal: Vehicle,
    seed: int,
    index: int,
    folder: Path,
    duration: float,
    log_rate: float,
    rate: float | None = None,
) -> dict[str, Any]:
    """Write ``fit.csv`` and ``holdout.csv`` of one case; returns the truth record (expected answer,
    the truth car itself under ``truth``...).

    ``rate``: internal rate [Hz] (default :func:`truth_rate` of the case's truth).
    """
    rng = np.random.default_rng([seed, index])
    model = spec.model
    vals, weight = nominal_values(nominal)
    wheelbase = nominal.params.wheelbase if model == "half" else 0.0
    speeds = (float(rng.uniform(*FIT_SPEEDS)), float(rng.uniform(*HOLDOUT_SPEEDS)))
    exc = [make_inputs(rng, model, v, duration, log_rate, 0.08 * weight, wheelbase) for v in speeds]
    parts = Parts()
    probe = (
        axle_signals(simulate(build_truth(parts, nominal), exc[0], log_rate), model)[0]
        if any(
            i in ("comp_stop_prog", "comp_stop_linear", "rebound_stop", "position_damping")
            for i in spec.ingredients
        )
        else {}
    )
    for ing in spec.ingredients:
        apply_ingredient(ing, parts, rng, probe, vals, weight)
    truth = build_truth(parts, nominal)
    rate = truth_rate(truth) if rate is None else rate
    chain = MeasurementChain(log_rate=log_rate, **parts.chain)
    channels = QUARTER_CHANNELS if model == "quarter" else HALF_CHANNELS
    paths, record = {}, {"speeds": list(speeds), "internal_rate": rate}
    for label, ex in zip(("fit", "holdout"), exc):
        sig = simulate(truth, ex, log_rate, rate)
        if label == "fit":
            expected, law = answer(parts, axle_signals(sig, model), vals, weight, 1.0 / rate)
        road = ex.road_half(rate)[::2]
        hold = np.repeat(ex.command, round(rate / log_rate), axis=0)[: road.shape[0]]
        if model == "quarter":
            ins = {"road": road, "force": hold}
        else:
            ins = {
                "road_front": road[:, 0],
                "road_rear": road[:, 1],
                "force_front": hold[:, 0],
                "force_rear": hold[:, 1],
            }
        t, cols, info = measure_signals(chain, rate, duration, {c: sig[c] for c in channels}, ins, rng)
        manifest = {
            "model": nominal.model,
            "parameters": {k: float(v) for k, v in vars(nominal.params).items()},
            "speed": ex.speed,
        }
        paths[label] = write_log(folder / f"{label}.csv", t, cols, manifest)
        totals = [a["tire_total"] for a in axle_signals(sig, model)]
        record[f"liftoff_share_{label}"] = float(np.mean([np.mean(x <= 0) for x in totals]))
        if label == "fit":
            for name in list(expected):  # sensor answers: the gain/offset the chain actually applied
                if name.startswith("sensor_gain."):
                    expected[name] = {"gain": info[name.split(".", 1)[1]]["gain"]}
                elif name.startswith("sensor_offset."):
                    ch = info[name.split(".", 1)[1]]
                    expected[name] = {"offset": ch["offset"] + ch["bias"]}
        else:
            record["true_noise"] = {
                c: info[c]["noise_rms"] / float(np.sqrt(np.mean(cols[c] ** 2))) for c in channels
            }
    if max(record["liftoff_share_fit"], record["liftoff_share_holdout"]) < MIN_LIFTOFF_SHARE:
        expected.pop("tire_liftoff", None)  # drawn, but the logs never show it: not observable
        law.pop("tire_liftoff", None)
    if model == "half":
        expected = {k: _half_params(k, v, nominal, vals) for k, v in expected.items()}
    record |= {
        "expected": expected,
        "law_matches": law,
        "unexplained": parts.unexplained,
        "paths": paths,
        "ingredients": list(spec.ingredients),
        "truth": truth,
    }
    return record


def _half_params(name: str, value: dict, nominal: Vehicle, vals: dict[str, float]) -> dict:
    """A parameter-error answer in the half car's fields (the diagnosis scales them together)."""
    base = name.removesuffix("_error")
    if not name.endswith("_error") or base not in HALF_FIELDS:
        return value
    scale = value[base] / vals[base]
    return {f: float(getattr(nominal.params, f)) * scale for f in HALF_FIELDS[base]}
