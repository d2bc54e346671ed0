"""Build roads from configuration mappings (the ``road:`` block of YAML scenarios)."""

from __future__ import annotations

import inspect
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from . import obstacles as ob
from .base import ProfileRoad, Road, SumRoad
from .iso8608 import iso8608_road, shaping_filter_road
from .measured import load_profile_csv

__all__ = ["OBSTACLE_TYPES", "SPEC_KEYS", "road_from_spec"]

OBSTACLE_TYPES: dict[str, Callable[..., Road]] = {
    "step": ob.Step,
    "cosine_depression": ob.CosineDepression,
    "half_sine_bump": ob.HalfSineBump,
    "triangular": ob.TriangularObstacle,
    "rectangular": ob.RectangularObstacle,
    "cosine_bump": ob.CosineBump,
    "pothole": ob.Pothole,
    "seed001_step_up": ob.seed001_step_up,
    "seed001_step_down": ob.seed001_step_down,
    "seed001_cosine_depression": ob.seed001_cosine_depression,
    "seed001_speed_bump": ob.seed001_speed_bump,
    "seed000_triangular": ob.seed000_triangular,
    "seed000_rectangular": ob.seed000_rectangular,
}
"""Obstacle ``type`` names accepted in a spec -> constructor (keywords = its parameters)."""

SPEC_KEYS: dict[str, str] = {
    "iso_class": "ISO 8608 class 'A'-'H' of a random road (needs length and an rng)",
    "length": "length of the random road, or of a flat base road without one [m]",
    "dx": "grid step of the random road [m], default 0.05",
    "generator": "'fft' (harmonic superposition, default) or 'shaping_filter' (seed 003)",
    "n_min": "fft: lowest spatial frequency [cycles/m], default 0.011",
    "n_max": "fft: highest spatial frequency [cycles/m], default 2.83",
    "speed": "shaping_filter: vehicle speed [m/s]",
    "lambda0": "shaping_filter: cut-off wavelength [m], default 100",
    "measured": "CSV path, or mapping with path, dx, elevation_scale, allow_large_elevation",
    "obstacles": "list of mappings, each with 'type' and that type's parameters",
    "contact_length": "tyre contact length [m] for contact-patch averaging of the whole road",
}
"""Top-level spec keys and their meaning."""

_GENERATORS = ("fft", "shaping_filter")
_MEASURED_KEYS = ("path", "dx", "elevation_scale", "allow_large_elevation")


def _check_keys(where: str, given: Mapping[str, Any], valid: tuple[str, ...]) -> None:
    unknown = sorted(set(given) - set(valid))
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; valid: {list(valid)}")


def _obstacle(index: int, item: Any) -> Road:
    where = f"road spec obstacles[{index}]"
    if not isinstance(item, Mapping):
        raise ValueError(f"{where} must be a mapping, got {type(item).__name__}")
    kind = item.get("type")
    if kind not in OBSTACLE_TYPES:
        raise ValueError(f"{where}: unknown type {kind!r}; valid: {list(OBSTACLE_TYPES)}")
    build = OBSTACLE_TYPES[kind]
    params = inspect.signature(build).parameters
    kwargs = {k: v for k, v in item.items() if k != "type"}
    _check_keys(f"{where} ({kind})", kwargs, ("type", *params))
    missing = [
        name
        for name, p in params.items()
        if p.default is inspect.Parameter.empty and name not in kwargs
    ]
    if missing:
        raise ValueError(f"{where} ({kind}): missing required key(s) {missing}")
    return build(**kwargs)


def _measured(value: Any, base_dir: Path | None) -> ProfileRoad:
    options = {"path": value} if isinstance(value, str | os.PathLike) else value
    if not isinstance(options, Mapping) or "path" not in options:
        raise ValueError("road spec 'measured' must be a CSV path or a mapping with 'path'")
    _check_keys("road spec measured", options, _MEASURED_KEYS)
    path = Path(options["path"])
    if base_dir is not None and not path.is_absolute():
        path = Path(base_dir) / path
    kwargs = {k: options[k] for k in ("elevation_scale", "allow_large_elevation") if k in options}
    return load_profile_csv(path, options.get("dx"), **kwargs)


def _random(spec: Mapping[str, Any], rng: np.random.Generator | None) -> ProfileRoad:
    if "length" not in spec:
        raise ValueError("road spec with 'iso_class' needs 'length' [m]")
    if rng is None:
        raise ValueError("road spec with 'iso_class' needs a numpy.random.Generator rng")
    generator = spec.get("generator", "fft")
    if generator not in _GENERATORS:
        raise ValueError(f"road spec: unknown generator {generator!r}; valid: {list(_GENERATORS)}")
    common = {"dx": spec.get("dx", 0.05)}
    if generator == "fft":
        for key in ("speed", "lambda0"):
            if key in spec:
                raise ValueError(f"road spec: {key!r} only applies to generator 'shaping_filter'")
        band = {k: spec[k] for k in ("n_min", "n_max") if k in spec}
        return iso8608_road(spec["iso_class"], spec["length"], rng, **common, **band)
    for key in ("n_min", "n_max"):
        if key in spec:
            raise ValueError(f"road spec: {key!r} only applies to generator 'fft'")
    if "speed" not in spec:
        raise ValueError("road spec with generator 'shaping_filter' needs 'speed' [m/s]")
    if "lambda0" in spec:
        common["lambda0"] = spec["lambda0"]
    return shaping_filter_road(spec["iso_class"], spec["length"], spec["speed"], rng, **common)


def road_from_spec(
    spec: Mapping[str, Any],
    rng: np.random.Generator | None,
    *,
    base_dir: str | os.PathLike[str] | None = None,
) -> Road:
    """Build a road from a configuration mapping.

    The parts present are summed: an ISO 8608 random road (``iso_class``), a measured
    profile (``measured``) and analytic ``obstacles``; ``contact_length`` then envelopes the
    sum. Without a random or measured road, ``length`` gives a flat base ``[0, length]``.
    See :data:`SPEC_KEYS` and :data:`OBSTACLE_TYPES` for the vocabulary.

    Parameters
    ----------
    spec : Mapping
        E.g. ``{"iso_class": "C", "length": 400, "obstacles": [{"type": "cosine_bump",
        "height": 0.05, "length": 0.5, "position": 30}]}``. Lengths and positions in m.
    rng : numpy.random.Generator or None
        Source of randomness for the random road; may be None if the spec has none.
    base_dir : str or os.PathLike, optional
        Directory that relative ``measured`` paths are resolved against (e.g. the YAML file's).

    Returns
    -------
    Road
        A :class:`ProfileRoad` when the spec has one part (or is enveloped), else a
        :class:`SumRoad`.

    Raises
    ------
    ValueError
        For unknown keys or obstacle types (listing the valid ones), missing parameters, or
        invalid values.

    Examples
    --------
    >>> road = road_from_spec({"obstacles": [{"type": "seed001_speed_bump", "position": 10}]}, None)
    >>> float(road.elevation(12.5))
    0.1
    """
    if not isinstance(spec, Mapping):
        raise ValueError(f"road spec must be a mapping, got {type(spec).__name__}")
    _check_keys("road spec", spec, tuple(SPEC_KEYS))
    parts: list[Road] = []
    if "iso_class" in spec:
        parts.append(_random(spec, rng))
    else:
        orphans = [k for k in ("generator", "n_min", "n_max", "speed", "lambda0") if k in spec]
        if orphans:
            raise ValueError(f"road spec: {orphans} need 'iso_class'")
    if "measured" in spec:
        parts.append(_measured(spec["measured"], None if base_dir is None else Path(base_dir)))
    if not parts and "length" in spec:
        # A bare length is a flat base road, so the scenario still has a finite extent.
        dx = spec.get("dx", 0.05)
        n = max(2, round(spec["length"] / dx) + 1)
        parts.append(ProfileRoad(x0=0.0, dx=dx, z=np.zeros(n)))
    items = spec.get("obstacles", [])
    if isinstance(items, str | bytes) or not isinstance(items, list | tuple):
        raise ValueError("road spec 'obstacles' must be a list of mappings")
    parts.extend(_obstacle(i, item) for i, item in enumerate(items))
    if not parts:
        raise ValueError(
            "road spec needs at least one of 'iso_class', 'measured', 'obstacles' or 'length'"
        )
    road = parts[0] if len(parts) == 1 else SumRoad(tuple(parts))
    if spec.get("contact_length") is not None:
        road = road.enveloped(spec["contact_length"])
    return road
