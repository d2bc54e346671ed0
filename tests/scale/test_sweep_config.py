"""Sweep files: grid and random expansion, dotted overrides, validation (no Ray needed)."""

from pathlib import Path

import pytest

from suspension_gym.agents.sweep import load_sweep, parse_sweep

CONFIGS = Path(__file__).resolve().parents[2] / "configs" / "sweeps"

GRID = {
    "name": "g", "kind": "train",
    "base": {"algo": "ppo", "timesteps": 64, "hyperparams": {"n_envs": 2, "gamma": 0.9}},
    "parameters": {"hyperparams.learning_rate": [1e-3, 3e-4], "seed": [0, 1, 2]},
}


def test_grid_is_every_combination_with_overrides_merged_into_base():
    cfg = parse_sweep(GRID)
    trials = cfg.trials()
    assert len(trials) == 6
    combos = {(t.params["hyperparams.learning_rate"], t.params["seed"]) for t in trials}
    assert combos == {(lr, s) for lr in (1e-3, 3e-4) for s in (0, 1, 2)}
    t = trials[4]
    assert t.settings["hyperparams"] == {"n_envs": 2, "gamma": 0.9, "learning_rate": t.params[
        "hyperparams.learning_rate"]}
    assert t.settings["seed"] == t.params["seed"] and t.settings["timesteps"] == 64
    assert "learning_rate" not in GRID["base"]["hyperparams"]  # the base is not modified
    assert len({t.name for t in trials}) == 6
    assert [t.name for t in trials] == [t.name for t in parse_sweep(GRID).trials()]  # stable names
    assert trials[0].name == "t0_learning_rate=0.001_seed=0"


def test_no_parameters_is_one_trial_of_the_base():
    cfg = parse_sweep({"kind": "evaluate", "base": {"policies": "passive"}})
    [t] = cfg.trials()
    assert t.settings == {"policies": "passive"} and t.params == {} and t.name == "t0"


RANDOM = {
    "kind": "train", "search": "random", "num_samples": 40, "seed": 3,
    "parameters": {"hyperparams.learning_rate": {"loguniform": [1e-4, 1e-2]},
                   "hyperparams.gamma": {"uniform": [0.9, 0.99]},
                   "seed": {"randint": [0, 2]},
                   "algo": ["ppo", "sac"]},
}


def test_random_search_draws_from_the_distributions_and_is_reproducible():
    trials = parse_sweep(RANDOM).trials()
    assert len(trials) == 40
    lrs = [t.params["hyperparams.learning_rate"] for t in trials]
    assert all(1e-4 <= v <= 1e-2 for v in lrs)
    assert min(lrs) < 1e-3 < max(lrs)  # log-uniform: a decade either side of 1e-3 is reached
    assert all(0.9 <= t.params["hyperparams.gamma"] <= 0.99 for t in trials)
    assert {t.params["seed"] for t in trials} == {0, 1, 2}  # randint includes both ends
    assert {t.params["algo"] for t in trials} == {"ppo", "sac"}
    again = parse_sweep(RANDOM).trials()
    assert [t.params for t in again] == [t.params for t in trials]
    other = parse_sweep({**RANDOM, "seed": 4}).trials()
    assert [t.params for t in other] != [t.params for t in trials]


@pytest.mark.parametrize(("change", "field"), [
    ({"kind": "fit"}, "kind"),
    ({"search": "bayes"}, "search"),
    ({"parameters": {"seed": {"uniform": [0, 1]}}}, "parameters.seed"),  # grid needs lists
    ({"parameters": {"learning_rate": [1e-3]}}, "learning_rate"),  # not a train setting
    ({"base": {"policies": "passive"}}, "policies"),
    ({"parameters": {"seed": []}}, "parameters.seed"),
    ({"cpus_per_trial": 0}, "cpus_per_trial"),
    ({"colour": "red"}, "colour"),
])
def test_bad_sweep_files_name_the_field(change, field):
    with pytest.raises(ValueError, match=field):
        parse_sweep({**GRID, **change})


@pytest.mark.parametrize("bad", [{"uniform": [1, 1]}, {"loguniform": [0, 1]}, {"normal": [0, 1]},
                                 {"uniform": [0]}])
def test_bad_distributions_are_refused(bad):
    with pytest.raises(ValueError, match=r"parameters\.hyperparams\.x"):
        parse_sweep({"kind": "train", "search": "random", "num_samples": 2,
                     "parameters": {"hyperparams.x": bad}})


def test_shipped_example_sweeps_are_valid():
    files = sorted(CONFIGS.glob("*.yaml"))
    assert {f.stem for f in files} >= {"ppo_quarter_seeds", "sac_quarter_random", "baselines_scenarios",
                                       "diagnosis_seeds"}
    kinds = set()
    for f in files:
        cfg = load_sweep(f)
        kinds.add(cfg.kind)
        assert cfg.trials()
    assert kinds == {"train", "evaluate", "diagnose-benchmark"}


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_sweep(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: [unclosed\n")
    with pytest.raises(ValueError, match="not valid YAML"):
        load_sweep(bad)
