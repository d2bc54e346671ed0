"""Quarter-car environments: ``QuarterCar``, ``InWheelQuarterCar``, ``QuarterCarPreview`` (-v0, -v1)."""

from __future__ import annotations

import dataclasses

from .base import SuspensionEnv
from .config import EnvDefaults
from .docs import COMMON
from .road_bank import RoadBankConfig

QUARTER_CAR = EnvDefaults(
    vehicle="carsim_class_a_quarter_car", max_force=1500.0, travel_limit=0.08,
    comfort_signals=("body_acc",), observations=("body_acc", "wheel_acc", "susp_defl", "susp_vel"),
)
IN_WHEEL = EnvDefaults(
    vehicle="carsim_class_a_in_wheel_s400", max_force=1500.0, travel_limit=0.08,
    comfort_signals=("body_acc",), observations=("body_acc", "wheel_acc", "susp_defl", "susp_vel"),
)

PREVIEW_SENSOR = {"height_noise": 0.002, "distance_error": 0.05, "latency": 0.02}
"""Default preview sensor of ``QuarterCarPreview-v0``: 2 mm height noise, points 5 cm farther
than reported, 20 ms old (a camera / lidar road scanner; set ``preview_sensor`` to change)."""
QUARTER_CAR_PREVIEW = EnvDefaults(
    vehicle="carsim_class_a_quarter_car", max_force=1500.0, travel_limit=0.08,
    comfort_signals=("body_acc",), observations=("body_acc", "wheel_acc", "susp_defl", "susp_vel"),
    options={"preview_times": tuple(round(0.01 * k, 2) for k in range(1, 26)),
             "preview_sensor": PREVIEW_SENSOR},
)

LIFTOFF = {"tire_liftoff": {}}
"""The effects the -v1 ids switch on: unilateral tyre contact."""
QUARTER_CAR_V1 = dataclasses.replace(QUARTER_CAR, effects=LIFTOFF)
IN_WHEEL_V1 = dataclasses.replace(IN_WHEEL, effects=LIFTOFF)
QUARTER_CAR_PREVIEW_V1 = dataclasses.replace(QUARTER_CAR_PREVIEW, effects=LIFTOFF)

BANK = {"road_bank": RoadBankConfig()}
"""The option the -v2 ids switch on: roads read from a road bank (``road_bank=None``: off)."""
QUARTER_CAR_V2 = dataclasses.replace(QUARTER_CAR_V1, options=BANK)

V2_NOTE = r"""
    ## Version

    This is the -v2 id: the -v1 physics (``tire_liftoff`` on), with each episode's road read
    from a road bank (keyword ``road_bank``, :class:`~suspension_gym.envs.gym.road_bank.RoadBankConfig`):
    per ISO class and speed one long exact ISO 8608 realisation (5 km by default), drawn once
    per process and read from a random offset, so a reset costs a few random draws instead of
    a road synthesis. The speed is drawn from 10, 11, ..., 30 m/s (``road_bank.speed_step``).
    Held-out evaluation (``suspension_gym.agents``) reads another bank (``road_bank.seed +
    1000003``). ``road_bank=None`` gives -v1's fresh road per episode. No preview observations.
"""

V1_NOTE = r"""
    ## Version

    This is the -v1 id: the tyre can leave the road (``tire_liftoff`` on by default), so
    the tyre force is never negative and the tyre load ratio never below -1. The physics
    stays exact: contact and flight each have an exact discrete map, and a step in which
    the tyre lands or lifts off is resolved to within 8 us of the change. Everything below
    is as in -v0 (same spaces, reward and termination); see the version history.
"""

_QUARTER_TABLES = r"""
    ## Action Space

    ``Box(-1, 1, (1,), float32)``:

    | Num | Action | Unit |
    |---|---|---|
    | 0 | actuator command ``a`` | - |

    Force actuator: force ``a * max_force`` (default 1500 N), positive pushing body and wheel
    apart. Semi-active damper: damping ``c_min + (a + 1) / 2 (c_max - c_min)``, force
    ``-c * susp_vel`` with the velocity at the start of the step (dissipative).

    Out-of-range actions are clipped (counted in ``info["action_clipped"]``); NaN or inf
    raises ``ValueError``.

    ## Observation Space

    ``Box(float32)``, sensor-like by default (accelerometers and a strut deflection sensor):

    | Num | Observation | Unit |
    |---|---|---|
    | 0 | ``body_acc``: body (sprung mass) vertical acceleration | m/s^2 |
    | 1 | ``wheel_acc``: wheel (unsprung mass) vertical acceleration | m/s^2 |
    | 2 | ``susp_defl``: suspension deflection, body minus wheel, positive in rebound | m |
    | 3 | ``susp_vel``: suspension deflection rate | m/s |

    Optional elements (``observations=``): any simulator output (``body_vel``, ``body_disp``,
    ``wheel_disp``, ``tire_defl``, ``tire_force`` [N], ``tire_load_ratio`` [-],
    ``actuator_force`` [N], ``body_acc_w`` [m/s^2], ...), ``road`` [m] and ``speed`` [m/s];
    ``preview=(d, ...)`` appends ``preview_<d>m`` [m] (road at ``d`` metres ahead minus the
    road under the wheel), ``preview_times=(t, ...)`` appends ``preview_<t>s`` [m] (the road
    ``t`` seconds ahead at the episode's speed), ``preview_sensor`` sets the preview's height
    noise, distance error and latency; ``full_state=True`` appends every simulator state
    ``x_<name>`` (displacements [m] from static equilibrium, rates [m/s], the 8 Wk filter states [m/s^2])
    and ``road``.
"""


class QuarterCarEnv(SuspensionEnv):
    __doc__ = r"""Active suspension of a two-degree-of-freedom quarter car.

    ## Description

    One corner of a car: the body (sprung mass, 187.5 kg) on a spring, damper and force
    actuator over the wheel (unsprung mass, 36.35 kg), which rides on the tyre spring over an
    ISO 8608 random road (vehicle ``carsim_class_a_quarter_car``, seed 003 Table 1). The agent
    commands the actuator every ``dt`` = 10 ms to trade ride comfort (ISO 2631 Wk-weighted
    body acceleration) against road holding (dynamic tyre load) within the suspension travel.
    The physics runs at 1 ms with the exact discretisation of the linear model (RK4 once a
    nonlinear effect such as ``bump_stop`` is switched on; ``tire_liftoff`` alone keeps an
    exact map per contact mode).
""" + _QUARTER_TABLES + COMMON

    defaults = QUARTER_CAR


class InWheelQuarterCarEnv(SuspensionEnv):
    __doc__ = r"""Active suspension of the seed 003 in-wheel-motor quarter car on rubber mounts.

    ## Description

    The quarter car of seed 003 with an Elaphe S400 in-wheel motor (17.6 kg) hung between
    wheel and suspension arm on two Zener rubber mounts (vehicle ``carsim_class_a_in_wheel_s400``:
    chassis 187.5 kg, arm 11.35 kg, motor, wheel 25 kg; 10 states). The actuator acts between
    chassis and arm. Everything else is as in ``QuarterCar-v0``; ``full_state`` additionally
    exposes the arm, motor and mount states, and ``motor_acc`` / ``arm_acc`` are available as
    observations.
""" + _QUARTER_TABLES + COMMON

    defaults = IN_WHEEL


class QuarterCarPreviewEnv(SuspensionEnv):
    __doc__ = r"""``QuarterCar-v0`` with a road-preview sensor: the road 0.25 s ahead of the tyre.

    ## Description

    The task of ``QuarterCar-v0`` (same vehicle, road, reward and termination), observed
    through the default sensors plus 25 preview elements ``preview_0.01s`` ...
    ``preview_0.25s`` [m]: the road elevation ``k dt`` seconds ahead at the episode's speed
    minus the road under the wheel (keyword ``preview_times``). The preview comes from a
    realistic sensor (keyword ``preview_sensor``, :class:`~.config.PreviewSensorConfig`):
    ``height_noise`` 2 mm (white, per element and step), ``distance_error`` +5 cm (every point
    lies that much farther ahead than reported) and ``latency`` 20 ms (the preview is two steps
    old); ``preview_sensor={}`` is the ideal sensor. The best controller with an ideal 0.25 s
    preview (``lqr-preview``) cuts the predicted cost of the LQR without preview by 54 %
    (``suspension-gym frontier --preview 0.25``).
""" + _QUARTER_TABLES + COMMON

    defaults = QUARTER_CAR_PREVIEW


class QuarterCarV1Env(QuarterCarEnv):
    __doc__ = QuarterCarEnv.__doc__.replace("quarter car.\n", "quarter car (-v1).\n", 1).replace(
        "\n    ## Description", V1_NOTE + "\n    ## Description", 1)

    defaults = QUARTER_CAR_V1


class InWheelQuarterCarV1Env(InWheelQuarterCarEnv):
    __doc__ = InWheelQuarterCarEnv.__doc__.replace("rubber mounts.\n", "rubber mounts (-v1).\n", 1).replace(
        "\n    ## Description", V1_NOTE + "\n    ## Description", 1)

    defaults = IN_WHEEL_V1


class QuarterCarPreviewV1Env(QuarterCarPreviewEnv):
    __doc__ = QuarterCarPreviewEnv.__doc__.replace(
        "ahead of the tyre.\n", "ahead of the tyre (-v1).\n", 1).replace(
        "\n    ## Description", V1_NOTE + "\n    ## Description", 1)

    defaults = QUARTER_CAR_PREVIEW_V1


class QuarterCarV2Env(QuarterCarEnv):
    __doc__ = QuarterCarEnv.__doc__.replace("quarter car.\n", "quarter car (-v2).\n", 1).replace(
        "\n    ## Description", V2_NOTE + "\n    ## Description", 1)

    defaults = QUARTER_CAR_V2
