"""Candidate explanations of a gap: catalogue effects, parameter errors, actuator and sensor maps.

Each :class:`Candidate` has named free parameters (catalogue names and SI units), bounds,
a coarse grid of starting values and a way to apply values to a :class:`~.variant.Variant`.
Bounds and grids scale with the vehicle (static load, damping, unsprung mass) and, for the end
stops, with the deflections the nominal model predicts on the fit logs, so one set of rules
fits a laboratory rig and a truck alike; a fit that ends on a bound is retried with a wider
one (:meth:`ParamSpec.widened`). Positive parameters are fitted in log space (they span
decades); signed ones (actuator and sensor gains, sensor offsets) in linear space.

Parameter-error candidates scale the nominal value(s) by one factor: the quarter car has one
field per error, the half car and in-wheel car scale all corresponding fields together
(``unsprung_mass_error`` of the half car scales ``front_unsprung_mass`` and
``rear_unsprung_mass``), keeping their ratio.

:meth:`Candidate.irrelevance` says when fitted values are a practical no-change (a parameter
within a few per cent of nominal, a symmetric "asymmetric" damper, a stop never reached):
such a candidate is reported as "nominal within tolerance", never selected.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import Vehicle
from .mount_specs import mount_material_specs, mount_report
from .variant import Variant

PARAMETER_FIELDS: dict[str, dict[str, tuple[str, ...]]] = {
    "quarter_car": {"sprung_mass": ("sprung_mass",), "unsprung_mass": ("unsprung_mass",),
                    "spring_stiffness": ("spring_stiffness",), "damping": ("damping",),
                    "tire_stiffness": ("tire_stiffness",)},
    "in_wheel_quarter_car": {"sprung_mass": ("chassis_mass",),
                             "unsprung_mass": ("wheel_mass", "motor_mass", "arm_mass"),
                             "spring_stiffness": ("spring_stiffness",), "damping": ("damping",),
                             "tire_stiffness": ("tire_stiffness",)},
    "half_car": {"sprung_mass": ("body_mass", "pitch_inertia"),
                 "unsprung_mass": ("front_unsprung_mass", "rear_unsprung_mass"),
                 "spring_stiffness": ("front_spring_stiffness", "rear_spring_stiffness"),
                 "damping": ("front_damping", "rear_damping"),
                 "tire_stiffness": ("front_tire_stiffness", "rear_tire_stiffness")},
}
"""Model -> quarter-car parameter name -> fields of the model's parameters it scales."""

EFFECT_CANDIDATES = ("damper_asymmetry", "damper_knee", "coulomb_friction", "bump_stop", "rebound_stop",
                     "tire_liftoff", "actuator_lag", "mount_viscoelasticity")
"""Effects tried by the diagnosis (``bump_stop`` is the compression stop, ``rebound_stop`` the
rebound one: both are the catalogue's ``bump_stop`` effect, each side with its own clearance)."""
NOT_CANDIDATES = {
    "tire_contact": "replaces the tyre law as a whole; a nominal model that has it states it (manifest "
                    "'effects'), and tire_liftoff is the candidate for a tyre that leaves the road",
    "actuator_limits": "saturation is a data-sheet value of the actuator, and a log holds the command, "
                       "not the delivered force it would be fitted from",
}
"""Catalogue effects that are not candidates, and why."""
PARAMETER_CANDIDATES = ("unsprung_mass_error", "sprung_mass_error", "spring_stiffness_error",
                        "damping_error", "tire_stiffness_error")
"""Parameter-error candidates (``<parameter>_error``)."""
SENSOR_KINDS = ("sensor_gain", "sensor_offset")
"""Per-channel sensor candidates, named ``sensor_gain.<channel>`` / ``sensor_offset.<channel>``."""
CANDIDATE_NAMES = (*EFFECT_CANDIDATES, *PARAMETER_CANDIDATES, "actuator_gain")
"""Every vehicle and actuator candidate, in report order (sensor candidates follow per channel)."""
STIFF_MARGIN = 1.5
"""A local fit sizes its RK4 step for parameters this much stiffer than its start."""
CONFLICTS = {frozenset(("damper_asymmetry", "damping_error"))}
"""Pairs that cannot be told apart: an asymmetric damper replaces the linear damping."""


def second_order_floor(tau: float, floor: float) -> float:
    """Smallest ``m`` of ``m tau^2 F'' + tau F' + F = u`` [-] whose faster pole has a time
    constant of at least ``floor`` [s] (``tau`` [s]: the sum of both time constants).

    The lag's floor says a lag of ``floor`` is no lag; a parasitic pole faster than that is
    no lag either, and left free it sizes the RK4 step: just above ``m``'s floor of 0.05 with
    ``tau`` at its floor, the fast pole sits at 95 000 1/s (a 16 us step on a 40 s log).
    With ``(1 + s t1)(1 + s floor)``, ``t1 = tau - floor``, the mean delay ``tau`` is kept;
    below ``tau = 2 floor`` both poles meet (critical damping, ``m = 1/4``).
    """
    if tau <= 2 * floor:
        return 0.25
    return floor * (tau - floor) / tau**2


@dataclass(frozen=True)
class ParamSpec:
    """One free parameter: catalogue name, SI bounds and coarse starting grid."""

    name: str
    """Parameter name as reported (``mount.alpha`` is the mount's geometric factor)."""
    lower: float
    """Lower bound (SI units; positive when ``log``)."""
    upper: float
    """Upper bound (SI units)."""
    grid: tuple[float, ...]
    """Starting values tried before the local fit (SI units)."""
    unit: str = ""
    """SI unit, for reports."""
    stiff_when_small: bool = False
    """Whether the dynamics stiffen as the value *decreases* (a lag time constant); RK4
    substeps are sized at :data:`STIFF_MARGIN` times the value towards the stiff side."""
    log: bool = True
    """Fit in log space (positive parameters spanning decades) or linear space (signed)."""
    floor_is_zero: bool = False
    """The lower bound stands for "absent" (a lag of 0.2 ms is no lag): reported as 0 there and
    never flagged as a bound hit."""
    hard: tuple[bool, bool] = (False, False)
    """Whether the lower / upper bound is physical (a mounted mass below the unsprung mass)
    and must not be widened."""

    def to_fit(self, value: float) -> float:
        return float(np.log(value)) if self.log else float(value)

    def from_fit(self, theta: float) -> float:
        return float(np.exp(theta)) if self.log else float(theta)

    def at_bound(self, value: float, margin: float = 0.01) -> str | None:
        """``"lower"``/``"upper"`` when ``value`` sits on a bound (within ``margin`` of the range)."""
        lo, hi, v = self.to_fit(self.lower), self.to_fit(self.upper), self.to_fit(value)
        span = max(hi - lo, 1e-12)
        if v - lo <= margin * span and not self.floor_is_zero and not self.hard[0]:
            return "lower"
        if hi - v <= margin * span and not self.hard[1]:
            return "upper"
        return None

    def widened(self, side: str, factor: float = 10.0) -> ParamSpec:
        """This spec with the ``side`` bound moved ``factor`` times further out."""
        if self.log:
            if side == "lower":
                return dataclasses.replace(self, lower=self.lower / factor)
            return dataclasses.replace(self, upper=self.upper * factor)
        span = self.upper - self.lower
        if side == "lower":
            return dataclasses.replace(self, lower=self.lower - (factor - 1) * span / 2)
        return dataclasses.replace(self, upper=self.upper + (factor - 1) * span / 2)


@dataclass(frozen=True)
class Candidate:
    """A candidate explanation: ``kind`` is ``effect``, ``parameter``, ``gain`` or ``sensor``."""

    name: str
    kind: str
    specs: tuple[ParamSpec, ...] = ()
    fields: tuple[str, ...] = ()
    """Parameter fields scaled by a parameter-error candidate."""
    scale: float = 1.0
    """Reference magnitude for relevance: static tyre load [N] (friction), largest nominal
    deflection on the stop's side [m] (stops), 95th percentile of strut speed [m/s] (damper
    knee), channel RMS (sensor offset), time step [s] (lag)."""

    @property
    def n_params(self) -> int:
        return len(self.specs)

    @property
    def channel(self) -> str | None:
        """Measured channel of a sensor candidate."""
        return self.name.split(".", 1)[1] if self.kind == "sensor" else None

    def starts(self) -> list[dict[str, float]]:
        """Cartesian product of the specs' grids."""
        grids = np.meshgrid(*[np.array(s.grid) for s in self.specs], indexing="ij")
        flat = [g.ravel() for g in grids] if self.specs else []
        count = flat[0].size if flat else 1
        return [{s.name: float(f[i]) for s, f in zip(self.specs, flat)} for i in range(count)]

    def with_spec(self, spec: ParamSpec) -> Candidate:
        """A copy with the spec of the same name replaced (a widened bound)."""
        return dataclasses.replace(self, specs=tuple(spec if s.name == spec.name else s for s in self.specs))

    def stiff_values(self, values: dict[str, float]) -> dict[str, float]:
        """Values sizing the integration step (see :attr:`ParamSpec.stiff_when_small`), within bounds."""
        out = dict(values)
        for s in self.specs:
            v = values[s.name]
            if not s.log:
                continue
            if s.stiff_when_small:
                # Just above a floor that means "absent" (reported 0) the law is at its stiffest
                # (a second-order lag's fast pole); at the floor itself it would size for none.
                floor = s.lower * (1 + 1e-5) if s.floor_is_zero else s.lower
                out[s.name] = max(floor, v / STIFF_MARGIN)
            else:
                out[s.name] = min(s.upper, STIFF_MARGIN * v)
        return out

    def report(self, values: dict[str, float], nominal: Vehicle) -> dict[str, Any]:
        """Parameters in catalogue form (mount nested; parameter errors as absolute values)."""
        if self.kind == "parameter":
            scale = values[self.specs[0].name] / _nominal_value(nominal, self.fields[0])
            return {f: _nominal_value(nominal, f) * scale for f in self.fields}
        if self.name == "mount_viscoelasticity":
            return {"mounted_mass": values["mounted_mass"], "mount": mount_report(values)}
        out = dict(values)
        for s in self.specs:
            # A value missing (a report of an older catalogue, a first-order lag) stays absent.
            if s.floor_is_zero and s.name in out and out[s.name] <= s.lower * (1 + 1e-6):
                out[s.name] = 0.0
        if self.name == "actuator_lag" and out.get("second_order", 0.0) > 0 and out["time_constant"] > 0:
            out["second_order"] = max(out["second_order"],
                                      second_order_floor(out["time_constant"], self.specs[0].lower))
        return out

    def apply(self, variant: Variant, values: dict[str, float], nominal: Vehicle) -> Variant:
        """``variant`` with this candidate's ``values`` applied."""
        vehicle = variant.vehicle
        if self.kind == "gain":
            return variant.replace(gain=variant.gain * values["gain"])
        if self.name == SAMPLED_INPUTS:
            return variant.replace(sampled_inputs=True)
        if self.kind == "chain":
            rep = self.report(values, nominal)
            cutoff = rep["cutoff"] if rep["cutoff"] < self.specs[1].upper * (1 - 1e-6) else math.inf
            return variant.replace(output_delay=rep["delay"], output_cutoff=cutoff)
        if self.kind == "sensor":
            key = self.name.split(".", 1)[0].removeprefix("sensor_")
            return variant.with_sensor(self.channel, **{key: values[key]})
        if self.kind == "parameter":
            changes = self.report(values, nominal)
            return variant.replace(vehicle=vehicle.replace(params=vehicle.params.replace(**changes)))
        if self.name in ("bump_stop", "rebound_stop"):
            stops = _stops(vehicle, self.name, values)
            return variant.replace(vehicle=vehicle.with_effects({"bump_stop": stops}))
        if self.name == "actuator_lag":
            # The dead time acts on the logged command (exact linear replay); the lag is a state.
            rep = self.report(values, nominal)
            tau, m = rep["time_constant"], rep.get("second_order", 0.0)
            out = variant.replace(delay=variant.delay + rep["delay"])
            if tau > 0:
                out = out.replace(vehicle=vehicle.with_effects(
                    {"actuator_lag": {"time_constant": tau, "second_order": m}}))
            return out
        return variant.replace(vehicle=vehicle.with_effects({self.name: self.report(values, nominal)}))

    def irrelevance(self, values: dict[str, float], nominal: Vehicle,
                    intervals: dict[str, tuple[float, float]] | None = None) -> str | None:
        """Why ``values`` are a practical no-change (``None`` when they are a real effect).

        ``intervals``: 95 % confidence intervals of the parameters; a change whose interval
        contains the no-change value is not established either (rules: :mod:`.relevance`).
        """
        from .relevance import irrelevance

        return irrelevance(self, values, nominal, intervals)


def _stops(vehicle: Vehicle, name: str, values: dict[str, float]) -> dict[str, float]:
    """The catalogue ``bump_stop`` with one side set from ``values``, keeping the other side."""
    bs = vehicle.effects.bump_stop
    cur = ({"clearance": bs.clearance, "stiffness": bs.stiffness, "rebound_clearance": bs.rebound_clearance,
            "rebound_stiffness": bs.rebound_stiffness} if bs is not None else
           {"clearance": values["clearance"], "stiffness": 0.0, "rebound_clearance": values["clearance"],
            "rebound_stiffness": 0.0})
    if name == "bump_stop":
        cur.update(clearance=values["clearance"], stiffness=values["stiffness"])
    else:
        cur.update(rebound_clearance=values["clearance"], rebound_stiffness=values["stiffness"])
    return cur


def _nominal_value(vehicle: Vehicle, field: str) -> float:
    return float(getattr(vehicle.params, field))


def _side_quantiles(deflection: np.ndarray, sign: float) -> np.ndarray:
    """Quantiles 50/85/93/97/99 % and the maximum of the deflection on one side (sign +1 rebound)."""
    side = sign * np.asarray(deflection, dtype=float)
    side = side[side > 0]
    if side.size < 8:
        return np.full(6, 0.01)
    return np.append(np.quantile(side, [0.5, 0.85, 0.93, 0.97, 0.99]), side.max())


def _speed_quantiles(deflection: np.ndarray, dt: float) -> np.ndarray:
    """Strut-speed quantiles 25/50/80/95 % [m/s] from the predicted deflection sampled every ``dt``."""
    speed = np.abs(np.diff(np.asarray(deflection, dtype=float))) / dt
    if speed.size < 8 or not np.any(speed > 0):
        return np.array([0.025, 0.05, 0.1, 0.2])
    return np.quantile(speed, [0.25, 0.5, 0.8, 0.95])


def build_candidates(nominal: Vehicle, deflection: np.ndarray, has_force: bool,
                     channels: dict[str, float] | None = None, dt: float = 0.005
                     ) -> tuple[list[Candidate], dict[str, str]]:
    """Candidates for ``nominal`` and the reasons the others are skipped.

    ``deflection``: suspension deflections the nominal model predicts on the fit logs [m],
    one sample every ``dt`` (sizes the end-stop clearance and damper-knee grids);
    ``has_force``: whether the fit logs excite the actuator (needed by ``actuator_lag`` and
    ``actuator_gain``); ``channels``: measured channel -> RMS on the fit logs (one
    ``sensor_gain`` and ``sensor_offset`` candidate each);
    ``dt``: log sample period [s].
    """
    model = nominal.build()
    weight = float(np.max(model.static_tire_loads))
    fields = PARAMETER_FIELDS[nominal.model]
    params = nominal.params
    known = set(nominal.effects.active)
    cands: list[Candidate] = []
    skipped: dict[str, str] = {}
    c_nom = float(np.mean([getattr(params, f) for f in fields["damping"]]))
    k_nom = float(np.mean([getattr(params, f) for f in fields["spring_stiffness"]]))
    m_s = float(getattr(params, fields["sprung_mass"][0]))
    c_ref = c_nom if c_nom > 0 else 0.5 * 2 * np.sqrt(k_nom * m_s)
    m_u = float(model.mass[1]) if nominal.model != "half_car" else float(params.front_unsprung_mass)
    for name in EFFECT_CANDIDATES:
        catalogue = "bump_stop" if name == "rebound_stop" else name
        if catalogue in known:
            skipped[name] = "already in the nominal model (manifest 'effects')"
            continue
        scale = 1.0
        if name == "damper_asymmetry":
            grid = (0.7 * c_ref, 1.5 * c_ref)
            specs = (ParamSpec("rebound_damping", 0.02 * c_ref, 50 * c_ref, grid, "N s/m"),
                     ParamSpec("compression_damping", 0.02 * c_ref, 50 * c_ref, grid, "N s/m"))
        elif name == "damper_knee":
            if c_nom <= 0:
                skipped[name] = "the nominal strut has no damper to shape"
                continue
            # The knee is observable only among the speeds the logs reach: its scale is the
            # 95th percentile of strut speed (a knee above it shapes under 5 % of the samples).
            # Below the 25th percentile a knee is a force step at rest, dry friction's shape
            # (one parameter, not a knee's two and a damping change): that bound is hard.
            q = _speed_quantiles(deflection, dt)
            scale = float(q[3])
            specs = (ParamSpec("knee_velocity", float(q[0]), 3.0 * scale, (float(q[1]), float(q[2])),
                               "m/s", hard=(True, False)),
                     ParamSpec("high_speed_ratio", 0.02, 5.0, (0.5, 1.6), "-"))
        elif name == "coulomb_friction":
            scale = weight
            specs = (ParamSpec("friction_force", 1e-3 * weight, 0.5 * weight,
                               (0.01 * weight, 0.03 * weight, 0.1 * weight), "N"),)
        elif name in ("bump_stop", "rebound_stop"):
            q = _side_quantiles(deflection, -1.0 if name == "bump_stop" else 1.0)
            scale = float(q[-1])
            specs = (ParamSpec("clearance", max(float(q[0]), 1e-4), max(1.5 * scale, 1e-3),
                               tuple(float(v) for v in q[1:5]), "m"),
                     ParamSpec("stiffness", 0.2 * k_nom, 500 * k_nom, (3 * k_nom, 12 * k_nom), "N/m"))
        elif name == "tire_liftoff":
            if "tire_contact" in known:
                skipped[name] = "tire_contact (unilateral) is in the nominal model"
                continue
            specs = ()
        elif name == "actuator_lag":
            if not has_force:
                skipped[name] = "the fit logs have no actuator force command to excite it"
                continue
            scale = dt
            specs = (ParamSpec("time_constant", 2e-4, 0.3, (0.003, 0.01, 0.03), "s", stiff_when_small=True,
                               floor_is_zero=True),
                     ParamSpec("delay", 1e-4, 0.25, (1e-4, 0.01, 0.03), "s", floor_is_zero=True),
                     # m of m tau^2 F'' + tau F' + F = u: at the floor (damping ratio 2.2) the
                     # lag is first order; above it a servo's resonance (m = 1 / (4 zeta^2)).
                     ParamSpec("second_order", 0.05, 4.0, (0.05, 0.6), "-", stiff_when_small=True,
                               floor_is_zero=True))
        else:  # mount_viscoelasticity
            if nominal.model == "in_wheel_quarter_car":
                skipped[name] = "the in-wheel model has its mounts built in"
                continue
            # A light mass on a stiff mount resonates far above any log's Nyquist frequency
            # (unobservable) and would force tiny RK4 steps in nonlinear combinations.
            specs = (ParamSpec("mounted_mass", 0.1 * m_u, 0.85 * m_u, (0.25 * m_u, 0.5 * m_u), "kg",
                               stiff_when_small=True, hard=(True, True)),
                     ParamSpec("mount.alpha", 2e-3, 0.3, (0.02, 0.06), "m"),
                     *mount_material_specs())
        cands.append(Candidate(name, "effect", specs, scale=scale))
    for name in PARAMETER_CANDIDATES:
        base = name.removesuffix("_error")
        fs = fields[base]
        nominal_value = float(getattr(params, fs[0]))
        if nominal_value <= 0:
            skipped[name] = f"nominal {fs[0]} is 0; a scale error cannot be fitted"
            continue
        unit = {"sprung_mass": "kg", "unsprung_mass": "kg", "spring_stiffness": "N/m",
                "damping": "N s/m", "tire_stiffness": "N/m"}[base]
        cands.append(Candidate(name, "parameter", (ParamSpec(
            fs[0], 0.2 * nominal_value, 5.0 * nominal_value, (nominal_value,), unit),), fields=fs))
    if has_force:
        cands.append(Candidate("actuator_gain", "gain", (ParamSpec("gain", -10.0, 10.0, (1.0, -1.0), "-",
                                                                   log=False),)))
    else:
        skipped["actuator_gain"] = "the fit logs have no actuator force command to excite it"
    for channel, rms in (channels or {}).items():
        cands.append(Candidate(f"sensor_gain.{channel}", "sensor",
                               (ParamSpec("gain", -5.0, 5.0, (1.0, -1.0), "-", log=False),), scale=rms))
        cands.append(Candidate(f"sensor_offset.{channel}", "sensor",
                               (ParamSpec("offset", -20.0 * rms, 20.0 * rms, (0.0,), "", log=False),),
                               scale=rms))
    return cands, skipped


MEASUREMENT_DELAY = "measurement_delay"
"""Name of the measurement-chain candidate (every output late by one delay)."""
SAMPLED_INPUTS = "sampled_inputs"
"""Name of the input-side measurement-chain candidate (inputs measured, not issued)."""


def measurement_candidate(dt: float) -> Candidate:
    """The measurement chain: output delay [s] and anti-alias cut-off [Hz] (see :mod:`.variant`).

    Not a property of the vehicle: when the data need it, it is fitted before the vehicle
    candidates, kept under all of them and reported as the measurement chain. The cut-off's
    upper bound (20x the sample rate) stands for "no filter".
    """
    fs = 1.0 / dt
    return Candidate(MEASUREMENT_DELAY, "chain", (
        ParamSpec("delay", 1e-4, 0.1, (1e-4, 0.003), "s", floor_is_zero=True),
        ParamSpec("cutoff", 0.1 * fs, 20 * fs, (0.3 * fs, 20 * fs), "Hz", hard=(False, True))))


def sampled_inputs_candidate() -> Candidate:
    """The logged road and force are samples of band-limited signals, measured through the same
    acquisition (anti-alias filter, sampling instants) as the outputs, not a held digital command
    and a piecewise-linear road (:mod:`.reconstruction`). No parameters: it is a reading of the
    log, decided on the holdout like any candidate and reported with the measurement chain."""
    return Candidate(SAMPLED_INPUTS, "chain")


def chain_candidates(dt: float) -> list[Candidate]:
    """The measurement-chain candidates: output delay and cut-off, and sampled inputs."""
    return [measurement_candidate(dt), sampled_inputs_candidate()]


def conflicts(a: str, b: str) -> bool:
    """Whether candidates ``a`` and ``b`` cannot be combined."""
    return frozenset((a, b)) in CONFLICTS
