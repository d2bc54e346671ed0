"""The package's vehicle models, assembled as mechanical networks.

* :func:`quarter_car` - 2 DOF (+1 with ``mount_viscoelasticity``),
* :func:`in_wheel_quarter_car` - seed 003, wheel / motor / arm / chassis with two Zener
  mounts (10 states as in the paper's eq. 18),
* :func:`half_car` - seed 001, 6 DOF with two seats, front/rear road inputs.

Effects act on every strut (``damper_asymmetry``, ``coulomb_friction``, ``bump_stop``),
every tyre (``tire_liftoff``, ``tire_contact``) and every actuator (``actuator_lag``,
``actuator_limits``); ``mount_viscoelasticity`` hangs part of each unsprung mass on a mount.
"""

from __future__ import annotations

from .effects import Effects
from .network import NetworkBuilder, VehicleModel
from .params import HalfCarParams, InWheelParams, QuarterCarParams


def _corner_outputs(b: NetworkBuilder, suffix: str, strut: int, tire: int, wheel: int,
                    motor: int | None, actuator: int) -> None:
    b.output(f"wheel_acc{suffix}", "acc", {wheel: 1.0})
    b.output(f"wheel_disp{suffix}", "disp", {wheel: 1.0})
    b.output(f"susp_defl{suffix}", "defl", strut)
    b.output(f"susp_vel{suffix}", "defl_rate", strut)
    b.output(f"tire_defl{suffix}", "defl", tire)
    b.output(f"tire_force{suffix}", "tire_force", tire)
    b.output(f"tire_load_ratio{suffix}", "tire_load_ratio", tire)
    b.output(f"actuator_force{suffix}", "actuator_force", actuator)
    if motor is not None:
        b.output(f"motor_acc{suffix}", "acc", {motor: 1.0})


def _wheel_with_optional_mount(b: NetworkBuilder, suffix: str, unsprung_mass: float,
                               effects: Effects) -> tuple[int, int | None]:
    mv = effects.mount_viscoelasticity
    if mv is None:
        return b.coord(f"wheel{suffix}", unsprung_mass), None
    if mv.mounted_mass >= unsprung_mass:
        raise ValueError(
            f"mount_viscoelasticity.mounted_mass ({mv.mounted_mass} kg) must be smaller than "
            f"the unsprung mass ({unsprung_mass} kg)"
        )
    wheel = b.coord(f"wheel{suffix}", unsprung_mass - mv.mounted_mass)
    motor = b.coord(f"motor{suffix}", mv.mounted_mass)
    b.zener(f"mount{suffix}", {motor: 1.0, wheel: -1.0}, mv.mount)
    return wheel, motor


def quarter_car(params: QuarterCarParams, effects: Effects | None = None) -> VehicleModel:
    """Quarter car: body (sprung) over wheel (unsprung) over the road."""
    effects = effects or Effects()
    b = NetworkBuilder(QuarterCarParams.model, road_inputs=("road",))
    body = b.coord("body", params.sprung_mass)
    wheel, motor = _wheel_with_optional_mount(b, "", params.unsprung_mass, effects)
    strut = b.element("strut", "strut", {body: 1.0, wheel: -1.0}, params.spring_stiffness,
                      params.damping)
    tire = b.element("tire", "tire", {wheel: 1.0}, params.tire_stiffness, params.tire_damping,
                     road={0: -1.0})
    b.actuator("actuator", strut)
    b.output("body_acc", "acc", {body: 1.0})
    b.output("body_disp", "disp", {body: 1.0})
    b.output("body_vel", "vel", {body: 1.0})
    _corner_outputs(b, "", strut, tire, wheel, motor, 0)
    return b.build(effects)


def in_wheel_quarter_car(params: InWheelParams, effects: Effects | None = None) -> VehicleModel:
    """Seed 003 in-wheel-motor quarter car (eqs 5-10); rigid mounts merge bodies exactly.

    With both mounts rigid the network is built exactly like :func:`quarter_car` with the
    unsprung mass m1 + m2 + m3, so the reduction is exact, not a limit.
    """
    effects = effects or Effects()
    if effects.mount_viscoelasticity is not None:
        raise ValueError(
            "the in-wheel model has its rubber mounts built in (lower_mount/upper_mount); "
            "mount_viscoelasticity applies to quarter_car and half_car"
        )
    if params.rigid:
        model = quarter_car(params.rigid_equivalent(), effects)
        return model
    b = NetworkBuilder(InWheelParams.model, road_inputs=("road",))
    body = b.coord("body", params.chassis_mass)
    # Bodies joined by a rigid mount share one coordinate (their masses add).
    lower, upper = params.lower_mount, params.upper_mount
    if upper is None:
        arm = motor = b.coord("arm", params.arm_mass + params.motor_mass)
    else:
        arm = b.coord("arm", params.arm_mass)
        motor = None
    if motor is None:
        motor = b.coord("motor", params.motor_mass + (0.0 if lower else params.wheel_mass))
    wheel = motor if lower is None else b.coord("wheel", params.wheel_mass)
    strut = b.element("strut", "strut", {body: 1.0, arm: -1.0}, params.spring_stiffness,
                      params.damping)
    tire = b.element("tire", "tire", {wheel: 1.0}, params.tire_stiffness, params.tire_damping,
                     road={0: -1.0})
    if lower is not None:
        b.zener("lower_mount", {motor: 1.0, wheel: -1.0}, lower)
    if upper is not None:
        b.zener("upper_mount", {arm: 1.0, motor: -1.0}, upper)
    b.actuator("actuator", strut)
    b.output("body_acc", "acc", {body: 1.0})
    b.output("body_disp", "disp", {body: 1.0})
    b.output("body_vel", "vel", {body: 1.0})
    b.output("arm_acc", "acc", {arm: 1.0})
    _corner_outputs(b, "", strut, tire, wheel, motor if motor not in (arm, wheel) else None, 0)
    return b.build(effects)


def half_car(params: HalfCarParams, effects: Effects | None = None) -> VehicleModel:
    """Seed 001 six-DOF half car with front and rear seats (eqs 2-12)."""
    effects = effects or Effects()
    p = params
    b = NetworkBuilder(HalfCarParams.model, road_inputs=("road_front", "road_rear"),
                       road_offsets=(0.0, -p.wheelbase))
    body = b.coord("body", p.body_mass)
    pitch = b.coord("pitch", p.pitch_inertia, translational=False)
    wf, mf = _wheel_with_optional_mount(b, "_front", p.front_unsprung_mass, effects)
    wr, mr = _wheel_with_optional_mount(b, "_rear", p.rear_unsprung_mass, effects)
    sf = b.coord("seat_front", p.front_seat_mass)
    sr = b.coord("seat_rear", p.rear_seat_mass)
    a, bb, c, d = p.cg_to_front_axle, p.cg_to_rear_axle, p.front_seat_offset, p.rear_seat_offset
    strut_f = b.element("strut_front", "strut", {body: 1.0, pitch: a, wf: -1.0},
                        p.front_spring_stiffness, p.front_damping)
    strut_r = b.element("strut_rear", "strut", {body: 1.0, pitch: -bb, wr: -1.0},
                        p.rear_spring_stiffness, p.rear_damping)
    tire_f = b.element("tire_front", "tire", {wf: 1.0}, p.front_tire_stiffness,
                       p.front_tire_damping, road={0: -1.0})
    tire_r = b.element("tire_rear", "tire", {wr: 1.0}, p.rear_tire_stiffness,
                       p.rear_tire_damping, road={1: -1.0})
    b.element("seat_front", "seat", {sf: 1.0, body: -1.0, pitch: c}, p.front_seat_stiffness,
              p.front_seat_damping)
    b.element("seat_rear", "seat", {sr: 1.0, body: -1.0, pitch: d}, p.rear_seat_stiffness,
              p.rear_seat_damping)
    b.actuator("actuator_front", strut_f)
    b.actuator("actuator_rear", strut_r)
    b.output("seat_acc_front", "acc", {sf: 1.0})
    b.output("seat_acc_rear", "acc", {sr: 1.0})
    b.output("body_acc", "acc", {body: 1.0})
    b.output("pitch_acc", "acc", {pitch: 1.0})
    b.output("body_acc_front", "acc", {body: 1.0, pitch: a})
    b.output("body_acc_rear", "acc", {body: 1.0, pitch: -bb})
    b.output("body_disp", "disp", {body: 1.0})
    b.output("pitch", "disp", {pitch: 1.0})
    b.output("body_disp_front", "disp", {body: 1.0, pitch: a})
    b.output("body_disp_rear", "disp", {body: 1.0, pitch: -bb})
    b.output("seat_disp_front", "disp", {sf: 1.0})
    b.output("seat_disp_rear", "disp", {sr: 1.0})
    _corner_outputs(b, "_front", strut_f, tire_f, wf, mf, 0)
    _corner_outputs(b, "_rear", strut_r, tire_r, wr, mr, 1)
    return b.build(effects)


BUILDERS = {cls.model: (cls, builder) for cls, builder in (
    (QuarterCarParams, quarter_car), (InWheelParams, in_wheel_quarter_car), (HalfCarParams, half_car))}
"""Model name -> (parameter class, builder); the names are the classes' own ``model``, and
every model of :data:`~.params.PARAMS_BY_MODEL` must have a builder here (a test checks)."""


def build_model(params, effects: Effects | dict | None = None) -> VehicleModel:
    """Build the model matching the type of ``params``."""
    effects = Effects.from_mapping(effects) if not isinstance(effects, Effects) else effects
    for cls, builder in BUILDERS.values():
        if isinstance(params, cls):
            return builder(params, effects)
    raise ValueError(f"no model for parameters of type {type(params).__name__}")
