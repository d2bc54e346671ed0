"""Blind benchmark of the diagnosis on synthetic logs with withheld effects.

Each case hides nothing, one or two of the candidates (:data:`.synthetic.HIDDEN_NAMES`) with
random parameters, simulates the truth car with the independent integrator of :mod:`.truth`,
adds sensor noise, writes one fit and one holdout log (different roads and speeds, see
:mod:`.synthetic`) whose manifests name only the nominal vehicle, and runs the diagnosis on
the files. The labels are compared afterwards.

Plan of ``n`` cases: no effect, every candidate alone, no effect again, then random
compatible pairs, repeated with new draws when ``n`` is larger.
"""

from __future__ import annotations

import itertools
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..config import Vehicle
from .candidates import conflicts
from .diagnose import DiagnosisSettings, diagnose_files
from .gap import shrink
from .synthetic import (
    FIT_SPEEDS,
    HIDDEN_NAMES,
    HOLDOUT_SPEEDS,
    draw_hidden,
    excitation,
    measure,
    static_weight,
    truth_car,
    write_case_log,
)
from .truth import TruthCar, simulate_truth

SHRINK_TARGET = 0.70
"""Holdout gap reduction a correct selection must reach (or reach the noise floor)."""
NOISE_MARGIN = 1.10
"""``gap_after <= NOISE_MARGIN * true noise floor`` counts as "down to the noise floor"."""
PARAM_TOLERANCE = 0.15
"""Relative parameter error counted as recovered."""
NONE = "none"


def case_plan(n: int, rng: np.random.Generator, names: tuple[str, ...] = HIDDEN_NAMES
              ) -> list[tuple[str, ...]]:
    """Hidden sets of ``n`` cases drawn from ``names`` (see module docstring)."""
    pairs = [p for p in itertools.combinations(names, 2) if not conflicts(*p)]
    plan: list[tuple[str, ...]] = []
    while len(plan) < n:
        order = [pairs[i] for i in rng.permutation(len(pairs))]
        plan += [(), *((h,) for h in names), (), *order]
    return plan[:n]


def _flat(params: dict[str, Any], prefix: str = "") -> dict[str, float]:
    out = {}
    for k, v in params.items():
        if isinstance(v, dict):
            out |= _flat(v, f"{prefix}{k}.")
        else:
            out[f"{prefix}{k}"] = float(v)
    return out


def parameter_errors(hidden: dict[str, dict], selected: dict[str, dict]) -> dict[str, dict[str, float]]:
    """Relative error of every true parameter of every correctly selected effect."""
    out = {}
    hidden = dict(hidden)
    if "bump_stop" in hidden and "rebound_stop" in selected:
        stop = hidden["bump_stop"]
        hidden["rebound_stop"] = {"clearance": stop.get("rebound_clearance", stop["clearance"]),
                                  "stiffness": stop.get("rebound_stiffness", stop["stiffness"])}
    for name, true in hidden.items():
        if name not in selected:
            continue
        fitted = _flat(selected[name])
        out[name] = {k: abs(fitted[k] - v) / abs(v) for k, v in _flat(true).items() if k in fitted and v != 0}
    return out


ENGAGED_SHARE = 0.005
"""A side of a hidden catalogue bump stop counts as present when the holdout deflection is past
its clearance in at least this share of samples (the diagnosis names each side separately)."""


def expected_names(hidden_names: tuple[str, ...], params: dict[str, dict], measured: dict[str, np.ndarray]
                   ) -> set[str]:
    """Candidate names a correct diagnosis selects for the hidden catalogue effects.

    The catalogue's ``bump_stop`` is two stops; the diagnosis names the compression side
    ``bump_stop`` and the rebound side ``rebound_stop``, each expected where the holdout log
    actually reaches it.
    """
    out = set(hidden_names)
    if "bump_stop" in out and "susp_defl" in measured:
        p, d = params["bump_stop"], measured["susp_defl"]
        out.discard("bump_stop")
        if np.mean(d < -p["clearance"]) >= ENGAGED_SHARE:
            out.add("bump_stop")
        if np.mean(d > p.get("rebound_clearance", p["clearance"])) >= ENGAGED_SHARE:
            out.add("rebound_stop")
    return out


def run_case(index: int, hidden_names: tuple[str, ...], nominal: Vehicle, seed: int, duration: float,
             dt: float, work: Path, progress: bool = False, candidates: tuple[str, ...] | None = None
             ) -> dict[str, Any]:
    """Generate, diagnose and score one case (``candidates``: restrict the diagnosis)."""
    rng = np.random.default_rng([seed, index])
    weight = static_weight(nominal)
    ex_fit = excitation(rng, duration, dt, float(rng.uniform(*FIT_SPEEDS)), weight)
    ex_hold = excitation(rng, duration, dt, float(rng.uniform(*HOLDOUT_SPEEDS)), weight)
    deflection = np.zeros(1)
    if "bump_stop" in hidden_names:
        nominal_run = simulate_truth(TruthCar(nominal.params), ex_fit.time, ex_fit.road, ex_fit.force)
        deflection = nominal_run["susp_defl"]
    hidden = [draw_hidden(n, nominal, rng, deflection) for n in hidden_names]
    car = truth_car(nominal, hidden)
    meas_fit, _ = measure(car, ex_fit, rng)
    meas_hold, noise_rms = measure(car, ex_hold, rng)
    folder = work / f"case_{index:03d}"
    fit_path = write_case_log(folder / "fit.csv", nominal, ex_fit, meas_fit)
    hold_path = write_case_log(folder / "holdout.csv", nominal, ex_hold, meas_hold)
    t0 = time.perf_counter()
    settings = DiagnosisSettings(candidates=candidates)
    diag = diagnose_files([fit_path], [hold_path], settings, progress=progress)
    seconds = time.perf_counter() - t0
    selected = ({t.name: t.candidate.report(t.values, nominal) for t in diag.selected.terms}
                if diag.selected is not None else {})
    true_params = {h.name: h.parameters for h in hidden}
    # True noise floor: each channel's noise RMS over the measured RMS (as the diagnosis defines it).
    true_noise = {c: e / float(np.sqrt(np.mean(meas_hold[c] ** 2))) for c, e in noise_rms.items()}
    true_floor = float(np.sqrt(np.mean(np.square(list(true_noise.values())))))
    before, after = diag.gap_before["overall"], diag.gap_after["overall"]
    expected = expected_names(hidden_names, true_params, meas_hold)
    correct = set(selected) == expected
    return {
        "case": index, "hidden": list(hidden_names), "hidden_parameters": true_params,
        "selected": sorted(selected), "selected_parameters": selected, "correct": bool(correct),
        "gap_before": diag.gap_before, "gap_after": diag.gap_after, "noise_floor": diag.noise,
        "true_noise_floor": true_floor, "shrink": shrink(before, after),
        "shrink_ok": bool(correct and (shrink(before, after) >= SHRINK_TARGET
                                       or after <= NOISE_MARGIN * true_floor)) if hidden_names else None,
        "parameter_errors": parameter_errors(true_params, selected) if correct else {},
        "speeds": [ex_fit.speed, ex_hold.speed], "seconds": seconds,
    }


def confusion_labels(results: list[dict]) -> list[str]:
    """``none``, every hideable candidate, then any other label a case selected (the rebound side
    of a stop, a damper knee, a sensor or chain candidate), in first-seen order."""
    labels = [NONE, *HIDDEN_NAMES]
    for r in results:
        labels += [s for s in r["selected"] if s not in labels]
    return labels


def confusion(results: list[dict]) -> dict[str, dict[str, int]]:
    """Label confusion counts: every hidden label (or ``none``) against every selected one (or ``none``)."""
    labels = confusion_labels(results)
    mat = {h: dict.fromkeys(labels, 0) for h in labels}
    for r in results:
        for h in r["hidden"] or [NONE]:
            for s in r["selected"] or [NONE]:
                mat[h][s] += 1
    return mat


def summarize(results: list[dict]) -> dict[str, Any]:
    """Headline figures: exact-set accuracy, no-effect selections, gap shrink, parameter errors, timing."""
    n = len(results)
    none_cases = [r for r in results if not r["hidden"]]
    effect_cases = [r for r in results if r["hidden"]]
    correct = [r for r in effect_cases if r["correct"]]
    errors = [e for r in correct for p in r["parameter_errors"].values() for e in p.values()]
    return {
        "cases": n,
        "exact_set_accuracy": sum(r["correct"] for r in results) / n if n else None,
        "none_cases": len(none_cases),
        "none_cases_with_selection": sum(bool(r["selected"]) for r in none_cases),
        "effect_cases": len(effect_cases),
        "effect_cases_correct": len(correct),
        "shrink_target_met": sum(bool(r["shrink_ok"]) for r in correct),
        "median_shrink_correct": float(np.median([r["shrink"] for r in correct])) if correct else None,
        "parameters_compared": len(errors),
        "parameters_within_15pct": sum(e <= PARAM_TOLERANCE for e in errors),
        "median_parameter_error": float(np.median(errors)) if errors else None,
        "max_parameter_error": float(np.max(errors)) if errors else None,
        "seconds_median": float(np.median([r["seconds"] for r in results])) if results else None,
        "seconds_max": float(np.max([r["seconds"] for r in results])) if results else None,
    }


def run_benchmark(n_cases: int, seed: int, nominal: Vehicle, duration: float = 40.0, dt: float = 0.005,
                  keep_logs: Path | None = None, progress: bool = True,
                  on_case: Callable[[list[dict]], None] | None = None,
                  candidates: tuple[str, ...] | None = None) -> tuple[list[dict], dict]:
    """Run ``n_cases`` blind cases; returns (per-case results, summary).

    ``candidates`` restricts both what is hidden and what the diagnosis tries (default all).

    ``on_case(results)`` is called after every case (the CLI rewrites its outputs, so a long
    run can be followed and an interrupted one keeps what it has).
    """
    from tqdm.auto import tqdm

    if nominal.model != "quarter_car" or nominal.effects.active:
        raise ValueError("the benchmark's truth simulator covers the plain quarter car only "
                         f"(got {nominal.model} with effects {list(nominal.effects.active)})")
    names = HIDDEN_NAMES if candidates is None else tuple(candidates)
    unknown = sorted(set(names) - set(HIDDEN_NAMES))
    if unknown:
        raise ValueError(f"unknown candidate(s) {unknown}; valid: {', '.join(HIDDEN_NAMES)}")
    plan = case_plan(n_cases, np.random.default_rng(seed), names)
    work = Path(keep_logs) if keep_logs is not None else Path(tempfile.mkdtemp(prefix="diagnose-benchmark-"))
    results = []
    try:
        for i, hidden in enumerate(tqdm(plan, desc="diagnose-benchmark", unit="case", disable=not progress)):
            results.append(run_case(i, hidden, nominal, seed, duration, dt, work, candidates=candidates))
            if on_case is not None:
                on_case(results)
    finally:
        if keep_logs is None:
            shutil.rmtree(work, ignore_errors=True)
    return results, summarize(results)
