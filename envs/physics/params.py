"""Vehicle parameter sets as validated, frozen dataclasses (SI units throughout).

Sign convention, used everywhere in the package: vertical displacements are positive
upwards and measured from static equilibrium; suspension *deflection* is sprung minus
unsprung displacement, positive in extension (rebound); tyre deflection is wheel minus
road displacement, so a compressed tyre has negative deflection. Dynamic tyre load is
positive when the tyre presses harder on the road than at rest.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import ClassVar

from ..checks import check_positive  # also imported from here by the effects

GRAVITY = 9.80665
"""Standard gravity [m/s^2]."""


def _coerce_floats(obj: object) -> None:
    # YAML gives ints for round numbers and (YAML 1.1) strings for "5e6": store floats so
    # equality, hashing and validation are uniform.
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, int) and not isinstance(value, bool):
            object.__setattr__(obj, f.name, float(value))
        elif isinstance(value, str):
            try:
                object.__setattr__(obj, f.name, float(value))
            except ValueError:
                raise ValueError(
                    f"{type(obj).__name__}.{f.name} must be a number, got {value!r}"
                ) from None


@dataclass(frozen=True)
class QuarterCarParams:
    """Two-degree-of-freedom quarter car.

    The names are the package's vocabulary (log manifests, diagnosis, configs).
    """

    model: ClassVar[str] = "quarter_car"
    """Model name in configs and log manifests (the key of :data:`PARAMS_BY_MODEL`)."""
    strut_damping_fields: ClassVar[tuple[str, ...]] = ("damping",)
    """The suspension-damper coefficients [N s/m], one field per strut."""
    spring_stiffness_fields: ClassVar[tuple[str, ...]] = ("spring_stiffness",)
    """The suspension-spring stiffnesses [N/m], one field per strut."""

    sprung_mass: float
    """Sprung (body) mass carried by one corner [kg]."""
    unsprung_mass: float
    """Unsprung mass: wheel, hub, brake, in-wheel motor if any [kg]."""
    spring_stiffness: float
    """Suspension spring stiffness at the wheel [N/m]."""
    damping: float
    """Suspension damper coefficient at the wheel [N s/m] (0 allowed)."""
    tire_stiffness: float
    """Vertical tyre stiffness [N/m]."""
    tire_damping: float = 0.0
    """Vertical tyre damping [N s/m] (0 allowed)."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(self, "sprung_mass", "unsprung_mass", "spring_stiffness", "tire_stiffness")
        check_positive(self, "damping", "tire_damping", allow_zero=True)

    @property
    def static_tire_load(self) -> float:
        """Static tyre load (sprung + unsprung weight) [N]."""
        return (self.sprung_mass + self.unsprung_mass) * GRAVITY

    @property
    def body_frequency(self) -> float:
        """Uncoupled body frequency with spring and tyre in series [Hz]."""
        k = self.spring_stiffness * self.tire_stiffness / (self.spring_stiffness + self.tire_stiffness)
        return math.sqrt(k / self.sprung_mass) / (2 * math.pi)

    @property
    def wheel_hop_frequency(self) -> float:
        """Uncoupled wheel-hop frequency, body held fixed [Hz]."""
        k = self.spring_stiffness + self.tire_stiffness
        return math.sqrt(k / self.unsprung_mass) / (2 * math.pi)

    @property
    def body_damping_ratio(self) -> float:
        """Damping ratio of the uncoupled body mode, c / (2 sqrt(k m_s)) [-]."""
        return self.damping / (2 * math.sqrt(self.spring_stiffness * self.sprung_mass))

    def replace(self, **changes: float) -> QuarterCarParams:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class ZenerMount:
    """Rubber mount as a Kelvin/Zener solid (seed 003, eqs 1-4).

    Material law sigma/eps = E0 + E1 s / (s + E1/C1); a mount of geometric factor
    ``alpha = A/h`` has stiffness ``k = alpha E`` and damping ``c = alpha C``.
    Defaults are seed 003 Table 3 (carbon-black rubber, 100 degC master curve).
    """

    alpha: float
    """Geometric factor A/h: equivalent cross-section over axial thickness [m]."""
    E0: float = 5.9814e6
    """Relaxed (equilibrium) Young's modulus [Pa]."""
    E1: float = 0.5261e6
    """Young's modulus of the Maxwell branch [Pa]."""
    C1: float = 0.0045e6
    """Dissipation rate of the Maxwell branch [Pa s]."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(self, "alpha", "E0", "E1", "C1")

    @property
    def static_stiffness(self) -> float:
        """k_0 = alpha E0 [N/m]."""
        return self.alpha * self.E0

    @property
    def branch_stiffness(self) -> float:
        """k_1 = alpha E1 [N/m]."""
        return self.alpha * self.E1

    @property
    def branch_damping(self) -> float:
        """c_1 = alpha C1 [N s/m]."""
        return self.alpha * self.C1

    @property
    def relaxation_rate(self) -> float:
        """E1 / C1, corner of the viscoelastic high-pass [rad/s]."""
        return self.E1 / self.C1


@dataclass(frozen=True)
class InWheelParams:
    """Quarter car with an in-wheel motor on two rubber mounts (seed 003, eqs 5-10, Fig. 4).

    Masses from the road up: wheel (m1) - lower mount - motor (m2) - upper mount -
    suspension arm (m3) - spring/damper - chassis (m4). ``lower_mount``/``upper_mount``
    set to ``None`` make that mount rigid; with both rigid the model *is* the quarter car
    with unsprung mass m1 + m2 + m3 (see :meth:`rigid_equivalent`).
    """

    model: ClassVar[str] = "in_wheel_quarter_car"
    """Model name in configs and log manifests (the key of :data:`PARAMS_BY_MODEL`)."""
    strut_damping_fields: ClassVar[tuple[str, ...]] = ("damping",)
    """The suspension-damper coefficients [N s/m], one field per strut."""
    spring_stiffness_fields: ClassVar[tuple[str, ...]] = ("spring_stiffness",)
    """The suspension-spring stiffnesses [N/m], one field per strut."""

    wheel_mass: float
    """m1, wheel [kg]."""
    motor_mass: float
    """m2, in-wheel motor [kg] (0 allowed only with both mounts rigid)."""
    arm_mass: float
    """m3, suspension arm / upright [kg]."""
    chassis_mass: float
    """m4, chassis share of the corner [kg]."""
    tire_stiffness: float
    """k1 [N/m]."""
    spring_stiffness: float
    """k4 [N/m]."""
    damping: float
    """c4 [N s/m]."""
    tire_damping: float = 0.0
    """Vertical tyre damping [N s/m]."""
    lower_mount: ZenerMount | None = field(default_factory=lambda: ZenerMount(alpha=0.04894))
    """Mount between wheel and motor rotor (k_{2,0}, k_{2,1}, c_{2,1}); None = rigid."""
    upper_mount: ZenerMount | None = field(default_factory=lambda: ZenerMount(alpha=0.04894))
    """Mount between motor stator and suspension arm (k_{3,*}, c_{3,1}); None = rigid."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(self, "wheel_mass", "arm_mass", "chassis_mass")
        check_positive(self, "tire_stiffness", "spring_stiffness")
        check_positive(self, "motor_mass", "damping", "tire_damping", allow_zero=True)
        for name in ("lower_mount", "upper_mount"):
            mount = getattr(self, name)
            if isinstance(mount, dict):
                object.__setattr__(self, name, ZenerMount(**mount))
            elif mount is not None and not isinstance(mount, ZenerMount):
                raise ValueError(f"InWheelParams.{name} must be a ZenerMount or None")
        if self.motor_mass == 0 and (self.lower_mount or self.upper_mount):
            raise ValueError("InWheelParams.motor_mass must be positive when a mount is elastic")

    @property
    def unsprung_mass(self) -> float:
        """m1 + m2 + m3 [kg]."""
        return self.wheel_mass + self.motor_mass + self.arm_mass

    @property
    def rigid(self) -> bool:
        """True when both mounts are rigid."""
        return self.lower_mount is None and self.upper_mount is None

    def rigid_equivalent(self) -> QuarterCarParams:
        """The quarter car these parameters reduce to with infinitely stiff mounts."""
        return QuarterCarParams(
            sprung_mass=self.chassis_mass,
            unsprung_mass=self.unsprung_mass,
            spring_stiffness=self.spring_stiffness,
            damping=self.damping,
            tire_stiffness=self.tire_stiffness,
            tire_damping=self.tire_damping,
        )

    def replace(self, **changes) -> InWheelParams:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class HalfCarParams:
    """Six-DOF half car with two seats (seed 001, eqs 1-12, Tables 4-5).

    Coordinates: body heave at the CG, pitch (positive nose up, so a point a distance
    ``x`` ahead of the CG moves ``z + x theta``), front/rear unsprung heave, front/rear
    seat heave. Both seats of seed 001 sit *behind* the CG at ``front_seat_offset`` and
    ``rear_seat_offset``.
    """

    model: ClassVar[str] = "half_car"
    """Model name in configs and log manifests (the key of :data:`PARAMS_BY_MODEL`)."""
    strut_damping_fields: ClassVar[tuple[str, ...]] = ("front_damping", "rear_damping")
    """The suspension-damper coefficients [N s/m], one field per strut."""
    spring_stiffness_fields: ClassVar[tuple[str, ...]] = ("front_spring_stiffness", "rear_spring_stiffness")
    """The suspension-spring stiffnesses [N/m], one field per strut."""

    body_mass: float
    """m_c, half-car body mass [kg]."""
    pitch_inertia: float
    """I_yy, half-car pitch moment of inertia [kg m^2]."""
    front_unsprung_mass: float
    """m_uf [kg]."""
    rear_unsprung_mass: float
    """m_ur [kg]."""
    front_seat_mass: float
    """m_sf, seat plus occupant [kg]."""
    rear_seat_mass: float
    """m_sr, seat plus occupant [kg]."""
    front_spring_stiffness: float
    """k_fs [N/m]."""
    rear_spring_stiffness: float
    """k_rs [N/m]."""
    front_damping: float
    """c_fs, equivalent linear damping [N s/m]."""
    rear_damping: float
    """c_rs [N s/m]."""
    front_tire_stiffness: float
    """k_tf [N/m]."""
    rear_tire_stiffness: float
    """k_tr [N/m]."""
    front_seat_stiffness: float
    """k_f [N/m]."""
    rear_seat_stiffness: float
    """k_r [N/m]."""
    front_seat_damping: float
    """c_f [N s/m]."""
    rear_seat_damping: float
    """c_r [N s/m]."""
    cg_to_front_axle: float
    """a [m]."""
    cg_to_rear_axle: float
    """b [m]."""
    front_seat_offset: float
    """c, distance of the front seat behind the CG [m] (negative = ahead)."""
    rear_seat_offset: float
    """d, distance of the rear seat behind the CG [m] (negative = ahead)."""
    front_tire_damping: float = 0.0
    """c_tf [N s/m]."""
    rear_tire_damping: float = 0.0
    """c_tr [N s/m]."""

    def __post_init__(self) -> None:
        _coerce_floats(self)
        check_positive(
            self, "body_mass", "pitch_inertia", "front_unsprung_mass", "rear_unsprung_mass",
            "front_seat_mass", "rear_seat_mass", "front_spring_stiffness",
            "rear_spring_stiffness", "front_tire_stiffness", "rear_tire_stiffness",
            "front_seat_stiffness", "rear_seat_stiffness", "cg_to_front_axle", "cg_to_rear_axle",
        )
        check_positive(
            self, "front_damping", "rear_damping", "front_seat_damping", "rear_seat_damping",
            "front_tire_damping", "rear_tire_damping", allow_zero=True,
        )
        for name in ("front_seat_offset", "rear_seat_offset"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"HalfCarParams.{name} must be finite")

    @property
    def wheelbase(self) -> float:
        """a + b [m]; the rear wheel meets the road the front met ``wheelbase/speed`` earlier."""
        return self.cg_to_front_axle + self.cg_to_rear_axle

    @property
    def total_mass(self) -> float:
        """All masses of the half car [kg]."""
        return (self.body_mass + self.front_unsprung_mass + self.rear_unsprung_mass
                + self.front_seat_mass + self.rear_seat_mass)

    def replace(self, **changes) -> HalfCarParams:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


PARAMS_BY_MODEL = {cls.model: cls for cls in (QuarterCarParams, InWheelParams, HalfCarParams)}
"""Model name (as used in configs and log manifests) -> parameter class; each model's builder
is registered under the same name in :data:`~.models.BUILDERS`."""


def strut_damping_fields(params) -> tuple[str, ...]:
    """Damper coefficient fields [N s/m] of a parameter dataclass (one per strut)."""
    found = getattr(type(params), "strut_damping_fields", ())
    if not found:
        raise ValueError(f"{type(params).__name__} has no damping field")
    return found
