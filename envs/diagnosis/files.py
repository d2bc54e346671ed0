"""Report output on top of the package's atomic writers (:mod:`suspension_gym.envs.io`),
with strict JSON: NaN and inf become ``null`` so every report parses everywhere."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

from ..io import save_figure_atomic, write_text_atomic

__all__ = ["jsonable", "save_figure_atomic", "write_json_atomic", "write_text_atomic"]


def jsonable(value: Any) -> Any:
    """Plain JSON types: numpy scalars/arrays to Python, non-finite floats to ``None``."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if hasattr(value, "tolist"):
        return jsonable(value.tolist())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Path):
        return str(value)
    return value


def write_json_atomic(path: str | os.PathLike, data: Any) -> Path:
    """Write ``data`` as indented JSON atomically (NaN/inf become ``null``)."""
    return write_text_atomic(path, json.dumps(jsonable(data), indent=2) + "\n")

