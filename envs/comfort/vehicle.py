"""Road-holding and suspension-travel metrics of simulated or measured records.

Displacements are measured from static equilibrium [m], so the static tyre and spring
deflections are not part of the signals. Time runs along ``axis`` (default last); other
axes are a batch and the results drop the time axis.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .metrics import _record, _rms, _sum_squares


def _positive(value, what: str) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(v) & (v > 0.0)):
        raise ValueError(f"{what} must be positive and finite, got {value}")
    return v


def road_holding_index(z_unsprung, z_road, k_tyre, static_load, *, axis: int = -1) -> np.ndarray:
    """RMS of the road-holding index ``eta = k1 (z1 - z0) / W`` [-].

    Eq. 14 of seed ``003_16a51ce0f608854a.txt``: the dynamic force of a linear tyre of
    stiffness ``k1`` over the static wheel load ``W``. ``|eta| > 1`` means the wheel
    leaves the road (for ``z1 - z0 > W/k1``) in a model that lets the tyre pull.

    Parameters
    ----------
    z_unsprung : array_like
        Wheel (unsprung-mass) displacement ``z1`` [m].
    z_road : array_like
        Road elevation under the tyre ``z0`` [m], broadcastable to ``z_unsprung``.
    k_tyre : float
        Tyre vertical stiffness ``k1`` [N/m].
    static_load : float or array_like
        Static wheel load ``W`` [N] (the weight carried by this tyre), broadcastable to
        the batch shape.

    Returns
    -------
    numpy.ndarray
        RMS of ``eta`` over time [-].
    """
    z1, z0 = np.broadcast_arrays(np.asarray(z_unsprung, dtype=float),
                                 np.asarray(z_road, dtype=float))
    rms_deflection = _rms(z1 - z0, axis, "z_unsprung - z_road")
    return _positive(k_tyre, "k_tyre") * rms_deflection / _positive(static_load, "static_load")


def dynamic_tyre_load_ratio(dynamic_force, static_load, *, axis: int = -1) -> np.ndarray:
    """RMS dynamic tyre load over static load, ``rms(F_dyn) / F_static`` [-].

    Parameters
    ----------
    dynamic_force : array_like
        Dynamic tyre force ``F_dyn`` [N]: total tyre force minus the static load (for a
        linear tyre ``k1 (z0 - z1)`` plus any tyre damping; its sign does not matter here).
    static_load : float or array_like
        Static wheel load [N], broadcastable to the batch shape.
    """
    return _rms(dynamic_force, axis, "dynamic_force") / _positive(static_load, "static_load")


@dataclass(frozen=True)
class TravelStats:
    """Suspension-travel statistics for deflection ``d = z_sprung - z_unsprung``.

    Positive ``d`` is extension (rebound), negative is compression (bump); every field is
    non-negative [m], a float for one record or an array over the batch.
    """

    rms: np.ndarray | float
    """RMS deflection [m]."""
    max_abs: np.ndarray | float
    """Largest ``|d|`` [m]."""
    max_compression: np.ndarray | float
    """Largest compression ``max(0, -min d)`` [m]."""
    max_rebound: np.ndarray | float
    """Largest extension ``max(0, max d)`` [m]."""

    def as_dict(self) -> dict:
        """Fields as a plain dict (JSON-friendly for one record)."""
        return asdict(self)


def suspension_travel_stats(deflection, *, axis: int = -1) -> TravelStats:
    """Travel statistics of a suspension deflection record.

    Parameters
    ----------
    deflection : array_like
        ``z_sprung - z_unsprung`` at the suspension [m], from static equilibrium, positive
        in extension.

    Returns
    -------
    TravelStats
        ``rms``, ``max_abs``, ``max_compression`` and ``max_rebound`` [m].
    """
    d, largest, smallest, back = _record(deflection, axis, "deflection")
    out = {
        "rms": back * np.sqrt(_sum_squares(d) / d.shape[-1]),
        "max_abs": np.maximum(largest, -smallest),
        "max_compression": np.maximum(0.0, -smallest),
        "max_rebound": np.maximum(0.0, largest),
    }
    if d.ndim == 1:
        out = {k: float(v) for k, v in out.items()}
    return TravelStats(**out)
