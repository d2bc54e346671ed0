"""The stepwise selection's logic on a scripted attributor (holdout J per explanation, no physics).

The numbers are those of a digressive-damper case: the knee alone is the best first term; on
top of the knee held fixed, Coulomb friction patches the missing low-speed damping better than
the damping error can (it needs the knee to move), so greedy search takes knee + friction and
then the measurement-chain reading; the jointly fitted pair knee + damping is better than
knee + friction, and with the chain reading added it is the best explanation of all.
"""

from types import SimpleNamespace

from suspension_gym.envs.diagnosis.attribution import Scored, SelectionRules, Term
from suspension_gym.envs.diagnosis.candidates import Candidate, ParamSpec
from suspension_gym.envs.diagnosis.gap import gap_dict
from suspension_gym.envs.diagnosis.selection import select

NOISE = 0.0259
J_NOMINAL = 0.066
JOINT = {  # jointly fitted explanation -> holdout J
    ("knee",): 0.0106, ("friction",): 0.020, ("damping",): 0.030, ("chain",): 0.050,
    ("friction", "knee"): 0.003995, ("damping", "knee"): 0.003075, ("chain", "knee"): 0.0085,
    ("damping", "friction"): 0.012, ("chain", "friction"): 0.019, ("chain", "damping"): 0.029,
    ("chain", "friction", "knee"): 0.00185, ("chain", "damping", "knee"): 0.00090,
    ("damping", "friction", "knee"): 0.0030,
}
FIXED = {  # added on top of the earlier terms held at their values
    ("friction", "knee"): 0.0040, ("damping", "knee"): 0.0090, ("chain", "knee"): 0.0085,
}
SCREEN = {"friction": 0.008, "damping": 0.003, "chain": 0.0028}


def _cand(name, n=1):
    return Candidate(name, "effect", tuple(ParamSpec(f"p{i}", 0.1, 10.0, (1.0,)) for i in range(n)))


class ScriptedAttributor:
    def __init__(self):
        self.rules = SelectionRules()
        self.nominal = None
        self.pool = None

    def _scored(self, terms, j):
        return Scored(list(terms), j, j, gap_dict({"x": j ** 0.5}), gap_dict({"x": j ** 0.5}),
                      gap_dict({"x": max(NOISE, 0.9 * j ** 0.5)}))

    def fit(self, terms, grid_for=None, free=None, max_nfev=None, retries=1):
        key = tuple(sorted(t.name for t in terms))
        table = FIXED if free is not None and len(terms) > 1 else JOINT
        return self._scored(terms, table.get(key, JOINT.get(key, J_NOMINAL)))

    def fit_many(self, jobs, labels):
        return [self.fit(terms, **kw) for terms, kw in jobs]

    def screen(self, current, pool, by_name):
        return {n: SCREEN.get(n, 0.0) for n in pool}

    def compose(self, terms):
        linear = all(t.name in ("damping", "chain") for t in terms)
        return SimpleNamespace(vehicle=SimpleNamespace(build=lambda: SimpleNamespace(is_linear=linear)))

    def irrelevant(self, scored):
        return scored.irrelevant(self.nominal)

    def tick(self, label):
        pass


def test_the_best_pair_resumes_forward_and_replaces_a_worse_greedy_selection():
    cands = [_cand("knee", 2), _cand("friction"), _cand("damping"), _cand("chain", 0)]
    noise = gap_dict({"x": NOISE})
    _, selected, steps, _ = select(ScriptedAttributor(), cands, J_NOMINAL, noise)
    greedy = [s["explanation"] for s in steps if s["step"] == "add" and s["accepted"]]
    assert greedy[:2] == [["knee"], ["knee", "friction"]]  # what greedy search alone ends with
    assert set(selected.names) == {"knee", "damping", "chain"}
    assert selected.j_holdout == JOINT[("chain", "damping", "knee")]


def test_a_forward_step_refits_the_two_best_additions_jointly():
    # Held fixed on top of the knee, the damping error loses to friction; jointly it wins.
    att = ScriptedAttributor()
    att.rules = SelectionRules(max_effects=2)
    _, selected, steps, _ = select(att, [_cand("knee", 2), _cand("friction"), _cand("damping")],
                                   J_NOMINAL, gap_dict({"x": NOISE}))
    second = next(s for s in steps if s["step"] == "add" and len(s["explanation"]) == 2)
    assert set(second["explanation"]) == {"knee", "damping"} and second["accepted"]
    assert set(selected.names) == {"knee", "damping"}


def test_a_parameter_error_is_tried_with_the_earlier_terms_free():
    seen = []

    class Recording(ScriptedAttributor):
        def __init__(self):
            super().__init__()
            self.nominal = SimpleNamespace(params=SimpleNamespace(damping=1.0))

        def fit(self, terms, grid_for=None, free=None, max_nfev=None, retries=1):
            seen.append((tuple(t.name for t in terms), free))
            scored = super().fit(terms, grid_for, free, max_nfev, retries)
            # A parameter error fitted 40 % above nominal (a relevant change).
            moved = [Term(t.candidate, {"damping": 1.4} if t.candidate.kind == "parameter" else t.values)
                     for t in scored.terms]
            return Scored(moved, scored.j_fit, scored.j_holdout, scored.gap_holdout, scored.gap_fit,
                          scored.noise)

    spec = ParamSpec("damping", 0.2, 5.0, (1.0,))
    damping = Candidate("damping", "parameter", (spec,), fields=("damping",))
    att = Recording()
    att.rules = SelectionRules(max_effects=2)
    _, _, steps, _ = select(att, [_cand("knee", 2), _cand("friction"), damping], J_NOMINAL,
                                   gap_dict({"x": NOISE}))
    tried = {}
    for names, free in seen:  # the first fit of each pair is its forward trial
        tried.setdefault(names, free)
    assert tried[("knee", "damping")] is None and tried[("knee", "friction")] == {"friction"}
    second = next(s for s in steps if s["step"] == "add" and len(s["explanation"]) == 2)
    assert set(second["explanation"]) == {"knee", "damping"}


def test_a_chain_reading_is_tried_with_the_earlier_terms_free():
    # A lag fitted to logs whose command was anti-alias filtered bends its resonance to absorb
    # the filter; the sampled-inputs reading only helps once the lag may move back.
    seen = []

    class Recording(ScriptedAttributor):
        def fit(self, terms, grid_for=None, free=None, max_nfev=None, retries=1):
            seen.append((tuple(t.name for t in terms), free))
            return super().fit(terms, grid_for, free, max_nfev, retries)

    att = Recording()
    att.rules = SelectionRules(max_effects=3)
    chain = Candidate("chain", "chain")
    select(att, [_cand("knee", 2), _cand("friction"), _cand("damping"), chain], J_NOMINAL,
           gap_dict({"x": NOISE}))
    tried = {}
    for names, free in seen:
        tried.setdefault(names, free)
    assert tried[("knee", "chain")] is None and tried[("knee", "friction")] == {"friction"}


def test_a_candidate_that_cannot_be_fitted_loses_and_the_selection_goes_on():
    class Failing(ScriptedAttributor):
        def fit(self, terms, grid_for=None, free=None, max_nfev=None, retries=1):
            if any(t.name == "friction" for t in terms):
                return Scored.failure(terms, ["x"], "no start gave a finite replay")
            return super().fit(terms, grid_for, free, max_nfev, retries)

    cands = [_cand("knee", 2), _cand("friction"), _cand("damping"), _cand("chain", 0)]
    singles, selected, steps, _ = select(Failing(), cands, J_NOMINAL, gap_dict({"x": NOISE}))
    assert [s.names[0] for s in singles][-1] == "friction" and singles[-1].failed
    assert all(not s.failed for s in singles[:-1])
    assert "friction" not in selected.names
    assert set(selected.names) == {"knee", "damping", "chain"}
    assert all("friction" not in s.get("explanation", []) for s in steps)


def test_a_chain_reading_does_not_take_a_vehicle_effects_place():
    att = ScriptedAttributor()
    att.rules = SelectionRules(max_effects=2)
    cands = [_cand("knee", 2), _cand("friction"), _cand("damping"), Candidate("chain", "chain")]
    _, selected, _, _ = select(att, cands, J_NOMINAL, gap_dict({"x": NOISE}))
    assert set(selected.names) == {"knee", "damping", "chain"}


def test_the_screens_first_choice_is_refitted_jointly_wherever_it_ranks_held():
    # Friction under a damper fitted without it: poor while the damper is held, best once free.
    solo = {("a",): 0.0106, ("b",): 0.02, ("c",): 0.03, ("d",): 0.04}
    held = {("a", "b"): 0.0095, ("a", "c"): 0.0050, ("a", "d"): 0.0060}
    joint = {("a", "b"): 0.0010, ("a", "c"): 0.0045, ("a", "d"): 0.0055}

    class Interacting(ScriptedAttributor):
        def fit(self, terms, grid_for=None, free=None, max_nfev=None, retries=1):
            key = tuple(sorted(t.name for t in terms))
            table = held if free is not None and len(terms) > 1 else {**solo, **joint}
            return self._scored(terms, table.get(key, J_NOMINAL))

        def screen(self, current, pool, by_name):
            return {n: {"b": 0.008, "c": 0.003, "d": 0.0028}.get(n, 0.0) for n in pool}

    att = Interacting()
    att.rules = SelectionRules(max_effects=2)
    _, _, steps, _ = select(att, [_cand("a", 2), _cand("b"), _cand("c"), _cand("d")], J_NOMINAL,
                            gap_dict({"x": NOISE}))
    second = next(s for s in steps if s["step"] == "add" and len(s["explanation"]) == 2)
    assert set(second["explanation"]) == {"a", "b"} and second["accepted"]
    assert second["holdout_J"] == joint[("a", "b")]


def test_an_offset_within_an_asymmetric_dampers_mean_shift_is_its_model_form(tmp_path, nominal, make_pair):
    """An asymmetric damper pumps the mean deflection; a sensor offset of a tenth of that shift
    is what a real damper's other law leaves (model form), a large one is a sensor's own."""
    import numpy as np

    from suspension_gym.envs.diagnosis.attribution import Attributor
    from suspension_gym.envs.diagnosis.candidates import build_candidates
    from suspension_gym.envs.diagnosis.dataset import LogSet
    from suspension_gym.envs.diagnosis.diagnose import load_logs

    asym = {"rebound_damping": 4200.0, "compression_damping": 1300.0}
    fit, hold = load_logs(*[[p] for p in make_pair(tmp_path, nominal, {"damper_asymmetry": asym}, seed=5,
                                                   duration=6.0)])
    channels = fit[0].channels
    att = Attributor(nominal, LogSet(fit, channels), LogSet(hold, channels))
    cands, _ = build_candidates(nominal, np.zeros(8), True, channels=dict(att.fit_set.scale))
    by = {c.name: c for c in cands}
    damper = Term(by["damper_asymmetry"], asym)
    shift = att._mean_shift([damper])["susp_defl"]
    # The independent truth (solve_ivp) shows the same pumping as the replay's law.
    logged = float(np.mean(np.concatenate(att.fit_set.measured["susp_defl"])))
    nominal_mean = logged - shift
    assert abs(shift) > 0.2 * att.fit_set.scale["susp_defl"] and abs(nominal_mean) < 0.2 * abs(shift)

    def offset(b):
        return Term(by["sensor_offset.susp_defl"], {"offset": b})

    def scored(terms):
        return Scored(terms, 0.0, 0.0, gap_dict({"x": 0.1}), gap_dict({"x": 0.1}), gap_dict({"x": 0.1}))

    small, large = 0.1 * shift, 0.6 * shift
    assert "model form" in att.irrelevant(scored([damper, offset(small)]))["sensor_offset.susp_defl"]
    assert att.irrelevant(scored([damper, offset(large)])) == {}
    assert att.irrelevant(scored([offset(small)])) == {}  # no effect shifts the mean: the sensor's
