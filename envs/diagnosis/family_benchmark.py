"""Blind benchmark of the diagnosis on the independent truth family (``diagnose-benchmark``).

For each case of :data:`.family_cases.CASE_PLAN` and each seed: generate fit and holdout logs
(:func:`.family_cases.generate_case`), run :func:`.diagnose.diagnose_files` on the files, read
the same report the user gets (:func:`.report.build_report`) and score it against the case's
expected catalogue answer:

* **exact set**: the selected effect names equal the expected ones (strings: names the
  diagnosis cannot express yet simply never match); an ``unexplained`` case is right when the
  report's verdict class (:func:`verdict_class`) is ``"partly unexplained"`` or
  ``"unexplained"`` (a verdict without a class counts as missing);
* **parameters**: relative error of every expected parameter of every correctly named effect,
  within :data:`PARAM_TOLERANCE` where the truth's law is the catalogue's and
  :data:`EQUIVALENT_TOLERANCE` of the equivalent where it is not (an expected 0, e.g. no dead
  time, is met within :data:`ZERO_TOLERANCE` absolute);
* **gap**: holdout gap shrink >= :data:`SHRINK_TARGET`, or gap after <= :data:`FLOOR_MARGIN`
  x the true noise floor (the chain's added noise over the measured RMS, per channel, RMS-combined);
* seconds per diagnosis;
* optionally (``control=True``) the control check of :mod:`.control_check`: the
  env's LQR designed on the nominal and on the augmented model, predicted vs true closed-loop
  a_w and tyre load in the truth car (``result["control"]``).

Cases run serially or in a :class:`concurrent.futures.ProcessPoolExecutor`; each case draws
from its own seed, so the results do not depend on ``workers``. Finished cases are passed to
``on_case`` as they complete; :func:`run_family` skips cases already in ``done``.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np

from ..config import Vehicle
from .family_cases import CASE_PLAN, KINDS, CaseSpec, generate_case

SHRINK_TARGET = 0.70
FLOOR_MARGIN = 1.5
PARAM_TOLERANCE = 0.15
EQUIVALENT_TOLERANCE = 0.30
ZERO_TOLERANCE = {"delay": 0.002, "time_constant": 0.002}
"""Absolute tolerance [SI] where the expected value is 0."""
VERDICTS = ("no gap", "explained", "partly unexplained", "unexplained")
"""Verdict classes; an unexplainable case is right with either of the last two."""
NONE = "none"
UNEXPLAINED = "unexplained"


def select_cases(cases: str | None = None, kinds: Iterable[str] | None = None) -> list[tuple[int, CaseSpec]]:
    """``(plan index, spec)`` of the cases to run.

    ``cases``: ``None`` (all), ``"N"`` (the first N) or comma-separated case names or indices;
    ``kinds``: keep only these kinds (:data:`.family_cases.KINDS`; ``half`` = half-car cases).
    """
    plan = list(enumerate(CASE_PLAN))
    if cases:
        tokens = [c.strip() for c in cases.split(",") if c.strip()]
        names = {s.name: i for i, s in plan}
        if len(tokens) == 1 and tokens[0].isdigit():
            plan = plan[: int(tokens[0])]
        else:
            picked = []
            for tok in tokens:
                i = int(tok) if tok.isdigit() else names.get(tok)
                if i is None or not 0 <= i < len(CASE_PLAN):
                    raise ValueError(
                        f"unknown case {tok!r}; valid: indices 0-{len(CASE_PLAN) - 1} or {', '.join(names)}"
                    )
                picked.append((i, CASE_PLAN[i]))
            plan = picked
    if kinds:
        kinds = set(kinds)
        bad = sorted(kinds - set(KINDS))
        if bad:
            raise ValueError(f"unknown kind(s) {bad}; valid: {', '.join(KINDS)}")
        plan = [(i, s) for i, s in plan if s.kind in kinds or ("half" in kinds and s.model == "half")]
    return plan


def _flat(params: dict[str, Any], prefix: str = "") -> dict[str, float]:
    out = {}
    for k, v in params.items():
        if isinstance(v, dict):
            out |= _flat(v, f"{prefix}{k}.")
        elif isinstance(v, int | float):
            out[f"{prefix}{k}"] = float(v)
    return out


def parameter_scores(
    expected: dict[str, dict], law: dict[str, bool], selected: dict[str, dict]
) -> dict[str, dict[str, dict[str, float | bool]]]:
    """``{effect: {parameter: {error, tolerance, ok}}}`` for every expected effect that was selected."""
    out = {}
    for name, true in expected.items():
        if name not in selected:
            continue
        fitted, tol = _flat(selected[name]), PARAM_TOLERANCE if law.get(name) else EQUIVALENT_TOLERANCE
        scores = {}
        for k, v in _flat(true).items():
            if k not in fitted:
                scores[k] = {"error": None, "tolerance": tol, "ok": False}
            elif v == 0:
                err = abs(fitted[k])
                scores[k] = {
                    "error": err,
                    "tolerance": ZERO_TOLERANCE.get(k.rsplit(".", 1)[-1], 0.0),
                    "absolute": True,
                    "ok": err <= ZERO_TOLERANCE.get(k.rsplit(".", 1)[-1], 0.0),
                }
            else:
                err = abs(fitted[k] - v) / abs(v)
                scores[k] = {"error": err, "tolerance": tol, "ok": err <= tol}
        out[name] = scores
    return out


def verdict_class(report: dict[str, Any]) -> str | None:
    """The report's verdict class (:data:`VERDICTS`), else None (missing).

    Read from ``verdict`` when it is a class, else from ``outcome``, else from a ``verdict``
    sentence that starts with a class and a colon (``"partly unexplained: gap ..."``).
    """
    for key in ("verdict", "outcome"):
        if report.get(key) in VERDICTS:
            return report[key]
    text = report.get("verdict")
    head = text.split(":", 1)[0].strip() if isinstance(text, str) and ":" in text else None
    return head if head in VERDICTS else None


def run_case(
    seed: int,
    index: int,
    nominals: dict[str, Vehicle],
    duration: float,
    log_rate: float,
    work: str,
    candidates: tuple[str, ...] | None = None,
    keep: bool = False,
    control: bool = False,
    fit_workers: int = 1,
) -> dict[str, Any]:
    """Generate, diagnose and score case ``index`` of :data:`CASE_PLAN` for ``seed``.

    ``control``: add the control check (:func:`control_entry`) under ``"control"``;
    ``fit_workers``: processes of the diagnosis itself (:mod:`.parallel`).
    """
    from .diagnose import DiagnosisSettings, diagnose_files
    from .report import build_report

    spec = CASE_PLAN[index]
    nominal = nominals[spec.model]
    folder = Path(work) / f"seed{seed}" / f"{index:02d}_{spec.name.replace('+', '_')}"
    t0 = time.perf_counter()
    truth = generate_case(spec, nominal, seed, index, folder, duration, log_rate)
    t_gen = time.perf_counter() - t0
    try:
        t0 = time.perf_counter()
        diag = diagnose_files(
            [truth["paths"]["fit"]],
            [truth["paths"]["holdout"]],
            DiagnosisSettings(candidates=candidates, workers=fit_workers),
            progress=False,
        )
        seconds = time.perf_counter() - t0
        report = build_report(diag)
    finally:
        if not keep:
            shutil.rmtree(folder, ignore_errors=True)
    selected = {s["effect"]: s["parameters"] for s in report["selected"]}
    expected, law = truth["expected"], truth["law_matches"]
    verdict = verdict_class(report)
    unexplained = bool(truth["unexplained"])
    correct = verdict in VERDICTS[2:] if unexplained else set(selected) == set(expected)
    true_floor = float(np.sqrt(np.mean(np.square(list(truth["true_noise"].values())))))
    before, after = report["gap_before"]["overall"], report["gap_after"]["overall"]
    shrink = (before - after) / before if before else 0.0
    params = parameter_scores(expected, law, selected) if correct and not unexplained else {}
    result = {
        "seed": seed,
        "case": index,
        "name": spec.name,
        "kind": spec.kind,
        "model": spec.model,
        "ingredients": truth["ingredients"],
        "expected": expected,
        "law_matches": law,
        "expected_set": [UNEXPLAINED] if unexplained else sorted(expected),
        "selected": sorted(selected),
        "selected_parameters": selected,
        "correct": bool(correct),
        "verdict": verdict,
        "verdict_text": report.get("verdict"),
        "gap_before": before,
        "gap_after": after,
        "noise_floor": report["noise_floor"]["overall"],
        "true_noise_floor": true_floor,
        "shrink": shrink,
        "gap_ok": bool(shrink >= SHRINK_TARGET or after <= FLOOR_MARGIN * true_floor),
        "parameters": params,
        "parameters_ok": all(p["ok"] for e in params.values() for p in e.values()) if params else None,
        "speeds": truth["speeds"],
        "liftoff_share": [truth["liftoff_share_fit"], truth["liftoff_share_holdout"]],
        "seconds": seconds,
        "generation_seconds": t_gen,
    }
    if control:
        result["control"] = control_entry(truth["truth"], nominal, diag.variant)
    return result


def control_entry(truth, nominal: Vehicle, variant) -> dict[str, Any] | None:
    """:func:`.control_check.control_check` of one case (``{"error": ...}`` when the check
    cannot run on the case)."""
    from .control_check import control_check

    try:
        return control_check(truth, nominal, variant)
    except ValueError as exc:
        return {"error": str(exc)}


def run_family(
    seeds: Iterable[int],
    plan: list[tuple[int, CaseSpec]],
    nominals: dict[str, Vehicle],
    duration: float = 40.0,
    log_rate: float = 200.0,
    workers: int = 1,
    candidates: tuple[str, ...] | None = None,
    keep_logs: Path | None = None,
    done: list[dict] | None = None,
    progress: bool = True,
    on_case: Callable[[list[dict]], None] | None = None,
    control: bool = False,
    fit_workers: int = 1,
) -> list[dict]:
    """Run every (seed, case) not already in ``done``; returns all results, sorted by seed and case.

    ``control``: every case gets the control check (:func:`control_entry`); a case of ``done``
    without one gets it from its regenerated truth and its ``selected_parameters``.
    """
    from tqdm.auto import tqdm

    results = list(done or [])
    finished = {(r["seed"], r["case"]) for r in results}
    todo = [(s, i) for s in seeds for i, _ in plan if (s, i) not in finished]
    work = Path(keep_logs) if keep_logs is not None else Path(tempfile.mkdtemp(prefix="family-benchmark-"))
    args = dict(
        nominals=nominals,
        duration=duration,
        log_rate=log_rate,
        work=str(work),
        candidates=candidates,
        keep=keep_logs is not None,
        control=control,
        fit_workers=fit_workers,
    )
    if control:
        from .control_check import check_result

        for r in results:
            if "control" not in r:
                try:
                    r["control"] = check_result(r, nominals[r["model"]], duration, log_rate)
                except ValueError as exc:
                    r["control"] = {"error": str(exc)}
    bar = tqdm(total=len(todo), desc="diagnose-benchmark", unit="case", disable=not progress)

    def add(result: dict) -> None:
        results.append(result)
        results.sort(key=lambda r: (r["seed"], r["case"]))
        bar.update(1)
        if on_case is not None:
            on_case(results)

    try:
        if workers <= 1:
            for s, i in todo:
                add(run_case(s, i, **args))
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(run_case, s, i, **args) for s, i in todo]
                for f in as_completed(futures):
                    add(f.result())
    finally:
        bar.close()
        if keep_logs is None:
            shutil.rmtree(work, ignore_errors=True)
    return results


def confusion(results: list[dict]) -> dict[str, dict[str, int]]:
    """Expected label (or ``none``/``unexplained``) against selected label (or ``none``)."""
    rows = sorted({h for r in results for h in (r["expected_set"] or [NONE])})
    cols = sorted({s for r in results for s in (r["selected"] or [NONE])} | set(rows) - {UNEXPLAINED})
    mat = {h: dict.fromkeys(cols, 0) for h in rows}
    for r in results:
        for h in r["expected_set"] or [NONE]:
            for s in r["selected"] or [NONE]:
                mat[h][s] += 1
    return mat


def summarize(results: list[dict]) -> dict[str, Any]:
    """Headline figures against the independent-family targets, overall and per seed."""

    def figures(rs: list[dict]) -> dict[str, Any]:
        none = [r for r in rs if not r["expected_set"]]
        scored = [p for r in rs for e in r["parameters"].values() for p in e.values()]
        errs = [p["error"] for p in scored if p["error"] is not None and not p.get("absolute")]
        effect = [r for r in rs if r["expected_set"]]
        return {
            "cases": len(rs),
            "exact_set_correct": sum(r["correct"] for r in rs),
            "exact_set_accuracy": sum(r["correct"] for r in rs) / len(rs) if rs else None,
            "none_cases": len(none),
            "none_cases_with_selection": sum(bool(r["selected"]) for r in none),
            "effect_cases": len(effect),
            "effect_cases_correct": sum(r["correct"] for r in effect),
            "gap_target_met": sum(r["gap_ok"] for r in effect if r["correct"]),
            "parameters_compared": len(scored),
            "parameters_within_tolerance": sum(p["ok"] for p in scored),
            "median_parameter_error": float(np.median(errs)) if errs else None,
            "max_parameter_error": float(np.max(errs)) if errs else None,
            "seconds_median": float(np.median([r["seconds"] for r in rs])) if rs else None,
            "seconds_max": float(np.max([r["seconds"] for r in rs])) if rs else None,
        }

    seeds = sorted({r["seed"] for r in results})
    return {
        **figures(results),
        "per_seed": {str(s): figures([r for r in results if r["seed"] == s]) for s in seeds},
    }
