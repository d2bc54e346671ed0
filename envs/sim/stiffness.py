"""How stiff a nonlinear vehicle model can get: the fastest rate an explicit integrator meets.

:class:`~.simulator.Simulator` sizes its RK4 step from a quick bound (every element's extra
stiffness and damping over the lightest mass, twice). That bound is cheap and safe for the
environments, but on a half car with 11 kg wheels and dry friction it is twice the true rate,
and a replay that must run hundreds of times pays for it twice. :func:`stiffest_rate` instead
linearises the model where its laws are stiffest (friction in stick, inside the end stops, the
stiffer damper side, the contact's tangent at three times the static load) and takes the
largest eigenvalue of that Jacobian, mounts and actuator states included.
"""

from __future__ import annotations

import numpy as np

from ..physics.network import VehicleModel


def stiffest_rate(model: VehicleModel) -> float:
    """Largest eigenvalue magnitude [1/s] of ``model`` linearised in each regime of its laws.

    Regimes: every strut in or out of its end stops, on its softer or stiffer damper slope
    (dry friction in stick adds ``F / v_s`` to the low-speed one); more damping can make a
    mode slower, so the softer slope counts too.
    """
    a = np.array(model.state_space().A, dtype=float)
    if a.size == 0:
        return 1.0
    fx = model.effects
    k, c = np.array(model.k, dtype=float), np.array(model.c, dtype=float)
    struts, tires = np.asarray(model._struts, dtype=int), np.asarray(model._tires, dtype=int)
    k_stiff, c_lo, c_hi = k.copy(), c.copy(), c.copy()
    if fx.damper_asymmetry is not None:
        da = fx.damper_asymmetry
        c_lo[struts] = min(da.rebound_damping, da.compression_damping)
        c_hi[struts] = max(da.rebound_damping, da.compression_damping)
    # Friction sticks at rest, where the damper has its low-speed slope; a knee's other slope
    # acts only above the knee speed.
    c_rest = c_hi[struts].copy()
    if fx.coulomb_friction is not None:
        c_rest += fx.coulomb_friction.friction_force / fx.coulomb_friction.smoothing_velocity
    if fx.damper_knee is not None:
        r = fx.damper_knee.high_speed_ratio
        c_lo[struts] *= min(r, 1.0)
        c_hi[struts] *= max(r, 1.0)
    c_hi[struts] = np.maximum(c_hi[struts], c_rest)
    if fx.bump_stop is not None:
        k_stiff[struts] += fx.bump_stop.max_stiffness
    if fx.tire_contact is not None:
        tc = fx.tire_contact
        w = float(np.max(model.static_tire_loads))
        delta = (3 * w / tc.stiffness) ** (1 / tc.exponent)
        k_stiff[tires] = np.maximum(k[tires], tc.exponent * tc.stiffness * delta ** (tc.exponent - 1))
        c_hi[tires] += tc.damping
    g = np.asarray(model.G, dtype=float)
    n = g.shape[1]
    minv = np.asarray(model._minv, dtype=float)[:, None]
    rate = float(np.max(np.abs(np.linalg.eigvals(a))))
    for k_r in (k, k_stiff):
        for c_r in (c_lo, c_hi):
            # States are [coordinates, velocities, mount states, actuator forces]: a regime
            # changes only the element forces, i.e. the velocity rows' first two blocks.
            ar = a.copy()
            ar[n:2 * n, :n] -= minv * (g.T @ ((k_r - k)[:, None] * g))
            ar[n:2 * n, n:2 * n] -= minv * (g.T @ ((c_r - c)[:, None] * g))
            rate = max(rate, float(np.max(np.abs(np.linalg.eigvals(ar)))))
    return rate
