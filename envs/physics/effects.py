"""The catalogue of switchable nonlinear / unmodelled effects (SI units).

Every model accepts an :class:`Effects` set. An absent effect is ``None`` (off). The names
are stable: they are YAML keys, diagnosis candidates and ``info`` fields.

Sign convention (see :mod:`.params`): suspension deflection ``d`` = sprung minus unsprung
displacement, positive in extension (rebound); ``d_dot > 0`` is rebound, ``< 0`` compression.
Element forces are *tension positive*: a positive strut force pulls body and wheel together.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar

from .params import ZenerMount, _coerce_floats, check_positive


@dataclass(frozen=True)
class DamperAsymmetry:
    """Bilinear damper: different coefficients in rebound and compression.

    Replaces the linear suspension damping of every strut.
    """

    nonlinear: ClassVar[bool] = True
    """Whether the effect makes the dynamics nonlinear; nonlinear effects
    are removed to form a model's linear part."""

    rebound_damping: float
    """Coefficient while extending, d_dot > 0 [N s/m]."""
    compression_damping: float
    """Coefficient while compressing, d_dot < 0 [N s/m]."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(self, "rebound_damping", "compression_damping", allow_zero=True)


@dataclass(frozen=True)
class DamperKnee:
    """Knee-shaped damper: above ``knee_velocity`` the damping slope becomes
    ``high_speed_ratio`` times the low-speed one, in rebound and compression.

    Digressive (blow-off valves opening, ``high_speed_ratio < 1``) is how most road dampers
    are built; progressive (``> 1``) exists too. It shapes whichever damper the strut has: the
    linear damping or the two sides of ``damper_asymmetry``, so the low-speed coefficient is
    that damper's and the force stays continuous at the knee::

        F = c v                                        |v| <= knee_velocity
        F = c sign(v) (knee_velocity + r (|v| - knee_velocity))   beyond
    """

    nonlinear: ClassVar[bool] = True
    """Whether the effect makes the dynamics nonlinear; nonlinear effects
    are removed to form a model's linear part."""

    knee_velocity: float
    """Strut speed at the knee, both sides [m/s]."""
    high_speed_ratio: float
    """Slope above the knee over the slope below it [-] (< 1 digressive, > 1 progressive)."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(self, "knee_velocity")
        check_positive(self, "high_speed_ratio", allow_zero=True)


@dataclass(frozen=True)
class CoulombFriction:
    """Dry friction in the strut (seals, bushings): F = friction_force tanh(d_dot / v_s).

    The tanh regularisation keeps the right-hand side Lipschitz so a fixed-step integrator
    and ``solve_ivp`` agree; ``smoothing_velocity`` well below typical strut speeds
    (0.05-0.5 m/s) makes it indistinguishable from the discontinuous law.
    """

    nonlinear: ClassVar[bool] = True
    """Whether the effect makes the dynamics nonlinear; nonlinear effects
    are removed to form a model's linear part."""

    friction_force: float
    """Break-away / sliding friction force magnitude [N]."""
    smoothing_velocity: float = 0.01
    """Velocity scale of the tanh regularisation [m/s]."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(self, "friction_force", allow_zero=True)
        check_positive(self, "smoothing_velocity")


@dataclass(frozen=True)
class BumpStop:
    """Linear end stops: extra stiffness beyond the free travel, in compression and rebound.

    The compression stop engages when ``d < -clearance``, the rebound stop when
    ``d > rebound_clearance``. Each side has its own stiffness; a side with zero stiffness has
    no stop (a compression-only bump stop is ``rebound_stiffness: 0``), but not both.
    """

    nonlinear: ClassVar[bool] = True
    """Whether the effect makes the dynamics nonlinear; nonlinear effects
    are removed to form a model's linear part."""

    clearance: float
    """Free compression travel from static ride height [m]."""
    stiffness: float
    """Compression-stop stiffness once engaged [N/m] (0 = no compression stop)."""
    rebound_clearance: float | None = None
    """Free rebound travel [m]; defaults to ``clearance``."""
    rebound_stiffness: float | None = None
    """Rebound-stop stiffness once engaged [N/m]; defaults to ``stiffness`` (0 = no rebound stop)."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(self, "clearance")
        check_positive(self, "stiffness", allow_zero=True)
        if self.rebound_clearance is None:
            object.__setattr__(self, "rebound_clearance", self.clearance)
        if self.rebound_stiffness is None:
            object.__setattr__(self, "rebound_stiffness", self.stiffness)
        check_positive(self, "rebound_clearance")
        check_positive(self, "rebound_stiffness", allow_zero=True)
        if self.stiffness == 0 and self.rebound_stiffness == 0:
            raise ValueError("BumpStop.stiffness and BumpStop.rebound_stiffness are both 0: no stop at all")

    @property
    def max_stiffness(self) -> float:
        """Stiffer of the two stops [N/m] (sizes integration steps)."""
        return max(self.stiffness, self.rebound_stiffness)


@dataclass(frozen=True)
class TireLiftoff:
    """Unilateral tyre contact: the tyre can push on the road but never pull.

    The total tyre force (static load plus dynamic force) is clipped at zero, so the
    dynamic tyre load cannot fall below minus the static load. No parameters.
    """

    nonlinear: ClassVar[bool] = True
    """Whether the effect makes the dynamics nonlinear; nonlinear effects
    are removed to form a model's linear part."""


@dataclass(frozen=True)
class TireContact:
    """Nonlinear unilateral tyre-road contact (seed 000, Table 4).

    Compressive contact force ``F = stiffness * delta**exponent + damping * delta_dot``
    for penetration ``delta > 0``, clipped at zero (no adhesion). The static penetration
    follows from the static load. Replaces the linear tyre stiffness and damping.
    """

    nonlinear: ClassVar[bool] = True
    """Whether the effect makes the dynamics nonlinear; nonlinear effects
    are removed to form a model's linear part."""

    stiffness: float = 5.2e5
    """Contact stiffness [N/m**exponent]."""
    exponent: float = 1.1
    """Force exponent [-]."""
    damping: float = 4.8e3
    """Contact damping [N s/m]."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(self, "stiffness", "exponent")
        check_positive(self, "damping", allow_zero=True)


@dataclass(frozen=True)
class ActuatorLag:
    """Lag and pure delay between force command and force:
    ``m tau^2 F'' + tau F' + F = u(t - delay)``.

    ``second_order = m = 0`` is the first-order lag ``F' = (u(t-delay) - F)/tau``; ``m > 0`` a
    second-order actuator (servo valve, motor current loop) of natural frequency
    ``1 / (tau sqrt(m))`` and damping ratio ``1 / (2 sqrt(m))``, with the force rate a state.
    """

    nonlinear: ClassVar[bool] = False
    """Whether the effect makes the dynamics nonlinear (a lag and a delay are linear); nonlinear effects
    are removed to form a model's linear part."""

    time_constant: float
    """Lag time constant tau [s] (0 = no lag)."""
    delay: float = 0.0
    """Transport delay [s]; realised at the physics step (rounded to whole substeps)."""
    second_order: float = 0.0
    """Coefficient ``m`` [-] of ``tau^2 F''`` (0 = first order); needs ``time_constant > 0``."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(self, "time_constant", "delay", "second_order", allow_zero=True)
        if self.second_order > 0 and self.time_constant <= 0:
            raise ValueError("ActuatorLag.second_order > 0 needs time_constant > 0")

    @property
    def order(self) -> int:
        """States per actuator: 0 (no lag), 1 (force) or 2 (force and its rate)."""
        return 0 if self.time_constant <= 0 else 2 if self.second_order > 0 else 1


@dataclass(frozen=True)
class ActuatorLimits:
    """Force and slew-rate saturation of the actuator."""

    nonlinear: ClassVar[bool] = True
    """Whether the effect makes the dynamics nonlinear (the slew-rate limit clips the force rate);
    nonlinear effects are removed to form a model's linear part."""

    max_force: float = math.inf
    """Force saturation |F| <= max_force [N]."""
    max_rate: float = math.inf
    """Slew-rate saturation |dF/dt| <= max_rate [N/s]."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        for name in ("max_force", "max_rate"):
            value = getattr(self, name)
            if not (isinstance(value, float) and value > 0):
                raise ValueError(f"ActuatorLimits.{name} must be positive, got {value!r}")


@dataclass(frozen=True)
class MountViscoelasticity:
    """Part of the unsprung mass (an in-wheel motor) hung on a Zener rubber mount.

    The nominal model lumps ``mounted_mass`` rigidly into the unsprung mass; with this
    effect it becomes its own body, attached to the wheel through ``mount`` (seed 003).
    The in-wheel-motor model has its two mounts natively and rejects this effect.
    """

    nonlinear: ClassVar[bool] = False
    """Whether the effect makes the dynamics nonlinear (a Zener mount is linear); nonlinear effects
    are removed to form a model's linear part."""

    mounted_mass: float
    """Mass moved out of the unsprung mass onto the mount [kg]."""
    mount: ZenerMount = dataclasses.field(default_factory=lambda: ZenerMount(alpha=0.04894))
    """The mount's material and geometric factor."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(self, "mounted_mass")
        if isinstance(self.mount, dict):
            object.__setattr__(self, "mount", ZenerMount(**self.mount))
        if not isinstance(self.mount, ZenerMount):
            raise ValueError("MountViscoelasticity.mount must be a ZenerMount")


EFFECT_TYPES: dict[str, type] = {
    "damper_asymmetry": DamperAsymmetry,
    "damper_knee": DamperKnee,
    "coulomb_friction": CoulombFriction,
    "bump_stop": BumpStop,
    "tire_liftoff": TireLiftoff,
    "tire_contact": TireContact,
    "actuator_lag": ActuatorLag,
    "actuator_limits": ActuatorLimits,
    "mount_viscoelasticity": MountViscoelasticity,
}
"""Catalogue name -> parameter class. Adding an effect is one class here plus its entry; the
registry test (``tests/physics/test_effect_registry.py``) names every consumer it must reach."""

NONLINEAR_EFFECTS: tuple[str, ...] = tuple(n for n, cls in EFFECT_TYPES.items() if cls.nonlinear)
"""Effects removed to form a model's linear part (they leave the state layout unchanged)."""


@dataclass(frozen=True)
class Effects:
    """A set of switched-on effects; each field is an effect's parameters or ``None`` (off)."""

    damper_asymmetry: DamperAsymmetry | None = None
    damper_knee: DamperKnee | None = None
    coulomb_friction: CoulombFriction | None = None
    bump_stop: BumpStop | None = None
    tire_liftoff: TireLiftoff | None = None
    tire_contact: TireContact | None = None
    actuator_lag: ActuatorLag | None = None
    actuator_limits: ActuatorLimits | None = None
    mount_viscoelasticity: MountViscoelasticity | None = None

    def __post_init__(self) -> None:
        for name, cls in EFFECT_TYPES.items():
            value = getattr(self, name)
            if value is not None and not isinstance(value, cls):
                raise ValueError(f"Effects.{name} must be a {cls.__name__} or None, got {value!r}")

    @classmethod
    def from_mapping(cls, mapping: dict[str, Any] | None) -> Effects:
        """Build from ``{name: {param: value}}`` (YAML form). ``True``/``{}`` = defaults.

        Unknown effect or parameter names raise ``ValueError`` listing the valid ones.
        """
        if mapping is None:
            return cls()
        if isinstance(mapping, Effects):
            return mapping
        if not isinstance(mapping, dict):
            raise ValueError(f"effects must be a mapping of effect name -> parameters, got {mapping!r}")
        kwargs = {}
        for name, params in mapping.items():
            if name not in EFFECT_TYPES:
                raise ValueError(
                    f"unknown effect {name!r}; valid effects: {', '.join(EFFECT_TYPES)}"
                )
            if params is None or params is False:
                continue
            kwargs[name] = make_effect(name, {} if params is True else params)
        return cls(**kwargs)

    def to_mapping(self) -> dict[str, dict[str, Any]]:
        """The YAML form (inverse of :meth:`from_mapping`)."""
        out = {}
        for name in EFFECT_TYPES:
            value = getattr(self, name)
            if value is not None:
                out[name] = _to_plain(value)
        return out

    @property
    def active(self) -> tuple[str, ...]:
        """Names of the switched-on effects."""
        return tuple(n for n in EFFECT_TYPES if getattr(self, n) is not None)

    @property
    def nonlinear(self) -> bool:
        """True if any effect makes the dynamics nonlinear (lag/delay/mounts stay linear)."""
        if self.actuator_limits is not None and math.isfinite(self.actuator_limits.max_rate):
            return True
        # Force saturation alone clips the command: the dynamics stay linear.
        return any(getattr(self, n) is not None for n in NONLINEAR_EFFECTS if n != "actuator_limits")

    def replace(self, **changes) -> Effects:
        """A copy with effects added (parameter objects or mappings) or removed (``None``)."""
        resolved = {
            k: (make_effect(k, v) if isinstance(v, dict) else v) for k, v in changes.items()
        }
        return dataclasses.replace(self, **resolved)


def make_effect(name: str, params: dict[str, Any]) -> Any:
    """Construct effect ``name`` from a parameter mapping, rejecting unknown parameters."""
    if name not in EFFECT_TYPES:
        raise ValueError(f"unknown effect {name!r}; valid effects: {', '.join(EFFECT_TYPES)}")
    cls = EFFECT_TYPES[name]
    if not isinstance(params, dict):
        raise ValueError(f"parameters of effect {name!r} must be a mapping, got {params!r}")
    valid = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(params) - set(valid))
    if unknown:
        raise ValueError(
            f"unknown parameter(s) {unknown} for effect {name!r}; valid: {valid or 'none'}"
        )
    try:
        return cls(**params)
    except TypeError as exc:
        raise ValueError(f"effect {name!r}: {exc}") from None


def _to_plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj):
        return {f.name: _to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    return obj
