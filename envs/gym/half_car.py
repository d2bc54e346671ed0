"""Half-car environment: ``HalfCar-v0`` and ``HalfCar-v1``."""

from __future__ import annotations

import dataclasses

from .base import SuspensionEnv
from .config import EnvDefaults
from .docs import COMMON
from .quarter_car import BANK, LIFTOFF, V1_NOTE, V2_NOTE

HALF_CAR = EnvDefaults(
    vehicle="ford_ka_ev_half_car", max_force=2000.0, travel_limit=0.10,
    comfort_signals=("seat_acc_front", "seat_acc_rear"),
    observations=("seat_acc_front", "seat_acc_rear", "body_acc_front", "body_acc_rear",
                  "wheel_acc_front", "wheel_acc_rear", "susp_defl_front", "susp_defl_rear",
                  "susp_vel_front", "susp_vel_rear"),
)


class HalfCarEnv(SuspensionEnv):
    __doc__ = r"""Active suspension of the seed 001 six-degree-of-freedom half car with two seats.

    ## Description

    Body heave and pitch, front and rear wheels and a front and a rear seat on their own
    springs (vehicle ``ford_ka_ev_half_car``: the Ford Ka converted to electric drive, seed 001 Tables
    4-5; ``vehicle="ford_ka_ice_half_car"`` gives the unconverted car). The rear wheel follows the
    front one on the same road, one wheelbase (2.42 m) behind. Two force actuators, front and
    rear. The comfort term uses the Wk-weighted accelerations of both seats.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``:

    | Num | Action | Unit |
    |---|---|---|
    | 0 | front actuator command | - |
    | 1 | rear actuator command | - |

    As in ``QuarterCar-v0``: force ``a * max_force`` (default 2000 N) positive pushing body
    and wheel apart, or semi-active damping.

    Out-of-range actions are clipped (counted in ``info["action_clipped"]``); NaN or inf
    raises ``ValueError``.

    ## Observation Space

    ``Box(float32)``, sensor-like by default:

    | Num | Observation | Unit |
    |---|---|---|
    | 0 | ``seat_acc_front``: front seat vertical acceleration | m/s^2 |
    | 1 | ``seat_acc_rear``: rear seat vertical acceleration | m/s^2 |
    | 2 | ``body_acc_front``: body acceleration above the front axle | m/s^2 |
    | 3 | ``body_acc_rear``: body acceleration above the rear axle | m/s^2 |
    | 4 | ``wheel_acc_front``: front wheel acceleration | m/s^2 |
    | 5 | ``wheel_acc_rear``: rear wheel acceleration | m/s^2 |
    | 6 | ``susp_defl_front``: front suspension deflection, positive in rebound | m |
    | 7 | ``susp_defl_rear``: rear suspension deflection | m |
    | 8 | ``susp_vel_front``: front deflection rate | m/s |
    | 9 | ``susp_vel_rear``: rear deflection rate | m/s |

    Optional elements: any simulator output (``body_acc``, ``pitch_acc`` [rad/s^2], ``pitch``
    [rad], ``*_disp``, ``tire_force_*`` [N], ``tire_load_ratio_*``, ``seat_acc_front_w``, ...),
    ``road_front``, ``road_rear`` [m], ``speed`` [m/s]; ``preview`` (ahead of the front axle);
    ``full_state`` (12 plant states, 2 x 8 Wk filter states, road under both wheels).
""" + COMMON

    defaults = HALF_CAR


HALF_CAR_V1 = dataclasses.replace(HALF_CAR, effects=LIFTOFF)


class HalfCarV1Env(HalfCarEnv):
    __doc__ = HalfCarEnv.__doc__.replace("with two seats.\n", "with two seats (-v1).\n", 1).replace(
        "\n    ## Description", V1_NOTE.replace("the tyre lands", "a tyre lands").replace(
            "the tyre can leave", "each tyre can leave") + "\n    ## Description", 1)

    defaults = HALF_CAR_V1


HALF_CAR_V2 = dataclasses.replace(HALF_CAR_V1, options=BANK)


_V2_NOTE = V2_NOTE.replace("(``tire_liftoff`` on)", "(``tire_liftoff`` on at both tyres)")


class HalfCarV2Env(HalfCarEnv):
    __doc__ = HalfCarEnv.__doc__.replace("with two seats.\n", "with two seats (-v2).\n", 1).replace(
        "\n    ## Description", _V2_NOTE + "\n    ## Description", 1)

    defaults = HALF_CAR_V2
