"""Shipped vehicles are named <vehicle>_<model> and cite their paper; the 0.1 names still load."""

import warnings

import pytest

from suspension_gym.envs.config import RENAMED_VEHICLES, config_dir, list_vehicles, load_vehicle


def test_names_end_with_the_model_and_sources_cite_a_paper():
    for name in list_vehicles():
        vehicle = load_vehicle(name)
        assert vehicle.name == name
        assert name.endswith(("_half_car", "_quarter_car", "_in_wheel_s400")), name
        text = (config_dir() / f"{name}.yaml").read_text()
        assert text.startswith("# Paper: "), name
        assert '"' in vehicle.source.split(";")[0] or "'" in vehicle.source.split(";")[0], vehicle.source
        assert ".txt" in vehicle.source  # and the seed text it was read from


@pytest.mark.parametrize("old", sorted(RENAMED_VEHICLES))
def test_old_names_load_with_a_deprecation_warning(old):
    new = RENAMED_VEHICLES[old]
    with pytest.warns(DeprecationWarning, match=f"now called '{new}'"):
        vehicle = load_vehicle(old)
    assert vehicle == load_vehicle(new)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_vehicle(new)  # the new name does not warn
