"""Environment options as frozen dataclasses (SI units) and the keyword parser of every env.

Each option group is a dataclass; an environment keyword takes either the dataclass, a
mapping of its fields, or a preset name (``actuator="semi_active"``, ``road="C"``). Unknown
keywords or fields raise ``ValueError`` listing the valid ones, so a typo never silently
falls back to a default.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..checks import positive
from ..roads import ISO8608_CLASSES, Road
from .road_bank import RoadBankConfig

OBSTACLE_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "cosine_bump": {"height": (0.02, 0.06), "length": (0.3, 1.5)},
    "pothole": {"depth": (0.02, 0.05), "length": (0.3, 1.0)},
}
"""Random obstacles: type -> parameter -> uniform range [m]. Positions are drawn uniformly
over the middle 20-80 % of the distance driven in the episode."""


@dataclass(frozen=True)
class RoadConfig:
    """How each episode's road and speed are drawn (all through the env's ``np_random``)."""

    iso_classes: tuple[str, ...] = ("B", "C")
    """ISO 8608 classes, one drawn uniformly per episode; ``()`` for no random road."""
    speed: tuple[float, float] = (10.0, 30.0)
    """Forward speed range [m/s], drawn uniformly per episode; equal bounds fix it."""
    obstacle_probability: float = 0.2
    """Probability that an episode has one random obstacle (see :data:`OBSTACLE_RANGES`)."""
    obstacle_types: tuple[str, ...] = ("cosine_bump", "pothole")
    """Types a random obstacle is drawn from."""
    obstacles: tuple[Mapping[str, Any], ...] = ()
    """Fixed obstacles in every episode, in the ``road_from_spec`` form (``type`` plus that
    type's parameters); ``position`` [m] is measured from the front axle's start. Evaluated
    exactly at every physics step (random obstacles are sampled on the road grid)."""
    profile: Road | None = None
    """A fixed road object (``envs.roads``) driven every episode instead of the ISO road,
    evaluated exactly at every physics step."""
    start: float = 0.0
    """Front-axle start position on ``profile`` [m]."""

    def __post_init__(self) -> None:
        classes = self.iso_classes
        classes = tuple(str(c).upper() for c in ((classes,) if isinstance(classes, str) else classes))
        bad = [c for c in classes if c not in ISO8608_CLASSES]
        if bad:
            raise ValueError(f"road.iso_classes: unknown {bad}; valid: {list(ISO8608_CLASSES)}")
        object.__setattr__(self, "iso_classes", classes)
        speed = self.speed
        if isinstance(speed, int | float):
            speed = (speed, speed)
        speed = tuple(float(s) for s in speed)
        if len(speed) != 2 or not (0 < speed[0] <= speed[1] < math.inf):
            raise ValueError(f"road.speed must be a speed or a range 0 < low <= high [m/s], "
                             f"got {self.speed!r}")
        object.__setattr__(self, "speed", speed)
        p = float(self.obstacle_probability)
        if not 0.0 <= p <= 1.0:
            raise ValueError(f"road.obstacle_probability must be in [0, 1], got {p!r}")
        object.__setattr__(self, "obstacle_probability", p)
        types = tuple(self.obstacle_types)
        bad = [t for t in types if t not in OBSTACLE_RANGES]
        if bad or (p > 0 and not types):
            raise ValueError(f"road.obstacle_types: unknown {bad}; valid: {list(OBSTACLE_RANGES)}")
        object.__setattr__(self, "obstacle_types", types)
        object.__setattr__(self, "obstacles", tuple(dict(o) for o in self.obstacles))
        if self.profile is not None and not isinstance(self.profile, Road):
            raise ValueError("road.profile must be a Road from suspension_gym.envs.roads")
        if self.profile is not None and self.iso_classes:
            object.__setattr__(self, "iso_classes", ())
        if not math.isfinite(self.start):
            raise ValueError(f"road.start must be finite, got {self.start!r}")


@dataclass(frozen=True)
class ActuatorConfig:
    """The actuator between body and wheel of every corner."""

    type: str = "force"
    """``"force"``: action x ``max_force`` is the force command; ``"semi_active"``: the action
    sets a damping coefficient between ``min_damping`` and ``max_damping`` (the passive damper
    is removed) and the force is ``-c * susp_vel`` with the velocity at the start of the step."""
    max_force: float | None = None
    """Force at action +-1 [N] (``"force"``); ``None`` = the env's default."""
    time_constant: float = 0.0
    """First-order lag of the force [s] (``actuator_lag`` effect); 0 = ideal."""
    delay: float = 0.0
    """Transport delay of the command [s] (``actuator_lag`` effect)."""
    max_rate: float = math.inf
    """Slew-rate limit [N/s] (``actuator_limits`` effect); finite makes the model nonlinear (RK4)."""
    min_damping: float | None = None
    """Semi-active damping at action -1 [N s/m]; ``None`` = 0.2 x the passive damping."""
    max_damping: float | None = None
    """Semi-active damping at action +1 [N s/m]; ``None`` = 2.5 x the passive damping."""

    def __post_init__(self) -> None:
        if self.type not in ("force", "semi_active"):
            raise ValueError(f"actuator.type must be 'force' or 'semi_active', got {self.type!r}")
        _check_nonneg(self, "actuator", "time_constant", "delay")
        for name in ("max_force", "max_rate", "min_damping", "max_damping"):
            value = getattr(self, name)
            if value is not None and not (value > 0 if name != "min_damping" else value >= 0):
                raise ValueError(f"actuator.{name} must be positive, got {value!r}")
        if (self.min_damping is not None and self.max_damping is not None
                and self.min_damping > self.max_damping):
            raise ValueError("actuator.min_damping must not exceed actuator.max_damping")


ACTUATOR_PRESETS: dict[str, dict[str, Any]] = {
    "force": {},
    "lagged": {"time_constant": 0.02},
    "semi_active": {"type": "semi_active"},
}
"""Names accepted by ``actuator=``: ideal force, force behind a 20 ms lag, semi-active damper."""


@dataclass(frozen=True)
class RewardConfig:
    """Weights and normalisation of ``reward = -sum(terms)``.

    Terms per step: ``comfort * mean_k (a_w,k / comfort_ref)^2`` over the comfort signals
    (Wk-weighted body or seat accelerations), ``road_holding * mean_k (F_dyn,k / F_static,k /
    road_holding_ref)^2`` over tyres, ``travel * mean_k max(0, (|d_k| / limit - 1 + m) / m)^2``
    with ``m = travel_margin`` (0 until the last ``m`` of the travel, 1 at the bump stop) and
    ``effort * mean_k (F_k / max_force)^2``.
    """

    comfort: float = 1.0
    """Weight of the ISO 2631 ride-comfort term."""
    road_holding: float = 1.0
    """Weight of the dynamic tyre-load term."""
    travel: float = 1.0
    """Weight of the suspension-travel penalty near the bump stops."""
    effort: float | None = None
    """Weight of the actuator-effort term; ``None`` = 0.1 (force) or 0 (semi-active)."""
    comfort_ref: float | None = None
    """Normaliser of a_w [m/s^2]; ``None`` = RMS a_w of the passive vehicle on ISO class C at
    20 m/s (from its frequency response), so that vehicle scores about 1."""
    road_holding_ref: float | None = None
    """Normaliser of the dynamic tyre-load ratio [-]; ``None`` = passive RMS as above."""
    travel_margin: float = 0.25
    """Fraction of the travel limit over which the travel penalty rises from 0 to 1 [-]."""
    weighting: str = "Wk"
    """ISO 2631 weighting of the comfort signals (``envs.comfort.WEIGHTINGS``)."""
    comfort_signals: tuple[str, ...] | None = None
    """Acceleration outputs that are weighted; ``None`` = body (quarter cars) or both seats."""

    def __post_init__(self) -> None:
        _check_nonneg(self, "reward", "comfort", "road_holding", "travel")
        if self.effort is not None:
            _check_nonneg(self, "reward", "effort")
        for name in ("comfort_ref", "road_holding_ref"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ValueError(f"reward.{name} must be positive, got {value!r}")
        if not 0 < self.travel_margin <= 1:
            raise ValueError(f"reward.travel_margin must be in (0, 1], got {self.travel_margin!r}")
        if self.comfort_signals is not None:
            object.__setattr__(self, "comfort_signals", tuple(self.comfort_signals))


@dataclass(frozen=True)
class TerminationConfig:
    """Episode end on travel beyond the bump stops or on tyre lift-off."""

    travel: str = "terminate"
    """``"terminate"`` or ``"penalize"`` (the travel term keeps growing past the limit)."""
    liftoff: str = "penalize"
    """``"terminate"`` or ``"penalize"`` (``liftoff_penalty`` per step with a tyre off the road)."""
    travel_limit: float | None = None
    """Compression travel to the bump stop [m]; ``None`` = the vehicle's ``bump_stop``
    clearance, else the env default."""
    rebound_limit: float | None = None
    """Rebound travel limit [m]; ``None`` = ``bump_stop.rebound_clearance`` or ``travel_limit``."""
    termination_penalty: float = 5.0
    """Charged per remaining step on termination, so ending early never pays."""
    liftoff_penalty: float = 1.0
    """Per step with a tyre load ratio <= -1 (``liftoff="penalize"``)."""

    def __post_init__(self) -> None:
        for name in ("travel", "liftoff"):
            if getattr(self, name) not in ("terminate", "penalize"):
                raise ValueError(f"termination.{name} must be 'terminate' or 'penalize', "
                                 f"got {getattr(self, name)!r}")
        _check_nonneg(self, "termination", "termination_penalty", "liftoff_penalty")
        for name in ("travel_limit", "rebound_limit"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ValueError(f"termination.{name} must be positive [m], got {value!r}")


@dataclass(frozen=True)
class PreviewSensorConfig:
    """Imperfections of the road-preview sensor (the ``preview`` / ``preview_times`` elements).

    ``height_noise`` adds white Gaussian noise to every preview element each step (a scanning
    sensor re-measures each point); ``distance_error`` shifts every measured point: the sensor
    reports the elevation ``distance_error`` metres farther ahead than the element's name says
    (negative: nearer); ``latency`` delays the preview elements (not the other sensors): each
    step's preview is the one measured ``latency`` seconds before, relative to the road under
    the wheel then.
    """

    height_noise: float = 0.0
    """Standard deviation of the elevation error [m]."""
    distance_error: float = 0.0
    """Offset of the measured points along the road [m]."""
    latency: float = 0.0
    """Age of the preview data [s], a multiple of ``dt``."""

    def __post_init__(self) -> None:
        _check_nonneg(self, "preview_sensor", "height_noise", "latency")
        if not (isinstance(self.distance_error, int | float) and math.isfinite(self.distance_error)):
            raise ValueError(f"preview_sensor.distance_error must be a finite number [m], "
                             f"got {self.distance_error!r}")


@dataclass(frozen=True)
class EnvDefaults:
    """What differs between the registered environments."""

    vehicle: str
    max_force: float
    travel_limit: float
    comfort_signals: tuple[str, ...]
    observations: tuple[str, ...]
    options: Mapping[str, Any] = field(default_factory=dict)
    """Default keywords of a registered task (e.g. its preview), overridden by the user's."""
    effects: Mapping[str, Any] = field(default_factory=dict)
    """Effects the registered version switches on (``-v1``: ``tire_liftoff``); the ``effects``
    keyword adds to them or switches one off (``{"tire_liftoff": None}``)."""


@dataclass(frozen=True)
class EnvOptions:
    """Every keyword of an environment after validation (see the env class docstrings)."""

    vehicle: Any
    effects: Any = None
    road: RoadConfig = field(default_factory=RoadConfig)
    dt: float = 0.01
    substeps: int | None = None
    episode_length: float = 10.0
    reward: RewardConfig = field(default_factory=RewardConfig)
    actuator: ActuatorConfig = field(default_factory=ActuatorConfig)
    observations: tuple[str, ...] = ()
    preview: tuple[float, ...] = ()
    preview_times: tuple[float, ...] = ()
    preview_sensor: PreviewSensorConfig = field(default_factory=PreviewSensorConfig)
    full_state: bool = False
    sensor_noise: tuple[tuple[str, float], ...] = ()
    sensor_delay: float = 0.0
    termination: TerminationConfig = field(default_factory=TerminationConfig)
    domain_randomization: tuple[tuple[str, float, float], ...] = ()
    road_bank: RoadBankConfig | None = None

    @property
    def episode_steps(self) -> int:
        return round(self.episode_length / self.dt)

    @property
    def delay_steps(self) -> int:
        return round(self.sensor_delay / self.dt)


OPTION_NAMES: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(EnvOptions))


def _check_nonneg(obj: object, group: str, *names: str) -> None:
    for name in names:
        positive(f"{group}.{name}", getattr(obj, name), allow_zero=True)


def _group(cls: type, value: Any, name: str, presets: Mapping[str, Mapping] | None = None):
    """Coerce a keyword into the dataclass ``cls`` (instance, mapping or preset name)."""
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if isinstance(value, str) and presets is not None:
        if value not in presets:
            raise ValueError(f"unknown {name} preset {value!r}; valid: {list(presets)}")
        return cls(**presets[value])
    if not isinstance(value, Mapping):
        raise ValueError(f"{name} must be a {cls.__name__}, a mapping of its fields"
                         f"{' or a preset name' if presets else ''}, got {value!r}")
    valid = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(value) - set(valid))
    if unknown:
        raise ValueError(f"unknown {name} field(s) {unknown}; valid: {valid}")
    try:
        return cls(**value)
    except TypeError as exc:
        raise ValueError(f"{name}: {exc}") from None


def _road(value: Any) -> RoadConfig:
    if isinstance(value, Road):
        return RoadConfig(profile=value, iso_classes=(), obstacle_probability=0.0)
    if isinstance(value, str):
        return RoadConfig(iso_classes=(value,))
    return _group(RoadConfig, value, "road")


def _positive(name: str, value: Any) -> float:
    return positive(name, value)


def _names(name: str, value: Any) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise ValueError(f"{name} must be a sequence of names, got {value!r}")
    return tuple(str(v) for v in value)


def parse_options(defaults: EnvDefaults, kwargs: Mapping[str, Any]) -> EnvOptions:
    """Validate environment keywords into :class:`EnvOptions`.

    Raises
    ------
    ValueError
        For an unknown keyword (listing the valid ones) or an invalid value.
    """
    unknown = sorted(set(kwargs) - set(OPTION_NAMES))
    if unknown:
        raise ValueError(f"unknown keyword(s) {unknown}; valid keywords: {list(OPTION_NAMES)} "
                         "(plus render_mode)")
    kw = {**defaults.options, **kwargs}
    dt = _positive("dt", kw.get("dt", 0.01))
    episode_length = _positive("episode_length", kw.get("episode_length", 10.0))
    if round(episode_length / dt) < 1 or abs(round(episode_length / dt) * dt - episode_length) > 1e-9:
        raise ValueError(f"episode_length ({episode_length} s) must be a whole number of dt ({dt} s)")
    delay = kw.get("sensor_delay", 0.0)
    if not (isinstance(delay, int | float) and delay >= 0
            and abs(round(delay / dt) * dt - delay) <= 1e-9):
        raise ValueError(f"sensor_delay must be a non-negative multiple of dt [s], got {delay!r}")
    substeps = kw.get("substeps")
    if substeps is not None and not (isinstance(substeps, int) and substeps >= 1):
        raise ValueError(f"substeps must be a positive integer or None, got {substeps!r}")
    actuator = _group(ActuatorConfig, kw.get("actuator"), "actuator", ACTUATOR_PRESETS)
    if actuator.max_force is None:
        actuator = dataclasses.replace(actuator, max_force=defaults.max_force)
    reward = _group(RewardConfig, kw.get("reward"), "reward")
    if reward.comfort_signals is None:
        reward = dataclasses.replace(reward, comfort_signals=defaults.comfort_signals)
    if reward.effort is None:
        reward = dataclasses.replace(reward, effort=0.1 if actuator.type == "force" else 0.0)
    termination = _group(TerminationConfig, kw.get("termination"), "termination")
    observations = kw.get("observations")
    observations = defaults.observations if observations is None else _names("observations", observations)
    preview = tuple(float(d) for d in (kw.get("preview") or ()))
    if any(not (math.isfinite(d) and 0 < d <= 50) for d in preview):
        raise ValueError(f"preview distances must be in (0, 50] m, got {preview!r}")
    preview_times = tuple(float(t) for t in (kw.get("preview_times") or ()))
    if any(not (math.isfinite(t) and 0 < t <= 5) for t in preview_times):
        raise ValueError(f"preview_times must be in (0, 5] s, got {preview_times!r}")
    preview_sensor = _group(PreviewSensorConfig, kw.get("preview_sensor"), "preview_sensor")
    if abs(round(preview_sensor.latency / dt) * dt - preview_sensor.latency) > 1e-9:
        raise ValueError(f"preview_sensor.latency must be a multiple of dt [s], "
                         f"got {preview_sensor.latency!r}")
    road = _road(kw.get("road"))
    nearest = min([*preview, *(t * road.speed[0] for t in preview_times)], default=math.inf)
    if nearest + preview_sensor.distance_error < 0:
        raise ValueError(f"preview_sensor.distance_error {preview_sensor.distance_error} m puts the nearest "
                         f"preview point ({nearest:g} m at the lowest speed) behind the wheel")
    noise = kw.get("sensor_noise") or {}
    if not isinstance(noise, Mapping):
        raise ValueError(f"sensor_noise must be a mapping of observation name -> std, got {noise!r}")
    for key, std in noise.items():
        if not (isinstance(std, int | float) and math.isfinite(std) and std >= 0):
            raise ValueError(f"sensor_noise[{key!r}] must be a non-negative std, got {std!r}")
    dr = kw.get("domain_randomization") or {}
    if not isinstance(dr, Mapping):
        raise ValueError("domain_randomization must map parameter names to (low, high) ranges")
    ranges = []
    for key, rng in dr.items():
        lo, hi = (float(v) for v in rng) if isinstance(rng, Sequence) and len(rng) == 2 else (None, None)
        if lo is None or not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
            raise ValueError(f"domain_randomization[{key!r}] must be a range 0 < low <= high, got {rng!r}")
        ranges.append((str(key), lo, hi))
    bank = kw.get("road_bank")
    bank = None if bank is None else _group(RoadBankConfig, bank, "road_bank")
    return EnvOptions(
        vehicle=kw.get("vehicle", defaults.vehicle), effects=kw.get("effects"), road=road,
        dt=dt, substeps=substeps, episode_length=episode_length, reward=reward, actuator=actuator,
        observations=observations, preview=preview, preview_times=preview_times,
        preview_sensor=preview_sensor, full_state=bool(kw.get("full_state", False)),
        sensor_noise=tuple((str(k), float(v)) for k, v in noise.items()), sensor_delay=float(delay),
        termination=termination,
        domain_randomization=tuple(ranges), road_bank=bank,
    )
