"""`suspension-gym reproduce --quick`: JSON schema, stable ids, Markdown report, figures."""

from __future__ import annotations

import itertools
import json
import math

import pytest

from suspension_gym.agents.cli import main
from suspension_gym.envs.reproduce.items import ID_PATTERN, ITEM_KEYS


def _ids(prefix: str, *parts) -> set[str]:
    return {".".join((prefix, *combo)) for combo in itertools.product(*parts)}


# The documented id scheme, spelled out independently of the code that generates it: a
# renamed or dropped id breaks downstream comparisons, so it must break this test first.
MASSES = ("m2_0", "m2_17.6", "m2_23", "m2_34.8", "m2_40")
EXPECTED = (
    _ids("seed003", ("f_s", "f_u"), MASSES)
    | {f"seed003.{x}" for x in (
        "c_opt_comfort.m2_17.6", "c_opt_holding.m2_17.6", "aw_opt.m2_0", "aw_opt.m2_40",
        "aw_opt_increase.m2_0_to_40", "eta_opt.m2_0", "eta_opt.m2_40", "eta_opt_increase.m2_0_to_40",
        "alpha_opt", "alpha_opt.aw_change", "alpha_opt.eta_change", "bushing_power.lower",
        "bushing_power.upper", "bushing_area.lower", "bushing_area.upper")}
    | _ids("seed001", ("vdv", "rms"), ("step_up", "step_down", "cosine", "speed_bump"), ("front", "rear"),
           ("ice", "ev"), ("sym", "bilinear"))
    | _ids("seed001", ("vdv_change", "rms_change"), ("step_up", "step_down", "cosine", "speed_bump"),
           ("front", "rear"), ("sym", "bilinear"))
    | _ids("seed002", ("body_acc_psd_peak", "tire_load_psd_peak"), ("mu_45", "mu_50", "mu_55", "mu_60"))
    | _ids("seed002", ("body_acc_psd_peak_growth",), ("analytic", "simulated"), ("mu_45_to_60",))
    | _ids("seed002", ("tire_load_psd_peak_growth",), ("analytic", "simulated"),
           ("mu_45_to_50", "mu_55_to_60", "mu_45_to_60"))
    | {"seed002.tire_load_variance_growth.mu_45_to_50", "seed002.body_acc_psd_peak_freq.mu_45",
       "seed002.body_acc_psd_peak_freq.mu_60"}
    | _ids("seed000", ("f_dominant",), ("triangular", "rectangular"), ("no_motor", "motor"), ("vel", "acc"))
    | _ids("seed000", ("wheel_disp_peak", "wheel_vel_peak", "wheel_acc_peak", "rms_body", "vdv_body"),
           ("triangular", "rectangular"), ("no_motor", "motor"))
    | _ids("seed000", ("motor_effect",), ("wheel_acc_peak", "vdv_body"), ("triangular", "rectangular"))
    | _ids("seed000", ("sweep",), ("k_1.2e4", "k_2.4e4", "c_1.2e3", "c_3.6e3"), ("triangular", "rectangular"),
           ("no_motor", "motor"), ("rms_body", "vdv_body", "wheel_acc_peak"))
    | _ids("seed000", ("sweep_effect",), ("k", "c"), ("triangular", "rectangular"), ("no_motor", "motor"))
)


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--out", str(out), "--quick"]) == 0
    return out


def test_json_schema(quick_run):
    items = json.loads((quick_run / "reproduction.json").read_text())
    assert isinstance(items, list) and items
    for it in items:
        assert tuple(it) == ITEM_KEYS
        assert ID_PATTERN.match(it["id"])
        for key in ("paper", "quantity", "unit", "note"):
            assert isinstance(it[key], str)
        assert it["paper"].startswith(("000_", "001_", "002_", "003_")), it["id"]
        assert isinstance(it["ours"], float) and math.isfinite(it["ours"])
        if it["paper_value"] is None or it["paper_value"] == 0:
            assert it["rel_diff"] is None
        else:
            expect = (it["ours"] - it["paper_value"]) / abs(it["paper_value"])
            # ours is rounded to 6 significant digits before rel_diff is compared.
            tol = 1e-5 * abs(it["ours"] / it["paper_value"]) + 1e-5 * abs(expect) + 1e-9
            assert it["rel_diff"] == pytest.approx(expect, abs=tol)


def test_ids_stable_and_unique(quick_run):
    ids = [it["id"] for it in json.loads((quick_run / "reproduction.json").read_text())]
    assert len(ids) == len(set(ids))
    assert set(ids) == EXPECTED


def test_markdown_and_figures(quick_run):
    md = (quick_run / "reproduction.md").read_text()
    assert "--quick" in md
    for seed in ("Seed 000", "Seed 001", "Seed 002", "Seed 003"):
        assert seed in md
    assert "`seed003.f_u.m2_17.6`" in md
    pngs = sorted((quick_run / "figures").glob("*.png"))
    assert len(pngs) >= 4
    for p in pngs:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"figures/{p.name}" in md
    assert not list(quick_run.rglob("*.tmp")), "temporary files left behind"


def test_only_selects_seeds(tmp_path):
    assert main(["reproduce", "--out", str(tmp_path), "--quick", "--only", "seed002", "--no-figures"]) == 0
    ids = {it["id"] for it in json.loads((tmp_path / "reproduction.json").read_text())}
    assert ids == {i for i in EXPECTED if i.startswith("seed002.")}
    assert not (tmp_path / "figures").exists()


def test_unknown_seed_is_an_error(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path), "--only", "seed009"]) == 2
    assert "seed009" in capsys.readouterr().err
