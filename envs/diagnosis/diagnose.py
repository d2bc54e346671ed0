"""The diagnosis pipeline: read logs, replay, localise, attribute, assemble the report.

:func:`diagnose` does everything but writing; :func:`~.report.write_report` writes the
outputs. All logs are validated before any work starts, so a bad log costs nothing and
leaves nothing behind.
"""

from __future__ import annotations

import dataclasses
import os
import time
from dataclasses import dataclass, field

import numpy as np

from ..config import Vehicle
from .attribution import Attributor, Scored, SelectionRules
from .candidates import CANDIDATE_NAMES, SENSOR_KINDS, build_candidates, chain_candidates
from .dataset import LogSet
from .gap import gap_dict, noise_floor
from .localize import bands, regimes, windows
from .logs import MeasuredLog, check_compatible, read_log
from .parallel import FitPool
from .replay import Replay
from .selection import select
from .variant import Variant

UNIT_RATIO_LIMIT = 30.0
"""Measured-over-replayed RMS beyond which (or below its inverse) a channel's units are suspect."""


@dataclass(frozen=True)
class DiagnosisSettings:
    """Options of one diagnosis."""

    skip: float = 1.0
    """Seconds excluded at the start of every log (unknown initial state) [s]."""
    segment: float = 0.5
    """Kept length of a segmented nonlinear replay [s] (without numba; with it a nonlinear
    replay is one compiled pass over the whole log)."""
    warmup: float = 1.5
    """Lead-in of each segment [s] (the replay's cost is ``segment + warmup`` of simulation)."""
    candidates: tuple[str, ...] | None = None
    """Candidates to try (default: all that apply, the measurement chain's ``measurement_delay``
    and ``sampled_inputs`` included; a restricted list includes a chain candidate only when it
    names it)."""
    rules: SelectionRules = field(default_factory=SelectionRules)
    """Selection thresholds."""
    workers: int = 1
    """Processes for the independent fits (:mod:`.parallel`); the result does not depend on it."""

    def __post_init__(self) -> None:
        if not isinstance(self.workers, int) or self.workers < 1:
            raise ValueError(f"workers must be a positive integer, got {self.workers!r}")


@dataclass(frozen=True, eq=False)
class Diagnosis:
    """Everything a report needs."""

    nominal: Vehicle
    augmented: Vehicle
    """The vehicle with the selected effects and parameters (actuator dead time included)."""
    gain: float
    """Actuator command gain of the selected explanation (signed)."""
    variant: Variant
    """Everything the augmented replay runs: vehicle, actuator gain and delay, sensor maps."""
    fit: LogSet
    holdout: LogSet
    nominal_holdout: Replay
    augmented_holdout: Replay
    singles: list[Scored]
    selected: Scored | None
    steps: list[dict]
    skipped: dict[str, str]
    gap_before: dict
    gap_after: dict
    noise: dict
    localization: dict[str, list]
    """``{"bands", "regimes", "windows"}`` of :mod:`.localize` on the holdout logs."""
    seconds: float
    settings: DiagnosisSettings
    evaluations: int = 0
    """Replays run by the attribution."""
    chain: Scored | None = None
    """The measurement chain (output delay and anti-alias cut-off, sampled inputs) when the
    selection needs it; its holdout figures are those of the whole selected explanation."""


def load_logs(fit_paths: list[str | os.PathLike], holdout_paths: list[str | os.PathLike]
              ) -> tuple[list[MeasuredLog], list[MeasuredLog]]:
    """Read and cross-check every log (raises before any work if one is bad)."""
    if not fit_paths:
        raise ValueError("no fit logs given (--fit)")
    if not holdout_paths:
        raise ValueError("no holdout logs given (--holdout)")
    both = set(map(os.path.abspath, fit_paths)) & set(map(os.path.abspath, holdout_paths))
    if both:
        raise ValueError(f"{sorted(both)[0]}: a log cannot be both a fit and a holdout log")
    fit = [read_log(p) for p in fit_paths]
    hold = [read_log(p) for p in holdout_paths]
    check_compatible(fit + hold)
    return fit, hold


def _check_units(logset: LogSet, replay: Replay) -> None:
    for c in logset.channels:
        for i, log in enumerate(logset.logs):
            meas = logset.measured[c][i]
            pred = logset.predicted(replay, c)[i]
            rm, rp = float(np.sqrt(np.mean(meas ** 2))), float(np.sqrt(np.mean(pred ** 2)))
            if rp > 0 and not (1 / UNIT_RATIO_LIMIT < rm / rp < UNIT_RATIO_LIMIT):
                raise ValueError(f"{log.path}: column {c!r}: measured RMS {rm:.4g} is {rm / rp:.3g}x the "
                                 f"nominal model's ({rp:.4g}); wrong units or wrong vehicle?")


def diagnose(fit_logs: list[MeasuredLog], holdout_logs: list[MeasuredLog],
             settings: DiagnosisSettings | None = None, progress: bool = True) -> Diagnosis:
    """Replay, localise and attribute the gap between the logs and their nominal vehicle."""
    from tqdm.auto import tqdm

    settings = settings or DiagnosisSettings()
    t0 = time.perf_counter()
    nominal = fit_logs[0].vehicle
    channels = fit_logs[0].channels
    kw = dict(skip=settings.skip, segment=settings.segment, warmup=settings.warmup)
    fit, hold = LogSet(fit_logs, channels, **kw), LogSet(holdout_logs, channels, **kw)
    nom_fit = fit.predict(nominal, mode="sequential")
    nom_hold = hold.predict(nominal, mode="sequential")
    _check_units(fit, nom_fit)
    _check_units(hold, nom_hold)
    gap_before = hold.gap(nom_hold)
    noise = noise_floor(hold.residuals(nom_hold), hold.measured)
    j0 = gap_before["overall"] ** 2
    defl_name = "susp_defl" if "susp_defl" in nom_fit.names else "susp_defl_front"
    deflection = np.concatenate(fit.predicted(nom_fit, defl_name))
    has_force = all(log.has_force and np.any(log.force != 0) for log in fit_logs)
    dt = float(np.median([log.dt for log in fit_logs]))
    cands, skipped = build_candidates(nominal, deflection, has_force, channels=dict(fit.scale), dt=dt)
    chain = chain_candidates(dt)
    if settings.candidates is not None:
        wanted = set(settings.candidates)
        # "sensor_gain" / "sensor_offset" select that sensor candidate of every channel.
        chain_names = [c.name for c in chain]
        known = {c.name for c in cands} | set(skipped) | set(SENSOR_KINDS) | set(chain_names)
        unknown = sorted(wanted - known)
        if unknown:
            raise ValueError(f"unknown candidate(s) {unknown}; valid: "
                             f"{', '.join([*CANDIDATE_NAMES, *SENSOR_KINDS, *chain_names])}")
        cands = [c for c in cands if c.name in wanted or c.name.split(".", 1)[0] in wanted]
        chain = [c for c in chain if c.name in wanted]
    with tqdm(total=None, desc="diagnose", unit="fit", disable=not progress, leave=False) as bar:
        attributor = Attributor(nominal, fit, hold, settings.rules, progress=bar)
        pool = [*cands, *chain]
        if settings.workers > 1:
            with FitPool(attributor, settings.workers) as attributor.pool:
                singles, selected, steps, noise = select(attributor, pool, j0, noise)
            attributor.pool = None
        else:
            singles, selected, steps, noise = select(attributor, pool, j0, noise)
    skipped.update({s.names[0]: f"fit failed: {s.failed}" for s in singles if s.failed})
    singles = [s for s in singles if not s.failed]
    chain = None
    if selected is not None and any(t.candidate.kind == "chain" for t in selected.terms):
        # The measurement chain competes with the vehicle candidates in the selection (a delay
        # can mimic a mass or damping error and the reverse), but it is the data's property:
        # it sits under the vehicle explanation and is reported apart.
        attributor.base = [t for t in selected.terms if t.candidate.kind == "chain"]
        chain = dataclasses.replace(selected, terms=attributor.base)
        vehicle_terms = [t for t in selected.terms if t.candidate.kind != "chain"]
        selected = dataclasses.replace(selected, terms=vehicle_terms) if vehicle_terms else None
    variant = attributor.compose(selected.terms if selected is not None else [])
    if selected is None and chain is None:
        aug_hold, gap_after = nom_hold, gap_before
    else:
        aug_hold = hold.predict_variant(variant, mode="sequential")
        gap_after = hold.gap(aug_hold)
        # The selected model's residual bounds the sensor noise too (usually the tightest).
        final = noise_floor(hold.residuals(aug_hold), hold.measured)["channels"]
        noise = gap_dict({c: min(v, final[c]) for c, v in noise["channels"].items()})
    localization = {"bands": bands(hold, nom_hold, aug_hold), "regimes": regimes(hold, nom_hold, aug_hold),
                    "windows": windows(hold, nom_hold, aug_hold)}
    return Diagnosis(
        nominal=nominal, augmented=variant.augmented_vehicle(), gain=variant.gain, variant=variant,
        fit=fit, holdout=hold,
        nominal_holdout=nom_hold, augmented_holdout=aug_hold, singles=singles, selected=selected,
        steps=steps, skipped=skipped, gap_before=gap_before, gap_after=gap_after, noise=noise, chain=chain,
        localization=localization, seconds=time.perf_counter() - t0, settings=settings,
        evaluations=attributor.evaluations,
    )


def diagnose_files(fit_paths, holdout_paths, settings: DiagnosisSettings | None = None,
                   progress: bool = True) -> Diagnosis:
    """:func:`diagnose` on log files (all validated first)."""
    fit, hold = load_logs(fit_paths, holdout_paths)
    return diagnose(fit, hold, settings, progress)
