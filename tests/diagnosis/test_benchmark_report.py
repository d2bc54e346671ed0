"""The catalogue benchmark's confusion matrix takes every label a diagnosis can select."""

from suspension_gym.envs.diagnosis.benchmark import confusion
from suspension_gym.envs.diagnosis.benchmark_report import format_confusion


def test_selected_labels_outside_the_hideable_ones_are_counted():
    results = [{"hidden": ["bump_stop"], "selected": ["bump_stop", "rebound_stop"]},
               {"hidden": [], "selected": ["damper_knee"]},
               {"hidden": ["coulomb_friction"], "selected": ["coulomb_friction"]}]
    mat = confusion(results)
    assert mat["bump_stop"]["rebound_stop"] == 1 and mat["bump_stop"]["bump_stop"] == 1
    assert mat["none"]["damper_knee"] == 1 and mat["coulomb_friction"]["coulomb_friction"] == 1
    text = format_confusion(results)
    assert "rebound_stop" in text and "knee" in text
