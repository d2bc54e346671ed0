"""Sim-to-real gap diagnosis from measured logs."""

from __future__ import annotations

from ..._lazy import lazy_exports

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

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS, globals())
