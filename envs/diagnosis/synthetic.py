"""Synthetic "real" logs for the blind benchmark: hidden effects, excitation and sensor noise.

Excitation design (the same for every case, so it tells the diagnosis nothing about the label):

* road: an ISO 8608 class C profile plus an obstacle (raised-cosine bump or pothole, 2-4 cm
  high, 0.5-1.5 m long) every 4-7 s. The random road keeps the damper, spring and tyre busy
  at every frequency up to wheel hop; the obstacles drive the suspension into the large
  deflections that engage a bump stop and unload the tyre to lift-off;
* speed: fit logs at 9-13 m/s, holdout logs at 16-22 m/s, on different road realisations,
  so the holdout tests the explanation at another operating point;
* actuator: a random-phase multisine force command (0.3-25 Hz, RMS 8 % of the static tyre
  load). Without it actuator lag and gain are unobservable and sprung/unsprung mass errors
  are nearly confounded with stiffness errors (a known force gives the masses directly);
* sensors: body and wheel acceleration and suspension deflection with white Gaussian noise of
  1-3 % of each clean channel's RMS (inputs road and force are exact, as on a test rig).

Hidden parameters are drawn so each effect is clearly active: damper rebound/compression ratio
2-6, friction 3-8 % of the static load, bump-stop clearance at the 90-97th percentile of the
nominal deflection, lag 8-30 ms, a mount carrying 30-50 % of the unsprung mass, parameter and
gain errors of 15-30 % either way.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..config import Vehicle
from ..physics.effects import Effects
from ..physics.params import GRAVITY
from ..roads import CosineBump, SumRoad, iso8608_road
from .logs import write_log
from .truth import TruthCar, simulate_truth

BENCHMARK_CHANNELS = ("body_acc", "wheel_acc", "susp_defl")
"""Measured outputs of the synthetic logs."""
FIT_SPEEDS = (9.0, 13.0)
"""Speed range of fit logs [m/s]."""
HOLDOUT_SPEEDS = (16.0, 22.0)
"""Speed range of holdout logs [m/s]."""
HIDDEN_NAMES = ("damper_asymmetry", "coulomb_friction", "bump_stop", "tire_liftoff", "actuator_lag",
                "mount_viscoelasticity", "unsprung_mass_error", "sprung_mass_error",
                "spring_stiffness_error", "damping_error", "tire_stiffness_error", "actuator_gain")
"""Everything the benchmark can hide (the diagnosis's candidate names)."""


@dataclass(frozen=True)
class Excitation:
    """Inputs of one log: uniform time [s], road under the tyre [m], force command [N]."""

    time: np.ndarray
    road: np.ndarray
    force: np.ndarray
    speed: float
    """Forward speed [m/s]."""


@dataclass(frozen=True)
class Hidden:
    """One hidden effect with its true parameters (catalogue form)."""

    name: str
    parameters: dict[str, Any] = field(default_factory=dict)


def excitation(rng: np.random.Generator, duration: float, dt: float, speed: float, weight: float,
               road_class: str = "C", force_fraction: float = 0.08) -> Excitation:
    """Road plus obstacles at ``speed`` and a multisine actuator command (see module docstring)."""
    n = round(duration / dt) + 1
    t = np.arange(n) * dt
    length = speed * duration + 5.0
    base = iso8608_road(road_class, length, rng, dx=0.05)
    obstacles = []
    x = speed * rng.uniform(2.0, 4.0)
    while x < length - 2.0:
        height = rng.uniform(0.02, 0.04) * rng.choice([-1.0, 1.0])
        obstacles.append(CosineBump(height=float(height), length=float(rng.uniform(0.5, 1.5)),
                                    position=float(x)))
        x += speed * rng.uniform(4.0, 7.0)
    road = SumRoad((base, *obstacles))
    z = road.elevation(speed * t)
    freqs = np.geomspace(0.3, 25.0, 60)
    phases = rng.uniform(0.0, 2 * np.pi, freqs.size)
    f = np.sin(2 * np.pi * freqs[None, :] * t[:, None] + phases[None, :]).sum(axis=1)
    f *= force_fraction * weight / np.sqrt(np.mean(f ** 2))
    return Excitation(t, z - z[0], f, float(speed))


def draw_hidden(name: str, nominal: Vehicle, rng: np.random.Generator, deflection: np.ndarray) -> Hidden:
    """Random true parameters of hidden effect ``name`` for a quarter-car ``nominal``."""
    p = nominal.params
    sign = rng.choice([-1.0, 1.0])
    factor = float(1.0 + sign * rng.uniform(0.15, 0.30))
    if name == "damper_asymmetry":
        return Hidden(name, {"rebound_damping": p.damping * float(rng.uniform(1.4, 2.1)),
                             "compression_damping": p.damping * float(rng.uniform(0.35, 0.7))})
    if name == "coulomb_friction":
        return Hidden(name, {"friction_force": float(rng.uniform(0.03, 0.08) * p.static_tire_load)})
    if name == "bump_stop":
        q = float(np.quantile(np.abs(deflection), rng.uniform(0.90, 0.97)))
        return Hidden(name, {"clearance": q, "stiffness": float(p.spring_stiffness * rng.uniform(4, 12))})
    if name == "tire_liftoff":
        return Hidden(name, {})
    if name == "actuator_lag":
        return Hidden(name, {"time_constant": float(rng.uniform(0.008, 0.03))})
    if name == "mount_viscoelasticity":
        return Hidden(name, {"mounted_mass": float(p.unsprung_mass * rng.uniform(0.3, 0.5)),
                             "mount": {"alpha": float(rng.uniform(0.02, 0.06))}})
    if name == "actuator_gain":
        return Hidden(name, {"gain": factor})
    if name.endswith("_error"):
        field_name = name.removesuffix("_error")
        return Hidden(name, {field_name: float(getattr(p, field_name)) * factor})
    raise ValueError(f"unknown hidden effect {name!r}; valid: {', '.join(HIDDEN_NAMES)}")


def truth_car(nominal: Vehicle, hidden: list[Hidden]) -> TruthCar:
    """The truth car: nominal parameters with the hidden errors, effects and gain."""
    params, gain, effects = nominal.params, 1.0, {}
    for h in hidden:
        if h.name == "actuator_gain":
            gain = h.parameters["gain"]
        elif h.name.endswith("_error"):
            params = params.replace(**h.parameters)
        else:
            effects[h.name] = h.parameters
    return TruthCar(params, Effects.from_mapping(effects), gain)


def measure(car: TruthCar, exc: Excitation, rng: np.random.Generator,
            noise: tuple[float, float] = (0.01, 0.03), channels: tuple[str, ...] = BENCHMARK_CHANNELS
            ) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    """Noisy measured channels of ``car`` under ``exc`` and the RMS of the noise added to each.

    ``noise``: range of the noise standard deviation as a fraction of the clean channel's RMS.
    """
    clean = simulate_truth(car, exc.time, exc.road, exc.force)
    out, added = {}, {}
    for c in channels:
        x = clean[c]
        e = rng.normal(0.0, float(rng.uniform(*noise)) * float(np.sqrt(np.mean(x ** 2))), x.size)
        out[c] = x + e
        added[c] = float(np.sqrt(np.mean(e ** 2)))
    return out, added


def write_case_log(path: Path, nominal: Vehicle, exc: Excitation, measured: dict[str, np.ndarray]) -> Path:
    """Write one synthetic log and its manifest (the nominal vehicle only: the diagnosis is blind)."""
    columns = {"road": exc.road, "force": exc.force, **measured}
    manifest = {"model": nominal.model, "parameters": _plain(nominal.params), "speed": exc.speed}
    return write_log(path, exc.time, columns, manifest)


def static_weight(nominal: Vehicle) -> float:
    """Static tyre load of a quarter car [N]."""
    p = nominal.params
    return (p.sprung_mass + p.unsprung_mass) * GRAVITY


def _plain(params) -> dict[str, float]:
    return {k: float(v) for k, v in vars(params).items()}


EXAMPLE_EFFECT = {"damper_asymmetry": {"rebound_damping": 4200.0, "compression_damping": 1300.0}}
"""Effect hidden in the shipped example logs (carsim_class_a_quarter_car, damping 2388 N s/m)."""


def write_examples(folder: str | Path, seed: int = 2024, duration: float = 20.0, dt: float = 0.005
                   ) -> list[Path]:
    """Write the shipped example pair ``example_fit.csv`` / ``example_holdout.csv`` (+ manifests).

    A seed003 quarter car whose damper is asymmetric (:data:`EXAMPLE_EFFECT`), measured with
    the benchmark's excitation and noise; the manifests name only the nominal vehicle.
    """
    from ..config import load_vehicle

    nominal = load_vehicle("carsim_class_a_quarter_car")
    rng = np.random.default_rng(seed)
    car = TruthCar(nominal.params, Effects.from_mapping(EXAMPLE_EFFECT))
    paths = []
    for name, speeds in (("example_fit", FIT_SPEEDS), ("example_holdout", HOLDOUT_SPEEDS)):
        exc = excitation(rng, duration, dt, float(rng.uniform(*speeds)), static_weight(nominal))
        measured, _ = measure(car, exc, rng)
        columns = {"road": exc.road, "force": exc.force, **measured}
        manifest = {"vehicle": "carsim_class_a_quarter_car", "speed": exc.speed,
                    "description": "synthetic test-bench log (suspension_gym.envs.diagnosis.synthetic."
                                   "write_examples); the damper is asymmetric, the manifest does not say so"}
        paths.append(write_log(Path(folder) / f"{name}.csv", exc.time, columns, manifest, digits=7))
    return paths
