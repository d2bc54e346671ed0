"""Stepwise selection of the explanation, judged on the holdout gap ``J`` against the noise ``Jn``.

``J`` is the mean squared channel NRMSE on the holdout logs, ``Jn`` the same measure for sensor
noise alone (:mod:`.gap`). A change is accepted only when the holdout improves by more than
:meth:`SelectionRules.threshold`: a share of the gap above noise, a share of ``Jn`` plus a
penalty per fitted parameter, and at least 1 % of ``J``.

1. **Alone:** every candidate is fitted on the fit logs and scored on the holdout logs.
2. **Forward:** the first term is the best solo candidate; later ones are ranked by a score
   test on the current fit residual (a dominant first effect distorts the other solo fits),
   the best few fitted on top of the current terms (a parameter error jointly with them), the
   best two of those refitted jointly and the better joint fit taken.
3. **Backward:** a term whose removal (the rest refitted) the test does not reject is dropped,
   so an early partial explanation is not kept once the true ones are in.
4. **Pairs:** if a gap above noise remains, greedy search may have been misled by a first
   step that mimics two effects at once (a tyre-stiffness error looks like heavier sprung and
   unsprung masses). Every pair of candidates with linear dynamics is then fitted jointly,
   which is cheap (exact replays); forward and backward steps resume from the best pair, and
   the result replaces the greedy selection if it explains the holdout better (each parameter
   penalised).

Stops once ``J <= (1 + gap_margin) Jn``: what is left is noise.
"""

from __future__ import annotations

import itertools

from .attribution import Attributor, Scored, Term
from .candidates import Candidate, conflicts
from .gap import gap_dict


def _penalised(s: Scored, attributor: Attributor, j_noise: float) -> float:
    return s.j_holdout + attributor.rules.param_penalty * j_noise * s.n_params


def _effects(s: Scored) -> int:
    """Vehicle effects of an explanation: a measurement-chain reading is the data's, not one."""
    return sum(t.candidate.kind != "chain" for t in s.terms)


def _forward(att: Attributor, singles: list[Scored], current: Scored | None, j_nominal: float,
             j_noise: float, steps: list[dict]) -> Scored | None:
    rules = att.rules
    by_name = {s.names[0]: s for s in singles}
    j_cur = j_nominal if current is None else current.j_holdout
    while rules.gap_left(j_cur, j_noise):
        chosen = () if current is None else current.names
        full = current is not None and _effects(current) >= rules.max_effects
        pool = [s.names[0] for s in singles
                if s.names[0] not in chosen and not any(conflicts(s.names[0], c) for c in chosen)
                and not (full and s.terms[0].candidate.kind != "chain")]
        if not pool:
            break
        if current is None:
            trials = [by_name[n] for n in pool
                      if by_name[n].j_holdout < j_nominal and not att.irrelevant(by_name[n])]
        else:
            scores = att.screen(current, pool, by_name)
            steps.append({"step": "screen", "explanation": list(chosen), "scores": scores})
            top = max(scores.values(), default=0.0)
            ranked = [n for n in sorted(scores, key=lambda n: -scores[n])
                      if scores[n] > rules.screen_fraction * top][:rules.top_k]
            # A parameter error moves the operating point of every term fitted so far (a damping
            # change under a damper knee), and a measurement-chain reading changes the inputs and
            # outputs every term was fitted to (a lag's resonance absorbs the missing anti-alias
            # filter of the logged command): both are tried with those terms free, an effect on
            # top of them.
            def free(n: str) -> set[str] | None:
                return None if by_name[n].terms[0].candidate.kind in ("parameter", "chain") else {n}

            jobs = [([*current.terms, Term(by_name[n].terms[0].candidate, dict(by_name[n].terms[0].values))],
                     {"grid_for": n, "free": free(n), "max_nfev": rules.joint_nfev}) for n in ranked]
            trials = [t for t in att.fit_many(jobs, [f"{'+'.join(chosen)}+{n}" for n in ranked])
                      if not t.failed]
        if not trials:
            break
        best = min(trials, key=lambda s: _penalised(s, att, j_noise))
        if current is not None:
            order = sorted(trials, key=lambda s: _penalised(s, att, j_noise))[:rules.joint_top]
            # The screen's favourite is refitted jointly too: an effect that biases the terms
            # before it (friction under a damper fitted without it) scores poorly while they are
            # held, and only a joint fit shows what it explains.
            lead = next((t for t in trials if t.names[-1] == ranked[0]), None)
            if lead is not None and all(lead is not t for t in order):
                order.append(lead)
            joints = att.fit_many([(s.terms, {"max_nfev": rules.joint_nfev}) for s in order],
                                  [f"joint {'+'.join(s.names)}" for s in order])
            refits = [j if j.j_fit <= s.j_fit else s for s, j in zip(order, joints)]
            best = min(refits, key=lambda s: _penalised(s, att, j_noise))
        added = best.n_params - (current.n_params if current else 0)
        need = rules.threshold(j_cur, j_noise, added)
        gain = j_cur - best.j_holdout
        why = att.irrelevant(best).get(best.names[-1])
        accepted = gain > need and why is None
        steps.append({"step": "add", "candidate": best.names[-1], "explanation": list(best.names),
                      "holdout_J": best.j_holdout, "improvement": gain, "required": need,
                      "accepted": bool(accepted), **({"reason": why} if why else {})})
        if not accepted:
            break
        current, j_cur = best, best.j_holdout
    return current


def _backward(att: Attributor, singles: list[Scored], current: Scored, j_noise: float,
              steps: list[dict]) -> Scored:
    by_name = {s.names[0]: s for s in singles}
    changed = True
    while changed and len(current.terms) > 1:
        stale = att.irrelevant(current)
        if stale:
            name = next(iter(stale))
            rest = [u for u in current.terms if u.name != name]
            att.tick(f"without {name}")
            reduced = (by_name[rest[0].name] if len(rest) == 1
                       else att.fit(rest, max_nfev=att.rules.joint_nfev))
            if reduced.failed:
                break
            steps.append({"step": "remove", "candidate": name, "explanation": list(reduced.names),
                          "holdout_J": reduced.j_holdout, "improvement": None, "required": None,
                          "accepted": True, "reason": stale[name]})
            current = reduced
            continue
        changed = False
        for t in current.terms:
            rest = [u for u in current.terms if u is not t]
            if len(rest) == 1:
                reduced = by_name[rest[0].name]  # the other term alone: already fitted
            else:
                att.tick(f"without {t.name}")
                reduced = att.fit(rest, max_nfev=att.rules.joint_nfev)
                if reduced.failed:
                    continue  # no model without this term: it stays
            need = att.rules.threshold(reduced.j_holdout, j_noise, t.candidate.n_params)
            loss = reduced.j_holdout - current.j_holdout
            keep = loss > need
            steps.append({"step": "remove", "candidate": t.name, "explanation": list(reduced.names),
                          "holdout_J": reduced.j_holdout, "improvement": loss, "required": need,
                          "accepted": bool(not keep)})
            if not keep:
                current, changed = reduced, True
                break
    return current


def _linear(att: Attributor, cand: Candidate) -> bool:
    return att.compose([Term(cand, cand.starts()[0])]).vehicle.build().is_linear


def _pair_pool(att: Attributor, singles: list[Scored], j_nominal: float) -> list[tuple[Scored, Scored]]:
    """Pairs fitted jointly: every pair of linear candidates (exact replays, cheap) and every
    pair among the best :attr:`SelectionRules.pair_pool` solo candidates that improve on the
    nominal model, nonlinear ones included (asymmetry + friction, lag + gain, stop + lift-off
    bias each other's solo fits)."""
    linear = [s for s in singles if _linear(att, s.terms[0].candidate)]
    top = [s for s in singles if s.j_holdout < j_nominal][:att.rules.pair_pool]
    pairs, seen = [], set()
    for a, b in [*itertools.combinations(linear, 2), *itertools.combinations(top, 2)]:
        key = frozenset((a.names[0], b.names[0]))
        if key not in seen and not conflicts(a.names[0], b.names[0]):
            seen.add(key)
            pairs.append((a, b))
    return pairs


def _best_pair(att: Attributor, singles: list[Scored], j_nominal: float, j_noise: float,
               steps: list[dict]) -> Scored | None:
    """The best jointly fitted pair whose members are both needed and relevant."""
    best = None
    pool = _pair_pool(att, singles, j_nominal)
    jobs = [([Term(a.terms[0].candidate, dict(a.terms[0].values)),
              Term(b.terms[0].candidate, dict(b.terms[0].values))], {"max_nfev": att.rules.joint_nfev})
            for a, b in pool]
    fitted = att.fit_many(jobs, [f"pair {a.names[0]}+{b.names[0]}" for a, b in pool])
    for (a, b), pair in zip(pool, fitted):
        # Each member must be needed: the pair must beat either member alone by the threshold.
        needed = all(alone.j_holdout - pair.j_holdout > att.rules.threshold(alone.j_holdout, j_noise, k)
                     for alone, k in ((a, b.n_params), (b, a.n_params))) and not att.irrelevant(pair)
        if needed and (best is None or _penalised(pair, att, j_noise) < _penalised(best, att, j_noise)):
            best = pair
    if best is not None:
        steps.append({"step": "pair", "candidate": "+".join(best.names), "explanation": list(best.names),
                      "holdout_J": best.j_holdout, "improvement": None, "required": None, "accepted": True})
    return best


def select(att: Attributor, candidates: list[Candidate], j_nominal: float, noise: dict
           ) -> tuple[list[Scored], Scored | None, list[dict], dict]:
    """Fit every candidate alone, then select (see module docstring).

    ``noise`` is the noise floor estimated from the nominal residual; every candidate's holdout
    residual gives another upper bound, and the smallest per channel is used. Returns (every
    candidate alone, best holdout first, those that could not be fitted last with ``failed`` set;
    the selected explanation or ``None``; the selection steps; the noise floor).
    """
    rules = att.rules
    singles = att.fit_many([([Term(cand, dict(cand.starts()[0]))], {"grid_for": cand.name})
                            for cand in candidates], [cand.name for cand in candidates])
    singles.sort(key=lambda s: s.j_holdout)
    everything, singles = singles, [s for s in singles if not s.failed]
    noise = gap_dict({c: min([v, *(s.noise["channels"][c] for s in singles)])
                      for c, v in noise["channels"].items()})
    j_noise = noise["overall"] ** 2
    steps: list[dict] = []
    current = _forward(att, singles, None, j_nominal, j_noise, steps)
    if current is not None and len(current.terms) > 1:
        current = _backward(att, singles, current, j_noise, steps)
    j_cur = j_nominal if current is None else current.j_holdout
    if rules.gap_left(j_cur, j_noise) and rules.max_effects >= 2:
        pair = _best_pair(att, singles, j_nominal, j_noise, steps)
        # The pair competes after its own forward and backward steps: the greedy selection may
        # hold a third term (a measurement-chain reading) the pair has not had the chance to take.
        alt = None
        if pair is not None:
            alt = _forward(att, singles, pair, j_nominal, j_noise, steps)
            alt = _backward(att, singles, alt, j_noise, steps)
        if alt is not None and (current is None
                                or _penalised(alt, att, j_noise) < _penalised(current, att, j_noise)):
            current = alt
            steps.append({"step": "pair", "candidate": None, "explanation": list(current.names),
                          "holdout_J": current.j_holdout, "improvement": None, "required": None,
                          "accepted": True})
        else:
            kept = list(current.names) if current else []
            steps.append({"step": "pair", "candidate": None, "explanation": kept, "holdout_J": j_cur,
                          "improvement": None, "required": None, "accepted": False})
    return everything, current, steps, noise
