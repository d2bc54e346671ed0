"""Atomic file output: every report, config, table and figure is written via temp file + rename,
so a reader (or a crash) never leaves a half-written file behind.

JSON is strict (RFC 8259): NaN and infinities become ``null`` (:func:`jsonable`), so every
report parses everywhere, not only in Python.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: str | os.PathLike, writer: Callable[[str], None]) -> Path:
    """Create ``path`` by calling ``writer(tmp_path)`` on a temp file beside it, then renaming.

    The file gets the permissions a plain ``open()`` would give (``mkstemp`` makes 0600).
    The temporary name ends with the target's suffix, because some writers derive the
    format from it or append their own (SB3's ``model.save`` adds ``.zip`` otherwise).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=f".tmp{path.suffix}")
    os.close(fd)
    try:
        writer(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return write_atomic(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


def jsonable(value: Any) -> Any:
    """Plain JSON types: numpy scalars/arrays to Python, non-finite floats to ``None``, paths
    to strings, complex numbers to ``[real, imag]``; mappings and sequences recursively."""
    if isinstance(value, dict):
        return {_key(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, str | int | bool) or value is None:
        return value
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return jsonable(value.tolist())
    if isinstance(value, complex):
        return [jsonable(value.real), jsonable(value.imag)]
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return value


def _key(key: Any) -> Any:
    if isinstance(key, str | int | float | bool) or key is None:
        return key  # json.dumps spells these keys itself
    if hasattr(key, "item"):
        return key.item()
    return str(key)


def write_json_atomic(path: str | os.PathLike, data: Any) -> Path:
    """Write ``data`` as indented, strict JSON atomically (see :func:`jsonable`; NaN/inf -> null).

    Raises ``TypeError`` for values JSON cannot hold (and ``jsonable`` does not convert).
    """
    text = json.dumps(jsonable(data), indent=2, allow_nan=False, default=_default)
    return write_text_atomic(path, text + "\n")


def agg_pyplot():
    """``matplotlib.pyplot`` on the Agg backend, imported on first use.

    Lazily, so commands that write no figures never pay for matplotlib; Agg, so they need
    no display.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure_atomic(fig, path: str | os.PathLike, dpi: int = 110) -> Path:
    """Save a matplotlib figure as PNG atomically and close it."""
    import matplotlib.pyplot as plt

    try:
        return write_atomic(path, lambda tmp: fig.savefig(tmp, format="png", dpi=dpi, bbox_inches="tight"))
    finally:
        plt.close(fig)


def _default(obj: Any) -> Any:
    import numpy as np

    if isinstance(obj, np.ndarray | np.generic):
        return jsonable(obj.tolist())
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")
