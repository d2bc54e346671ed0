"""Log manifests: the JSON beside each log CSV naming the vehicle, known effects and column units.

See :mod:`.logs` for the format. Every problem raises ``ValueError`` naming the manifest.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from ..config import Vehicle, load_vehicle, params_from_mapping
from ..physics.effects import Effects
from ..physics.params import PARAMS_BY_MODEL
from .channels import unit_factor

MANIFEST_KEYS = ("model", "parameters", "vehicle", "speed", "effects", "channels", "name", "description")
"""Keys a manifest may have."""


def manifest_path(csv_path: str | os.PathLike) -> Path:
    """The manifest beside a log: same directory and stem, ``.json`` suffix."""
    return Path(csv_path).with_suffix(".json")


def vehicle_from_manifest(man: dict[str, Any], where: str, base: Path) -> Vehicle:
    """The nominal vehicle of a manifest, with its known effects (YAML paths relative to ``base``)."""
    if "vehicle" in man:
        if "model" in man or "parameters" in man:
            raise ValueError(f"{where}: give either 'vehicle' or 'model' + 'parameters', not both")
        spec = man["vehicle"]
        if not isinstance(spec, str):
            raise ValueError(f"{where}: 'vehicle' must be a config name or a YAML path, got {spec!r}")
        local = base / spec
        try:
            vehicle = load_vehicle(str(local) if local.suffix in (".yaml", ".yml") else spec)
        except (ValueError, FileNotFoundError) as exc:
            raise ValueError(f"{where}: {exc}") from None
    else:
        model = man.get("model")
        if model not in PARAMS_BY_MODEL:
            raise ValueError(f"{where}: 'model' must be one of {list(PARAMS_BY_MODEL)}, got {model!r}")
        params = man.get("parameters")
        if not isinstance(params, dict):
            raise ValueError(f"{where}: 'parameters' must be a mapping of {model} parameter names")
        vehicle = Vehicle(model=model, params=params_from_mapping(model, params, where),
                          name=str(man.get("name", "logged_vehicle")))
    try:
        return vehicle.with_effects(Effects.from_mapping(man.get("effects") or {}))
    except ValueError as exc:
        raise ValueError(f"{where}: effects: {exc}") from None


def read_manifest(path: Path) -> dict[str, Any]:
    """The manifest as a dict, unknown keys rejected."""
    if not path.exists():
        raise FileNotFoundError(f"manifest not found: {path} (expected beside the log, same stem)")
    try:
        man = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON: {exc}") from None
    if not isinstance(man, dict):
        raise ValueError(f"{path}: the manifest must be a JSON object")
    unknown = sorted(set(man) - set(MANIFEST_KEYS))
    if unknown:
        raise ValueError(f"{path}: unknown manifest key(s) {unknown}; valid: {list(MANIFEST_KEYS)}")
    return man


def column_factors(path: str, man_path: Path, header: list[str], channels: Any) -> dict[str, float]:
    """Factor to SI of every CSV column; ``channels`` must list exactly the CSV's columns."""
    if channels is None:
        return {name: 1.0 for name in header}
    if not isinstance(channels, dict):
        raise ValueError(f"{man_path}: 'channels' must map each CSV column to its unit")
    for name in header:
        if name not in channels:
            raise ValueError(f"{man_path}: column {name!r} of {path} has no unit in 'channels'")
    extra = [c for c in channels if c not in header]
    if extra:
        raise ValueError(f"{man_path}: 'channels' lists column {extra[0]!r}, which {path} does not have")
    return {name: unit_factor(name, channels[name], str(man_path)) for name in header}
