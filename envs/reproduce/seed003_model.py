"""Seed 003 set-up shared by its reproductions: vehicle, road, weighting, ride metrics.

Seed ``003_16a51ce0f608854a.txt``: a quarter car with an in-wheel motor (Table 1, motors of
Table 2) on ISO 8608 class C at 46.5 km/h (section 3.2), the road from the first-order
shaping filter (eqs 11-12, lambda0 = 100 m), comfort as the RMS of the chassis acceleration
through the paper's 3rd-order ISO 2631 approximation (eq 13) and road holding as the RMS of
eta = k1 (z1 - z0) / W with W the weight of all four masses (eqs 14-15), which is the
core's ``tire_load_ratio`` output. Ride metrics come two ways: in closed form from the FRFs
and the road PSD (the expectation) and from 10 s simulations (what the paper ran).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..comfort import analog_response, weighting_state_space
from ..config import load_vehicle
from ..physics.models import build_model
from ..physics.params import InWheelParams, ZenerMount
from ..roads import shaping_filter_psd, shaping_filter_road
from ..sim.run import simulate
from .spectral import output_psds, psd_rms, resonance_grid

SEED = "003_16a51ce0f608854a.txt"
SPEED = 46.5 / 3.6
"""Vehicle speed, the WLTC average 46.5 km/h (section 3.2) [m/s]."""
ROAD_CLASS = "C"
LAMBDA0 = 100.0
"""Shaping-filter cut-off wavelength (eq 12) [m]."""
WEIGHTING = "Wk_seed003"
"""The paper's 3rd-order ISO 2631 approximation (eq 13)."""
MOTOR_MASSES = (0.0, 17.6, 23.0, 34.8, 40.0)
"""No motor and the four Elaphe motors of Table 2 [kg]."""
S400_MASS = 17.6
"""Elaphe S400, the paper's baseline motor [kg]."""
DURATION = 10.0
"""Length of the paper's time-domain runs [s]."""
F_BAND = (0.01, 200.0)
"""Frequency range of the closed-form integrals [Hz]; the shaping-filter road of eq 12 is
not band-limited, so this covers 0.0008-15 cycles/m at 46.5 km/h."""
DAMPING_BOUNDS = (50.0, 8000.0)
"""Search range of the suspension damping c4 [N s/m]."""


@dataclass(frozen=True)
class Settings:
    """Resolution of the seed 003 computations (``--quick`` lowers all of them)."""

    n_freq: int
    """Points of the log frequency grid of the closed-form integrals."""
    n_roads: int
    """Road realisations of the time-domain checks."""
    n_damping: int
    """Points of the c4 grid of the time-domain damping sweep."""
    n_alpha: int
    """Points per axis of the alpha_2 x alpha_3 grid."""
    dt: float
    """Output step of the time-domain runs [s]."""


FULL = Settings(n_freq=1200, n_roads=16, n_damping=13, n_alpha=11, dt=2e-3)
QUICK = Settings(n_freq=300, n_roads=3, n_damping=4, n_alpha=3, dt=5e-3)


def base_params() -> InWheelParams:
    """The shipped S400 vehicle (Tables 1-3, alpha = 48.94 mm, c4 = 2388 N s/m)."""
    return load_vehicle("carsim_class_a_in_wheel_s400").params


def rigid_params(motor_mass: float, damping: float) -> InWheelParams:
    """Table 1 vehicle with a motor of ``motor_mass`` [kg] on rigid mounts, damping c4 [N s/m]."""
    return base_params().replace(motor_mass=motor_mass, damping=damping, lower_mount=None,
                                 upper_mount=None)


def mounted_params(alpha_lower: float, alpha_upper: float, damping: float | None = None
                   ) -> InWheelParams:
    """S400 vehicle with Zener mounts of geometric factors ``alpha`` [m] (Table 3 rubber)."""
    base = base_params()
    return base.replace(lower_mount=ZenerMount(alpha_lower), upper_mount=ZenerMount(alpha_upper),
                        damping=base.damping if damping is None else damping)


def road_psd(n: np.ndarray) -> np.ndarray:
    """Spatial PSD of the eq-12 shaping-filter road, class C [m^3]."""
    return shaping_filter_psd(n, ROAD_CLASS, LAMBDA0)


def freq_grid(settings: Settings) -> np.ndarray:
    """Log-spaced frequency grid over :data:`F_BAND` [Hz]."""
    return np.geomspace(*F_BAND, settings.n_freq)


def comfort_weighting(f_hz: np.ndarray, weighting: str = WEIGHTING) -> np.ndarray:
    """Complex comfort weighting at ``f_hz`` [Hz]."""
    return analog_response(f_hz, weighting)


def ride_rms(params: InWheelParams, f_hz: np.ndarray, weighting: str = WEIGHTING
             ) -> tuple[float, float]:
    """Expected ``(RMS a_w [m/s^2], RMS eta [-])`` on the seed 003 road, in closed form."""
    model = build_model(params)
    f_hz = resonance_grid(f_hz, model)
    psds = output_psds(model, f_hz, SPEED, road_psd, ("body_acc", "tire_load_ratio"),
                       weightings={"body_acc": lambda f: comfort_weighting(f, weighting)})
    return psd_rms(f_hz, psds["body_acc"]), psd_rms(f_hz, psds["tire_load_ratio"])


def roads(n_roads: int, seed: int) -> list:
    """``n_roads`` shaping-filter roads (eq 12) long enough for :data:`DURATION` [s].

    One fixed seed per purpose, so every damping value or mount size sees the same roads
    (common random numbers: differences between designs are not road noise).
    """
    rng = np.random.default_rng(seed)
    length = SPEED * DURATION + 5.0
    return [shaping_filter_road(ROAD_CLASS, length, SPEED, rng, dx=0.02, lambda0=LAMBDA0)
            for _ in range(n_roads)]


def simulate_ride(params: InWheelParams, road_list: list, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-road ``(RMS a_w, RMS eta)`` of a :data:`DURATION` s run, arrays of shape (n_roads,).

    The eq-13 weighting runs as continuous states inside the exact simulation.
    """
    model = build_model(params)
    res = simulate(model, road_list, SPEED, DURATION, dt=dt,
                   weightings={"a_w": ("body_acc", weighting_state_space(WEIGHTING))})
    a_w, eta = res["a_w"][:, 1:], res["tire_load_ratio"][:, 1:]
    return np.sqrt(np.mean(a_w ** 2, axis=1)), np.sqrt(np.mean(eta ** 2, axis=1))


def mean_sd(x: np.ndarray) -> str:
    """``"mean ± sd"`` of a sample, for notes."""
    x = np.asarray(x, dtype=float)
    sd = float(np.std(x, ddof=1)) if x.size > 1 else 0.0
    return f"{float(np.mean(x)):.4g} ± {sd:.2g}"
