"""Road banks: one long ISO 8608 realisation per (class, speed), read at a random offset.

A fresh exact realisation per episode costs an FFT, its phase draws and a ring write of the
whole episode at every reset (~300 us a vehicle), more than a training step of the batch
allows when episodes end a few at a time. With a bank (``road_bank=`` keyword, on by default
in the -v2 ids) each (ISO class, speed) has one long realisation, drawn once per process with
:func:`~suspension_gym.envs.roads.iso8608_road` on that speed's grid ``dx = GRID v h`` (the
grid of the per-episode roads), and an episode reads it from a random offset: a reset draws a
few numbers and the steps read their samples from the bank
(:class:`~suspension_gym.envs.gym.bank_reader.BankReader`).

Each bank is one whole period of the harmonic superposition (``n`` points, ``n`` the FFT
length, harmonics ``k / (n dx)``): its spectrum is exactly the specification's, and the
profile is periodic, so a window that runs past the bank's end continues on its first points
without a seam (each bank is stored followed by a copy of its first points).

The speed is drawn from ``low, low + speed_step, ..., high`` (one bank each) instead of
uniformly over the range. Banks depend only on their key ``(class, dx, length, seed)``, are
cached per process (a pickled or forked env rebuilds them lazily from the key), and
held-out evaluation uses :func:`held_out`: the same configuration with another seed.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import scipy.fft

from ..roads import ISO8608_CLASSES, iso8608_road

HELD_OUT_SEED_OFFSET = 1_000_003
"""Added to a training bank's seed for held-out evaluation (:func:`held_out`)."""


@dataclass(frozen=True)
class RoadBankConfig:
    """The road bank of an environment (keyword ``road_bank``; ``None`` draws a fresh road
    per episode)."""

    seed: int = 0
    """Seed of the realisations (non-negative integer); held-out evaluation uses
    ``seed + HELD_OUT_SEED_OFFSET``."""
    length: float = 5000.0
    """Road per (class, speed) [m], rounded up to an FFT length of grid points (5 km: 17-50
    episodes of 10 s at 30-10 m/s; about 47 MB for two classes and 21 speeds)."""
    speed_step: float = 1.0
    """Spacing of the speeds [m/s]: each episode draws one of ``low, low + step, ..., high``
    of ``road.speed`` uniformly (one bank per speed)."""

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer) or self.seed < 0:
            raise ValueError(f"road_bank.seed must be a non-negative integer, got {self.seed!r}")
        object.__setattr__(self, "seed", int(self.seed))
        for name in ("length", "speed_step"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"road_bank.{name} must be positive, got {value!r}")
            object.__setattr__(self, name, float(value))


def held_out(bank: RoadBankConfig) -> RoadBankConfig:
    """The bank of held-out evaluation for training bank ``bank``: another seed, never its own."""
    return dataclasses.replace(bank, seed=bank.seed + HELD_OUT_SEED_OFFSET)


def bank_speeds(speed: tuple[float, float], step: float) -> np.ndarray:
    """The bank speeds [m/s] of the range ``speed`` (low, high) at spacing ``step``."""
    lo, hi = speed
    count = round((hi - lo) / step)
    if abs(lo + count * step - hi) > 1e-9 * max(1.0, hi):
        raise ValueError(f"road_bank.speed_step {step:g} m/s must divide the speed range {lo:g}-{hi:g} m/s")
    return lo + step * np.arange(count + 1)


def bank_profile(road_class: str, dx: float, length: float, seed: int) -> np.ndarray:
    """One bank: a whole period of :func:`~suspension_gym.envs.roads.iso8608_road` [m] on the
    grid ``dx`` [m], ``n >= length / dx`` points (an FFT length), from its own generator."""
    from .episode_roads import N_MAX, N_MIN

    n = scipy.fft.next_fast_len(max(16, math.ceil(length / dx)), real=True)
    # The generator of every bank comes from its key alone: a bank is the same in any set.
    key = [seed, list(ISO8608_CLASSES).index(road_class), round(dx * 1e12)]
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(key)))
    # (n - 1) dx gives n points and an FFT of exactly n: the period is the profile itself.
    z = iso8608_road(road_class, (n - 1) * dx, rng, dx=dx, n_min=N_MIN, n_max=N_MAX).z
    assert z.size == n == scipy.fft.next_fast_len(n, real=True)
    return z


_SETS: dict[tuple, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
"""Process-wide cache: key -> (flat array, first index of each bank, points of each bank)."""


class BankSet:
    """The banks of one configuration, laid end to end in one flat array (see module docstring).

    Bank ``b = c * n_speeds + s`` (class ``classes[c]``, speed ``speeds[s]``) has ``sizes[b]``
    points from ``starts[b]``, followed by its first ``tail`` points (the period repeated), so
    any window of up to ``tail`` points from any offset is one slice; ``tail`` zeros come
    first. Pickles as its key.
    """

    def __init__(self, classes: tuple[str, ...], speeds: np.ndarray, h: float, length: float,
                 seed: int, tail: int) -> None:
        self.key = (tuple(classes), tuple(float(v) for v in speeds), float(h), float(length),
                    int(seed), int(tail))
        self.classes, self.speeds = tuple(classes), np.asarray(speeds, dtype=float)
        self.h = float(h)
        """Physics step [s]: the bank of speed ``v`` has the episode grid ``dx = GRID v h``."""
        self.tail = int(tail)
        self._cached = None

    def _data(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        data = self._cached
        if data is not None:
            return data
        data = _SETS.get(self.key)
        if data is None:
            classes, speeds, _, length, seed, tail = self.key
            banks = [bank_profile(c, self.dx(v), length, seed) for c in classes for v in speeds]
            sizes = np.array([b.size for b in banks], dtype=np.int64)
            # ``tail`` zeros first (reads may start up to that far before a window: their
            # samples are never used), then every bank followed by its tail, which repeats the
            # period (np.resize cycles through it when the bank is shorter).
            starts = tail + np.cumsum(sizes + tail) - (sizes + tail)
            flat = np.concatenate([np.zeros(tail), *(np.concatenate([b, np.resize(b, tail)]) for b in banks)])
            flat.setflags(write=False)
            data = _SETS[self.key] = (flat, starts, sizes)
        self._cached = data
        return data

    @property
    def flat(self) -> np.ndarray:
        """Every bank and its tail, end to end [m] (read-only)."""
        return self._data()[0]

    @property
    def starts(self) -> np.ndarray:
        return self._data()[1]

    @property
    def sizes(self) -> np.ndarray:
        return self._data()[2]

    def dx(self, speed: float) -> float:
        """Grid step [m] of the bank of ``speed`` [m/s] (as :meth:`.EpisodeRoads.grid`)."""
        from .episode_roads import GRID

        return GRID * speed * self.h

    def __getstate__(self) -> dict:
        return {"key": self.key}

    def __setstate__(self, state: dict) -> None:
        classes, speeds, h, length, seed, tail = state["key"]
        self.__init__(classes, np.array(speeds), h, length, seed, tail)
