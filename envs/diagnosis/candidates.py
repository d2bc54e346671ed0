"""Candidate explanations of a gap: catalogue effects, parameter errors and an actuator gain.

Each :class:`Candidate` has named free parameters (catalogue names and SI units), bounds,
a coarse grid of starting values and a way to apply values to the nominal vehicle. Bounds and
grids scale with the vehicle (static load, damping, unsprung mass) and, for the bump stop,
with the deflections the nominal model predicts on the fit logs, so one set of rules fits
any car. Fits run in log space: every parameter is positive and spans decades.

Parameter-error candidates scale the nominal value(s) by one factor: the quarter car has one
field per error, the half car and in-wheel car scale all corresponding fields together
(``unsprung_mass_error`` of the half car scales ``front_unsprung_mass`` and
``rear_unsprung_mass``), keeping their ratio.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import Vehicle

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

EFFECT_CANDIDATES = ("damper_asymmetry", "coulomb_friction", "bump_stop", "tire_liftoff", "actuator_lag",
                     "mount_viscoelasticity")
"""Catalogue effects tried by the diagnosis."""
PARAMETER_CANDIDATES = ("unsprung_mass_error", "sprung_mass_error", "spring_stiffness_error",
                        "damping_error", "tire_stiffness_error")
"""Parameter-error candidates (``<parameter>_error``)."""
CANDIDATE_NAMES = (*EFFECT_CANDIDATES, *PARAMETER_CANDIDATES, "actuator_gain")
"""Every candidate, in report order."""
STIFF_MARGIN = 1.5
"""A local fit sizes its RK4 step for parameters this much stiffer than its start."""
CONFLICTS = {frozenset(("damper_asymmetry", "damping_error"))}
"""Pairs that cannot be told apart: an asymmetric damper replaces the linear damping."""


@dataclass(frozen=True)
class ParamSpec:
    """One free parameter: catalogue name, SI bounds and coarse starting grid."""

    name: str
    """Parameter name as reported (``mount.alpha`` is the mount's geometric factor)."""
    lower: float
    """Lower bound (SI units, positive)."""
    upper: float
    """Upper bound (SI units)."""
    grid: tuple[float, ...]
    """Starting values tried before the local fit (SI units)."""
    unit: str = ""
    """SI unit, for reports."""
    stiff_when_small: bool = False
    """Whether the dynamics stiffen as the value *decreases* (a lag time constant); RK4
    substeps are sized at :data:`STIFF_MARGIN` times the value towards the stiff side."""


@dataclass(frozen=True)
class Candidate:
    """A candidate explanation: effect (``kind="effect"``), parameter error or actuator gain."""

    name: str
    kind: str
    specs: tuple[ParamSpec, ...] = ()
    fields: tuple[str, ...] = ()
    """Parameter fields scaled by a parameter-error candidate."""

    @property
    def n_params(self) -> int:
        return len(self.specs)

    def starts(self) -> list[dict[str, float]]:
        """Cartesian product of the specs' grids."""
        grids = np.meshgrid(*[np.array(s.grid) for s in self.specs], indexing="ij")
        flat = [g.ravel() for g in grids] if self.specs else []
        count = flat[0].size if flat else 1
        return [{s.name: float(f[i]) for s, f in zip(self.specs, flat)} for i in range(count)]

    def stiff_values(self, values: dict[str, float]) -> dict[str, float]:
        """Values sizing the integration step (see :attr:`ParamSpec.stiff_when_small`), within bounds."""
        out = dict(values)
        for s in self.specs:
            v = values[s.name]
            if s.stiff_when_small:
                out[s.name] = max(s.lower, v / STIFF_MARGIN)
            else:
                out[s.name] = min(s.upper, STIFF_MARGIN * v)
        return out

    def report(self, values: dict[str, float], nominal: Vehicle) -> dict[str, Any]:
        """Parameters in catalogue form (mount nested; parameter errors as absolute values)."""
        if self.kind == "parameter":
            scale = values[self.specs[0].name] / _nominal_value(nominal, self.fields[0])
            return {f: _nominal_value(nominal, f) * scale for f in self.fields}
        if self.name == "mount_viscoelasticity":
            return {"mounted_mass": values["mounted_mass"], "mount": {"alpha": values["mount.alpha"]}}
        return dict(values)

    def apply(self, vehicle: Vehicle, gain: float, values: dict[str, float], nominal: Vehicle
              ) -> tuple[Vehicle, float]:
        """``(vehicle, gain)`` with this candidate's ``values`` applied."""
        if self.kind == "gain":
            return vehicle, gain * values["gain"]
        if self.kind == "parameter":
            changes = self.report(values, nominal)
            return vehicle.replace(params=vehicle.params.replace(**changes)), gain
        return vehicle.with_effects({self.name: self.report(values, nominal)}), gain


def _nominal_value(vehicle: Vehicle, field: str) -> float:
    return float(getattr(vehicle.params, field))


def build_candidates(nominal: Vehicle, deflection: np.ndarray, has_force: bool) -> tuple[
        list[Candidate], dict[str, str]]:
    """Candidates for ``nominal`` and the reasons the others are skipped.

    ``deflection``: suspension deflections the nominal model predicts on the fit logs [m]
    (sizes the bump-stop clearance grid); ``has_force``: whether the fit logs excite the
    actuator (needed by ``actuator_lag`` and ``actuator_gain``).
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
    absd = np.abs(np.asarray(deflection, dtype=float))
    q = np.quantile(absd, [0.5, 0.85, 0.93, 0.97, 0.99]) if absd.size else np.full(5, 0.01)
    m_u = float(model.mass[1]) if nominal.model != "half_car" else float(params.front_unsprung_mass)
    for name in EFFECT_CANDIDATES:
        if name in known:
            skipped[name] = "already in the nominal model (manifest 'effects')"
            continue
        if name == "damper_asymmetry":
            grid = (0.7 * c_ref, 1.5 * c_ref)
            specs = (ParamSpec("rebound_damping", 0.05 * c_ref, 20 * c_ref, grid, "N s/m"),
                     ParamSpec("compression_damping", 0.05 * c_ref, 20 * c_ref, grid, "N s/m"))
        elif name == "coulomb_friction":
            specs = (ParamSpec("friction_force", 1e-3 * weight, 0.3 * weight,
                               (0.01 * weight, 0.03 * weight, 0.1 * weight), "N"),)
        elif name == "bump_stop":
            top = max(float(q[-1]) * 1.5, 1e-3)
            specs = (ParamSpec("clearance", max(float(q[0]), 1e-4), top, tuple(float(v) for v in q[1:]), "m"),
                     ParamSpec("stiffness", 0.5 * k_nom, 200 * k_nom, (3 * k_nom, 12 * k_nom), "N/m"))
        elif name == "tire_liftoff":
            if "tire_contact" in known:
                skipped[name] = "tire_contact (unilateral) is in the nominal model"
                continue
            specs = ()
        elif name == "actuator_lag":
            if not has_force:
                skipped[name] = "the fit logs have no actuator force command to excite it"
                continue
            specs = (ParamSpec("time_constant", 2e-4, 0.3, (0.003, 0.01, 0.03), "s", stiff_when_small=True),)
        else:  # mount_viscoelasticity
            if nominal.model == "in_wheel_quarter_car":
                skipped[name] = "the in-wheel model has its mounts built in"
                continue
            # A light mass on a stiff mount resonates far above any log's Nyquist frequency
            # (unobservable) and would force tiny RK4 steps in nonlinear combinations.
            specs = (ParamSpec("mounted_mass", 0.1 * m_u, 0.85 * m_u, (0.25 * m_u, 0.5 * m_u), "kg",
                               stiff_when_small=True),
                     ParamSpec("mount.alpha", 2e-3, 0.3, (0.02, 0.06), "m"))
        cands.append(Candidate(name, "effect", specs))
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
            fs[0], 0.4 * nominal_value, 2.5 * nominal_value, (nominal_value,), unit),), fields=fs))
    if has_force:
        cands.append(Candidate("actuator_gain", "gain", (ParamSpec("gain", 0.1, 5.0, (1.0,), "-"),)))
    else:
        skipped["actuator_gain"] = "the fit logs have no actuator force command to excite it"
    return cands, skipped


def conflicts(a: str, b: str) -> bool:
    """Whether candidates ``a`` and ``b`` cannot be combined."""
    return frozenset((a, b)) in CONFLICTS
