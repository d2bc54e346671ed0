"""Per-episode roads, pre-sampled on the physics-step grid of every vehicle.

At reset each vehicle draws its episode (ISO 8608 class, speed, road realisation, obstacle)
from its own generator. With the speed fixed for the episode, the wheel positions at the
physics steps are ``x0 + v h j``, so the road is sampled once at reset and each step only
copies the samples of its window: no interpolation in the hot path (where the front road
is linear between stored samples, the step's matrix interpolates, see :mod:`.plant`).

The random road *is* :func:`~suspension_gym.envs.roads.iso8608_road` on the grid
``dx = GRID v h`` (the same draws and formula, evaluated in batches across the vehicles that
reset together; equal to rounding), plus obstacles sampled on that grid, so
:meth:`EpisodeRoads.episode_road` can rebuild it with the roads module for any vehicle, e.g.
to replay the episode with :func:`~suspension_gym.envs.sim.run.simulate`.

:class:`~suspension_gym.envs.gym.road_ring.RoadRing` holds the samples of every vehicle,
indexed by a tick shared by all of them, so a step reads one window for the whole batch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.fft

from ..roads import (
    ISO8608_CLASSES,
    ISO8608_N0,
    CosineBump,
    Pothole,
    ProfileRoad,
    Road,
    SumRoad,
    iso8608_road,
)
from ..roads.spec import road_from_spec
from .config import OBSTACLE_RANGES, RoadConfig
from .road_ring import RoadRing

N_MIN, N_MAX = 0.011, 2.83
"""ISO 8608 band realised by the random road [cycles/m] (the roads module's defaults)."""
_CHUNK = 64
"""Vehicles generated per batch: bounds the work buffers to a few MB."""
GRID = 2
"""Physics steps per step of the ISO road grid: ``dx = GRID v h`` (0.02-0.06 m at 10-30 m/s
with h = 1 ms, the roads module's 0.05 m resolution). The samples in between are the
piecewise-linear road, exactly as :class:`~suspension_gym.envs.roads.ProfileRoad` evaluates it;
a grid twice as fine would only double the FFT and phase draws of every reset."""


class EpisodeDraw(NamedTuple):
    """What one vehicle drew at reset (a tuple: made thousands of times per second).

    ``road_class`` (or None), ``speed`` [m/s], ``rng_state`` (the generator state just before
    the road phases, to rebuild the road exactly), ``obstacle`` (type and parameters, the
    position measured from the start [m], or None) and, with a road bank, ``bank_offset``
    (the flat bank index of the episode's grid point 0, see :mod:`.bank_reader`).
    """

    road_class: str | None
    speed: float
    rng_state: dict | None
    obstacle: tuple[str, tuple[tuple[str, float], ...]] | None
    bank_offset: int | None = None


@dataclass(frozen=True, eq=False)
class EpisodeRoad:
    """A vehicle's episode road: drive ``road`` from front-axle position ``start`` at ``speed``."""

    road: Road
    start: float
    """Front-axle position at t = 0 [m]."""
    speed: float
    """[m/s]"""
    road_class: str | None
    obstacle: str | None


class EpisodeRoads:
    """Draws episodes and samples their roads for a vehicle with wheels at ``offsets``.

    The random episode road is a :class:`~suspension_gym.envs.roads.ProfileRoad` on the grid
    ``dx = GRID v h``: the ISO 8608 realisation plus the random obstacle sampled at its
    points; the front wheel passes a grid point every ``GRID`` physics steps and
    ``front_rate`` (``GRID`` or 1) says whether the ring stores only those. A configured
    ``profile`` or fixed ``obstacles`` are instead evaluated exactly at every physics step
    (the road is then their sum with the grid road).
    """

    def __init__(self, config: RoadConfig, offsets: tuple[float, ...], h: float, substeps: int,
                 episode_steps: int, preview: float = 0.0, front_rate: int = 1) -> None:
        if front_rate not in (1, GRID):
            raise ValueError(f"front_rate must be 1 or {GRID}")
        # Configured roads (a fixed profile, fixed obstacles: steps with 10 mm ramps...) are
        # sampled at the wheels' exact positions every physics step; the random episodes'
        # smooth obstacles go on the ISO grid, whose front samples then suffice.
        self.exact = config.profile is not None or bool(config.obstacles)
        if self.exact:
            front_rate = 1
        self.config = config
        self.offsets = np.asarray(offsets, dtype=float)
        self.h = h
        self.wheelbase = float(-self.offsets.min())
        v_min = config.speed[0]
        self.lookahead = math.ceil(preview / (v_min * h)) + 2 if preview > 0 else 0
        self.samples = episode_steps * substeps + 1 + self.lookahead
        """Physics steps of road each wheel needs per episode (look-ahead included)."""
        self.rates = (front_rate,) + (1,) * (self.offsets.size - 1)
        # The grid starts `lead` points behind the front axle (>= one wheelbase at any speed),
        # and one grid length for every speed keeps the FFT size common to the whole batch.
        self.lead = math.ceil(self.wheelbase / (GRID * v_min * h)) + 2
        self.n_pts = self.lead + math.ceil(self.samples / GRID) + 2
        self.n_fft = scipy.fft.next_fast_len(self.n_pts, real=True)
        k = np.arange(self.n_fft // 2 + 1, dtype=float)
        self._inv_k = np.divide(1.0, k, out=np.zeros_like(k), where=k > 0)
        self._work: dict[str, np.ndarray] = {}
        self.bank = None
        """The :class:`~.road_bank.BankSet` episodes are read from, if any (set by its reader)."""
        self.fixed = None
        if config.obstacles:
            self.fixed = road_from_spec({"obstacles": [dict(o) for o in config.obstacles]}, None)

    # --- drawing -------------------------------------------------------------------------
    def draw(self, rng: np.random.Generator) -> tuple[EpisodeDraw, tuple[int, np.ndarray] | None]:
        """One episode's draws, in a fixed order: class, speed, road phases, obstacle.

        Returns the draw and, for an ISO road, ``(lo, u)``: the uniform phase draws ``u`` of
        the harmonics ``lo, lo + 1, ...`` of its band (see :meth:`band`), else None.
        """
        cfg = self.config
        cls = None
        if cfg.iso_classes:
            cls = cfg.iso_classes[int(rng.integers(len(cfg.iso_classes)))] if len(
                cfg.iso_classes) > 1 else cfg.iso_classes[0]
        lo, hi = cfg.speed
        speed = _uniform(rng, lo, hi) if hi > lo else lo
        state, ph = None, None
        if cls is not None:
            bits = rng.bit_generator
            state = bits.state
            # The draws of iso8608_road's uniform(0, 2 pi, size) (phase = 2 pi u, bit for bit),
            # so the road can be rebuilt from the state; scaled later, in band only.
            size = self.n_fft // 2 + 1
            lo, hi = self.band(speed)
            used = hi + 1
            if type(bits) is np.random.PCG64 and used < size:
                # Only the harmonics up to the band's end are used: PCG64 skips the others in
                # O(log n), exactly as drawing them would (random() takes one output each).
                u = rng.random(used)
                bits.advance(size - used)
                if state["has_uint32"]:  # advance() drops the buffered half of an output
                    after = bits.state
                    after["has_uint32"], after["uinteger"] = 1, state["uinteger"]
                    bits.state = after
            else:
                u = rng.random(size)
            ph = (lo, u[lo:max(lo, used)])
        return EpisodeDraw(cls, speed, state, self.obstacle(rng, speed)), ph

    def obstacle(self, rng: np.random.Generator, speed: float, u: float | None = None) -> tuple | None:
        """The episode's random obstacle (or None) at ``speed`` [m/s], the last draws; ``u``:
        its first draw (``rng.random()``, whether there is one) when the caller drew it."""
        cfg, p = self.config, self.config.obstacle_probability
        if not (p > 0 and (rng.random() if u is None else u) < p):
            return None
        kind = cfg.obstacle_types[int(rng.integers(len(cfg.obstacle_types)))]
        ranges = OBSTACLE_RANGES[kind]
        # One random(k): the k values of k random() calls, bit for bit (as _uniform draws them).
        us = rng.random(len(ranges) + 1).tolist()
        params = [(k, lo + (hi - lo) * x) for (k, (lo, hi)), x in zip(ranges.items(), us)]
        distance = speed * (self.samples - self.lookahead - 1) * self.h
        params.append(("position", (0.2 + (0.8 - 0.2) * us[-1]) * distance))
        return (kind, tuple(params))

    def band(self, speed: float) -> tuple[int, int]:
        """First and last harmonic of the ISO band realised on the grid of ``speed`` [m/s]."""
        return _band(1.0 / (self.n_fft * GRID * speed * self.h), self.n_fft)

    def grid(self, draw: EpisodeDraw) -> tuple[float, float, float]:
        """(x0, dx, start) [m]: the episode grid ``x0 + dx i`` and the front-axle start."""
        dx = GRID * draw.speed * self.h
        start = self.config.start if self.config.profile is not None else (
            self.lead * dx if draw.road_class is not None else 0.0)
        return start - self.lead * dx, dx, start

    def _extras(self, draw: EpisodeDraw, start: float) -> list[Road]:
        parts: list[Road] = [] if self.config.profile is None else [self.config.profile]
        if self.fixed is not None:
            parts.append(self.fixed.shifted(start))
        if draw.obstacle is not None:
            kind, params = draw.obstacle
            kw = dict(params)
            kw["position"] += start
            parts.append(CosineBump(**kw) if kind == "cosine_bump" else Pothole(**kw))
        return parts

    # --- sampling ------------------------------------------------------------------------
    def _buffer(self, name: str, shape: tuple[int, ...], dtype=float) -> np.ndarray:
        """Reusable work array (fresh large temporaries cost page faults at every reset)."""
        buf = self._work.get(name)
        if buf is None or buf.shape[0] < shape[0]:
            buf = self._work[name] = np.zeros(shape, dtype=dtype)
        return buf[:shape[0]]

    def profiles(self, draws: list[EpisodeDraw], phases: list) -> np.ndarray:
        """(M, n_fft) episode roads on their grids (see :meth:`grid`); a work buffer.

        ISO rows are iso8608_road's harmonic sum, its amplitudes ``sqrt(2 Gd(n_k) dn)``
        written ``c / k`` with ``c = sqrt(2 Gd(n0) n0^2 / dn)`` (equal for the w = 2 PSD),
        evaluated for the whole batch by one inverse FFT; obstacles are added on the grid.
        """
        n_fft, m = self.n_fft, len(draws)
        width = n_fft // 2 + 1
        spectra = self._buffer("spectra", (m, width), complex)
        rows, lows, sizes, scales, angles = [], [], [], [], []
        for i, (d, ph) in enumerate(zip(draws, phases)):
            if d.road_class is not None and ph[1].size:
                dn = 1.0 / (n_fft * GRID * d.speed * self.h)
                rows.append(i)
                lows.append(ph[0])
                sizes.append(ph[1].size)
                scales.append(0.5 * n_fft * math.sqrt(
                    2.0 * ISO8608_CLASSES[d.road_class] * ISO8608_N0 ** 2 / dn))
                angles.append(ph[1])
        flat = None
        if rows:  # the bands of the whole batch in one pass: one set of phasors, one scatter
            size = np.array(sizes)
            first = np.cumsum(size) - size  # where each band starts in the concatenation
            k = np.arange(int(size.sum())) + np.repeat(np.array(lows) - first, size)
            flat = np.repeat(np.array(rows) * width, size) + k
            amp = np.repeat(np.array(scales), size) * self._inv_k[k]
            spectra.reshape(-1)[flat] = _phasors(np.concatenate(angles), amp)
        z = np.fft.irfft(spectra, n_fft, axis=-1, out=self._buffer("profiles", (m, n_fft)))
        if flat is not None:
            spectra.reshape(-1)[flat] = 0.0  # the buffer stays zero outside the bands written
        if not self.exact:
            for i, d in enumerate(draws):
                if d.obstacle is not None:
                    x0, dx, start = self.grid(d)
                    for road in self._extras(d, start):
                        _add_on_grid(z[i, :self.n_pts], road, x0, dx)
        return z

    def _wheel(self, z: np.ndarray, draw: EpisodeDraw, offset: float, out: np.ndarray) -> None:
        """Road under a wheel at ``offset`` [m] at every physics step, from the grid road ``z``."""
        dx = self.grid(draw)[1]
        J = out.size
        for r in range(GRID):  # samples r, r + GRID, ... share one fraction of a grid step
            u0 = self.lead + (offset / dx + r / GRID)
            i0 = math.floor(u0)
            t = u0 - i0
            n_r = len(range(r, J, GRID))
            zz = z[i0:i0 + n_r + 1]
            dst = out[r::GRID]
            if t == 0.0:
                dst[:] = zz[:-1]
            else:
                np.multiply(zz[:-1], 1.0 - t, out=dst)
                dst += t * zz[1:]

    def fill(self, ring: RoadRing, cols: np.ndarray, tick0: int, draws: list[EpisodeDraw],
             phases: list) -> np.ndarray:
        """Sample the episodes of vehicles ``cols`` into ``ring``; returns the road at t = 0."""
        r0 = np.empty((len(cols), self.offsets.size))
        J = self.samples
        for s in range(0, len(cols), _CHUNK):
            part = slice(s, s + _CHUNK)
            d_part = draws[part]
            z = self.profiles(d_part, phases[part])
            c = cols[part]
            target = slice(int(c[0]), int(c[-1]) + 1) if c[-1] - c[0] + 1 == len(c) else c
            for k, (off, q) in enumerate(zip(self.offsets, self.rates)):
                if q == GRID and off == 0.0:  # the front on its grid: the profile itself
                    block = z[:, self.lead:self.lead + math.ceil((J - 1) / GRID) + 1]
                else:
                    block = self._buffer("wheel", (len(d_part), J))
                    for i, d in enumerate(d_part):
                        self._wheel(z[i], d, off, block[i])
                        if self.exact:  # configured roads at the wheel's exact positions
                            start = self.grid(d)[2]
                            x = start + off + d.speed * (np.arange(J) * self.h)
                            for road in self._extras(d, start):
                                block[i] += _evaluate(road, x)
                ring.write(k, target, tick0, block)
                r0[part, k] = block[:, 0]
        return r0

    def episode_road(self, draw: EpisodeDraw) -> EpisodeRoad:
        """Rebuild a vehicle's episode road with the roads module (for replays and tests)."""
        x0, dx, start = self.grid(draw)
        z = np.zeros(self.n_pts)
        if draw.bank_offset is not None:  # a window of the bank (itself an iso8608_road)
            z += self.bank.flat[draw.bank_offset:draw.bank_offset + self.n_pts]
        elif draw.road_class is not None:
            rng = np.random.Generator(np.random.PCG64())
            rng.bit_generator.state = draw.rng_state
            z += iso8608_road(draw.road_class, (self.n_pts - 1) * dx, rng, dx=dx, n_min=N_MIN,
                              n_max=N_MAX).z
        extras = self._extras(draw, start)
        road: Road = ProfileRoad(x0=x0, dx=dx, z=z)
        if self.exact:
            parts = ([road] if draw.road_class is not None else []) + extras
            road = parts[0] if len(parts) == 1 else SumRoad(tuple(parts))
        else:
            x = x0 + dx * np.arange(self.n_pts)
            for extra in extras:
                z += extra.elevation(x)
            road = ProfileRoad(x0=x0, dx=dx, z=z)
        return EpisodeRoad(road, start, draw.speed, draw.road_class,
                           draw.obstacle[0] if draw.obstacle else None)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_work"] = {}  # work buffers are rebuilt on demand
        return state


def _phasors(u: np.ndarray, amp: np.ndarray) -> np.ndarray:
    """``amp * exp(2 pi i u)`` through the half-angle tangent, to a few ulp of cos and sin.

    NumPy's float64 ``cos`` and ``sin`` are scalar libm calls (14 ns an element on the 2-core
    machine) while ``tan`` is vectorised: with ``t = tan(pi v)``, ``v = u - rint(u)`` in
    [-1/2, 1/2], ``cos = (1 - t^2) / (1 + t^2)`` and ``sin = 2 t / (1 + t^2)`` take a fifth of
    the time of the two calls. ``t`` stays finite (``pi/2`` is not a double) and both
    quotients are well conditioned in ``t``, even where it is large.
    """
    t = u - np.rint(u)
    t *= np.pi
    np.tan(t, out=t)
    t2 = t * t
    d = 1.0 + t2
    np.divide(amp, d, out=d)
    out = np.empty(u.size, dtype=complex)
    np.subtract(1.0, t2, out=t2)
    np.multiply(t2, d, out=out.real)
    t *= 2.0
    np.multiply(t, d, out=out.imag)
    return out


def _uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    """``float(rng.uniform(lo, hi))``, bit for bit (numpy computes ``lo + (hi - lo) u``), without
    the argument handling that makes a scalar ``uniform`` cost 4x a ``random()``."""
    return lo + (hi - lo) * rng.random()


def _band(dn: float, n_fft: int) -> tuple[int, int]:
    """First and last harmonic k with N_MIN <= k dn <= N_MAX (iso8608_road's band mask)."""
    lo = max(1, math.ceil(N_MIN / dn))
    while lo * dn < N_MIN:
        lo += 1
    while lo > 1 and (lo - 1) * dn >= N_MIN:
        lo -= 1
    hi = math.floor(N_MAX / dn)
    while hi * dn > N_MAX:
        hi -= 1
    while (hi + 1) * dn <= N_MAX:
        hi += 1
    return lo, min(hi, (n_fft - 1) // 2)


def _add_on_grid(z: np.ndarray, road: Road, x0: float, dx: float) -> None:
    """``z += road.elevation(x0 + dx * arange(z.size))``, evaluating only over its extent."""
    a, b = road.extent
    n = z.size
    i0 = min(max(math.floor((a - x0) / dx) - 1, 0), n)
    i1 = min(max(math.ceil((b - x0) / dx) + 2, i0), n)
    if i1 == i0:  # the extent is off the grid: the road is one constant over it
        z += road.elevation(np.array([x0]))[0]
        return
    inner = road.elevation(x0 + dx * np.arange(i0, i1))
    z[i0:i1] += inner
    # The span reaches one point past the extent on either side (unless clipped at the
    # grid's ends), where the road is flat: those values continue it.
    if i0 > 0 and inner[0]:
        z[:i0] += inner[0]
    if i1 < n and inner[-1]:
        z[i1:] += inner[-1]


def _evaluate(road: Road, x: np.ndarray) -> np.ndarray:
    """``road.elevation(x)`` for sorted ``x``, evaluated only over the road's extent.

    Outside its extent a road is flat, so one call on the extent plus one sample either side
    gives every value.
    """
    a, b = road.extent
    i0 = max(int(np.searchsorted(x, a, side="left")) - 1, 0)
    i1 = min(int(np.searchsorted(x, b, side="right")) + 1, x.size)
    out = np.empty_like(x)
    if i1 <= i0:  # the extent lies between two samples or outside: still flat either side
        i0, i1 = max(i1 - 1, 0), min(i1 + 1, x.size)
    inner = road.elevation(x[i0:i1])
    out[i0:i1] = inner
    out[:i0] = inner[0]
    out[i1:] = inner[-1]
    return out
