"""Tyre enveloping as contact-patch averaging (an equivalent-road filter).

A tyre does not follow features shorter than its contact patch: it bridges a narrow pothole and
starts climbing a step before its centre reaches it. The simplest model replaces the road by its
moving average over the contact length ``l``::

    z_e(x) = (1 / l) ∫_{x - l/2}^{x + l/2} z(s) ds

and feeds ``z_e`` to a point-contact tyre. It preserves the mean (and the area of any bump),
turns a step into a ramp of length ``l`` and attenuates a harmonic of spatial frequency ``n`` by
``|sin(π n l) / (π n l)|``. It is linear and independent of tyre load and obstacle height, unlike
real enveloping (e.g. the tandem-cam "effective road" models); use it as a first-order
correction for obstacles shorter than about two contact lengths, not as a tyre model.
"""

from __future__ import annotations

import math

import numpy as np

from .base import ProfileRoad, Road

__all__ = ["contact_patch_average"]


def contact_patch_average(
    road: Road, contact_length: float = 0.2, dx: float | None = None
) -> ProfileRoad:
    """Moving average of ``road`` over a centred window of ``contact_length``.

    Parameters
    ----------
    road : Road
        Road to filter; its extent must be finite.
    contact_length : float, optional
        Contact-patch length [m], positive (0.2 m is typical for a passenger-car tyre).
    dx : float, optional
        Output grid step [m]. Default: the profile's own step for a :class:`ProfileRoad`,
        otherwise ``min(5 mm, contact_length / 20)`` so short obstacles are resolved.

    Returns
    -------
    ProfileRoad
        Averaged road on a grid covering the road's extent widened by half a contact length
        on each side, so the smeared edges are kept. For a :class:`ProfileRoad` the grid values
        are the exact average of its piecewise-linear interpolant.
    """
    if not (math.isfinite(contact_length) and contact_length > 0):
        raise ValueError(f"contact_length must be positive, got {contact_length!r}")
    if dx is not None and not (math.isfinite(dx) and dx > 0):
        raise ValueError(f"dx must be positive, got {dx!r}")
    if isinstance(road, ProfileRoad) and (dx is None or dx == road.dx):
        base = road
    else:
        start, end = road.extent
        if not (math.isfinite(start) and math.isfinite(end)):
            raise ValueError(f"cannot envelope a road with infinite extent {road.extent}")
        step = min(0.005, contact_length / 20.0) if dx is None else dx
        # One extra point each side captures a jump exactly at an extent edge.
        n = math.ceil((end - start) / step) + 3
        base = road.sample(start - step, step, n)
    half = 0.5 * contact_length
    pad = math.ceil(half / base.dx)
    x = base.x0 + base.dx * np.arange(-pad, base.n + pad)
    z = (base.integral(x + half) - base.integral(x - half)) / contact_length
    return ProfileRoad(x0=float(x[0]), dx=base.dx, z=z)
