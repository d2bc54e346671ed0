"""Assemble what an environment simulates: vehicle + effects + actuator -> model -> Simulator.

The ISO 2631 weighting filters (:func:`~suspension_gym.envs.sim.weighting.weighting_filter`)
are carried as continuous-time states of the
:class:`~suspension_gym.envs.sim.simulator.Simulator` (``weightings=``), so the weighted
accelerations of the reward are exact state outputs, not post-processed signals. What the
environment rewards and stops on is in :mod:`.task`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from ..config import Vehicle, load_vehicle
from ..physics.effects import ActuatorLag, ActuatorLimits, Effects
from ..physics.network import VehicleModel
from ..physics.params import strut_damping_fields
from ..sim.contact import ContactModes
from ..sim.simulator import Simulator
from ..sim.weighting import weighted_name, weighting_filter
from .config import EnvDefaults, EnvOptions
from .task import REFERENCE_ROAD, passive_reference, travel_limits  # noqa: F401  (moved to .task)


@dataclass(frozen=True, eq=False)
class Assembly:
    """The resolved plant of one environment (shared by all its vehicles)."""

    nominal: Vehicle
    """The vehicle as configured (``vehicle`` + ``effects``), passive."""
    vehicle: Vehicle
    """As simulated: actuator effects added, passive damping removed for semi-active."""
    model: VehicleModel
    sim: Simulator
    comfort_outputs: tuple[str, ...]
    """Weighted acceleration outputs of the comfort term, e.g. ``("body_acc_w",)``."""
    corners: tuple[str, ...]
    """Output suffix of each corner: ``("",)`` or ``("_front", "_rear")``."""
    travel_limits: tuple[float, float]
    """(compression, rebound) travel to the bump stops [m]."""
    damping_range: np.ndarray | None
    """(n_actuators, 2) semi-active damping range [N s/m], or None."""
    fast: bool
    """True when exact lifted maps step the plant: one linear map (see :mod:`.plant`), or one
    per contact mode (:attr:`contact`)."""
    contact: ContactModes | None = None
    """The contact modes when tyre lift-off is the only nonlinear effect (see
    :mod:`.contact_plant`); :attr:`sim` then integrates the full model with RK4 on the same
    physics step, for ``plant="simulator"``."""
    linear_sim: Simulator | None = None
    """With :attr:`contact`: the exact simulator of the vehicle without lift-off."""


def lifted_map_exact(sim: Simulator, max_force: float | None) -> bool:
    """Whether the lifted linear step of ``sim`` equals :meth:`Simulator.step` for our commands.

    It holds the command over the step, so there must be no delay line, no slew limit and no
    saturation that commands can reach (``max_force`` None: semi-active, unbounded forces).
    """
    saturates = math.isfinite(sim.max_force) and (max_force is None or max_force > sim.max_force)
    return (sim.method == "exact" and sim.n_history == 0 and not sim.rate_limits_commands
            and not saturates)


def contact_simulators(vehicle: Vehicle, options: EnvOptions, substeps: int | None,
                       max_force: float | None) -> tuple[ContactModes, Simulator] | None:
    """The contact modes and the exact simulator of the linear part when ``tire_liftoff`` is
    the only nonlinear effect of ``vehicle`` and the lifted maps are exact for our commands
    (:func:`lifted_map_exact`), else None."""
    fx = vehicle.effects
    if fx.tire_liftoff is None or options.domain_randomization:
        return None
    rest = fx.replace(tire_liftoff=None)
    if rest.nonlinear:
        return None
    linear = make_simulator(vehicle.replace(effects=rest), options, substeps)
    if not lifted_map_exact(linear, max_force):
        return None
    return ContactModes(vehicle.build(), options.dt, linear.substeps, linear.weightings), linear


def version_effects(defaults: EnvDefaults, effects):
    """The ``effects`` keyword over the registered version's default effects: a mapping adds
    to or overrides them (``{"tire_liftoff": None}`` or ``False`` switches one off), an
    ``Effects`` adds its own."""
    if not defaults.effects:
        return effects
    if effects is None:
        return dict(defaults.effects)
    if isinstance(effects, Effects):
        effects = effects.to_mapping()
    if not isinstance(effects, dict):
        return effects  # Effects.from_mapping names the problem
    return {**defaults.effects, **effects}


def simulated_vehicle(nominal: Vehicle, options: EnvOptions) -> Vehicle:
    """``nominal`` with the actuator's effects; for semi-active, without its passive damper."""
    act = options.actuator
    extra = {}
    if act.time_constant > 0 or act.delay > 0:
        extra["actuator_lag"] = ActuatorLag(act.time_constant, act.delay)
    if math.isfinite(act.max_rate):
        extra["actuator_limits"] = ActuatorLimits(max_force=act.max_force, max_rate=act.max_rate)
    vehicle = nominal.with_effects(Effects(**extra)) if extra else nominal
    if act.type == "semi_active":
        shaped = [n for n in ("damper_asymmetry", "damper_knee") if getattr(vehicle.effects, n) is not None]
        if shaped:
            raise ValueError("actuator 'semi_active' replaces the passive damper; "
                             f"it cannot be combined with the {' and '.join(shaped)} effect")
        zero = {f: 0.0 for f in strut_damping_fields(vehicle.params)}
        vehicle = vehicle.replace(params=dataclasses.replace(vehicle.params, **zero))
    return vehicle


def make_simulator(vehicle: Vehicle, options: EnvOptions, substeps: int | None = None) -> Simulator:
    filt = weighting_filter(options.reward.weighting)
    weightings = {weighted_name(s): (s, filt) for s in options.reward.comfort_signals}
    model = vehicle.build()
    for s in options.reward.comfort_signals:
        model.output_index(s)  # clear error for an unknown comfort signal
    return Simulator(model, options.dt, substeps=substeps or options.substeps, weightings=weightings)


@functools.lru_cache(maxsize=8)
def _model_and_wheels(name: str) -> tuple[str, int]:
    """Model name and number of wheels of a shipped vehicle."""
    vehicle = load_vehicle(name)
    return vehicle.model, vehicle.build().n_road


def check_wheels(defaults: EnvDefaults, vehicle: Vehicle) -> None:
    """A vehicle with another number of wheels than the env's own is a model mismatch (its
    observations and reward would name signals the vehicle does not have)."""
    own, wheels = _model_and_wheels(defaults.vehicle)
    if own == vehicle.model:
        return
    theirs = vehicle.build().n_road
    if wheels != theirs:
        raise ValueError(
            f"vehicle {vehicle.name!r} is a {vehicle.model} model with {theirs} wheel(s); this "
            f"environment simulates a {own} with {wheels} (its default vehicle is "
            f"{defaults.vehicle!r}): use suspension_gym/HalfCar-v0 for half cars, "
            "suspension_gym/QuarterCar-v0 or InWheelQuarterCar-v0 for quarter cars")


def assemble(defaults: EnvDefaults, options: EnvOptions) -> Assembly:
    """Resolve vehicle, effects, actuator, weighting and limits of an environment."""
    nominal = load_vehicle(options.vehicle)
    if options.vehicle != defaults.vehicle:
        check_wheels(defaults, nominal)
    effects = version_effects(defaults, options.effects)
    if effects is not None:
        nominal = nominal.with_effects(effects)
    vehicle = simulated_vehicle(nominal, options)
    substeps = options.substeps
    if options.domain_randomization:
        check_randomization(vehicle, options.domain_randomization)
        substeps = substeps or randomization_substeps(vehicle, options)
    semi = options.actuator.type == "semi_active"
    # Only the versions with lift-off on by default take the contact maps: -v0 with the
    # tire_liftoff keyword integrates with RK4 as it always did (its results stay as they were).
    contact = (contact_simulators(vehicle, options, substeps, None if semi else options.actuator.max_force)
               if "tire_liftoff" in defaults.effects else None)
    if contact is not None:
        substeps = contact[1].substeps  # the exact path's physics step, for RK4 too
    sim = make_simulator(vehicle, options, substeps)
    model = sim.model
    corners = ("_front", "_rear") if model.n_road == 2 else ("",)
    limits = travel_limits(vehicle, options.termination, defaults.travel_limit)
    damping_range = None
    if options.actuator.type == "semi_active":
        passive = np.array([getattr(nominal.params, f) for f in strut_damping_fields(nominal.params)])
        lo = options.actuator.min_damping
        hi = options.actuator.max_damping
        damping_range = np.stack([passive * 0.2 if lo is None else np.full_like(passive, lo),
                                  passive * 2.5 if hi is None else np.full_like(passive, hi)], axis=1)
        if np.any(damping_range[:, 0] > damping_range[:, 1]):
            raise ValueError(f"semi-active damping range {damping_range.tolist()} is empty")
    force = options.actuator.max_force if damping_range is None else None
    comfort = tuple(weighted_name(s) for s in options.reward.comfort_signals)
    fast = lifted_map_exact(sim, force) or contact is not None
    return Assembly(nominal, vehicle, model, sim, comfort, corners, limits, damping_range, fast,
                    *(contact or (None, None)))


# --- domain randomisation ----------------------------------------------------------------

def _split(name: str) -> tuple[str | None, str]:
    return tuple(name.split(".", 1)) if "." in name else (None, name)  # type: ignore[return-value]


def check_randomization(vehicle: Vehicle, ranges) -> None:
    """Reject names that are neither vehicle parameters nor parameters of an active effect."""
    params = [f.name for f in dataclasses.fields(vehicle.params)]
    for name, _, _ in ranges:
        effect, param = _split(name)
        if effect is None:
            if param not in params:
                raise ValueError(f"domain_randomization: unknown parameter {name!r}; valid: {params} "
                                 "or '<effect>.<parameter>' of an active effect")
            continue
        obj = getattr(vehicle.effects, effect, None)
        fields = [f.name for f in dataclasses.fields(obj)] if obj is not None else []
        if param not in fields:
            raise ValueError(f"domain_randomization: {name!r} is not a parameter of an active effect "
                             f"(active: {list(vehicle.effects.active)})")


def randomized_vehicle(vehicle: Vehicle, values: dict[str, float]) -> Vehicle:
    """``vehicle`` with parameters set to ``values`` (names as in ``domain_randomization``)."""
    direct = {k: v for k, v in values.items() if "." not in k}
    out = vehicle.replace(params=dataclasses.replace(vehicle.params, **direct)) if direct else vehicle
    by_effect: dict[str, dict[str, float]] = {}
    for k, v in values.items():
        if "." in k:
            e, p = k.split(".", 1)
            by_effect.setdefault(e, {})[p] = v
    if by_effect:
        changes = {e: dataclasses.replace(getattr(out.effects, e), **p) for e, p in by_effect.items()}
        out = out.replace(effects=dataclasses.replace(out.effects, **changes))
    return out


def randomization_substeps(vehicle: Vehicle, options: EnvOptions) -> int:
    """Substeps that keep RK4 stable over the whole randomisation box (exact path: the default).

    Every randomised vehicle must share one physics step, because the road is sampled on it.
    Each parameter at each end of its range (others nominal) and all-low / all-high are tried.
    """
    ranges = options.domain_randomization
    corners = [{n: lo for n, lo, _ in ranges}, {n: hi for n, _, hi in ranges}]
    corners += [{n: v} for n, lo, hi in ranges for v in (lo, hi)]
    steps = [make_simulator(vehicle, options).substeps]
    steps += [make_simulator(randomized_vehicle(vehicle, c), options).substeps for c in corners]
    return max(steps)
