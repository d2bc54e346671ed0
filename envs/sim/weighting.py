"""ISO 2631 frequency weighting carried as simulation states.

The comfort layer defines the filters; this module turns them into the
``{name: (output, StateSpace)}`` form :class:`~.simulator.Simulator` augments the vehicle
with, so the weighted acceleration is an exact output of the discretised system (no
post-filtering of sampled signals, no bilinear-transform warping).
"""

from __future__ import annotations

import numpy as np

from ..comfort.weighting import weighting_state_space
from ..physics.network import VehicleModel
from ..physics.statespace import StateSpace

COMFORT_OUTPUTS = {
    "quarter_car": ("body_acc",),
    "in_wheel_quarter_car": ("body_acc",),
    "half_car": ("seat_acc_front", "seat_acc_rear"),
}
"""Accelerations whose weighted value measures ride comfort, per model."""


def weighting_filter(weighting: str = "Wk") -> StateSpace:
    """The named weighting (``Wk``, ``Wd``, ``Wk_seed001``, ``Wk_seed003``) as a SISO StateSpace.

    Input ``acc``, output ``acc_w`` (same unit), states ``<canonical name>_<i>``; the
    environments, the simulators of the commands and the baselines all use this one.
    """
    w = weighting_state_space(weighting)
    states = tuple(f"{w.weighting}_{i}" for i in range(w.n_states))
    return StateSpace(np.array(w.A), np.array(w.B), np.array(w.C), np.array(w.D), states,
                      ("acc",), ("acc_w",))


def weighted_name(signal: str) -> str:
    """Output name of the weighted version of acceleration output ``signal``."""
    return f"{signal}_w"


def comfort_weightings(model: VehicleModel, weighting: str = "Wk", outputs=None
                       ) -> dict[str, tuple[str, StateSpace]]:
    """``{"<output>_w": (output, filter)}`` for the model's comfort accelerations."""
    outputs = outputs or COMFORT_OUTPUTS.get(model.name, ("body_acc",))
    filt = weighting_filter(weighting)
    return {weighted_name(o): (o, filt) for o in outputs}
