"""``CompiledStep``: a batch's step through the compiled kernel (:mod:`.step_kernel`).

With one linear map for the batch (:class:`~.plant.LinearPlant`) the kernel does the product
too, block by block, from the map's nonzero entries; with the contact plant
(:class:`~.contact_plant.ContactPlant`) :func:`.contact_step.finish` does its whole step in
the blocks (the all-contact product, the maps of vehicles in flight, the mode test and the
located re-step of mode changes); otherwise (a map per vehicle) the plant steps as in the
numpy path and the kernel does the rest.
This holds the kernel's constant operands, taken from the core once: the map's sparse rows,
the layout's rows, the task's term weights, penalties and rules, the running sums' rows, and
a work buffer. Views of the core's arrays are taken at every step, never
kept (a pickled core would copy a kept view apart from its array)."""

from __future__ import annotations

import numpy as np

from . import contact_step
from . import step_kernel as kernel
from .contact_plant import ContactPlant
from .plant import LinearPlant, sparse_rows
from .step_result import StepResult


def _absolute(rows, start: int) -> np.ndarray:
    """Row indices ``rows`` (a slice or array, relative to ``start``) as absolute int64 rows."""
    if isinstance(rows, slice):
        rows = np.arange(rows.start, rows.stop)
    return np.ascontiguousarray(np.asarray(rows, dtype=np.int64) + start)


class CompiledStep:
    """The compiled step of a batch ``core`` (see module docstring)."""

    def __init__(self, core) -> None:
        if not self.applies(core):
            raise ValueError("CompiledStep needs numba and a batch on the exact linear or contact plant")
        self.core = core
        lay, task, n = core.layout, core.task, core.n
        ip = np.zeros(kernel.N_PARAMS, dtype=np.int64)
        ip[kernel.P_TRAVEL0], ip[kernel.P_TRAVEL1] = lay.travel.start, lay.travel.stop
        ip[kernel.P_LIM1], ip[kernel.P_COST0] = lay.limits.stop, lay.cost.start
        ip[kernel.P_TRAVEL_TERM] = bool(task.travel_terminates)
        ip[kernel.P_LIFT_TERM] = bool(task.liftoff_terminates)
        ip[kernel.P_T] = core.T
        ip[kernel.P_OBS] = bool(core._plain_obs)
        self.ip = ip
        self.fp = np.array([-task.termination.termination_penalty, task.liftoff_penalty])
        self.W = np.ascontiguousarray(lay.term_weights)
        self.obs_rows = np.ascontiguousarray(lay.obs_rows, dtype=np.int64)
        k = self.obs_rows.size
        self.obs_low = np.ascontiguousarray(lay.obs_low[:k], dtype=float)
        self.obs_high = np.ascontiguousarray(lay.obs_high[:k], dtype=float)
        self.rec_rows = np.arange(lay.rec.start, lay.rec.stop, dtype=np.int64)
        sums = core.sums
        none = np.zeros(0, dtype=np.int64)
        if sums is not None:
            ip[kernel.P_SUMS], ip[kernel.P_NCOMF] = 1, sums.nc
            start = lay.rec.start
            self.sum_rows = tuple(_absolute(r, start) for r in (sums._sq, sums._defl, sums._force, sums._vel))
        else:
            self.sum_rows = (none, none, none, none)
        self._ended = np.empty(n, dtype=np.int64)
        self._all = np.ones(n, dtype=bool)
        self._dummy = np.zeros((0, n))
        # One map for the batch: the kernel does the product too, block by block (see
        # step_kernel._product); otherwise the plant steps itself and the kernel does the rest.
        plant = core.plant
        self.fused = type(plant) is LinearPlant and plant.M.ndim == 2
        self.contact = type(plant) is ContactPlant
        if self.fused or self.contact:  # the contact plant's all-contact map: outputs, then mu rows
            self.csr = sparse_rows(plant.M if self.fused else plant.M[0])
        else:
            self.csr = (np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0))

    @staticmethod
    def applies(core) -> bool:
        """Whether ``core`` can step through the kernel: numba installed, a batch of vehicles
        on an exact plant (linear, or one linear map per contact mode)."""
        return kernel.AVAILABLE and core.n > 1 and type(core.plant) in (LinearPlant, ContactPlant)

    def step(self, action: np.ndarray, active: np.ndarray | None) -> StepResult:
        """:meth:`~.core.BatchedSuspension.step`, compiled (the same results to rounding)."""
        core = self.core
        plant = core.plant
        if kernel.in_range(action):
            a, clipped = action, core._zeros
        else:
            a, clipped = core._checked(action)
        t = core.tick
        core.ring.read(t, plant.window)
        u = core._actuator_input(a)
        if self.fused:
            src, out = plant.operands(u)
        elif self.contact:
            src, dest, out = plant.operands(u)
        else:
            plant.step(u)
            src, out = self._dummy, plant.out
        n = core.n
        ip = self.ip
        ip[kernel.P_TICK] = t + 1
        quad = np.empty((self.W.shape[0], n))
        reward, term_pen, lift_pen = np.empty(n), np.empty(n), np.empty(n)
        terminated, truncated = np.empty(n, dtype=bool), np.empty(n, dtype=bool)
        obs = np.empty((n, core.n_obs), dtype=np.float32)
        sums = core.sums
        acc = (self._dummy,) * 4 if sums is None else (sums.squares, sums.fourth, sums.max_abs, sums.power)
        record = core.records.data[t % core.records.rows]
        args = (ip, self.fp, out, self.W, self.obs_rows, self.obs_low, self.obs_high, self.rec_rows,
                *self.sum_rows, core.first_tick, core.end_tick, self._all if active is None else active,
                quad, reward, term_pen, lift_pen, terminated, truncated, record, *acc, obs, self._ended,
                *self.csr, src)
        if self.contact:
            n_end, n_hit, n_flight = contact_step.finish(*args, dest, *plant.kernel_constants, plant.mode,
                                                         *plant.kernel_maps)
            plant.swap()
            plant.flying(int(n_flight))
        else:
            n_end, n_hit = kernel.finish(*args)
            if self.fused:
                plant.swap()
        core.tick = t + 1
        if not core._plain_obs:
            obs = core._observe_step(out, t)
        elif core.hist is not None:
            obs = core._delayed(obs, t)
        penalties = {"liftoff": lift_pen, "termination": term_pen} if n_hit else None
        metrics, idx = None, None
        if n_end:
            idx = self._ended[:n_end].copy()
            metrics = core._metrics(idx)
        return StepResult(obs, reward, terminated, truncated, quad, penalties, clipped, metrics, idx)
