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
    loads = np.asarray(static_loads, dtype=float)
    force = [signals[f"actuator_force{c}"] for c in corners]
    return assemble(
        comfort, corners,
        aw=np.array([rms(signals[s], axis=axis) for s in comfort]),
        dose=np.array([vdv(signals[s], 1.0 / dt, axis=axis) for s in comfort]),
        tyre=np.array([dynamic_tyre_load_ratio(signals[f"tire_force{c}"], loads[k], axis=axis)
                       for k, c in enumerate(corners)]),
        travel=np.array([suspension_travel_stats(signals[f"susp_defl{c}"], axis=axis).max_abs
                         for c in corners]),
        energy=np.array([_sum_abs_product(f, signals[f"susp_vel{c}"], axis) * dt
                         for f, c in zip(force, corners)]),
        force_ms=np.array([rms(f, axis=axis) ** 2 for f in force]),
        clipped=clipped, steps=np.full(np.shape(clipped), float(np.shape(force[-1])[axis])))


def assemble(comfort: tuple[str, ...], corners: tuple[str, ...], *, aw: np.ndarray, dose: np.ndarray,
             tyre: np.ndarray, travel: np.ndarray, energy: np.ndarray, force_ms: np.ndarray,
             clipped: np.ndarray, steps: np.ndarray) -> dict[str, np.ndarray]:
    """The metrics dict (keys of :func:`metric_names`, in that order) from per-signal values.

    ``aw``, ``dose``: (n_comfort, M) RMS [m/s^2] and VDV [m/s^1.75] per comfort signal;
    ``tyre``, ``travel``, ``energy``, ``force_ms``: (n_corners, M) RMS dynamic / static tyre
    load [-], largest ``|deflection|`` [m], ``sum |F v| dt`` [J] and mean square actuator force
    [N^2] per corner; ``clipped``, ``steps``: (M,). Shared by the records and the running sums.
    """
    out: dict[str, np.ndarray] = {"a_w_rms": np.sqrt(np.mean(aw * aw, axis=0)), "vdv": np.max(dose, axis=0)}
    if len(comfort) > 1:
        out.update({f"a_w_rms_{s[:-2]}": aw[k] for k, s in enumerate(comfort)})
        out.update({f"vdv_{s[:-2]}": dose[k] for k, s in enumerate(comfort)})
    out["tire_load_ratio_rms"] = np.sqrt(np.mean(tyre * tyre, axis=0))
    out["max_travel"] = np.max(travel, axis=0)
    if len(corners) > 1:
        out.update({f"tire_load_ratio_rms{c}": tyre[k] for k, c in enumerate(corners)})
        out.update({f"max_travel{c}": travel[k] for k, c in enumerate(corners)})
    out["actuator_energy"] = np.sum(energy, axis=0)
    out["actuator_rms_force"] = np.sqrt(np.sum(force_ms, axis=0) / len(corners))
    out["clipped_actions"] = np.asarray(clipped, dtype=float)
    out["episode_steps"] = np.asarray(steps, dtype=float)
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
