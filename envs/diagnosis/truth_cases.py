"""Ingredients of the truth family's cases: true laws drawn at random and the catalogue answer.

A case is a list of *ingredients* (``"knee_asym"``, ``"stribeck"``, ...). Each ingredient
changes the truth car (or the measurement chain) away from the nominal vehicle and says what
a competent engineer should be told in catalogue terms: candidate name, catalogue parameters
(SI) and whether the truth's law *is* the catalogue's (``law_matches``). Where the law differs,
the parameter is an **equivalent**, defined on the truth's own fit-log motion:

* damper (``damper_asymmetry``): per side, the least-squares slope through the origin of the
  truth's damper force (plus any viscous friction term) against the deflection rate, over the
  fit log's internal-rate samples on that side (``sum v F / sum v^2``). Sides within 10 % of
  each other are one damping (``damping_error`` if more than 3 % off nominal, else nothing);
* damper knee (``damper_knee``, for a truth damper with knees): the catalogue law with one
  knee and one high/low slope ratio for both sides, fitted in least squares to the truth's
  damper force over the fit log's rates (:func:`knee_equivalent`); the damper's sides are then
  its low-speed slopes. No knee is expected when the ratio is within 15 % of 1 or fewer than
  5 % of the rates exceed the knee;
* friction (``coulomb_friction``): least-squares level ``F`` of ``F tanh(v / 0.01 m/s)`` (the
  catalogue's smoothing) fitted to the dry Stribeck force over the fit log's rates;
* stops (``bump_stop`` compression, ``rebound_stop``): the linear stop (clearance and stiffness)
  whose force best matches the truth's over the fit log in least squares (:func:`linear_stop`;
  a progressive stop is matched by a later clearance and a steeper slope, not by its own
  clearance with a secant);
* actuator (``actuator_lag``): the truth's own second-order law with dead time, in the
  catalogue's form ``m tau^2 F'' + tau F' + F = u(t - delay)``: ``tau = 2 zeta / wn``,
  ``m = 1 / (4 zeta^2)`` (the law matches);
* mount (``mount_viscoelasticity``): the true mounted mass and the catalogue Zener (seed 003
  Table 3 rubber's relaxed modulus and relaxation rate, :data:`CATALOGUE_RUBBER`; ``alpha`` and
  the branch modulus ``E1`` free) whose force best matches the truth's on the fit log's mount
  deflection (:func:`equivalent_mount`).

"Minimum relevant" rule: a parameter 1-3 % off nominal (or a gain within 3 % of 1) is nominal,
the expected answer is none for it. The truth's tyre is bilateral unless the case hides
lift-off, so the expected set stays decidable (a real tyre on these roads lifts off in about
1 % of the samples; each case records its share).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .truth_laws import KneeDamper, MaxwellMount, ProgressiveStop, StribeckFriction

CATALOGUE_RUBBER = (5.9814e6, 0.5261e6, 0.0045e6)
"""``(E0 [Pa], E1 [Pa], C1 [Pa s])`` of the catalogue's default Zener mount (seed 003 Table 3)."""
CATALOGUE_FRICTION_SMOOTHING = 0.01
"""Smoothing velocity of the catalogue's Coulomb friction [m/s]."""
RELEVANT = 0.03
"""Relative change below which a parameter counts as nominal."""
SIDES_DIFFER = 0.10
"""Relative difference of the two damper equivalents beyond which the answer is an asymmetry."""
KNEE_RELEVANT = 0.15
"""High- over low-speed damping slope within this of 1 is a linear damper (no knee)."""
KNEE_SHARE = 0.05
"""Fraction of the fit log's strut speeds that must exceed a knee for it to be in the log."""
PARAMS = ("sprung_mass", "unsprung_mass", "spring_stiffness", "damping", "tire_stiffness")


@dataclass
class Parts:
    """Mutable description of one truth car (per-axle quantities scale with the axle's nominal)."""

    scale: dict[str, float] = field(default_factory=lambda: dict.fromkeys(PARAMS, 1.0))
    """Truth over nominal for each quarter-car parameter [-]."""
    rebound: tuple[float, float, float] | None = None
    """Damper rebound side ``(c_low / c_nom, c_high / c_nom, knee [m/s])``; None: linear."""
    compression: tuple[float, float, float] | None = None
    friction: tuple[float, float, float, float] | None = None
    """``(Fc / W, Fs / Fc, vs [m/s], b / c_nom)``."""
    stops: list[tuple[str, float, float, float]] = field(default_factory=list)
    """``(side, clearance [m], k1 / k_nom, k3 / k1 [1/m^2])``."""
    liftoff: bool = False
    tyre_nonlinearity: float = 0.0
    actuator: tuple[float, float, float, float] = (math.inf, 1.0, 0.0, 1.0)
    """``(wn [rad/s], zeta, delay [s], gain)``."""
    mount: tuple[float, float, tuple[tuple[float, float], ...]] | None = None
    """``(mounted mass / m_u, k0 [N/m], ((k_i / k0, r_i [1/s]), ...))``."""
    appendage: tuple[float, float, float] | None = None
    """``(mass / m_s, frequency [Hz], damping ratio)``."""
    position_damping: float = 0.0
    """Extra damping per |deflection|, over the nominal damping [1/m]."""
    chain: dict[str, Any] = field(default_factory=dict)
    """Overrides of :class:`~.measurement.MeasurementChain` fields."""
    expected: dict[str, dict] = field(default_factory=dict)
    law_matches: dict[str, bool] = field(default_factory=dict)
    unexplained: bool = False


def _factor(rng: np.random.Generator, lo: float = 0.15, hi: float = 0.30) -> float:
    return float(1.0 + rng.choice([-1.0, 1.0]) * rng.uniform(lo, hi))


def apply_ingredient(
    name: str,
    parts: Parts,
    rng: np.random.Generator,
    probe: dict[str, np.ndarray],
    nominal: dict[str, float],
    weight: float,
) -> None:
    """Draw ingredient ``name`` into ``parts`` (``probe``: nominal-truth fit-log signals)."""
    u = rng.uniform
    if name == "knee_asym":
        parts.rebound = (u(1.6, 2.4), 0.0, u(0.08, 0.15))
        parts.rebound = (parts.rebound[0], parts.rebound[0] * u(0.3, 0.5), parts.rebound[2])
        low = u(0.4, 0.7)
        parts.compression = (low, low * u(0.4, 0.6), u(0.08, 0.15))
    elif name == "asym_linear":
        r, c = u(1.4, 2.1), u(0.35, 0.7)
        parts.rebound, parts.compression = (r, r, 1.0), (c, c, 1.0)
    elif name == "digressive":
        low, knee = u(1.3, 1.6), u(0.08, 0.14)
        parts.rebound = parts.compression = (low, u(0.4, 0.6), knee)
    elif name == "stribeck":
        parts.friction = (u(0.03, 0.06), u(1.3, 1.8), u(0.01, 0.03), u(0.0, 0.02))
    elif name in ("comp_stop_prog", "comp_stop_linear", "rebound_stop"):
        side = "rebound" if name == "rebound_stop" else "compression"
        travel = probe["susp_defl"] if side == "rebound" else -probe["susp_defl"]
        travel = travel[travel > 0]
        clearance = float(np.quantile(travel, u(0.90, 0.96)))
        k3 = 0.0 if name == "comp_stop_linear" else u(0.5, 2.0) / 0.01**2
        parts.stops.append((side, clearance, u(3.0, 8.0), k3))
    elif name == "liftoff":
        parts.liftoff = True
        parts.tyre_nonlinearity = u(0.05, 0.12)
        parts.expected["tire_liftoff"], parts.law_matches["tire_liftoff"] = {}, True
    elif name == "tyre_nonlinear":
        parts.tyre_nonlinearity = u(0.05, 0.12)
    elif name in ("act2", "act2_delay"):
        wn, zeta = 2 * math.pi * u(8.0, 15.0), u(0.5, 0.8)
        delay = u(0.004, 0.012) if name == "act2_delay" else 0.0
        parts.actuator = (wn, zeta, delay, parts.actuator[3])
        # The catalogue's second-order lag m tau^2 F'' + tau F' + F = u(t - delay) is this law.
        parts.expected["actuator_lag"] = {"time_constant": 2 * zeta / wn, "delay": delay,
                                          "second_order": 1 / (4 * zeta**2)}
        parts.law_matches["actuator_lag"] = True
    elif name in ("reversed", "rescaled", "gain_small"):
        g = {
            "reversed": -u(0.8, 1.25),
            "rescaled": float(rng.choice([u(0.55, 0.8), u(1.25, 1.6)])),
            "gain_small": _factor(rng, 0.01, RELEVANT),
        }[name]
        parts.actuator = (*parts.actuator[:3], g)
        if name != "gain_small":
            parts.expected["actuator_gain"], parts.law_matches["actuator_gain"] = {"gain": g}, True
    elif name == "mount":
        k0 = CATALOGUE_RUBBER[0] * u(0.02, 0.06)
        parts.mount = (u(0.3, 0.5), k0, ((u(0.3, 0.5), u(40.0, 80.0)), (u(0.15, 0.3), u(300.0, 600.0))))
    elif name.endswith("_error") or name.endswith("_small"):
        base = name.rsplit("_", 1)[0]
        if base not in PARAMS:
            raise ValueError(f"unknown ingredient {name!r}")
        f = _factor(rng) if name.endswith("_error") else _factor(rng, 0.01, RELEVANT)
        parts.scale[base] *= f
    elif name == "gravity":
        parts.chain.setdefault("offsets", {})["body_acc"] = 9.80665
    elif name == "reversed_defl":
        parts.chain.setdefault("gains", {})["susp_defl"] = -1.0
    elif name == "wheel_gain":
        parts.chain.setdefault("gains", {})["wheel_acc"] = u(0.8, 0.88)
    elif name == "appendage":
        parts.appendage = (u(0.1, 0.15), u(8.0, 14.0), u(0.05, 0.1))
        parts.unexplained = True
    elif name == "position_damping":
        ref = float(np.median(np.abs(probe["susp_defl"])))
        parts.position_damping = u(2.0, 4.0) / ref
        parts.unexplained = True
    elif name == "chain_bessel":
        parts.chain |= {"filter_kind": "bessel", "coloured_noise": (0.01, 0.02)}
    elif name == "chain_rough":
        parts.chain |= {"jitter": 0.05, "lsb": 2e-3, "ar_pole": 0.97}
    elif name == "chain_quiet":
        parts.chain |= {"white_noise": (0.002, 0.004), "coloured_noise": (0.001, 0.002)}
    elif name != "chain":
        raise ValueError(f"unknown ingredient {name!r}")


def damper_force(side: tuple[float, float, float] | None, c_nom: float, v: np.ndarray) -> np.ndarray:
    """Damper magnitude [N] of one side at speeds ``v >= 0`` [m/s]."""
    if side is None:
        return c_nom * v
    law = KneeDamper(side[0] * c_nom, side[1] * c_nom, side[2], 0.02 if side[0] != side[1] else 0.0)
    return np.array([law.magnitude(float(x)) for x in v])


def friction_law(parts: Parts, weight: float, c_nom: float) -> StribeckFriction | None:
    """The truth's friction law, if any."""
    if parts.friction is None:
        return None
    fc, ratio, vs, b = parts.friction
    return StribeckFriction(fc * weight, fc * weight * ratio, vs, b * c_nom)


def stop_laws(parts: Parts, k_nom: float) -> tuple[ProgressiveStop, ...]:
    """The truth's stops."""
    return tuple(ProgressiveStop(cl, k1 * k_nom, k3 * k1 * k_nom, side) for side, cl, k1, k3 in parts.stops)


def mount_law(parts: Parts) -> MaxwellMount | None:
    """The truth's mount, if any."""
    if parts.mount is None:
        return None
    _, k0, branches = parts.mount
    return MaxwellMount(k0, tuple((k * k0, r) for k, r in branches))


def linear_stop(stop: ProgressiveStop, d: np.ndarray, points: int = 400) -> tuple[float, float] | None:
    """Best linear stop ``(clearance [m], stiffness [N/m])`` for ``stop`` over deflections ``d`` [m].

    Least squares of the stop force over every fit-log sample (free ones count: a clearance
    too small is penalised where the truth is still free), the clearance searched on a grid that
    contains the true one (a linear truth gives itself back), the stiffness in closed form.
    None if the stop never engages.
    """
    travel = -d if stop.side == "compression" else d
    force = np.array([stop.magnitude(stop.engagement(float(q))) for q in d])
    if not np.any(force > 0):
        return None
    reach = float(np.max(travel))
    grid = np.unique(np.concatenate([[stop.clearance], np.linspace(0.5 * stop.clearance, reach, points)]))
    best = None
    for c in grid[grid < reach]:
        z = np.maximum(travel - c, 0.0)
        k = float(np.sum(z * force) / np.sum(z * z))
        sse = float(np.sum((force - k * z) ** 2))
        if best is None or sse < best[0] * (1.0 - 1e-9):  # ties keep the smaller (true) clearance
            best = (sse, float(c), k)
    return best[1], best[2]


def equivalent_alpha(mount: MaxwellMount, band: tuple[float, float] = (2.0, 30.0)) -> float:
    """Catalogue-rubber ``alpha`` [m] best matching ``mount``'s complex stiffness over ``band`` [Hz]."""
    e0, e1, c1 = CATALOGUE_RUBBER
    w = 2 * np.pi * np.geomspace(*band, 60)
    g = e0 + e1 * 1j * w / (1j * w + e1 / c1)
    k = mount.complex_stiffness(w)
    return float(np.real(np.sum(np.conj(g) * k)) / np.sum(np.abs(g) ** 2))


def equivalent_mount(mount: MaxwellMount, deflection: np.ndarray, dt: float) -> dict[str, float]:
    """The catalogue Zener mount (``alpha`` [m], branch modulus ``E1`` [Pa]; the catalogue
    rubber's ``E0`` and relaxation rate ``E1 / C1``, so ``C1`` [Pa s] follows) whose force best
    matches ``mount``'s on the fit log's mount deflection, the form the diagnosis fits.

    ``deflection``: mounted mass relative to the wheel [m], sampled every ``dt`` [s]. Least
    squares of the force over the log (Parseval: the complex-stiffness error weighted by the
    deflection's spectrum, so the answer is exact in frequency and weighs the band the mount
    actually works in); linear in ``alpha E0`` and ``alpha E1``.
    """
    e0, e1, c1 = CATALOGUE_RUBBER
    rate = e1 / c1
    spec = np.fft.rfft(np.asarray(deflection, dtype=float) - np.mean(deflection))[1:]
    jw = 1j * 2 * np.pi * np.fft.rfftfreq(len(deflection), dt)[1:]
    target = mount.complex_stiffness(jw.imag) * spec
    basis = np.column_stack([spec, jw / (jw + rate) * spec])
    a = np.vstack([basis.real, basis.imag])
    k0, k1 = np.linalg.lstsq(a, np.concatenate([target.real, target.imag]), rcond=None)[0]
    alpha = float(k0 / e0)
    return {"alpha": alpha, "E1": float(k1 / alpha), "C1": float(k1 / alpha / rate)}


def answer(
    parts: Parts, fit: list[dict[str, np.ndarray]], nominal: dict[str, float], weight: float,
    dt: float | None = None,
) -> tuple[dict[str, dict], dict[str, bool]]:
    """The expected catalogue answer ``(effects, law_matches)`` from the truth's fit-log signals.

    ``fit``: one signal dict per axle with ``susp_defl`` [m] and ``susp_vel`` [m/s] (and
    ``mount_defl`` [m] with a mount), sampled every ``dt`` [s] (needed with a mount);
    ``nominal``: nominal quarter-car values (per axle: the diagnosis scales axles together).
    """
    expected, law = dict(parts.expected), dict(parts.law_matches)
    c_nom = nominal["damping"]
    c_true = c_nom * parts.scale["damping"]
    v = np.concatenate([f["susp_vel"] for f in fit])
    d = np.concatenate([f["susp_defl"] for f in fit])
    viscous = parts.friction[3] * c_nom if parts.friction else 0.0
    slopes, sides = [], []
    for side, sel in ((parts.rebound, v > 0), (parts.compression, v < 0)):
        speed = np.abs(v[sel])
        force = damper_force(side, c_true, speed) + viscous * speed
        slopes.append(float(np.sum(speed * force) / np.sum(speed**2)))
        sides.append((speed, force))
    kneed = any(s is not None and s[0] != s[1] for s in (parts.rebound, parts.compression))
    knee = knee_equivalent(*sides) if kneed else None
    if knee is not None:
        slopes = list(knee[:2])
        expected["damper_knee"] = {"knee_velocity": knee[2], "high_speed_ratio": knee[3]}
        law["damper_knee"] = False
    sides_differ = abs(slopes[0] - slopes[1]) > SIDES_DIFFER * 0.5 * (slopes[0] + slopes[1])
    exact_damper = all(s is None or s[0] == s[1] for s in (parts.rebound, parts.compression)) and not viscous
    exact_damper = exact_damper and knee is None
    if sides_differ:
        expected["damper_asymmetry"] = {"rebound_damping": slopes[0], "compression_damping": slopes[1]}
        law["damper_asymmetry"] = exact_damper
    else:
        mean = float(np.sum(np.abs(v) * np.where(v > 0, slopes[0], slopes[1]) * np.abs(v)) / np.sum(v**2))
        parts = replace(parts, scale=parts.scale | {"damping": mean / c_nom})
        law["damping_error"] = exact_damper
    fr = friction_law(parts, weight, c_nom)
    if fr is not None:
        dry = np.array([fr.dry(float(x)) for x in v])
        g = np.tanh(v / CATALOGUE_FRICTION_SMOOTHING)
        expected["coulomb_friction"] = {"friction_force": float(np.sum(g * dry) / np.sum(g * g))}
        law["coulomb_friction"] = False
    for stop in stop_laws(parts, nominal["spring_stiffness"] * parts.scale["spring_stiffness"]):
        fitted = linear_stop(stop, d)
        if fitted is None:
            continue
        name = "bump_stop" if stop.side == "compression" else "rebound_stop"
        expected[name] = {"clearance": fitted[0], "stiffness": fitted[1]}
        law[name] = stop.k3 == 0
    mount = mount_law(parts)
    if mount is not None:
        mm = parts.mount[0] * nominal["unsprung_mass"] * parts.scale["unsprung_mass"]
        if dt is None:
            raise ValueError("a mount's answer needs the fit signals' sample interval dt [s]")
        d = np.concatenate([f["mount_defl"] for f in fit])
        eq = equivalent_mount(mount, d, dt)
        # C1 follows E1 at the catalogue's relaxation rate: the fitted values are alpha and E1.
        expected["mount_viscoelasticity"] = {"mounted_mass": mm,
                                             "mount": {"alpha": eq["alpha"], "E1": eq["E1"]}}
        law["mount_viscoelasticity"] = False
    for p in PARAMS:
        s = parts.scale[p]
        if abs(s - 1.0) > RELEVANT and not (p == "damping" and sides_differ):
            expected[f"{p}_error"] = {p: nominal[p] * s}
            law.setdefault(f"{p}_error", True)
    for kind, values in (("gain", parts.chain.get("gains", {})), ("offset", parts.chain.get("offsets", {}))):
        for ch, val in values.items():
            expected[f"sensor_{kind}.{ch}"] = {kind: val}
            law[f"sensor_{kind}.{ch}"] = True
    return expected, {k: law[k] for k in expected}


def knee_equivalent(rebound: tuple[np.ndarray, np.ndarray], compression: tuple[np.ndarray, np.ndarray]
                    ) -> tuple[float, float, float, float] | None:
    """The catalogue ``damper_knee`` (with its damper) closest to a truth damper, or None when
    no knee is relevant.

    ``rebound``, ``compression``: ``(speed [m/s], force magnitude [N])`` of the fit log's
    samples on each side. Least squares over every sample of ``c_side (min(s, vk) + r max(s - vk,
    0))``: for a knee ``vk`` and ratio ``r`` each side's slope ``c_side`` is closed form; ``r``
    is a bounded scalar search per knee on a grid of speed quantiles. Returns ``(c_rebound,
    c_compression [N s/m], knee_velocity [m/s], high_speed_ratio)``; None when the ratio is
    within :data:`KNEE_RELEVANT` of 1 or fewer than :data:`KNEE_SHARE` of the samples exceed
    the knee (the knee is not in the log).
    """
    from scipy.optimize import minimize_scalar

    speeds = np.concatenate([rebound[0], compression[0]])

    def fit(vk: float, r: float) -> tuple[float, list[float]]:
        sse, cs = 0.0, []
        for s, f in (rebound, compression):
            h = np.minimum(s, vk) + r * np.maximum(s - vk, 0.0)
            c = float(np.sum(h * f) / np.sum(h * h))
            sse += float(np.sum((f - c * h) ** 2))
            cs.append(c)
        return sse, cs

    def best_ratio(vk: float):
        return minimize_scalar(lambda r: fit(vk, r)[0], bounds=(0.0, 5.0), method="bounded",
                               options={"xatol": 1e-5})

    grid = np.quantile(speeds, np.linspace(0.05, 0.995, 90))
    sse = [best_ratio(float(vk)).fun for vk in grid]
    i = int(np.argmin(sse))
    res = minimize_scalar(lambda vk: best_ratio(vk).fun, method="bounded", options={"xatol": 1e-6},
                          bounds=(float(grid[max(i - 1, 0)]), float(grid[min(i + 1, grid.size - 1)])))
    vk = float(res.x) if res.fun <= sse[i] else float(grid[i])
    r = float(best_ratio(vk).x)
    if abs(r - 1.0) <= KNEE_RELEVANT or np.mean(speeds > vk) < KNEE_SHARE:
        return None
    cs = fit(vk, r)[1]
    return cs[0], cs[1], vk, r
