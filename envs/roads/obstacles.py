"""Discrete road obstacles as analytic functions of distance.

Every obstacle starts at ``position`` [m] and occupies ``[position, position + span)``; it is
exactly 0 before, and 0 after (a :class:`Step` stays at its height). Shapes follow the papers in
``shared/seeds``:

* seed 001 (``001_01f27f058d4b0ec3.txt``, section 3.2.1): ±0.075 m steps, a two-period cosine
  depression (depth 0.075 m, wavelength 3 m, eqs 13-15) and a half-sine speed bump
  (0.1 m x 5 m, the second eq 15), all at 60 km/h;
* seed 000 (``000_2757edbcc49af7e7.txt``, section 4.2): a triangular obstacle 44 mm high on an
  85 mm base and a rectangular one 44 mm high and 200 mm long, crossed at about 12 km/h.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np

from ..checks import check_positive
from .base import Road, _ExtentLength

__all__ = [
    "SEED000_SPEED",
    "SEED001_SPEED",
    "CosineBump",
    "CosineDepression",
    "HalfSineBump",
    "Pothole",
    "RectangularObstacle",
    "Step",
    "TriangularObstacle",
    "seed000_rectangular",
    "seed000_triangular",
    "seed001_cosine_depression",
    "seed001_speed_bump",
    "seed001_step_down",
    "seed001_step_up",
]

SEED001_SPEED = 60.0 / 3.6
"""Vehicle speed of all seed 001 road cases [m/s] (60 km/h)."""
SEED000_SPEED = 12.0 / 3.6
"""Approximate crossing speed of the seed 000 obstacles [m/s] (~12 km/h)."""


def _is_real(value: object) -> bool:
    return isinstance(value, Real) and not isinstance(value, bool)


def _is_integer(value: object) -> bool:
    return isinstance(value, Integral) and not isinstance(value, bool)


def _positive(owner: object, name: str) -> None:
    check_positive(owner, name)


def _nonzero(owner: object, name: str) -> None:
    value = getattr(owner, name)
    if not (_is_real(value) and math.isfinite(value) and value != 0):
        raise ValueError(
            f"{type(owner).__name__}.{name} must be non-zero and finite, got {value!r}"
        )


def _finite(owner: object, name: str, minimum: float | None = None) -> None:
    value = getattr(owner, name)
    ok = _is_real(value) and math.isfinite(value)
    if not ok or (minimum is not None and value < minimum):
        bound = "" if minimum is None else f" and >= {minimum}"
        raise ValueError(f"{type(owner).__name__}.{name} must be finite{bound}, got {value!r}")


class _Obstacle(Road):
    """Shared evaluation: shape on ``[0, span)`` of the local coordinate, constant outside."""

    position: float

    @property
    def _span(self) -> float:
        raise NotImplementedError

    @property
    def _after(self) -> float:
        return 0.0

    def _shape(self, u: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _shape_slope(self, u: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    @property
    def extent(self) -> tuple[float, float]:
        return (self.position, self.position + self._span)

    def _eval(self, x: np.ndarray, inner, after: float) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        start, end = self.extent
        # clip bounds +-inf and keeps NaN, which no comparison below selects: NaN stays NaN.
        out = np.array(inner(np.clip(x - start, 0.0, self._span)), dtype=np.float64)
        # Compare x itself with the extent: x - position can round to just below span at
        # x == end and leave a residue of a few ulps where the road must be flat.
        out[x < start] = 0.0
        out[x >= end] = after
        return out

    def elevation(self, x: np.ndarray) -> np.ndarray:
        return self._eval(x, self._shape, self._after)

    def slope(self, x: np.ndarray) -> np.ndarray:
        return self._eval(x, self._shape_slope, 0.0)


@dataclass(frozen=True, eq=True)
class Step(_ExtentLength, _Obstacle):
    """Step up (``height > 0``) or down (``height < 0``) with a linear ramp.

    ``z = height * (x - position) / ramp`` on the ramp, ``height`` after it. The default
    10 mm ramp keeps the road continuous (a true discontinuity has an infinite vertical
    velocity ``V dz/dx``) while staying far shorter than any tyre contact patch; ``ramp=0``
    gives the mathematical step (right-continuous, slope 0 everywhere). Seed 001 applies
    ±0.075 m with a Simulink step block.
    """

    height: float
    """Height change [m]; positive up, negative down, non-zero."""
    position: float = 0.0
    """Distance where the ramp starts [m]."""
    ramp: float = 0.01
    """Length of the linear ramp [m], >= 0."""

    def __post_init__(self) -> None:
        _nonzero(self, "height")
        _finite(self, "position")
        _finite(self, "ramp", minimum=0.0)

    @property
    def _span(self) -> float:
        return self.ramp

    @property
    def _after(self) -> float:
        return self.height

    def _shape(self, u: np.ndarray) -> np.ndarray:
        return self.height * u / self.ramp if self.ramp > 0 else np.full(u.shape, self.height)

    def _shape_slope(self, u: np.ndarray) -> np.ndarray:
        return np.full(u.shape, self.height / self.ramp if self.ramp > 0 else 0.0)


@dataclass(frozen=True, eq=True)
class CosineDepression(_ExtentLength, _Obstacle):
    """Consecutive cosine dips: ``z = depth / 2 * (cos(2π (x - position) / wavelength) - 1)``.

    Seed 001, eq 13 with ``ω = 2π V / λ`` (eq 15): depth 0.075 m, wavelength 3 m, two periods
    (its Fig. 7). The paper writes the front input with ``t - τ``; read literally that starts
    with a jump, so the shape here starts at zero phase and the rear wheel gets its delay
    ``(a + b) / V`` from the geometry, by sampling the same road one wheelbase behind.
    """

    depth: float
    """Depth of each dip [m], positive (the road goes down to ``-depth``)."""
    wavelength: float
    """Length of one period [m], positive."""
    position: float = 0.0
    """Distance where the first dip starts [m]."""
    periods: int = 2
    """Number of periods, >= 1."""

    def __post_init__(self) -> None:
        _positive(self, "depth")
        _positive(self, "wavelength")
        _finite(self, "position")
        if not (_is_integer(self.periods) and self.periods >= 1):
            raise ValueError(
                f"CosineDepression.periods must be an integer >= 1, got {self.periods!r}"
            )

    @property
    def _span(self) -> float:
        return self.periods * self.wavelength

    def _shape(self, u: np.ndarray) -> np.ndarray:
        return 0.5 * self.depth * (np.cos(2.0 * np.pi * u / self.wavelength) - 1.0)

    def _shape_slope(self, u: np.ndarray) -> np.ndarray:
        k = 2.0 * np.pi / self.wavelength
        return -0.5 * self.depth * k * np.sin(k * u)


@dataclass(frozen=True, eq=True)
class HalfSineBump(_Obstacle):
    """Half-sine speed bump: ``z = height * sin(π (x - position) / length)``.

    Seed 001, second eq 15 (speed reducer after the Peruvian MTC criteria): ``h = 0.1 m``,
    ``L = 5 m``, ``d = 0``. The slope jumps at both ends (``±π h / L``).
    """

    height: float
    """Peak height [m], positive."""
    length: float
    """Base length [m], positive."""
    position: float = 0.0
    """Distance where the bump starts [m]."""

    def __post_init__(self) -> None:
        _positive(self, "height")
        _positive(self, "length")
        _finite(self, "position")

    @property
    def _span(self) -> float:
        return self.length

    def _shape(self, u: np.ndarray) -> np.ndarray:
        return self.height * np.sin(np.pi * u / self.length)

    def _shape_slope(self, u: np.ndarray) -> np.ndarray:
        k = np.pi / self.length
        return self.height * k * np.cos(k * u)


@dataclass(frozen=True, eq=True)
class TriangularObstacle(_Obstacle):
    """Triangular obstacle: linear up to ``height`` at the apex, linear back down.

    Seed 000 (section 4.2, Fig. 5): "an unevenness of 44 mm with a base length of 85 mm",
    chosen so the wheel moves up and then straight down. The figure is not in the text, so
    the apex is assumed central (``apex_fraction = 0.5``).
    """

    height: float
    """Apex height [m], positive."""
    length: float
    """Base length [m], positive."""
    position: float = 0.0
    """Distance where the base starts [m]."""
    apex_fraction: float = 0.5
    """Apex distance from the start as a fraction of ``length``, in (0, 1)."""

    def __post_init__(self) -> None:
        _positive(self, "height")
        _positive(self, "length")
        _finite(self, "position")
        if not (_is_real(self.apex_fraction) and 0.0 < self.apex_fraction < 1.0):
            raise ValueError(
                f"TriangularObstacle.apex_fraction must be in (0, 1), got {self.apex_fraction!r}"
            )

    @property
    def _span(self) -> float:
        return self.length

    def _shape(self, u: np.ndarray) -> np.ndarray:
        a = self.apex_fraction * self.length
        return np.where(
            u < a, self.height * u / a, self.height * (self.length - u) / (self.length - a)
        )

    def _shape_slope(self, u: np.ndarray) -> np.ndarray:
        a = self.apex_fraction * self.length
        return np.where(u < a, self.height / a, -self.height / (self.length - a))


@dataclass(frozen=True, eq=True)
class RectangularObstacle(_Obstacle):
    """Rectangular block with linear edge ramps inside its length.

    Seed 000 (section 4.2): 44 mm high, 200 mm long; the wheel's up and down motions are
    separated. ``length`` is the whole footprint, the flat top is ``length - 2 ramp``. The
    10 mm default ramps avoid a discontinuity (see :class:`Step`); ``ramp=0`` is a true
    rectangle.
    """

    height: float
    """Block height [m], positive."""
    length: float
    """Footprint length [m], positive."""
    position: float = 0.0
    """Distance where the block starts [m]."""
    ramp: float = 0.01
    """Length of each edge ramp [m], 0 <= ramp <= length / 2."""

    def __post_init__(self) -> None:
        _positive(self, "height")
        _positive(self, "length")
        _finite(self, "position")
        _finite(self, "ramp", minimum=0.0)
        if 2.0 * self.ramp > self.length:
            raise ValueError(
                f"RectangularObstacle.ramp must be at most length / 2 = {self.length / 2}, "
                f"got {self.ramp!r}"
            )

    @property
    def _span(self) -> float:
        return self.length

    def _shape(self, u: np.ndarray) -> np.ndarray:
        if self.ramp == 0:
            return np.full(u.shape, self.height)
        up = self.height * u / self.ramp
        down = self.height * (self.length - u) / self.ramp
        return np.minimum(np.minimum(up, down), self.height)

    def _shape_slope(self, u: np.ndarray) -> np.ndarray:
        if self.ramp == 0:
            return np.zeros(u.shape)
        k = self.height / self.ramp
        return np.where(u < self.ramp, k, np.where(u < self.length - self.ramp, 0.0, -k))


@dataclass(frozen=True, eq=True)
class CosineBump(_Obstacle):
    """One-period raised cosine: ``z = height / 2 * (1 - cos(2π (x - position) / length))``.

    ``height > 0`` is a bump, ``height < 0`` a pothole (see :func:`Pothole`); value and slope
    are continuous everywhere.
    """

    height: float
    """Peak elevation [m], non-zero; negative for a pothole."""
    length: float
    """Base length [m], positive."""
    position: float = 0.0
    """Distance where the bump starts [m]."""

    def __post_init__(self) -> None:
        _nonzero(self, "height")
        _positive(self, "length")
        _finite(self, "position")

    @property
    def _span(self) -> float:
        return self.length

    def _shape(self, u: np.ndarray) -> np.ndarray:
        return 0.5 * self.height * (1.0 - np.cos(2.0 * np.pi * u / self.length))

    def _shape_slope(self, u: np.ndarray) -> np.ndarray:
        k = 2.0 * np.pi / self.length
        return 0.5 * self.height * k * np.sin(k * u)


def Pothole(depth: float, length: float, position: float = 0.0) -> CosineBump:
    """Cosine pothole ``depth`` [m] deep (positive) and ``length`` [m] long, from ``position``."""
    if not (_is_real(depth) and math.isfinite(depth) and depth > 0):
        raise ValueError(f"Pothole.depth must be positive, got {depth!r}")
    return CosineBump(height=-float(depth), length=length, position=position)


def seed001_step_up(position: float = 0.0, ramp: float = 0.01) -> Step:
    """Seed 001 case 1: +0.075 m step (Fig. 5), crossed at :data:`SEED001_SPEED`."""
    return Step(height=0.075, position=position, ramp=ramp)


def seed001_step_down(position: float = 0.0, ramp: float = 0.01) -> Step:
    """Seed 001 case 2: -0.075 m step (Fig. 6), crossed at :data:`SEED001_SPEED`."""
    return Step(height=-0.075, position=position, ramp=ramp)


def seed001_cosine_depression(position: float = 0.0) -> CosineDepression:
    """Seed 001 case 3: two cosine dips, depth 0.075 m, wavelength 3 m (eqs 13-15, Fig. 7)."""
    return CosineDepression(depth=0.075, wavelength=3.0, position=position, periods=2)


def seed001_speed_bump(position: float = 0.0) -> HalfSineBump:
    """Seed 001 case 4: half-sine speed bump, 0.1 m x 5 m, ``d = 0`` (second eq 15, Fig. 8)."""
    return HalfSineBump(height=0.1, length=5.0, position=position)


def seed000_triangular(position: float = 0.0) -> TriangularObstacle:
    """Seed 000 triangular obstacle: 44 mm high, 85 mm base, crossed at :data:`SEED000_SPEED`."""
    return TriangularObstacle(height=0.044, length=0.085, position=position)


def seed000_rectangular(position: float = 0.0, ramp: float = 0.01) -> RectangularObstacle:
    """Seed 000 rectangular obstacle: 44 mm high, 200 mm long, at :data:`SEED000_SPEED`."""
    return RectangularObstacle(height=0.044, length=0.2, position=position, ramp=ramp)
