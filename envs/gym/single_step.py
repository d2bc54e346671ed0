"""``SingleStep``: the common step of a single environment, the batch's arithmetic on one vehicle.

A single environment is a :class:`~.core.BatchedSuspension` of one vehicle, and its step pays
for the batch's generality in Python: a dozen method calls, views and slices made afresh
every step, a :class:`~.step_result.StepResult` unpacked into the Gymnasium tuple. On the
common path of an exact plant (the linear one or the contact plant's per-mode maps; force
actuator, no sensor noise, delay or preview: ``QuarterCar-v0``, ``HalfCar-v2``) this class
makes every view once, per plant buffer, and
runs the same numpy operations on the same operands in the same order, so the results are
bit-identical to :meth:`~.core.BatchedSuspension.step`. A step that leaves the common path
(an action outside [-1, 1] or not finite, a travel ramp above 0, a limit reached, the end
of the episode) hands that part to the batch's own methods.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .contact_plant import ContactPlant
from .plant import LinearPlant


class _BufferViews:
    """One plant buffer's views: the step's input and output, the road window per channel,
    and the output rows the step reads."""

    def __init__(self, core, buf: np.ndarray, vec: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
        plant, lay = core.plant, core.layout
        self.vin, self.vout, self.act = vec[:3]  # the contact plant's vout runs on to its mu rows
        self.out = buf[plant.front:plant.front + lay.n_out]
        self.windows = []
        self.window = buf[:plant.nw]
        """Where a road bank's reader writes the step's samples (it has no stored windows)."""
        row = 0
        for windows in getattr(core.ring, "_single", None) or ():  # (slots, w) per channel
            w = windows.shape[1]
            self.windows.append((buf[row:row + w, 0], windows))
            row += w
        self.banked = getattr(core.ring, "_single", None) is None
        self.cost_quad = self.out[core._cost_quad]
        self.rec = self.out[lay.rec]


class SingleStep:
    """The step of a one-vehicle core on the common path (see module docstring)."""

    def __init__(self, core) -> None:
        if not self.applies(core):
            raise ValueError("SingleStep needs one vehicle on an exact (linear or contact) plant, force "
                             "actuator, no sensor noise, delay or preview")
        self.core = core
        plant = core.plant
        self._views = [_BufferViews(core, b, v) for b, v in zip(plant._bufs, plant._vec)]
        lay = core.layout
        self._obs_rows = lay.obs_rows
        # The rows read as Python floats after the product, in one take: limits, then records.
        self._n_lim = lay.limits.stop - lay.limits.start
        self._float_rows = np.r_[np.arange(lay.limits.start, lay.limits.stop), lay.rec_rows].astype(np.intp)
        # Fixed for the core's life: looked up once.
        self._records, self._n_rec_rows = core.records.data, core.records.rows
        self._slots, self._n_travel = getattr(core.ring, "slots", 1), core._n_travel
        self._w_quad, self._low, self._high = core._term_w_quad, core._low_1d, core._high_1d
        self._sq = np.empty(self._views[0].cost_quad.shape)
        self._quad = np.empty((self._w_quad.shape[0], 1))
        self._contact = type(plant) is ContactPlant
        self._act_col = [b[plant.nw:plant.nw + plant.na] for b in plant._bufs]

    @staticmethod
    def applies(core) -> bool:
        """Whether ``core`` runs the common path this class implements."""
        return (core.n == 1 and type(core.plant) in (LinearPlant, ContactPlant)
                and core.plant._vec is not None
                and not core.semi and core._plain_obs and core.hist is None
                and core._prev_hist is None
                # The info's signals are read before the travel ramps are clamped.
                and max(core.layout.rec_rows) < core.layout.travel.start)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, list, dict | None] | None:
        """One step with ``action`` (n_act,) float: (obs, reward, terminated, truncated, info
        values, episode metrics or None), or None, changing nothing, for an action outside
        [-1, 1] (or not finite), which :meth:`~.core.BatchedSuspension.step` clips or refuses."""
        core = self.core
        plant = core.plant
        cur = plant._cur
        v = self._views[cur]
        act = v.act
        act[:] = action
        vals = act.tolist()
        # As BatchedSuspension._checked: NaN or inf make the sum non-finite.
        if not (math.isfinite(sum(vals)) and min(vals) >= -1.0 and max(vals) <= 1.0):
            return None
        t = core.tick
        if v.banked:
            core.ring.read(t, v.window)
        else:
            slot = t % self._slots
            for dest, windows in v.windows:
                dest[:] = windows[slot]
        nxt = self._views[1 - cur]
        if self._contact:  # its mode's map, and a mode change located (ContactPlant.step)
            plant.step(self._act_col[cur])
            out = plant.out
        else:
            plant.M.dot(v.vin, out=nxt.vout)
            plant._cur = 1 - cur
            out = plant.out = nxt.out
        floats = nxt.vout.take(self._float_rows).tolist()
        lim = floats[:self._n_lim]
        if max(lim[:self._n_travel]) > 0.0:
            quad, hit = core._cost_terms(out)
        else:  # the batch's product, into buffers: quad is read here only
            quad = np.matmul(self._w_quad, np.square(nxt.cost_quad, out=self._sq), out=self._quad)
            hit = max(lim) > 1.0
        self._records[t % self._n_rec_rows] = nxt.rec
        core.tick = t + 1
        metrics = penalties = None
        terminated = truncated = False
        if hit or t + 1 >= core._next_end:
            term, trunc, penalties = core._terminate(out, hit, t + 1)
            terminated, truncated = bool(term[0]), bool(trunc[0])
            if terminated or truncated:
                metrics = core._metrics(np.flatnonzero(term | trunc))
        q = quad[:, 0].tolist()
        if penalties is None:
            reward = q[-1]
        else:
            reward = float((quad[-1] + penalties["liftoff"] + penalties["termination"])[0])
        s = nxt.vout.take(self._obs_rows)
        np.minimum(s, self._high, out=s)
        np.maximum(s, self._low, out=s)
        values = [-q[0], -q[1], -q[2], -q[3],
                  float(penalties["liftoff"][0]) if penalties else 0.0,
                  float(penalties["termination"][0]) if penalties else 0.0,
                  0, *floats[self._n_lim:]]
        return s.astype(np.float32), reward, terminated, truncated, values, metrics


def info_dict(keys: tuple[str, ...], values: list, metrics: dict[str, Any] | None) -> dict[str, Any]:
    """The step info of a single env from its values (in ``keys`` order) and episode metrics."""
    info: dict[str, Any] = dict(zip(keys, values))
    if metrics is not None:
        info["episode_metrics"] = {k: float(v[0]) for k, v in metrics.items()}
    return info
