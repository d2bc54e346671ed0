"""Force laws of the independent truth family, written from component physics, not the catalogue.

Plain floats and numpy only: nothing here imports the model code (``envs.physics``), so the
truth family cannot inherit a modelling choice of the diagnosis it is meant to test. Every
law is a frozen dataclass with SI units; ``force(...)`` returns the force the element
exerts and is defined for scalar floats (the integrators call it once per stage).

Sign conventions (as in the log format): the strut deflection ``d`` is sprung minus
unsprung displacement [m], positive in rebound (extension); ``v = dd/dt`` [m/s] is positive
in rebound. A strut force is a *tension* [N]: positive pulls body and wheel together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


def _check(obj, *names: str, allow_zero: bool = False) -> None:
    for n in names:
        v = getattr(obj, n)
        if not (math.isfinite(v) and (v >= 0 if allow_zero else v > 0)):
            raise ValueError(f"{type(obj).__name__}.{n} must be {'>= 0' if allow_zero else '> 0'}, got {v!r}")


@dataclass(frozen=True)
class KneeDamper:
    """One side of a damper: slope ``c_low`` below the knee velocity, ``c_high`` above it.

    Digressive when ``c_high < c_low`` (blow-off valve opening), progressive when larger.
    ``smooth`` [m/s] rounds the knee (hyperbolic blend, 0 = sharp piecewise-linear).
    """

    c_low: float
    """Slope below the knee [N s/m]."""
    c_high: float
    """Slope above the knee [N s/m]."""
    knee: float
    """Knee velocity [m/s]."""
    smooth: float = 0.0
    """Knee rounding velocity [m/s]."""

    def __post_init__(self) -> None:
        _check(self, "c_low", "knee")
        _check(self, "c_high", "smooth", allow_zero=True)

    def magnitude(self, speed: float) -> float:
        """Force [N] at relative speed ``speed >= 0`` [m/s]."""
        x = speed - self.knee
        if self.smooth > 0:
            ramp = 0.5 * (x + math.sqrt(x * x + self.smooth * self.smooth)) - 0.5 * (
                -self.knee + math.sqrt(self.knee * self.knee + self.smooth * self.smooth)
            )
        else:
            ramp = x if x > 0 else 0.0
        return self.c_low * speed + (self.c_high - self.c_low) * ramp


@dataclass(frozen=True)
class Damper:
    """Strut damper, separate rebound (v > 0) and compression (v < 0) characteristics."""

    rebound: KneeDamper
    compression: KneeDamper

    @classmethod
    def linear(cls, c: float) -> Damper:
        """A plain viscous damper of coefficient ``c`` [N s/m]."""
        side = KneeDamper(c, c, 1.0)
        return cls(side, side)

    def force(self, v: float) -> float:
        """Damper tension [N] at deflection rate ``v`` [m/s]."""
        return self.rebound.magnitude(v) if v > 0 else -self.compression.magnitude(-v)


@dataclass(frozen=True)
class StribeckFriction:
    """Seal/bushing friction: ``(Fc + (Fs - Fc) exp(-(v/vs)^2)) tanh(v/eps) + b v``."""

    sliding: float
    """Coulomb (sliding) level Fc [N]."""
    breakaway: float
    """Static (breakaway) level Fs >= Fc [N]."""
    stribeck_velocity: float
    """Stribeck velocity vs [m/s]."""
    viscous: float = 0.0
    """Viscous coefficient b [N s/m]."""
    regularization: float = 0.005
    """Velocity eps of the smooth sign [m/s]."""

    def __post_init__(self) -> None:
        _check(self, "sliding", "stribeck_velocity", "regularization")
        _check(self, "viscous", allow_zero=True)
        if self.breakaway < self.sliding:
            raise ValueError(f"StribeckFriction.breakaway must be >= sliding, got {self.breakaway!r}")

    def dry(self, v: float) -> float:
        """Velocity-weakening dry part [N] (no viscous term)."""
        level = self.sliding + (self.breakaway - self.sliding) * math.exp(
            -((v / self.stribeck_velocity) ** 2)
        )
        return level * math.tanh(v / self.regularization)

    def force(self, v: float) -> float:
        """Friction tension [N] at deflection rate ``v`` [m/s]."""
        return self.dry(v) + self.viscous * v


@dataclass(frozen=True)
class ProgressiveStop:
    """Rubber stop engaging beyond ``clearance``: ``k1 x + k3 x^3`` for engagement ``x > 0``.

    ``side="compression"`` engages when ``d < -clearance``, ``"rebound"`` when ``d > clearance``.
    """

    clearance: float
    """Free travel before contact [m]."""
    k1: float
    """Linear stiffness of the engaged stop [N/m]."""
    k3: float
    """Cubic stiffness [N/m^3] (progressive rubber)."""
    side: str = "compression"

    def __post_init__(self) -> None:
        _check(self, "clearance", "k1")
        _check(self, "k3", allow_zero=True)
        if self.side not in ("compression", "rebound"):
            raise ValueError(f"ProgressiveStop.side must be 'compression' or 'rebound', got {self.side!r}")

    def engagement(self, d: float) -> float:
        """Penetration into the stop [m] (0 when free)."""
        x = (-d if self.side == "compression" else d) - self.clearance
        return x if x > 0 else 0.0

    def magnitude(self, x: float) -> float:
        """Stop force [N] at engagement ``x >= 0`` [m]."""
        return self.k1 * x + self.k3 * x**3

    def force(self, d: float) -> float:
        """Stop tension [N] at deflection ``d`` [m] (negative in compression: pushes apart)."""
        f = self.magnitude(self.engagement(d))
        return -f if self.side == "compression" else f


@dataclass(frozen=True)
class MaxwellMount:
    """Generalised Maxwell (Wiechert) rubber mount: a spring ``k0`` plus spring-dashpot branches.

    Branch ``i`` of stiffness ``k_i`` [N/m] and relaxation rate ``r_i`` [1/s] has internal
    state ``s_i`` with ``ds_i/dt = r_i (delta - s_i)``; the mount force is
    ``k0 delta + sum k_i (delta - s_i)``. Complex stiffness ``k0 + sum k_i jw / (jw + r_i)``.
    """

    k0: float
    """Equilibrium stiffness [N/m]."""
    branches: tuple[tuple[float, float], ...] = field(default_factory=tuple)
    """``((k_i [N/m], r_i [1/s]), ...)``."""

    def __post_init__(self) -> None:
        _check(self, "k0")
        for k, r in self.branches:
            if not (k > 0 and r > 0):
                raise ValueError(f"MaxwellMount branch ({k!r}, {r!r}) must have positive stiffness and rate")

    def force(self, delta: float, states) -> float:
        """Mount force [N] at deflection ``delta`` [m] with branch states ``states`` [m]."""
        return self.k0 * delta + sum(k * (delta - s) for (k, _), s in zip(self.branches, states))

    def rates(self, delta: float, states) -> list[float]:
        """Branch state derivatives [m/s]."""
        return [r * (delta - s) for (_, r), s in zip(self.branches, states)]

    def complex_stiffness(self, omega):
        """Dynamic stiffness [N/m] at angular frequency ``omega`` [rad/s] (array ok)."""
        jw = 1j * omega
        return self.k0 + sum(k * jw / (jw + r) for k, r in self.branches)


@dataclass(frozen=True)
class SecondOrderActuator:
    """Force actuator ``f'' + 2 zeta wn f' + wn^2 f = wn^2 gain u(t - delay)``.

    ``natural_frequency=inf`` is a static actuator ``f = gain u(t - delay)``.
    """

    natural_frequency: float
    """wn [rad/s]."""
    damping_ratio: float
    """zeta [-]."""
    delay: float = 0.0
    """Dead time [s]."""
    gain: float = 1.0
    """Force per unit command (negative: reversed command) [-]."""

    def __post_init__(self) -> None:
        if not self.natural_frequency > 0:  # inf allowed: no dynamics (a static gain and dead time)
            raise ValueError(
                f"SecondOrderActuator.natural_frequency must be > 0, got {self.natural_frequency!r}"
            )
        _check(self, "damping_ratio")
        _check(self, "delay", allow_zero=True)
        if not (math.isfinite(self.gain) and self.gain != 0):
            raise ValueError(f"SecondOrderActuator.gain must be finite and non-zero, got {self.gain!r}")

    @property
    def dynamic(self) -> bool:
        """Whether the force lags the command (finite ``natural_frequency``)."""
        return math.isfinite(self.natural_frequency)

    @property
    def equivalent_time_constant(self) -> float:
        """First-order lag with the same low-frequency phase, ``2 zeta / wn`` [s] (0 if static)."""
        return 2.0 * self.damping_ratio / self.natural_frequency if self.dynamic else 0.0

    def acceleration(self, f: float, fdot: float, u_delayed: float) -> float:
        """``f''`` [N/s^2] given force, its rate and the delayed command."""
        wn = self.natural_frequency
        return wn * wn * (self.gain * u_delayed - f) - 2.0 * self.damping_ratio * wn * fdot


@dataclass(frozen=True)
class Tyre:
    """Radial tyre: ``F = k0 q + k2 q^2`` for compression ``q > 0`` [m], tangent ``stiffness`` at rest.

    ``nonlinearity`` is the share of the static tangent stiffness due to the quadratic term
    (``2 k2 q0 / stiffness``). ``liftoff``: the contact force cannot pull (``F = 0`` for
    ``q < 0``); without it the tyre continues linearly with slope ``k0`` (a bilateral spring).
    """

    stiffness: float
    """Tangent radial stiffness at the static load [N/m]."""
    static_load: float
    """Static wheel load [N]."""
    damping: float = 0.0
    """Radial damping [N s/m] (acts only in contact when ``liftoff``)."""
    nonlinearity: float = 0.0
    """Quadratic share of the static tangent stiffness [-], 0 <= . < 1."""
    liftoff: bool = False

    def __post_init__(self) -> None:
        _check(self, "stiffness", "static_load")
        _check(self, "damping", allow_zero=True)
        if not 0 <= self.nonlinearity < 1:
            raise ValueError(f"Tyre.nonlinearity must be in [0, 1), got {self.nonlinearity!r}")

    @property
    def static_deflection(self) -> float:
        """q0 [m], where ``F(q0) = static_load``."""
        return self.static_load / (self.stiffness * (1.0 - 0.5 * self.nonlinearity))

    @property
    def k0(self) -> float:
        """Linear coefficient [N/m]."""
        return self.stiffness * (1.0 - self.nonlinearity)

    @property
    def k2(self) -> float:
        """Quadratic coefficient [N/m^2]."""
        return self.stiffness * self.nonlinearity / (2.0 * self.static_deflection)

    def dynamic_load(self, penetration: float, rate: float) -> float:
        """Contact force minus static load [N], positive in compression.

        ``penetration`` = road minus wheel displacement from equilibrium [m], ``rate`` its
        derivative [m/s].
        """
        return self.compiled()(penetration, rate)

    def compiled(self):
        """:meth:`dynamic_load` as a closure over precomputed constants (the integrators' hot path)."""
        q0, k0, k2, c, w, lift = (
            self.static_deflection,
            self.k0,
            self.k2,
            self.damping,
            self.static_load,
            self.liftoff,
        )

        def load(penetration: float, rate: float) -> float:
            q = q0 + penetration
            if q >= 0:
                total = k0 * q + k2 * q * q + c * rate
                if lift and total < 0:
                    total = 0.0
            else:
                total = 0.0 if lift else k0 * q + c * rate
            return total - w

        return load


@dataclass(frozen=True)
class StrutLaw:
    """Everything acting across one strut (besides the actuator): spring, damper, friction, stops."""

    spring: float
    """Linear spring stiffness [N/m] (static preload excluded: deviations from equilibrium)."""
    damper: Damper
    friction: StribeckFriction | None = None
    stops: tuple[ProgressiveStop, ...] = ()
    position_damping: float = 0.0
    """Extra damping per unit |deflection| [N s/m per m]: a position-sensitive damper (no
    catalogue effect expresses it)."""

    def tension(self, d: float, v: float) -> float:
        """Strut tension [N] at deflection ``d`` [m] and rate ``v`` [m/s]."""
        f = self.spring * d + self.damper.force(v)
        if self.position_damping:
            f += self.position_damping * abs(d) * v
        if self.friction is not None:
            f += self.friction.force(v)
        for s in self.stops:
            f += s.force(d)
        return f
