"""Adding an effect is one class plus its registration: every consumer follows or is named here."""

import dataclasses
import re
from pathlib import Path

import pytest

from suspension_gym.envs.benchmarks.accuracy import ALL_EFFECTS, WITH_CONTACT
from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.diagnosis import truth
from suspension_gym.envs.diagnosis.candidates import EFFECT_CANDIDATES, NOT_CANDIDATES
from suspension_gym.envs.diagnosis.replay import linear_part
from suspension_gym.envs.physics.effects import EFFECT_TYPES, NONLINEAR_EFFECTS, Effects

README = Path(__file__).resolve().parents[2] / "README.md"
# The diagnosis names the two sides of the catalogue's bump stop separately.
CANDIDATE_EFFECT = {"rebound_stop": "bump_stop"}


@pytest.mark.parametrize("name", sorted(EFFECT_TYPES))
def test_every_effect_reaches_every_consumer(name):
    cls = EFFECT_TYPES[name]
    assert isinstance(getattr(cls, "nonlinear", None), bool), f"{cls.__name__} needs a nonlinear flag"
    assert (name in NONLINEAR_EFFECTS) == cls.nonlinear
    covered = {CANDIDATE_EFFECT.get(c, c) for c in EFFECT_CANDIDATES}
    assert (name in covered) != (name in NOT_CANDIDATES), (
        f"effect {name!r}: add a diagnosis candidate (candidates.EFFECT_CANDIDATES) or say why not "
        f"(candidates.NOT_CANDIDATES)")
    truth_supports = name not in truth.UNSUPPORTED_EFFECTS
    assert truth_supports == (name in covered), (
        f"effect {name!r}: a diagnosis candidate needs the benchmark truth (diagnosis/truth.py) "
        f"to simulate it")
    assert name in ALL_EFFECTS or name in WITH_CONTACT, (
        f"effect {name!r}: add it to the accuracy benchmark (benchmarks/accuracy.py ALL_EFFECTS)")
    rows = re.findall(r"^\| `(\w+)` \|", README.read_text(encoding="utf-8"), flags=re.M)
    assert name in rows, f"effect {name!r}: add a row to the README's effects table"
    for f in dataclasses.fields(cls):
        assert f.name in README.read_text(encoding="utf-8"), (
            f"effect {name!r}: parameter {f.name!r} missing from the README")


def test_linear_part_drops_exactly_the_nonlinear_effects():
    vehicle = load_vehicle("carsim_class_a_quarter_car").with_effects(
        {k: v for k, v in ALL_EFFECTS.items()})
    lin = linear_part(vehicle)
    assert set(lin.effects.active) == set(vehicle.effects.active) - set(NONLINEAR_EFFECTS)
    assert not lin.build().effects.nonlinear
    assert Effects.from_mapping({"actuator_limits": {"max_force": 100.0}}).nonlinear is False
