"""Road interface and the canonical sampled representation.

A road is a function ``z(x)`` of the longitudinal distance ``x`` [m] along the wheel track, not of
time, so every wheel samples it at its own position: the rear wheel sees
``z(x_front - wheelbase)`` and speed changes need no re-timing of the input.

Continuation convention (all roads)
-----------------------------------
Outside its ``extent`` a road is flat: before ``extent[0]`` and after ``extent[1]`` it holds a
constant (zero-order continuation). For analytic obstacles that constant is 0 before the
obstacle and 0 after it (a :class:`~suspension_gym.envs.roads.obstacles.Step` ends at its
height). A :class:`ProfileRoad` holds ``z[0]`` before its first grid point and ``z[-1]`` after its
last one, so it never jumps at its ends.

Derivative convention
---------------------
``slope(x)`` is the exact derivative of what ``elevation(x)`` returns. At a kink (grid point of a
profile, start of an obstacle) it is right-continuous: the slope of the piece that starts at
``x``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass, field
from numbers import Real

import numpy as np

__all__ = ["ProfileRoad", "Road", "ShiftedRoad", "SumRoad", "stack_profiles"]

# Snap tolerance, in ulps of |x| + |x0|, so that x computed as x0 + i*dx lands exactly on grid
# point i; without it rounding can put it 1 ulp before the point and return the previous
# segment's slope. A few ulps only, so off-grid points keep full accuracy on any grid.
_GRID_SNAP = 8.0 * np.finfo(np.float64).eps


class Road(ABC):
    """Road elevation as a function of longitudinal distance.

    Subclasses implement :meth:`elevation`, :meth:`slope`, :attr:`extent` and ``length``
    (``extent[1] - extent[0]`` [m], or the obstacle's own length field); composition (``+``),
    shifting, sampling and tyre enveloping come from this base.
    """

    @abstractmethod
    def elevation(self, x: np.ndarray) -> np.ndarray:
        """Road elevation [m] at distances ``x`` [m] (any shape; returns the same shape)."""

    @abstractmethod
    def slope(self, x: np.ndarray) -> np.ndarray:
        """Road slope dz/dx [-] at distances ``x`` [m]: the exact, right-continuous derivative."""

    @property
    @abstractmethod
    def extent(self) -> tuple[float, float]:
        """``(x_start, x_end)`` [m]: the road is constant (flat) outside this interval."""

    # Every road has ``length`` [m], the span of its non-flat part. It is only annotated here:
    # obstacles carry it as a dataclass field, and an inherited property would become that
    # field's default. Other roads get it from ``_ExtentLength``.
    length: float

    def sample(self, x0: float, dx: float, n: int) -> ProfileRoad:
        """Sample the road on the uniform grid ``x0 + dx * arange(n)``.

        Parameters
        ----------
        x0 : float
            First grid point [m].
        dx : float
            Grid step [m], positive.
        n : int
            Number of grid points, at least 2.

        Returns
        -------
        ProfileRoad
            Piecewise-linear interpolant of the samples. Features shorter than ``dx`` are
            not resolved; choose ``dx`` well below the shortest obstacle length.
        """
        if not dx > 0:
            raise ValueError(f"dx must be positive, got {dx!r}")
        if n < 2:
            raise ValueError(f"n must be at least 2, got {n!r}")
        x = x0 + dx * np.arange(n)
        return ProfileRoad(x0=float(x0), dx=float(dx), z=self.elevation(x))

    def shifted(self, distance: float = 0.0, elevation: float = 0.0) -> ShiftedRoad:
        """This road moved ``distance`` [m] forward and ``elevation`` [m] up."""
        return ShiftedRoad(self, float(distance), float(elevation))

    def enveloped(self, contact_length: float = 0.2, dx: float | None = None) -> ProfileRoad:
        """Equivalent road seen through a tyre contact patch (moving average).

        See :func:`suspension_gym.envs.roads.envelope.contact_patch_average`.
        """
        from .envelope import contact_patch_average  # the filter module builds on this one

        return contact_patch_average(self, contact_length, dx)

    def __add__(self, other: object) -> Road:
        if isinstance(other, Road):
            return SumRoad((self, other))
        if isinstance(other, Real) and not isinstance(other, bool):
            return SumRoad((self,), offset=float(other))
        return NotImplemented

    def __radd__(self, other: object) -> Road:
        # sum(roads) starts from the integer 0.
        if isinstance(other, Real) and not isinstance(other, bool):
            return SumRoad((self,), offset=float(other))
        return NotImplemented


class _ExtentLength:
    """Mixin: ``length`` [m] as the span of ``extent``, for roads without a length field."""

    @property
    def length(self) -> float:
        """Length [m] of the non-flat part, ``extent[1] - extent[0]``."""
        start, end = self.extent  # type: ignore[attr-defined]
        return end - start


@dataclass(frozen=True, eq=False)
class ProfileRoad(_ExtentLength, Road):
    """Uniformly sampled road, linear between grid points.

    The canonical representation handed to simulators. A batched environment can stack many
    profiles (see :func:`stack_profiles`) and index ``z`` itself:
    ``i = (x - x0) / dx``, ``z[i0] + (i - i0) * (z[i0 + 1] - z[i0])``.

    Parameters
    ----------
    x0 : float
        Distance [m] of the first grid point.
    dx : float
        Grid step [m], positive.
    z : numpy.ndarray
        Elevations [m] at ``x0 + dx * arange(len(z))``; 1-D, at least 2 finite values. Stored
        as a read-only float64 copy.

    Notes
    -----
    Before ``x0`` the road holds ``z[0]``; after the last grid point it holds ``z[-1]``.
    """

    x0: float
    """Distance of the first grid point [m]."""
    dx: float
    """Grid step [m]."""
    z: np.ndarray = field(repr=False)
    """Elevation at the grid points [m], read-only float64."""

    def __post_init__(self) -> None:
        z = np.array(self.z, dtype=np.float64)
        if z.ndim != 1 or z.size < 2:
            raise ValueError(f"z must be 1-D with at least 2 points, got shape {z.shape}")
        if not np.all(np.isfinite(z)):
            raise ValueError(f"z must be finite; first bad index {int(np.argmin(np.isfinite(z)))}")
        if not (math.isfinite(self.dx) and self.dx > 0):
            raise ValueError(f"dx must be positive and finite, got {self.dx!r}")
        if not math.isfinite(self.x0):
            raise ValueError(f"x0 must be finite, got {self.x0!r}")
        z.setflags(write=False)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "x0", float(self.x0))
        object.__setattr__(self, "dx", float(self.dx))

    @property
    def n(self) -> int:
        """Number of grid points."""
        return self.z.size

    @property
    def x(self) -> np.ndarray:
        """Grid points [m]."""
        return self.x0 + self.dx * np.arange(self.n)

    @property
    def x_end(self) -> float:
        """Last grid point [m]."""
        return self.x0 + self.dx * (self.n - 1)

    @property
    def extent(self) -> tuple[float, float]:
        return (self.x0, self.x_end)

    def _locate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Segment index, fraction within it, and whether each point is on the grid span."""
        x = np.asarray(x, dtype=np.float64)
        u = (x - self.x0) / self.dx
        ur = np.rint(u)
        # Rounding in x - x0 scales with |x| and |x0|, not with the grid index.
        tol = _GRID_SNAP * (np.abs(x) + abs(self.x0)) / self.dx
        u = np.where(np.abs(u - ur) <= tol, ur, u)
        inside = (u >= 0.0) & (u < self.n - 1)
        uc = np.clip(u, 0.0, self.n - 1)
        # NaN distances must give NaN elevations, not an invalid integer cast.
        i = np.minimum(np.where(np.isnan(uc), 0.0, uc).astype(np.intp), self.n - 2)
        return i, uc - i, inside

    def elevation(self, x: np.ndarray) -> np.ndarray:
        i, t, _ = self._locate(x)
        # This form is exact at both ends of a segment (t = 0 and t = 1), so the grid values
        # and the flat continuation reproduce z bit for bit.
        return (1.0 - t) * self.z[i] + t * self.z[i + 1]

    def slope(self, x: np.ndarray) -> np.ndarray:
        i, t, inside = self._locate(x)
        seg = np.where(inside, (self.z[i + 1] - self.z[i]) / self.dx, 0.0)
        return np.where(np.isnan(t), np.nan, seg)

    def integral(self, x: np.ndarray) -> np.ndarray:
        """Exact antiderivative ``∫_{x0}^{x} z(s) ds`` [m^2] of the interpolant (flat ends)."""
        i, t, _ = self._locate(x)
        cum = np.concatenate(([0.0], np.cumsum(0.5 * self.dx * (self.z[1:] + self.z[:-1]))))
        zi, dz = self.z[i], self.z[i + 1] - self.z[i]
        inner = cum[i] + self.dx * (zi * t + 0.5 * dz * t * t)
        xa = np.asarray(x, dtype=np.float64)
        before = self.z[0] * np.minimum(xa - self.x0, 0.0)
        after = self.z[-1] * np.maximum(xa - self.x_end, 0.0)
        return inner + before + after


@dataclass(frozen=True, eq=False)
class SumRoad(_ExtentLength, Road):
    """Superposition of roads plus a constant offset.

    Parameters
    ----------
    terms : tuple of Road
        Roads whose elevations add (e.g. an ISO 8608 road plus obstacles).
    offset : float
        Constant elevation [m] added everywhere.
    """

    terms: tuple[Road, ...]
    """The superposed roads."""
    offset: float = 0.0
    """Constant elevation offset [m]."""

    def __post_init__(self) -> None:
        flat: list[Road] = []
        offset = float(self.offset)
        for term in self.terms:
            if isinstance(term, SumRoad):
                # Flatten nested sums so a + b + c evaluates in one pass.
                flat.extend(term.terms)
                offset += term.offset
            elif isinstance(term, Road):
                flat.append(term)
            else:
                raise TypeError(f"SumRoad terms must be Road instances, got {type(term).__name__}")
        object.__setattr__(self, "terms", tuple(flat))
        object.__setattr__(self, "offset", offset)

    @property
    def extent(self) -> tuple[float, float]:
        if not self.terms:
            return (0.0, 0.0)
        extents = [t.extent for t in self.terms]
        return (min(e[0] for e in extents), max(e[1] for e in extents))

    def elevation(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        total = np.full(x.shape, self.offset)
        for term in self.terms:
            total = total + term.elevation(x)
        return total

    def slope(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        total = np.zeros(x.shape)
        for term in self.terms:
            total = total + term.slope(x)
        return total


@dataclass(frozen=True, eq=False)
class ShiftedRoad(_ExtentLength, Road):
    """A road moved along and above the track: ``z(x) = road.z(x - distance) + elevation``.

    Parameters
    ----------
    road : Road
        The road to shift.
    distance : float
        Forward shift [m].
    elevation_offset : float
        Upward shift [m].
    """

    road: Road
    """The road that is shifted."""
    distance: float = 0.0
    """Forward shift [m]."""
    elevation_offset: float = 0.0
    """Upward shift [m]."""

    @property
    def extent(self) -> tuple[float, float]:
        start, end = self.road.extent
        return (start + self.distance, end + self.distance)

    def elevation(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        return self.road.elevation(x - self.distance) + self.elevation_offset

    def slope(self, x: np.ndarray) -> np.ndarray:
        return self.road.slope(np.asarray(x, dtype=np.float64) - self.distance)


def stack_profiles(profiles: Sequence[ProfileRoad], n: int | None = None) -> np.ndarray:
    """Stack profiles that share ``x0`` and ``dx`` into an ``(N, n)`` elevation array [m].

    Shorter profiles are padded with their last value, which is exactly how a single
    :class:`ProfileRoad` continues beyond its end, so indexing the stack matches
    ``profile.elevation``.

    Parameters
    ----------
    profiles : sequence of ProfileRoad
        Profiles with identical ``x0`` and ``dx``.
    n : int, optional
        Columns of the result; default the longest profile. Longer profiles are truncated.

    Returns
    -------
    numpy.ndarray
        Shape ``(len(profiles), n)``, float64.
    """
    if not profiles:
        raise ValueError("stack_profiles needs at least one profile")
    x0, dx = profiles[0].x0, profiles[0].dx
    for k, p in enumerate(profiles):
        if p.x0 != x0 or p.dx != dx:
            raise ValueError(
                f"profile {k} has x0={p.x0}, dx={p.dx}; expected x0={x0}, dx={dx} "
                "(resample with Road.sample first)"
            )
    n = max(p.n for p in profiles) if n is None else int(n)
    out = np.empty((len(profiles), n))
    for k, p in enumerate(profiles):
        m = min(n, p.n)
        out[k, :m] = p.z[:m]
        out[k, m:] = p.z[-1]
    return out
