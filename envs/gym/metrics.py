"""Episode metrics, computed with the comfort module from the signals recorded in the episode.

The environment keeps, for every step of the episode, the end-of-step values of the
Wk-weighted accelerations, tyre forces, suspension deflections and velocities and actuator
forces, and hands them to the same functions a user applies to :func:`simulate` results
(:func:`~suspension_gym.envs.comfort.rms`, :func:`~suspension_gym.envs.comfort.vdv`,
:func:`~suspension_gym.envs.comfort.dynamic_tyre_load_ratio`,
:func:`~suspension_gym.envs.comfort.suspension_travel_stats`): with the actuator off the
numbers equal those of the core simulation over the same road, by construction.

=====================================  ======  ==============================================
key                                    unit    meaning
=====================================  ======  ==============================================
``a_w_rms``                            m/s^2   RMS Wk-weighted acceleration (root mean square
                                               over the comfort signals if several)
``a_w_rms_<signal>``                   m/s^2   per signal, when there are several
``vdv`` / ``vdv_<signal>``             m/s^1.75  vibration dose value (worst signal)
``tire_load_ratio_rms[_<corner>]``     -       RMS dynamic / static tyre load
``max_travel[_<corner>]``              m       largest ``|suspension deflection|``
``actuator_energy``                    J       ``sum_k |F_k v_k| dt`` over actuators
``actuator_rms_force``                 N       RMS actuator force
``clipped_actions``                    -       action elements clipped into [-1, 1]
``episode_steps``                      -       steps in the episode
=====================================  ======  ==============================================
"""

from __future__ import annotations

import numpy as np

from ..comfort import dynamic_tyre_load_ratio, rms, suspension_travel_stats, vdv


def metric_names(comfort: tuple[str, ...], corners: tuple[str, ...]) -> tuple[str, ...]:
    """Keys of :func:`episode_metrics` for these comfort signals and corners."""
    names = ["a_w_rms", "vdv"]
    if len(comfort) > 1:
        names += [f"a_w_rms_{s[:-2]}" for s in comfort] + [f"vdv_{s[:-2]}" for s in comfort]
    names += ["tire_load_ratio_rms", "max_travel"]
    if len(corners) > 1:
        names += [f"tire_load_ratio_rms{c}" for c in corners] + [f"max_travel{c}" for c in corners]
    return (*names, "actuator_energy", "actuator_rms_force", "clipped_actions", "episode_steps")


def episode_metrics(signals: dict[str, np.ndarray], comfort: tuple[str, ...], corners: tuple[str, ...],
                    static_loads: np.ndarray, dt: float, clipped: np.ndarray, axis: int = -1
                    ) -> dict[str, np.ndarray]:
    """Metrics of episodes from recorded signals, each (M, T) (or (T, M) with ``axis=0``).

    ``comfort``: weighted-acceleration signal names (``"body_acc_w"``); ``corners``: output
    suffixes; ``static_loads``: (n_corners,) or (n_corners, M) static tyre loads [N];
    ``clipped``: (M,) clipped action elements. Returns ``{key: (M,) array}``.
    """
    out: dict[str, np.ndarray] = {}
    aw = {s: rms(signals[s], axis=axis) for s in comfort}
    doses = {s: vdv(signals[s], 1.0 / dt, axis=axis) for s in comfort}
    out["a_w_rms"] = np.sqrt(np.mean([v * v for v in aw.values()], axis=0))
    out["vdv"] = np.max(list(doses.values()), axis=0)
    if len(comfort) > 1:
        out.update({f"a_w_rms_{s[:-2]}": v for s, v in aw.items()})
        out.update({f"vdv_{s[:-2]}": v for s, v in doses.items()})
    loads = np.asarray(static_loads, dtype=float)
    tyre = {c: dynamic_tyre_load_ratio(signals[f"tire_force{c}"], loads[k], axis=axis)
            for k, c in enumerate(corners)}
    travel = {c: np.asarray(suspension_travel_stats(signals[f"susp_defl{c}"], axis=axis).max_abs)
              for c in corners}
    out["tire_load_ratio_rms"] = np.sqrt(np.mean([v * v for v in tyre.values()], axis=0))
    out["max_travel"] = np.max(list(travel.values()), axis=0)
    if len(corners) > 1:
        out.update({f"tire_load_ratio_rms{c}": v for c, v in tyre.items()})
        out.update({f"max_travel{c}": v for c, v in travel.items()})
    energy, square = 0.0, 0.0
    for c in corners:
        force, vel = signals[f"actuator_force{c}"], signals[f"susp_vel{c}"]
        energy = energy + _sum_abs_product(force, vel, axis) * dt
        square = square + rms(force, axis=axis) ** 2
    out["actuator_energy"] = energy
    out["actuator_rms_force"] = np.sqrt(square / len(corners))
    out["clipped_actions"] = np.asarray(clipped, dtype=float)
    out["episode_steps"] = np.full(np.shape(clipped), float(np.shape(force)[axis]))
    return out


def _sum_abs_product(a: np.ndarray, b: np.ndarray, axis: int) -> np.ndarray:
    """``sum(|a b|, axis)``; for a large batch a few time steps at a time, time first (a
    temporary of its full size would cost more in first-touch page faults than the
    arithmetic)."""
    if a.size <= 1 << 18:
        p = np.multiply(a, b)
        return np.sum(np.abs(p, out=p), axis=axis)
    a, b = np.moveaxis(a, axis, 0), np.moveaxis(b, axis, 0)
    n = a.shape[0]
    step = max(1, min(n, (1 << 15) // max(1, a[0].size)))
    work = np.empty((step, *a.shape[1:]))
    total = np.zeros(a.shape[1:])
    for t in range(0, n, step):
        p = np.multiply(a[t:t + step], b[t:t + step], out=work[:min(step, n - t)])
        total += np.abs(p, out=p).sum(axis=0)
    return total
