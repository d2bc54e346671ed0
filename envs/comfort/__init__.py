"""ISO 2631-1 frequency weightings and ride-comfort / road-holding metrics.

* :mod:`.weighting` - Wk / Wd of ISO 2631-1 Annex A and the seed papers' Wk approximations
  as analog second-order sections and continuous-time state space,
* :mod:`.filtering` - digital weighting of sampled records (:func:`weighted`),
* :mod:`.metrics` - RMS, VDV, running RMS / MTVV, crest factor, Welch PSD,
* :mod:`.assessment` - Annex C comfort reactions, Annex B VDV zone, :func:`comfort_report`,
* :mod:`.vehicle` - road-holding index, dynamic tyre-load ratio, suspension travel,
* :mod:`.records` - CSV acceleration records (:func:`read_acceleration_csv`), used by
  :mod:`.cli` (``suspension-gym comfort``).

The names below are loaded on first use, so importing the package (as the
``suspension-gym comfort`` command-line parser does) does not import SciPy.
"""

from __future__ import annotations

from ..._lazy import lazy_exports

_EXPORTS: dict[str, str] = {
    "WEIGHTINGS": "weighting",
    "ISO_WEIGHTINGS": "weighting",
    "IsoWeighting": "weighting",
    "WeightingStateSpace": "weighting",
    "analog_response": "weighting",
    "analog_sections": "weighting",
    "sections_response": "weighting",
    "weighting_state_space": "weighting",
    "digital_sos": "filtering",
    "oversampling_factor": "filtering",
    "weighted": "filtering",
    "rms": "metrics",
    "vdv": "metrics",
    "running_rms": "metrics",
    "mtvv": "metrics",
    "crest_factor": "metrics",
    "psd": "metrics",
    "COMFORT_BANDS": "assessment",
    "VDV_CAUTION_ZONE": "assessment",
    "comfort_band": "assessment",
    "comfort_reactions": "assessment",
    "comfort_report": "assessment",
    "vdv_health_zone": "assessment",
    "AccelerationRecord": "records",
    "read_acceleration_csv": "records",
    "TravelStats": "vehicle",
    "dynamic_tyre_load_ratio": "vehicle",
    "road_holding_index": "vehicle",
    "suspension_travel_stats": "vehicle",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS, globals())
