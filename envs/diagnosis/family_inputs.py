"""Excitation of the truth family's logs: enveloped ISO road with obstacles and multisine commands.

The design is :mod:`.synthetic`'s (ISO 8608 class C road plus a 2-4 cm bump or pothole every
4-7 s, a 0.3-25 Hz random-phase multisine force command of 8 % of the static wheel load), but
the road is drawn once as a function of distance and sampled at the truth's own internal rate,
under a tyre that envelopes it over its contact patch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..roads import CosineBump, SumRoad, iso8608_road

TYRE_PATCH = 0.2
"""Contact-patch length [m] over which the tyre envelopes the road (the truth's road input is the
patch mean: a tyre cannot follow wavelengths shorter than its footprint)."""


def _road(rng: np.random.Generator, speed: float, duration: float, lead: float) -> SumRoad:
    length = speed * duration + lead + 5.0
    obstacles, x = [], speed * rng.uniform(2.0, 4.0) + lead
    while x < length - 2.0:
        obstacles.append(
            CosineBump(
                height=float(rng.uniform(0.02, 0.04) * rng.choice([-1.0, 1.0])),
                length=float(rng.uniform(0.5, 1.5)),
                position=float(x),
            )
        )
        x += speed * rng.uniform(4.0, 7.0)
    return SumRoad((iso8608_road("C", length, rng, dx=0.05), *obstacles))


def _enveloped(road: SumRoad, x: np.ndarray, points: int = 9) -> np.ndarray:
    """Road under a tyre of contact length :data:`TYRE_PATCH`: the mean elevation over the patch [m]."""
    offsets = np.linspace(-0.5, 0.5, points) * TYRE_PATCH
    return np.mean([road.elevation(x + o) for o in offsets], axis=0)


COMMAND_TONES = np.geomspace(0.3, 25.0, 60)
"""Frequencies [Hz] of the multisine force command, all at one amplitude."""


def _multisine(rng: np.random.Generator, t: np.ndarray, rms: float) -> np.ndarray:
    freqs = COMMAND_TONES
    f = np.sin(2 * np.pi * freqs[None, :] * t[:, None] + rng.uniform(0, 2 * np.pi, freqs.size)[None, :]).sum(
        axis=1
    )
    return f * rms / np.sqrt(np.mean(f**2))


@dataclass(frozen=True, eq=False)
class Inputs:
    """One log's true inputs: the road (drawn once, sampled at any internal rate) and the commands."""

    road: SumRoad
    command: np.ndarray
    """(T,) or (T, 2) force commands at the log rate [N]."""
    speed: float
    """[m/s]."""
    duration: float
    """[s]."""
    wheelbase: float = 0.0
    """Half car: the rear tyre follows the front one by this distance [m]; 0: quarter car."""

    def road_half(self, rate: float) -> np.ndarray:
        """Road under each tyre at every half step of ``rate`` [Hz], starting at 0 [m]."""
        th = np.arange(round(2 * self.duration * rate) + 1) * (0.5 / rate)
        front = _enveloped(self.road, self.speed * th + self.wheelbase + TYRE_PATCH)
        if self.command.ndim == 1:
            return front - front[0]
        rear = _enveloped(self.road, self.speed * th + TYRE_PATCH)
        return np.column_stack([front - front[0], rear - rear[0]])


def make_inputs(
    rng: np.random.Generator,
    model: str,
    speed: float,
    duration: float,
    log_rate: float,
    force_rms: float,
    wheelbase: float = 0.0,
) -> Inputs:
    """Road and multisine command(s) of one log (see :mod:`.synthetic` for the design)."""
    t = np.arange(round(duration * log_rate) + 1) / log_rate
    road = _road(rng, speed, duration, wheelbase + TYRE_PATCH)
    if model == "quarter":
        return Inputs(road, _multisine(rng, t, force_rms), speed, duration)
    cmd = np.column_stack([_multisine(rng, t, force_rms), _multisine(rng, t, force_rms)])
    return Inputs(road, cmd, speed, duration, wheelbase)
