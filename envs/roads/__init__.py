"""Road profiles defined in space: ISO 8608 random roads, discrete obstacles, measured profiles.

Every road is a :class:`Road`, a function of longitudinal distance ``x`` [m] with
``elevation(x)`` [m] and ``slope(x)`` [-]; each wheel samples it at its own position.
:class:`ProfileRoad` (uniform grid, linear between points) is the form simulators consume:
``road.sample(x0, dx, n)`` turns any road into one.
"""

from .base import ProfileRoad, Road, ShiftedRoad, SumRoad, stack_profiles
from .envelope import contact_patch_average
from .iso8608 import (
    ISO8608_CLASSES,
    ISO8608_N0,
    iso8608_psd,
    iso8608_road,
    road_velocity_intensity,
    shaping_filter_psd,
    shaping_filter_road,
)
from .measured import load_profile_csv
from .obstacles import (
    SEED000_SPEED,
    SEED001_SPEED,
    CosineBump,
    CosineDepression,
    HalfSineBump,
    Pothole,
    RectangularObstacle,
    Step,
    TriangularObstacle,
    seed000_rectangular,
    seed000_triangular,
    seed001_cosine_depression,
    seed001_speed_bump,
    seed001_step_down,
    seed001_step_up,
)
from .spec import OBSTACLE_TYPES, SPEC_KEYS, road_from_spec

__all__ = [
    "ISO8608_CLASSES",
    "ISO8608_N0",
    "OBSTACLE_TYPES",
    "SEED000_SPEED",
    "SEED001_SPEED",
    "SPEC_KEYS",
    "CosineBump",
    "CosineDepression",
    "HalfSineBump",
    "Pothole",
    "ProfileRoad",
    "RectangularObstacle",
    "Road",
    "ShiftedRoad",
    "Step",
    "SumRoad",
    "TriangularObstacle",
    "contact_patch_average",
    "iso8608_psd",
    "iso8608_road",
    "load_profile_csv",
    "road_from_spec",
    "road_velocity_intensity",
    "seed000_rectangular",
    "seed000_triangular",
    "seed001_cosine_depression",
    "seed001_speed_bump",
    "seed001_step_down",
    "seed001_step_up",
    "shaping_filter_psd",
    "shaping_filter_road",
    "stack_profiles",
]
