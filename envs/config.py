"""Vehicle configurations: YAML files in ``configs/vehicles/`` <-> :class:`Vehicle`.

A vehicle file::

    name: carsim_class_a_quarter_car   # <vehicle>_<model>
    model: quarter_car            # quarter_car | in_wheel_quarter_car | half_car
    source: "<the paper: authors, title, venue, year>; 003_16a51ce0f608854a.txt, Table 1"
    description: ...
    parameters: {sprung_mass: 187.5, ...}   # names of the model's parameter dataclass
    effects: {bump_stop: {clearance: 0.08, stiffness: 2.0e5}}   # optional

Unknown keys anywhere raise ``ValueError`` listing the valid ones. The names of version 0.1
(``seed001_ev``, ...) still load, with a ``DeprecationWarning`` (:data:`RENAMED_VEHICLES`).
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from .io import write_text_atomic
from .physics.effects import Effects
from .physics.models import build_model
from .physics.network import VehicleModel
from .physics.params import PARAMS_BY_MODEL, ZenerMount

VEHICLE_KEYS = ("name", "model", "source", "description", "parameters", "effects")
RENAMED_VEHICLES: dict[str, str] = {
    "seed000_panda_rear": "fiat_panda_rear_quarter_car",
    "seed000_panda_rear_motor": "fiat_panda_rear_in_wheel_motor_quarter_car",
    "seed001_ev": "ford_ka_ev_half_car",
    "seed001_ice": "ford_ka_ice_half_car",
    "seed002_conventional": "in_wheel_ev_no_motor_quarter_car",
    "seed002_in_wheel": "in_wheel_ev_quarter_car",
    "seed003_quarter_car": "carsim_class_a_quarter_car",
    "seed003_in_wheel_s400": "carsim_class_a_in_wheel_s400",
}
"""Old shipped vehicle name -> new one; the old names load with a ``DeprecationWarning``
until the next minor version."""


def config_dir(kind: str = "vehicles") -> Path:
    """Directory of the shipped configs of one kind (``vehicles``, ``scenarios``, ``agents``)."""
    return Path(str(resources.files("suspension_gym") / "configs" / kind))


def list_vehicles() -> list[str]:
    """Names of the shipped vehicle configs."""
    return sorted(p.stem for p in config_dir().glob("*.yaml"))


@dataclass(frozen=True)
class Vehicle:
    """A named parameter set plus effects: everything needed to build a model."""

    model: str
    params: Any
    effects: Effects = field(default_factory=Effects)
    name: str = "custom"
    source: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        if self.model not in PARAMS_BY_MODEL:
            raise ValueError(f"unknown model {self.model!r}; valid: {', '.join(PARAMS_BY_MODEL)}")
        if not isinstance(self.params, PARAMS_BY_MODEL[self.model]):
            raise ValueError(
                f"model {self.model!r} needs {PARAMS_BY_MODEL[self.model].__name__} parameters"
            )
        if not isinstance(self.effects, Effects):
            object.__setattr__(self, "effects", Effects.from_mapping(self.effects))

    def build(self) -> VehicleModel:
        """The assembled :class:`VehicleModel`."""
        return build_model(self.params, self.effects)

    def replace(self, **changes) -> Vehicle:
        return dataclasses.replace(self, **changes)

    def with_effects(self, effects: Effects | dict | None) -> Vehicle:
        """A copy with ``effects`` added on top of the vehicle's own."""
        extra = Effects.from_mapping(effects) if not isinstance(effects, Effects) else effects
        merged = {**self.effects.to_mapping(), **extra.to_mapping()}
        return self.replace(effects=Effects.from_mapping(merged))

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "model": self.model,
            "source": self.source,
            "description": self.description,
            "parameters": _plain(self.params),
            "effects": self.effects.to_mapping(),
        }

    def save(self, path: str | os.PathLike) -> Path:
        """Write the YAML form atomically (temp file + rename)."""
        return write_yaml_atomic(path, self.to_dict())

    @classmethod
    def from_dict(cls, data: dict[str, Any], origin: str = "<dict>") -> Vehicle:
        if not isinstance(data, dict):
            raise ValueError(f"{origin}: a vehicle config must be a mapping")
        unknown = sorted(set(data) - set(VEHICLE_KEYS))
        if unknown:
            raise ValueError(f"{origin}: unknown key(s) {unknown}; valid: {list(VEHICLE_KEYS)}")
        model = data.get("model")
        if model not in PARAMS_BY_MODEL:
            raise ValueError(f"{origin}: model must be one of {list(PARAMS_BY_MODEL)}, got {model!r}")
        params = params_from_mapping(model, data.get("parameters") or {}, origin)
        try:
            effects = Effects.from_mapping(data.get("effects") or {})
        except ValueError as exc:
            raise ValueError(f"{origin}: {exc}") from None
        return cls(model=model, params=params, effects=effects,
                   name=str(data.get("name", Path(origin).stem)),
                   source=str(data.get("source", "")),
                   description=str(data.get("description", "")))


def params_from_mapping(model: str, mapping: dict[str, Any], origin: str = "<dict>"):
    """Parameter dataclass of ``model`` from a mapping, rejecting unknown or missing names."""
    cls = PARAMS_BY_MODEL[model]
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(mapping) - set(fields))
    if unknown:
        raise ValueError(f"{origin}: unknown parameter(s) {unknown} for {model}; valid: {list(fields)}")
    required = [n for n, f in fields.items()
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    missing = [n for n in required if n not in mapping]
    if missing:
        raise ValueError(f"{origin}: missing parameter(s) {missing} for {model}")
    kwargs = dict(mapping)
    for key in ("lower_mount", "upper_mount"):
        if isinstance(kwargs.get(key), dict):
            kwargs[key] = ZenerMount(**kwargs[key])
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{origin}: {exc}") from None


def load_vehicle(spec: str | os.PathLike | Vehicle | Any) -> Vehicle:
    """A :class:`Vehicle` from a shipped config name, a YAML path, or a parameter dataclass."""
    if isinstance(spec, Vehicle):
        return spec
    for model, cls in PARAMS_BY_MODEL.items():
        if isinstance(spec, cls):
            return Vehicle(model=model, params=spec)
    if not isinstance(spec, str | os.PathLike):
        raise ValueError(f"vehicle must be a config name, a YAML path or parameters, got {spec!r}")
    path = Path(spec)
    if path.suffix not in (".yaml", ".yml"):
        if str(spec) in RENAMED_VEHICLES:
            new = RENAMED_VEHICLES[str(spec)]
            warnings.warn(f"vehicle {str(spec)!r} is now called {new!r}; the old name will be removed "
                          "in the next minor version", DeprecationWarning, stacklevel=2)
            spec = new
        shipped = config_dir() / f"{spec}.yaml"
        if not shipped.exists():
            raise ValueError(f"unknown vehicle {str(spec)!r}; shipped: {', '.join(list_vehicles())}")
        path = shipped
    if not path.exists():
        raise FileNotFoundError(f"vehicle config not found: {path}")
    with open(path) as fh:
        try:
            data = yaml.safe_load(fh)
        except yaml.YAMLError as exc:
            raise ValueError(f"{path}: not valid YAML: {exc}") from None
    return Vehicle.from_dict(data, origin=str(path))


def write_yaml_atomic(path: str | os.PathLike, data: Any) -> Path:
    """Dump ``data`` as YAML to ``path`` via a temp file in the same directory + rename."""
    return write_text_atomic(path, yaml.safe_dump(data, sort_keys=False))


def _plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj):
        return {f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    return obj
