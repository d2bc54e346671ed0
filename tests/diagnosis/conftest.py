"""Shared helpers: short synthetic logs from the independent truth simulator."""

from pathlib import Path

import numpy as np
import pytest

from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.diagnosis import synthetic as syn


@pytest.fixture(scope="session")
def nominal():
    return load_vehicle("carsim_class_a_quarter_car")


@pytest.fixture(scope="session")
def make_pair():
    return _make_pair


def _make_pair(folder: Path, nominal, hidden: dict, seed: int, duration: float = 10.0,
              hidden_holdout: dict | None = None, noise=(0.015, 0.02)):
    """Fit and holdout logs of a truth car with ``hidden`` = {candidate: parameters}."""
    rng = np.random.default_rng(seed)
    weight = syn.static_weight(nominal)
    paths = []
    held = hidden if hidden_holdout is None else hidden_holdout
    for name, speeds, spec in (("fit", syn.FIT_SPEEDS, hidden), ("holdout", syn.HOLDOUT_SPEEDS, held)):
        exc = syn.excitation(rng, duration, 0.005, float(rng.uniform(*speeds)), weight)
        car = syn.truth_car(nominal, [syn.Hidden(k, v) for k, v in spec.items()])
        measured, _ = syn.measure(car, exc, rng, noise=noise)
        paths.append(syn.write_case_log(folder / f"{name}.csv", nominal, exc, measured))
    return paths
