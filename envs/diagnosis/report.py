"""The diagnosis report: ``report.json``, ``report.md``, plots and ``augmented.yaml``.

Every file is written atomically (temp + rename), and only after the whole diagnosis has
succeeded, so a failed run leaves no partial report.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path
from typing import Any

from ..io import write_json_atomic, write_text_atomic
from .attribution import Scored
from .diagnose import Diagnosis
from .gap import shrink

REPORT_VERSION = 2
UNEXPLAINED_FACTOR = 1.5
"""A holdout gap left above this multiple of the noise floor is "partly unexplained"."""


def _params(scored: Scored, diag: Diagnosis) -> list[dict[str, Any]]:
    irrelevant = scored.irrelevant(diag.nominal)
    out = []
    for t in scored.terms:
        entry = {"effect": t.name, "kind": t.candidate.kind,
                 "parameters": t.candidate.report(t.values, diag.nominal),
                 "units": {s.name: s.unit for s in t.candidate.specs},
                 "intervals_95": {k: list(v) for k, v in scored.intervals.get(t.name, {}).items()},
                 "at_bound": scored.at_bound.get(t.name, {}),
                 "bounds_widened": scored.widened.get(t.name, {})}
        if t.name in irrelevant:
            entry["nominal_within_tolerance"] = irrelevant[t.name]
        out.append(entry)
    return out


def build_report(diag: Diagnosis) -> dict[str, Any]:
    """The JSON report: gaps, noise floor, measurement chain, candidates, selection, outcome, context."""
    rules = diag.settings.rules
    j0, jn = diag.gap_before["overall"] ** 2, diag.noise["overall"] ** 2
    candidates = []
    for s in diag.singles:
        term = _params(s, diag)[0]
        improvement = j0 - s.j_holdout
        candidates.append({
            **term, "kind": s.terms[0].candidate.kind, "n_parameters": s.n_params,
            "gap_after": s.gap_holdout, "fit_gap": s.gap_fit,
            "shrink": shrink(diag.gap_before["overall"], s.gap_holdout["overall"]),
            "supported": bool(rules.gap_left(j0, jn) and improvement > rules.threshold(j0, jn, s.n_params)
                              and "nominal_within_tolerance" not in term),
        })
    selected = _params(diag.selected, diag) if diag.selected is not None else []
    significant = rules.gap_left(j0, jn)
    outcome = _outcome(diag, significant)
    flags = [f"{e['effect']}.{k} ended on its {side} bound"
             for e in selected for k, side in e["at_bound"].items()]
    return {
        "version": REPORT_VERSION,
        "vehicle": {"model": diag.nominal.model, "name": diag.nominal.name,
                    "parameters": dataclasses.asdict(diag.nominal.params),
                    "known_effects": diag.nominal.effects.to_mapping()},
        "logs": {"fit": [log.path for log in diag.fit.logs],
                 "holdout": [log.path for log in diag.holdout.logs]},
        "channels": list(diag.fit.channels),
        "settings": {"skip_s": diag.settings.skip, "segment_s": diag.settings.segment,
                     "warmup_s": diag.settings.warmup, "rules": dict(vars(rules))},
        "gap_before": diag.gap_before,
        "noise_floor": diag.noise,
        "gap_significant": bool(significant),
        "outcome": outcome,
        "verdict": _verdict(diag, outcome),
        "unexplained": _rest(diag) if outcome in ("partly unexplained", "unexplained") else None,
        "flags": flags,
        "measurement_chain": _chain(diag),
        "localization": diag.localization,
        "candidates": candidates,
        "skipped_candidates": [{"effect": k, "reason": v} for k, v in diag.skipped.items()],
        "selection_steps": diag.steps,
        "selected": selected,
        "gap_after": diag.gap_after,
        "shrink": shrink(diag.gap_before["overall"], diag.gap_after["overall"]),
        "fit_gap_after": diag.selected.gap_fit if diag.selected is not None else None,
        "augmented": {"path": "augmented.yaml", "actuator_gain": diag.gain,
                      "actuator_delay_s": diag.variant.delay,
                      "sensors": [{"channel": c, "gain": g, "offset": b} for c, g, b in diag.variant.sensors],
                      "note": _gain_note(diag.gain, diag.variant.sensors)},
        "timing_s": diag.seconds,
        "replays": diag.evaluations,
    }


def _gain_note(gain: float, sensors=()) -> str:
    notes = []
    if gain != 1.0:
        what = "reversed and scaled" if gain < 0 else "scaled"
        notes.append(f"the actuator command is {what}: multiply commands by {gain:.4g} (the vehicle "
                     f"config has no actuator-gain field, so augmented.yaml cannot carry it)")
    for c, g, b in sensors:
        notes.append(f"sensor {c!r} reads {g:.4g} x the quantity {'+' if b >= 0 else '-'} {abs(b):.4g}: "
                     f"correct the measurement, not the vehicle")
    return "; ".join(notes)


def _chain(diag: Diagnosis) -> dict[str, Any] | None:
    if diag.chain is None:
        return None
    names = [t.name for t in diag.chain.terms]
    t = next((t for t in diag.chain.terms if t.candidate.specs), None)
    ci = diag.chain.intervals.get(t.name, {}) if t is not None else {}
    cutoff = diag.variant.output_cutoff
    notes = []
    if t is not None:
        notes.append("every measured output lags the model by this delay (anti-alias filter group delay "
                     "or a clock offset) and passes a 4th-order Butterworth low-pass at the cut-off")
    if diag.variant.sampled_inputs:
        notes.append("the logged road and force are measured through the data acquisition like the "
                     "outputs (filtered, sampled), not a held command: replayed from their band-limited "
                     "reconstruction")
    alone = next((c.gap_holdout for c in diag.singles if c.names == tuple(names)), None)
    return {"terms": names,
            "output_delay_s": diag.variant.output_delay,
            "anti_alias_cutoff_hz": cutoff if math.isfinite(cutoff) else None,
            "interval_95": list(ci.get("delay", (None, None))),
            "cutoff_interval_95": list(ci.get("cutoff", (None, None))),
            "sampled_inputs": bool(diag.variant.sampled_inputs),
            "gap_with_chain_only": alone,
            "note": "; ".join(notes) + "; a property of the data acquisition, not of the vehicle"}


def _outcome(diag: Diagnosis, significant: bool) -> str:
    """``no gap``, ``explained``, ``partly unexplained`` or ``unexplained``.

    ``no gap`` also when the measurement chain alone brings the gap to the noise floor: the
    vehicle then matches its nominal model.
    """
    if not significant:
        return "no gap"
    if diag.selected is None and diag.chain is None:
        return "unexplained"
    if diag.gap_after["overall"] > UNEXPLAINED_FACTOR * diag.noise["overall"]:
        return "partly unexplained"
    return "explained" if diag.selected is not None else "no gap"


def _verdict(diag: Diagnosis, outcome: str) -> str:
    b, n, a = diag.gap_before["overall"], diag.noise["overall"], diag.gap_after["overall"]
    chain = ""
    if diag.chain is not None:
        parts = [*(["anti-alias filter and delay"] if diag.variant.output_delay > 0
                    or math.isfinite(diag.variant.output_cutoff) else []),
                 *(["sampled inputs"] if diag.variant.sampled_inputs else [])]
        chain = f"the measurement chain ({' and '.join(parts) or 'as logged'})"
    if outcome == "no gap":
        if chain:
            return f"no gap: the holdout NRMSE {b:.3g} falls to {a:.3g} (noise floor {n:.3g}) with {chain}"
        return f"no gap: the holdout NRMSE {b:.3g} is at the sensor-noise floor {n:.3g}"
    if outcome == "unexplained":
        return (f"unexplained: gap {b:.3g} (noise floor {n:.3g}) that no candidate explains on the holdout "
                f"data; the model lacks something outside the catalogue")
    names = " + ".join([*([chain] if chain else []), *(diag.selected.names if diag.selected else ())])
    if outcome == "partly unexplained":
        return (f"partly unexplained: gap {b:.3g} -> {a:.3g} with {names}, still "
                f"{a / n:.2g}x the noise floor {n:.3g}; see 'unexplained' for where the rest lies")
    return f"explained: gap {b:.3g} -> {a:.3g} (noise floor {n:.3g}) by {names}"


def _rest(diag: Diagnosis, n: int = 3) -> dict[str, Any]:
    """Where the gap left after the selected explanation lies: bands, regimes, windows."""
    loc = diag.localization
    rows = [(v["gap_after"] or 0.0, b["center_hz"], c)
            for b in loc["bands"] for c, v in b["channels"].items()]
    rows.sort(reverse=True)
    regs = sorted(loc["regimes"], key=lambda r: -r["gap_after"]["overall"])
    wins = sorted(loc["windows"], key=lambda w: -w["gap_after"]["overall"])
    return {"bands": [{"center_hz": f, "channel": c, "gap_after": g} for g, f, c in rows[:n]],
            "regimes": [{"regime": r["regime"], "gap_after": r["gap_after"]["overall"]} for r in regs[:n]],
            "windows": [{"log": w["log"], "start": w["start"], "end": w["end"],
                         "gap_after": w["gap_after"]["overall"]} for w in wins[:n]],
            "channels": diag.gap_after["channels"]}


def _fmt(x: Any) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.4g}"
    if isinstance(x, dict):
        return ", ".join(f"{k}={_fmt(v)}" for k, v in x.items())
    return str(x)


def markdown(report: dict[str, Any]) -> str:
    """Human-readable report (links the PNG plots written beside it)."""
    chans = report["channels"]
    lines = ["# Sim-to-real gap diagnosis", "",
             f"**Verdict:** {report['verdict']}", "",
             f"Vehicle `{report['vehicle']['name']}` ({report['vehicle']['model']}); "
             f"fit logs: {', '.join(map(str, report['logs']['fit']))}; "
             f"holdout logs: {', '.join(map(str, report['logs']['holdout']))}.", "",
             "## Gap on the holdout logs (NRMSE)", "",
             "| channel | before | noise floor | after |", "|---|---|---|---|"]
    before, floor, after = report["gap_before"], report["noise_floor"], report["gap_after"]
    for c in chans:
        lines.append(f"| {c} | {_fmt(before['channels'][c])} | {_fmt(floor['channels'][c])} | "
                     f"{_fmt(after['channels'][c])} |")
    lines += [f"| **overall** | {_fmt(before['overall'])} | {_fmt(floor['overall'])} "
              f"| {_fmt(after['overall'])} |", "",
              f"Shrink: {100 * report['shrink']:.1f} %.", ""]
    chain = report["measurement_chain"]
    if chain and (chain["output_delay_s"] > 0 or chain["anti_alias_cutoff_hz"] is not None):
        lo, hi = chain["interval_95"]
        lines += [f"Measurement chain: outputs lag the model by {1e3 * chain['output_delay_s']:.3g} ms "
                  f"(95 % interval {_fmt(lo)} to {_fmt(hi)} s) behind an anti-alias low-pass at "
                  f"{_fmt(chain['anti_alias_cutoff_hz'])} Hz, modelled under every explanation.", ""]
    if chain and chain["sampled_inputs"]:
        lines += ["Measurement chain: the logged road and force are measured like the outputs (filtered "
                  "and sampled), not a held command; replayed from their band-limited reconstruction "
                  "under every explanation.", ""]
    lines += ["## Selected explanation", ""]
    if report["selected"]:
        for s in report["selected"]:
            ci = ", ".join(f"{k} [{_fmt(lo)}, {_fmt(hi)}]" for k, (lo, hi) in s["intervals_95"].items())
            extra = f" (95 % intervals: {ci})" if ci else ""
            lines.append(f"- `{s['effect']}`: {_fmt(s['parameters'])}{extra}")
    else:
        lines.append("- none")
    for flag in report["flags"]:
        lines.append(f"- **flag:** {flag} (widened once and refitted; the range may still be too narrow)")
    rest = report["unexplained"]
    if rest:
        lines += ["", "Where the unexplained rest lies: bands "
                  + ", ".join(f"{b['center_hz']:.3g} Hz ({b['channel']}, gap {b['gap_after']:.3g})"
                              for b in rest["bands"])
                  + "; regimes " + ", ".join(f"{r['regime']} ({r['gap_after']:.3g})" for r in rest["regimes"])
                  + "; windows "
                  + ", ".join(f"{w['log']} {w['start']:.1f}-{w['end']:.1f} s" for w in rest["windows"])
                  + "."]
    if report["augmented"]["note"]:
        lines += ["", f"Note: {report['augmented']['note']}."]
    lines += ["", "Augmented vehicle: `augmented.yaml` (load with `load_vehicle`).", "",
              "## Candidates alone (fitted on the fit logs, scored on the holdout logs)", "",
              "| candidate | parameters | holdout gap | shrink | supported |", "|---|---|---|---|---|"]
    for c in report["candidates"]:
        support = "yes" if c["supported"] else ("no: " + c["nominal_within_tolerance"]
                                                 if "nominal_within_tolerance" in c else "no")
        lines.append(f"| {c['effect']} | {_fmt(c['parameters'])} | {_fmt(c['gap_after']['overall'])} | "
                     f"{100 * c['shrink']:.1f} % | {support} |")
    for s in report["skipped_candidates"]:
        lines.append(f"| {s['effect']} | skipped: {s['reason']} | - | - | - |")
    lines += ["", "## Selection steps", "",
              "| step | candidate | explanation | holdout J | change | required | accepted |",
              "|---|---|---|---|---|---|---|"]
    for st in report["selection_steps"]:
        if st["step"] == "screen":
            best = sorted(st["scores"].items(), key=lambda kv: -kv[1])[:3]
            ranked = ", ".join(f"{k} ({v:.3g})" for k, v in best)
            lines.append(f"| screen | {ranked} | {' + '.join(st['explanation'])} | - | - | - | - |")
            continue
        expl = " + ".join(st["explanation"]) or "nominal"
        lines.append(f"| {st['step']} | {_fmt(st['candidate'])} | {expl} | "
                     f"{_fmt(st['holdout_J'])} | {_fmt(st['improvement'])} | {_fmt(st['required'])} | "
                     f"{'yes' if st['accepted'] else 'no'} |")
    loc = report["localization"]
    lines += ["", "## Where the gap lies", "", "### Frequency bands (largest residual share first)", "",
              "![per-band gap](bands.png)", "",
              "| band [Hz] | channel | gap before | gap after | residual share | road FRF ratio "
              "| coherence |",
              "|---|---|---|---|---|---|---|"]
    rows = [(b, c, v) for b in loc["bands"] for c, v in b["channels"].items()]
    rows.sort(key=lambda r: -r[2]["residual_share"])
    for b, c, v in rows[:10]:
        lines.append(f"| {b['center_hz']:.3g} | {c} | {_fmt(v['gap'])} | {_fmt(v['gap_after'])} | "
                     f"{100 * v['residual_share']:.1f} % | {_fmt(v.get('road_frf_ratio'))} | "
                     f"{_fmt(v.get('road_coherence'))} |")
    lines += ["", "### Operating regimes", "", "![per-regime gap](regimes.png)", "",
              "| regime | definition | time share | gap before | gap after | concentration |",
              "|---|---|---|---|---|---|"]
    for r in loc["regimes"]:
        lines.append(f"| {r['regime']} | {r['definition']} | {100 * r['fraction']:.1f} % | "
                     f"{_fmt(r['gap']['overall'])} | {_fmt(r['gap_after']['overall'])} | "
                     f"{_fmt(r['concentration'])} |")
    lines += ["", "### Worst time windows", "", "![worst windows](windows.png)", "",
              "| log | start [s] | end [s] | gap before | gap after | residual share |",
              "|---|---|---|---|---|---|"]
    for w in loc["windows"]:
        lines.append(f"| {w['log']} | {w['start']:.2f} | {w['end']:.2f} | {_fmt(w['gap']['overall'])} | "
                     f"{_fmt(w['gap_after']['overall'])} | {100 * w['share']:.1f} % |")
    lines += ["", f"Diagnosis time: {report['timing_s']:.1f} s ({report['replays']} replays).", ""]
    return "\n".join(lines)


def write_report(diag: Diagnosis, out_dir: str | os.PathLike) -> dict[str, Path]:
    """Write ``report.json``, ``report.md``, the PNG plots and ``augmented.yaml`` into ``out_dir``."""
    from .plots import plot_bands, plot_regimes, plot_windows

    out = Path(out_dir)
    report = build_report(diag)
    paths = {"bands": plot_bands(report, out / "bands.png"),
             "regimes": plot_regimes(report, out / "regimes.png"),
             "windows": plot_windows(diag, report, out / "windows.png")}
    described = diag.augmented.replace(
        name=f"{diag.nominal.name}_augmented",
        description=(f"{diag.nominal.name} with the explanation selected by suspension-gym diagnose "
                     f"({', '.join(diag.selected.names) if diag.selected else 'none'}). "
                     + _gain_note(diag.gain, diag.variant.sensors)).strip(),
        source="suspension-gym diagnose: " + ", ".join(map(str, report["logs"]["holdout"])))
    paths["augmented"] = described.save(out / "augmented.yaml")
    paths["markdown"] = write_text_atomic(out / "report.md", markdown(report))
    paths["json"] = write_json_atomic(out / "report.json", report)
    return paths


def summary_gap(gap: dict) -> str:
    """One-line form of a gap dict."""
    return ", ".join([f"overall {gap['overall']:.4g}", *(f"{k} {v:.4g}" for k, v in gap["channels"].items())])
