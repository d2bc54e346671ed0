"""Skyhook, groundhook and hybrid control laws, active and semi-active.

Sign conventions (those of the core): velocities up-positive [m/s]; suspension deflection
rate ``v_rel = v_body - v_wheel`` (positive in extension); actuator force ``F`` [N]
positive pushes body and wheel apart (up on the body, down on the wheel).

* skyhook: a damper to the sky on the body, ``F = -c_sky v_body``;
* groundhook: a damper to the ground on the wheel (the wheel feels ``-F``), ``F = c_ground v_wheel``;
* hybrid: ``F = -c_sky v_body + c_ground v_wheel`` (both gains free).

A semi-active damper can only dissipate: its force is ``F = -c v_rel`` with
``c in [c_min, c_max]``. :func:`semi_active_damping` gives the clipped-optimal
coefficient that best reproduces a desired force (``c = -F_des / v_rel`` where that is
dissipative, ``c_min`` where it is not), the continuous form of Karnopp's semi-active
skyhook.
"""

from __future__ import annotations

import numpy as np

HOOK_LAWS = ("skyhook", "groundhook", "hybrid")
"""Names of the hook laws."""


def hook_force(v_body: np.ndarray, v_wheel: np.ndarray, c_sky: float, c_ground: float) -> np.ndarray:
    """Desired actuator force [N] of the hybrid hook law (skyhook: ``c_ground = 0``).

    ``v_body``, ``v_wheel`` [m/s] are absolute vertical velocities at the strut (same
    shape); gains ``c_sky``, ``c_ground`` in N s/m.
    """
    return -c_sky * np.asarray(v_body, dtype=float) + c_ground * np.asarray(v_wheel, dtype=float)


def semi_active_damping(force: np.ndarray, v_rel: np.ndarray, c_min: float, c_max: float,
                        eps: float = 1e-6) -> np.ndarray:
    """Damping coefficient [N s/m] in ``[c_min, c_max]`` that best gives ``force`` [N].

    ``v_rel`` is the suspension deflection rate [m/s]. Where ``force * v_rel < 0`` (the
    force opposes the relative motion, so a damper can produce it) the coefficient is
    ``-force / v_rel`` clipped to the range; elsewhere ``c_min``. ``eps`` [m/s] guards the
    division near zero relative velocity.
    """
    force = np.asarray(force, dtype=float)
    v_rel = np.asarray(v_rel, dtype=float)
    dissipative = force * v_rel < 0
    safe = np.where(np.abs(v_rel) > eps, v_rel, np.copysign(eps, v_rel + 0.0))
    c = np.where(dissipative, -force / safe, c_min)
    return np.clip(c, c_min, c_max)


def dissipative_force(force: np.ndarray, v_rel: np.ndarray, c_min: float, c_max: float) -> np.ndarray:
    """The force [N] a semi-active damper produces when asked for ``force`` (see above)."""
    return -semi_active_damping(force, v_rel, c_min, c_max) * np.asarray(v_rel, dtype=float)
