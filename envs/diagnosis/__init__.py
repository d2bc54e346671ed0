"""Sim-to-real gap diagnosis from measured logs."""

from __future__ import annotations

import importlib

# Loaded on first use so the command-line parser (which imports this package) stays light.
_EXPORTS: dict[str, str] = {
    "MeasuredLog": "logs",
    "read_log": "logs",
    "write_log": "logs",
    "DiagnosisSettings": "diagnose",
    "diagnose": "diagnose",
    "diagnose_files": "diagnose",
    "SelectionRules": "attribution",
    "write_report": "report",
    "build_report": "report",
    "TruthCar": "truth",
    "simulate_truth": "truth",
    "run_benchmark": "benchmark",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
