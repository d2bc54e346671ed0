"""Truth-family benchmark: expected answers, case plan, scoring, determinism, harness end to end."""

import argparse
import json

import numpy as np
import pytest

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.diagnosis import benchmark_cli
from suspension_gym.envs.diagnosis import family_benchmark as fb
from suspension_gym.envs.diagnosis.family_cases import CASE_PLAN, KINDS, generate_case, nominal_values
from suspension_gym.envs.diagnosis.truth_cases import (
    CATALOGUE_RUBBER,
    Parts,
    answer,
    apply_ingredient,
    equivalent_alpha,
    equivalent_mount,
)
from suspension_gym.envs.diagnosis.truth_laws import MaxwellMount
from suspension_gym.envs.physics.params import ZenerMount

QUICK = ("damping_error", "tire_stiffness_error")


@pytest.fixture(scope="module")
def quarter():
    return load_vehicle("carsim_class_a_quarter_car")


def _motion(seed=0, n=20000):
    rng = np.random.default_rng(seed)
    return [
        {"susp_vel": rng.normal(0.0, 0.2, n), "susp_defl": rng.normal(0.0, 0.01, n), "tire_total": np.ones(n)}
    ]


def test_equivalents_reduce_to_the_catalogue_law(quarter):
    vals, weight = nominal_values(quarter)
    c = vals["damping"]
    parts = Parts(rebound=(2.0, 2.0, 1.0), compression=(0.5, 0.5, 1.0))
    expected, law = answer(parts, _motion(), vals, weight)
    assert expected == {
        "damper_asymmetry": {
            "rebound_damping": pytest.approx(2 * c),
            "compression_damping": pytest.approx(0.5 * c),
        }
    }
    assert law == {"damper_asymmetry": True}
    parts = Parts(stops=[("compression", 0.01, 5.0, 0.0)], friction=(0.04, 1.0, 0.02, 0.0))
    expected, law = answer(parts, _motion(), vals, weight)
    assert expected["bump_stop"] == {
        "clearance": 0.01,
        "stiffness": pytest.approx(5 * vals["spring_stiffness"]),
    }
    assert law["bump_stop"] and not law["coulomb_friction"]
    # Fs = Fc: the dry Stribeck law is a Coulomb law with a sharper sign; equivalent within 2 %.
    assert expected["coulomb_friction"]["friction_force"] == pytest.approx(0.04 * weight, rel=0.02)


def test_a_second_order_actuator_is_the_catalogue_lag_exactly(quarter):
    # wn^2 / (s^2 + 2 zeta wn s + wn^2) = 1 / (m tau^2 s^2 + tau s + 1):
    # tau = 2 zeta / wn, m = 1 / (4 zeta^2).
    vals, weight = nominal_values(quarter)
    parts = Parts()
    apply_ingredient("act2_delay", parts, np.random.default_rng(4), {}, vals, weight)
    wn, zeta, delay, _ = parts.actuator
    expected, law = answer(parts, _motion(), vals, weight)
    lag = expected["actuator_lag"]
    assert law["actuator_lag"] and lag["delay"] == delay > 0
    s = 2j * np.pi * np.array([0.5, 5.0, 20.0])
    tau, m = lag["time_constant"], lag["second_order"]
    truth = wn**2 / (s**2 + 2 * zeta * wn * s + wn**2)
    np.testing.assert_allclose(1 / (m * tau**2 * s**2 + tau * s + 1), truth, rtol=1e-12)


def test_linear_stop_equivalent_of_a_progressive_stop():
    from suspension_gym.envs.diagnosis.truth_cases import linear_stop
    from suspension_gym.envs.diagnosis.truth_laws import ProgressiveStop

    d = np.random.default_rng(0).normal(0.0, 0.01, 20000)
    assert linear_stop(ProgressiveStop(0.015, 1e5, 0.0, "rebound"), d) == pytest.approx((0.015, 1e5))
    prog = ProgressiveStop(0.015, 1e5, 1e9)
    c, k = linear_stop(prog, d)
    force = np.array([prog.magnitude(prog.engagement(x)) for x in d])
    x_true = np.maximum(-d - 0.015, 0.0)
    secant = np.sum(x_true * force) / np.sum(x_true**2)
    sse_secant = np.sum((force - secant * x_true) ** 2)
    assert np.sum((force - k * np.maximum(-d - c, 0.0)) ** 2) < 0.5 * sse_secant
    assert c > 0.015 and k > secant  # later and steeper than the secant at the true clearance
    assert linear_stop(ProgressiveStop(0.2, 1e5, 0.0), d) is None  # never engaged


def test_equivalent_alpha_of_a_catalogue_shaped_mount_is_alpha():
    z = ZenerMount(alpha=0.04)
    assert CATALOGUE_RUBBER == (z.E0, z.E1, z.C1)
    mount = MaxwellMount(z.static_stiffness, ((z.branch_stiffness, z.relaxation_rate),))
    assert equivalent_alpha(mount) == pytest.approx(0.04)


def test_equivalent_mount_recovers_a_zener_and_fits_two_branches():
    # A rubber of the catalogue's relaxation rate but another branch modulus is recovered
    # exactly (alpha, E1, C1), on any deflection.
    e0, e1, c1 = CATALOGUE_RUBBER
    z = ZenerMount(alpha=0.03, E1=0.45 * e0, C1=0.45 * e0 * c1 / e1)
    d = np.convolve(np.random.default_rng(3).standard_normal(4000), np.ones(8) / 8, "same") * 1e-3
    one = MaxwellMount(z.static_stiffness, ((z.branch_stiffness, z.relaxation_rate),))
    got = equivalent_mount(one, d, 1e-3)
    assert got == pytest.approx({"alpha": z.alpha, "E1": z.E1, "C1": z.C1}, rel=1e-6)
    # Two branches: the fitted branch's force error is far below the catalogue shape's.
    two = MaxwellMount(2.5e5, ((1.0e5, 60.0), (6e4, 450.0)))
    f = np.fft.rfftfreq(d.size, 1e-3)[1:]
    spec = np.fft.rfft(d - d.mean())[1:]
    k = two.complex_stiffness(2 * np.pi * f)

    def err(alpha, e1, c1):
        jw = 2j * np.pi * f
        return np.linalg.norm((alpha * (e0 + e1 * jw / (jw + e1 / c1)) - k) * spec)

    fit = equivalent_mount(two, d, 1e-3)
    shape = err(equivalent_alpha(two), *CATALOGUE_RUBBER[1:])
    assert err(fit["alpha"], fit["E1"], fit["C1"]) < 0.2 * shape


def test_minimum_relevant_rule(quarter):
    vals, weight = nominal_values(quarter)
    small = Parts(scale={**Parts().scale, "damping": 1.025, "tire_stiffness": 0.98})
    assert answer(small, _motion(), vals, weight)[0] == {}
    big = Parts(scale={**Parts().scale, "damping": 1.2})
    expected, law = answer(big, _motion(), vals, weight)
    assert expected == {"damping_error": {"damping": pytest.approx(1.2 * vals["damping"])}}
    assert law == {"damping_error": True}
    rng = np.random.default_rng(0)
    parts = Parts()
    apply_ingredient("gain_small", parts, rng, {}, vals, weight)
    assert abs(parts.actuator[3] - 1) <= 0.03 and answer(parts, _motion(), vals, weight)[0] == {}


def test_case_plan_covers_the_issue():
    assert len(CASE_PLAN) >= 40 and len({s.name for s in CASE_PLAN}) == len(CASE_PLAN)
    assert sum(s.kind == "none" for s in CASE_PLAN) >= 10
    assert sum(s.model == "half" for s in CASE_PLAN) >= 4
    assert {s.kind for s in CASE_PLAN} <= set(KINDS)
    probe = {"susp_defl": np.random.default_rng(0).normal(0, 0.01, 1000)}
    for spec in CASE_PLAN:  # every ingredient is known
        parts = Parts()
        for ing in spec.ingredients:
            apply_ingredient(ing, parts, np.random.default_rng(0), probe, {"unsprung_mass": 36.0}, 2000.0)


def test_select_cases():
    assert [i for i, _ in fb.select_cases("3")] == [0, 1, 2]
    picked = fb.select_cases("stribeck,0")
    assert [s.name for _, s in picked] == ["stribeck", CASE_PLAN[0].name]
    assert all(s.model == "half" for _, s in fb.select_cases(None, ["half"]))
    assert all(s.kind == "none" for _, s in fb.select_cases(None, ["none"]))
    with pytest.raises(ValueError, match="unknown case"):
        fb.select_cases("no_such_case")
    with pytest.raises(ValueError, match="unknown kind"):
        fb.select_cases(None, ["bogus"])


def test_parameter_scores_and_verdicts():
    expected = {"actuator_lag": {"time_constant": 0.02, "delay": 0.0}, "actuator_gain": {"gain": -1.0}}
    law = {"actuator_lag": False, "actuator_gain": True}
    sel = {"actuator_lag": {"time_constant": 0.025, "delay": 0.0015}, "actuator_gain": {"gain": -1.2}}
    s = fb.parameter_scores(expected, law, sel)
    assert (
        s["actuator_lag"]["time_constant"]["ok"] and s["actuator_lag"]["time_constant"]["tolerance"] == 0.30
    )
    assert s["actuator_lag"]["delay"]["ok"] and s["actuator_lag"]["delay"]["absolute"]
    assert not s["actuator_gain"]["gain"]["ok"]  # 20 % off a law that matches (15 %)
    assert fb.verdict_class({"verdict": "partly unexplained"}) == "partly unexplained"
    assert fb.verdict_class({"verdict": "partly unexplained: gap 0.2 -> 0.1"}) == "partly unexplained"
    assert fb.verdict_class({"verdict": "gap 0.1 explained by x"}) is None


def test_generation_is_deterministic(quarter, tmp_path):
    spec = next(s for s in CASE_PLAN if s.name == "knee_asym+stribeck")
    a = generate_case(spec, quarter, 3, 7, tmp_path / "a", 3.0, 200.0)
    b = generate_case(spec, quarter, 3, 7, tmp_path / "b", 3.0, 200.0)
    c = generate_case(spec, quarter, 4, 7, tmp_path / "c", 3.0, 200.0)
    for label in ("fit", "holdout"):
        assert a["paths"][label].read_text() == b["paths"][label].read_text()
        assert a["paths"][label].read_text() != c["paths"][label].read_text()
    assert a["expected"] == b["expected"]
    assert set(a["expected"]) == {"damper_asymmetry", "damper_knee", "coulomb_friction"}
    manifest = json.loads(a["paths"]["fit"].with_suffix(".json").read_text())
    assert "effects" not in manifest and manifest["model"] == "quarter_car"  # blind: nominal only


def _args(out, *extra):
    p = argparse.ArgumentParser()
    benchmark_cli.add_arguments(p)
    return p.parse_args(
        [
            "--cases",
            "none_chain,c_error",
            "--duration",
            "6",
            "--out",
            str(out),
            "--no-progress",
            "--candidates",
            ",".join(QUICK),
            *extra,
        ]
    )


def test_harness_end_to_end_resumes_and_parallel_matches_serial(tmp_path, capsys, monkeypatch):
    out = tmp_path / "bench"
    assert benchmark_cli.run(_args(out)) == 0
    data = json.loads((out / "benchmark.json").read_text())
    cases = data["cases"]
    assert [c["name"] for c in cases] == ["none_chain", "c_error"]
    assert cases[0]["expected_set"] == [] and cases[1]["expected_set"] == ["damping_error"]
    assert data["summary"]["cases"] == 2 and "0" in data["summary"]["per_seed"]
    assert "| none_chain |" in (out / "benchmark.md").read_text()
    assert "expected \\ selected" in capsys.readouterr().out

    def boom(*a, **k):
        raise AssertionError("a finished case was run again")

    monkeypatch.setattr(fb, "run_case", boom)
    assert benchmark_cli.run(_args(out)) == 0
    assert "2 case(s) resumed" in capsys.readouterr().out
    monkeypatch.undo()

    plan = fb.select_cases("none_chain,c_error")
    nominals = {
        "quarter": load_vehicle("carsim_class_a_quarter_car"),
        "half": load_vehicle("ford_ka_ev_half_car"),
    }
    par = fb.run_family([0], plan, nominals, duration=6.0, workers=2, candidates=QUICK, progress=False)
    for s, p in zip(cases, par):
        assert (s["selected"], s["gap_before"], s["gap_after"]) == (
            p["selected"],
            p["gap_before"],
            p["gap_after"],
        )


def test_catalogue_family_keeps_its_arguments(tmp_path):
    # The catalogue benchmark itself runs in test_cli.py::test_benchmark_cli_small.
    p = argparse.ArgumentParser()
    benchmark_cli.add_arguments(p)
    with pytest.raises(ValueError, match="single integer --seed"):
        benchmark_cli.run(p.parse_args(["--family", "catalogue", "--seed", "0,1", "--out", str(tmp_path)]))
    with pytest.raises(ValueError, match="independent family only"):
        benchmark_cli.run(p.parse_args(["--family", "catalogue", "--workers", "2", "--out", str(tmp_path)]))
    assert not any(tmp_path.iterdir())
