"""Package exports that load their module on first use (PEP 562 module ``__getattr__``).

Used by the subpackages whose ``__init__`` the command-line parser imports, so that parsing
``suspension-gym comfort ...`` does not import SciPy, torch or Stable-Baselines3.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable, Mapping, MutableMapping
from typing import Any


def lazy_exports(package: str, exports: Mapping[str, str], namespace: MutableMapping[str, Any],
                 also: Iterable[str] = ()) -> tuple[Callable[[str], Any], Callable[[], list[str]], list[str]]:
    """``(__getattr__, __dir__, __all__)`` for ``package`` exporting ``name -> submodule``.

    A name's submodule is imported the first time the name is looked up, and the value is
    cached in ``namespace`` (the package's ``globals()``); ``also`` adds eagerly defined
    names to ``__all__``.
    """

    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{module}", package), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__, sorted([*exports, *also])
