"""Attribution: fit candidate explanations on the fit logs, judge them on the holdout logs.

A fit minimises the mean squared channel NRMSE on the fit logs (each channel normalised by
its RMS, so no unit dominates) with :func:`scipy.optimize.least_squares` in log-parameter
space within the candidate's bounds, after a coarse grid of starts (bump-stop clearance,
friction level, lag time constant and mount are multimodal). The holdout logs never enter a
fit; they only score it.

The stepwise selection built on these fits is in :mod:`.selection`; its thresholds are the
:class:`SelectionRules` here.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from ..config import Vehicle
from .candidates import Candidate
from .dataset import LogSet
from .gap import noise_floor
from .relevance import offset_confounded
from .replay import rk4_step
from .uncertainty import intervals
from .variant import Variant

PENALTY_J = 100.0
"""Objective returned for parameter values the model rejects or that diverge."""


class NoValidStart(ValueError):
    """Every start of a fit gave an invalid or diverging replay."""


@dataclass(frozen=True)
class SelectionRules:
    """Thresholds of the stepwise selection (all relative to the noise floor ``Jn``)."""

    excess_fraction: float = 0.05
    """Share of the gap above noise a new candidate must remove."""
    noise_fraction: float = 0.05
    """Improvement required in units of the noise floor ``Jn``."""
    param_penalty: float = 0.02
    """Extra improvement required per fitted parameter, in units of ``Jn``."""
    min_relative: float = 0.01
    """Improvement required as a fraction of the current ``J`` (guards ``Jn`` near 0)."""
    gap_margin: float = 0.10
    """``J <= (1 + gap_margin) Jn`` counts as no gap left."""
    max_effects: int = 3
    """Most vehicle effects selected together (measurement-chain readings come on top)."""
    top_k: int = 4
    """Candidates tried on top of a selection."""
    screen_fraction: float = 0.05
    """Candidates whose score test is below this fraction of the best one are not fitted."""
    max_nfev: int = 25
    """Function evaluations of one local fit (Jacobian evaluations excluded)."""
    joint_nfev: int = 12
    """Function evaluations of a joint refit that starts near its optimum."""
    joint_top: int = 2
    """Best additions of a forward step refitted jointly before one is chosen: fitted alone on
    top of fixed terms, a candidate that needs the earlier terms to move (a low-speed damping
    under a damper knee) loses to one that patches them (friction). The screen's first choice is
    refitted jointly as well, wherever it ranks held."""
    pair_pool: int = 4
    """Best solo candidates whose pairs (nonlinear ones included) are fitted jointly."""

    def threshold(self, j_cur: float, j_noise: float, k: int) -> float:
        """Holdout improvement a candidate with ``k`` parameters must exceed."""
        return max(self.excess_fraction * max(j_cur - j_noise, 0.0) + (self.noise_fraction
                   + self.param_penalty * k) * j_noise, self.min_relative * j_cur)

    def gap_left(self, j_cur: float, j_noise: float) -> bool:
        return j_cur > (1.0 + self.gap_margin) * j_noise


@dataclass(frozen=True)
class Term:
    """A candidate with parameter values."""

    candidate: Candidate
    values: dict[str, float] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.candidate.name


@dataclass(frozen=True)
class Scored:
    """An explanation (list of terms) with its fit and holdout gaps."""

    terms: list[Term]
    j_fit: float
    j_holdout: float
    gap_holdout: dict
    gap_fit: dict
    noise: dict
    """Noise floor estimated from this explanation's holdout residual (an upper bound)."""
    evaluations: int = 0

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.terms)

    @property
    def n_params(self) -> int:
        return sum(t.candidate.n_params for t in self.terms)

    intervals: dict = field(default_factory=dict)
    """Term name -> parameter -> 95 % confidence interval (window-clustered sandwich)."""
    at_bound: dict = field(default_factory=dict)
    """Term name -> parameter -> ``"lower"``/``"upper"``: fits that ended on a bound even after
    widening it."""
    widened: dict = field(default_factory=dict)
    """Term name -> parameter -> the bounds after widening, where a fit was retried."""
    failed: str = ""
    """Why no fit exists (no start gave a finite replay); such an explanation scores ``inf``
    and is never selected."""

    @classmethod
    def failure(cls, terms: list[Term], channels: list[str], reason: str) -> Scored:
        """An explanation that could not be fitted: every gap infinite, ``failed`` = ``reason``."""
        gap = {"overall": math.inf, "channels": {c: math.inf for c in channels}}
        return cls(list(terms), math.inf, math.inf, gap, gap, gap, failed=reason)

    def irrelevant(self, nominal: Vehicle) -> dict[str, str]:
        """Terms whose values are a practical no-change, with the reason."""
        out = {}
        for t in self.terms:
            why = t.candidate.irrelevance(t.values, nominal, self.intervals.get(t.name))
            if why is not None:
                out[t.name] = why
        return out


class Attributor:
    """Fits and scores explanations of the gap between ``nominal`` and the logs."""

    def __init__(self, nominal: Vehicle, fit: LogSet, holdout: LogSet, rules: SelectionRules | None = None,
                 progress: Any = None) -> None:
        self.nominal = nominal
        self.fit_set = fit
        self.holdout = holdout
        self.rules = rules or SelectionRules()
        self.progress = progress
        self.evaluations = 0
        self.base: list[Term] = []
        """Terms applied under every explanation and not fitted by it: the measurement chain
        (:func:`.candidates.measurement_candidate`) once the selection has chosen it."""
        self.pool: Any = None
        """A :class:`.parallel.FitPool` for the independent fits, or ``None`` (serial)."""
        self._nominal_means: dict[str, float] | None = None

    def __getstate__(self) -> dict:
        # A worker's copy fits serially and has no progress bar of its own.
        return {**self.__dict__, "progress": None, "pool": None}

    # --- building blocks -------------------------------------------------------------
    def compose(self, terms: list[Term]) -> Variant:
        variant = Variant(self.nominal)
        names = {t.name for t in terms}
        for t in [*(b for b in self.base if b.name not in names), *terms]:
            variant = t.candidate.apply(variant, t.values, self.nominal)
        return variant

    def _step(self, terms: list[Term]) -> float | None:
        stiff = [Term(t.candidate, t.candidate.stiff_values(t.values)) for t in terms]
        try:
            vehicle = self.compose(stiff).vehicle
        except ValueError:
            vehicle = self.compose(terms).vehicle
        if vehicle.build().is_linear:
            return None
        return rk4_step(vehicle)

    def _objective(self, terms: list[Term], logset: LogSet, max_step: float | None) -> np.ndarray | None:
        self.evaluations += 1
        try:
            variant = self.compose(terms)
            # A trial far outside the step the RK4 was sized for may diverge; that is caught
            # below (non-finite residual -> penalty), so numpy's overflow warnings are noise.
            with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
                replay = logset.predict_variant(variant, max_step=max_step)
        except ValueError:
            return None
        r = logset.objective(replay)
        return r if np.all(np.isfinite(r)) and float(r @ r) < PENALTY_J else None

    def score_holdout(self, terms: list[Term], max_step: float | None = None) -> tuple[float, dict, dict]:
        """Holdout ``J``, gap and residual noise estimate of an explanation."""
        replay = self.holdout.predict_variant(self.compose(terms), max_step=max_step)
        gap = self.holdout.gap(replay)
        return gap["overall"] ** 2, gap, noise_floor(self.holdout.residuals(replay), self.holdout.measured)

    # --- fitting -----------------------------------------------------------------------
    def fit(self, terms: list[Term], grid_for: str | None = None, free: set[str] | None = None,
            max_nfev: int | None = None, retries: int = 1) -> Scored:
        """Fit the parameters of ``terms`` on the fit logs, then score on the holdout logs.

        ``grid_for`` names a term whose coarse grid is tried as extra starts (besides the
        current values); ``free`` names the terms whose parameters are fitted (default all;
        the others keep their values). A fitted value that ends on a bound is refitted with that
        bound widened (``retries`` times at most); what stays on a bound is in ``at_bound``.
        """
        start_evals = self.evaluations
        try:
            scored = self._fit_once(terms, grid_for, free, max_nfev)
        except NoValidStart as err:
            # One trial diverging everywhere (a law at the edge of its range) must not end the
            # diagnosis: the trial loses, the others go on.
            return dataclasses.replace(Scored.failure(terms, list(self.fit_set.channels), str(err)),
                                       evaluations=self.evaluations - start_evals)
        widened: dict[str, dict[str, list[float]]] = {}
        for _ in range(retries):
            hits = _bound_hits(scored, free)
            if not hits:
                break
            new_terms = []
            for t in scored.terms:
                cand = t.candidate
                for pname, side in hits.get(t.name, {}).items():
                    spec = next(sp for sp in cand.specs if sp.name == pname).widened(side)
                    cand = cand.with_spec(spec)
                    widened.setdefault(t.name, {})[pname] = [spec.lower, spec.upper]
                new_terms.append(Term(cand, dict(t.values)))
            scored = self._fit_once(new_terms, None, free, max_nfev)
        return dataclasses.replace(scored, at_bound=_bound_hits(scored, free), widened=widened,
                                   evaluations=self.evaluations - start_evals)

    def _fit_once(self, terms: list[Term], grid_for: str | None, free: set[str] | None,
                  max_nfev: int | None) -> Scored:
        max_nfev = self.rules.max_nfev if max_nfev is None else max_nfev
        terms = [Term(t.candidate, dict(t.values)) for t in terms]
        specs = [(i, s) for i, t in enumerate(terms) for s in t.candidate.specs
                 if free is None or t.name in free]

        def unpack(theta: np.ndarray) -> list[Term]:
            values = [dict(t.values) for t in terms]
            for (i, s), th in zip(specs, theta):
                values[i][s.name] = s.from_fit(th)
            return [Term(t.candidate, v) for t, v in zip(terms, values)]

        starts = [terms]
        if grid_for is not None:
            k = next(i for i, t in enumerate(terms) if t.name == grid_for)
            grid = [g for g in terms[k].candidate.starts() if g != terms[k].values]
            starts += [[*terms[:k], Term(terms[k].candidate, {**terms[k].values, **g}), *terms[k + 1:]]
                       for g in grid]
        best, best_j, n_res = None, math.inf, None
        for st in starts:
            r = self._objective(st, self.fit_set, self._step(st))
            if r is not None:
                n_res = r.size
                if float(r @ r) < best_j:
                    best, best_j = st, float(r @ r)
        if best is None:
            raise NoValidStart(f"no start gave a finite replay for {' + '.join(t.name for t in terms)}")
        # RK4 step sized once at the best start: a fixed integration error keeps the
        # objective smooth for the finite-difference Jacobian.
        max_step = self._step(best)
        theta0 = np.array([s.to_fit(best[i].values[s.name]) for i, s in specs])
        best_theta = theta0
        ci: dict[str, dict[str, tuple[float, float]]] = {}
        if specs:
            lo = np.array([s.to_fit(s.lower) for _, s in specs])
            hi = np.array([s.to_fit(s.upper) for _, s in specs])
            terms = best

            def fun(theta: np.ndarray) -> np.ndarray:
                r = self._objective(unpack(theta), self.fit_set, max_step)
                return np.full(n_res, math.sqrt(PENALTY_J / n_res)) if r is None else r

            sol = least_squares(fun, np.clip(theta0, lo + 1e-9, hi - 1e-9), bounds=(lo, hi), method="trf",
                                diff_step=1e-3, x_scale=1.0, xtol=1e-4, ftol=1e-6, gtol=1e-10,
                                max_nfev=max_nfev)
            if 2 * sol.cost < best_j:
                best_theta, best_j = sol.x, 2 * float(sol.cost)
            fitted = unpack(best_theta)
            ci = intervals(sol.jac, sol.fun, self.fit_set.window_ids, specs, sol.x,
                           [terms[i].name for i, _ in specs])
        else:
            fitted = best
        variant = self.compose(fitted)
        gap_fit = self.fit_set.gap(self.fit_set.predict_variant(variant, max_step=max_step))
        j_hold, gap_hold, noise = self.score_holdout(fitted, max_step)
        return Scored(fitted, gap_fit["overall"] ** 2, j_hold, gap_hold, gap_fit, noise, 0, intervals=ci)

    def fit_many(self, jobs: list[tuple[list[Term], dict]], labels: list[str]) -> list[Scored]:
        """:meth:`fit` of every ``(terms, keyword arguments)`` job, in order, in the pool's
        workers when there is one (the same results: fits are deterministic)."""
        if self.pool is None or len(jobs) < 2:
            out = []
            for (terms, kwargs), label in zip(jobs, labels):
                self.tick(label)
                out.append(self.fit(terms, **kwargs))
            return out
        out = list(self.pool.fits(jobs, done=lambda i: self.tick(labels[i])))
        self.evaluations += sum(s.evaluations for s in out)
        return out

    # --- selection helpers -------------------------------------------------------------
    def screen(self, current: Scored, pool: list[str], by_name: dict[str, Scored]) -> dict[str, float]:
        """How much of the current fit ``J`` each candidate of ``pool`` could remove.

        Score test: with ``r`` the current residual and ``d`` the change of the replay when the
        candidate is added (at its solo-fit values; parameter errors and gain at +10 %, their
        local sensitivity), the best rescaling of ``d`` removes ``(r.d)^2 / (d.d)`` of ``r.r``.
        One replay per candidate instead of a fit.
        """
        base = self._objective(current.terms, self.fit_set, self._step(current.terms))
        trials = []
        for n in pool:
            solo = by_name[n].terms[0]
            values = dict(solo.values)
            if solo.candidate.kind in ("parameter", "gain"):
                values = {s.name: 1.1 * s.grid[0] for s in solo.candidate.specs}
            trials.append([*current.terms, Term(solo.candidate, values)])
        if self.pool is not None and len(trials) > 1:
            replays = self.pool.objectives(trials)
            self.evaluations += len(trials)
        else:
            replays = [self._objective(terms, self.fit_set, self._step(terms)) for terms in trials]
        scores = {}
        for n, r in zip(pool, replays):
            if base is None or r is None:
                scores[n] = 0.0
                continue
            d = r - base
            dd = float(d @ d)
            scores[n] = float(base @ d) ** 2 / dd if dd > 0 else 0.0
        return scores

    def irrelevant(self, scored: Scored) -> dict[str, str]:
        """:meth:`Scored.irrelevant`, plus every sensor offset within the tolerance of the mean
        shift that the explanation's vehicle effects give its channel
        (:func:`.relevance.offset_confounded`)."""
        out = scored.irrelevant(self.nominal)
        offsets = [t for t in scored.terms if t.name.startswith("sensor_offset.") and t.name not in out]
        effects = [t for t in scored.terms if t.candidate.kind not in ("sensor", "chain")]
        if offsets and effects:
            shift = self._mean_shift(effects)
            for t in offsets:
                why = offset_confounded(t.values["offset"], shift[t.name.split(".", 1)[1]])
                if why is not None:
                    out[t.name] = why
        return out

    def _mean_shift(self, terms: list[Term]) -> dict[str, float]:
        """Change of every channel's mean replay on the fit logs that ``terms`` make."""
        def means(ts: list[Term]) -> dict[str, float]:
            with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
                replay = self.fit_set.predict_variant(self.compose(ts), max_step=self._step(ts))
            return {c: float(np.mean(np.concatenate(self.fit_set.predicted(replay, c))))
                    for c in self.fit_set.channels}

        if self._nominal_means is None:
            self._nominal_means = means([])
        return {c: m - self._nominal_means[c] for c, m in means(terms).items()}

    def tick(self, label: str) -> None:
        """Advance the progress bar by one fit, labelled."""
        if self.progress is not None:
            self.progress.set_postfix_str(label, refresh=False)
            self.progress.update(1)


def _bound_hits(scored: Scored, free: set[str] | None) -> dict[str, dict[str, str]]:
    """Term -> parameter -> side, for fitted values on a (widenable) bound."""
    hits: dict[str, dict[str, str]] = {}
    for t in scored.terms:
        if free is not None and t.name not in free:
            continue
        for s in t.candidate.specs:
            side = s.at_bound(t.values[s.name])
            if side is not None:
                hits.setdefault(t.name, {})[s.name] = side
    return hits
