"""Replay of measured logs through the core :class:`~suspension_gym.envs.sim.simulator.Simulator`.

The logged road is an input sampled at the log rate: each control step of the simulator spans
one log interval and gets the road linearly interpolated at its substep points; the force
column is the command held over the interval (scaled by an actuator ``gain``). Every replay
starts at rest in static equilibrium over the first road sample. With ``sampled=True`` the
logged inputs are read as samples of band-limited signals (measured through the data
acquisition, not issued as a held command): :mod:`.reconstruction` gives the held values, road
nodes and the same-instant inputs of the outputs' direct terms.

Two ways to run, same model and same simulator (``auto``: sequential with numba, else
segmented for nonlinear models):

* **sequential** - one pass over the whole log (all logs of one sample rate batched). Linear
  models use the simulator's exact lifted map (its documented ``PhiT``/``RT``/``UT``
  matrices) with the input terms formed for all steps at once, which is exact and ~10x faster
  than calling ``step`` per sample; models with actuator delay or limits call ``step``.
  Nonlinear models run :meth:`~suspension_gym.envs.sim.simulator.Simulator.trajectory`: with
  numba one compiled RK4 loop over the log (~20-30 ms for two 40 s logs), without it ``step``
  per sample.
* **segmented** - for nonlinear models without numba (RK4). The log is cut into short segments
  that run as one batch; each segment starts ``warmup`` seconds early from the state of the model's linear
  part (nonlinear effects removed, replayed sequentially and cached), so the difference of the
  two decays before the kept part begins. A 40 s log then costs one 2 s simulation instead
  of a 40 s one (steps, not batch rows, set the cost while the batch is small). The tests bound
  its deviation from the sequential replay; a strong bump stop or damper asymmetry, which moves
  the mean deflection away from the linear part's, needs the 1.5 s lead-in for that.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config import Vehicle
from ..physics import rhs_kernel
from ..physics.effects import NONLINEAR_EFFECTS, Effects
from ..physics.params import strut_damping_fields
from ..sim.simulator import RK4_STABILITY, Simulator
from ..sim.stiffness import stiffest_rate
from .logs import MeasuredLog
from .reconstruction import sampled_inputs
from .variant import delayed_command

RK4_MAX_STEP = 2.5e-3
"""Longest RK4 step of a replay [s]; the road is linear inside a log interval anyway."""
NONLINEAR_CACHE = 8
"""Nonlinear replays kept (oldest dropped first); the outputs of a cached replay are never
modified (:meth:`.dataset.LogSet.predict_variant` maps copies)."""
RK4_STEP_FACTOR = 6.0
"""Replay RK4 step over the core's stability rule: its ``h |lambda|max <= 0.25`` becomes 1.5,
inside RK4's stability limit (2.78); the stiffest modes (friction stick, lag) decay fast."""
MODAL_CONDITION_LIMIT = 1e6
"""Largest eigenvector condition number of the lifted map propagated mode by mode."""


@dataclass(frozen=True, eq=False)
class Replay:
    """Model outputs at every log sample: ``outputs[i]`` is (T_i, n_outputs) for log ``i``."""

    names: tuple[str, ...]
    """Model output names (columns of each array)."""
    outputs: list[np.ndarray]

    def channel(self, log_index: int, name: str) -> np.ndarray:
        """One output of one log, (T,)."""
        return self.outputs[log_index][:, self.names.index(name)]


def linear_part(vehicle: Vehicle) -> Vehicle:
    """The vehicle without its nonlinear effects (same states, so states carry over).

    An asymmetric damper becomes a linear one with the mean coefficient, and a damper knee
    scales it by the mean of its two slopes (``(1 + high_speed_ratio) / 2``): the reference
    trajectory then stays close to the nonlinear one and a short warm-up suffices.
    """
    fx = vehicle.effects
    out = vehicle.replace(effects=fx.replace(**{n: None for n in NONLINEAR_EFFECTS}))
    fields = strut_damping_fields(vehicle.params)
    coef = {f: float(getattr(vehicle.params, f)) for f in fields}
    da = fx.damper_asymmetry
    if da is not None:
        coef = dict.fromkeys(fields, 0.5 * (da.rebound_damping + da.compression_damping))
    if fx.damper_knee is not None:
        coef = {f: c * 0.5 * (1.0 + fx.damper_knee.high_speed_ratio) for f, c in coef.items()}
    if da is not None or fx.damper_knee is not None:
        out = out.replace(params=vehicle.params.replace(**coef))
    return out


def rk4_step(vehicle: Vehicle) -> float:
    """Longest RK4 step for a nonlinear vehicle [s]: ``h |lambda|max <= 0.25 RK4_STEP_FACTOR``.

    ``lambda`` is the fastest eigenvalue of the model linearised in each regime of its laws
    (:func:`~suspension_gym.envs.sim.stiffness.stiffest_rate`; the core's own quicker bound is
    up to twice that and would double every replay's cost). A fit should call this once with
    its stiffest parameters and keep the result, so the integration error does not jump
    between evaluations of the objective.
    """
    return min(RK4_MAX_STEP, RK4_STEP_FACTOR * RK4_STABILITY / stiffest_rate(vehicle.build()))


def _key(vehicle: Vehicle, gain: float, delay: float = 0.0, sampled: bool = False) -> str:
    return repr((vehicle.model, vehicle.params, vehicle.effects.to_mapping(), float(gain), float(delay),
                 bool(sampled)))


def _direct_inputs(sim: Simulator) -> bool:
    """Whether the outputs' direct force term is the logged command itself (no dead time or limit
    of the model's own between them)."""
    return sim.n_history == 0 and sim.model.effects.actuator_limits is None


class Replayer:
    """Replays a fixed set of logs for any variant of their vehicle.

    Parameters
    ----------
    logs:
        Validated logs; logs with the same sample period are simulated as one batch.
    segment, warmup:
        Kept length and lead-in of the segments of a segmented replay [s].
    """

    def __init__(self, logs: list[MeasuredLog], segment: float = 0.5, warmup: float = 1.5) -> None:
        if not logs:
            raise ValueError("no logs to replay")
        self.logs = list(logs)
        self.segment = float(segment)
        self.warmup = float(warmup)
        groups: dict[float, list[int]] = {}
        for i, log in enumerate(self.logs):
            dt = next((d for d in groups if math.isclose(d, log.dt, rel_tol=1e-9)), log.dt)
            groups.setdefault(dt, []).append(i)
        self._groups = [(dt, idx) for dt, idx in groups.items()]
        self._linear_cache: dict[str, Replay] = {}
        self._state_cache: dict[str, list[np.ndarray]] = {}
        self._nonlinear_cache: dict[tuple, Replay] = {}

    # --- public ----------------------------------------------------------------------
    def run(self, vehicle: Vehicle, gain: float = 1.0, mode: str = "auto",
            max_step: float | None = None, delay: float = 0.0, sampled: bool = False) -> Replay:
        """Replay every log with ``vehicle``, actuator ``gain`` (signed) and dead time ``delay`` [s].

        ``mode``: ``"auto"`` (sequential if linear or numba is installed, else segmented),
        ``"sequential"`` or ``"segmented"``. ``max_step`` caps the RK4 step [s] (default
        :func:`rk4_step`). The delay acts on the logged command (:func:`.variant.delayed_command`).
        ``sampled``: the logged inputs are samples of band-limited signals (:mod:`.reconstruction`).
        """
        if mode not in ("auto", "sequential", "segmented"):
            raise ValueError(f"mode must be 'auto', 'sequential' or 'segmented', got {mode!r}")
        model = vehicle.build()
        if model.is_linear:
            return self._linear(vehicle, gain, delay, sampled)[0]
        h = rk4_step(vehicle) if max_step is None else max_step
        # Sensor and output-chain candidates change only the replay's outputs: a fit or score
        # test of one of them on top of a nonlinear explanation replays the same vehicle again.
        key = (_key(vehicle, gain, delay, sampled), float(h), mode)
        cached = self._nonlinear_cache.get(key)
        if cached is not None:
            return cached
        outputs: list[np.ndarray | None] = [None] * len(self.logs)
        for dt, idx in self._groups:
            sim = Simulator(model, dt, substeps=max(1, math.ceil(dt / h - 1e-9)), method="rk4")
            if mode == "sequential" or (mode == "auto" and rhs_kernel.AVAILABLE):
                ys = self._sequential_step(sim, idx, gain, delay=delay, sampled=sampled)
            else:
                ys = self._segmented(sim, vehicle, gain, idx, delay, sampled)
            for i, y in zip(idx, ys):
                outputs[i] = y
        replay = Replay(tuple(model.output_names), outputs)
        if NONLINEAR_CACHE > 0:
            while len(self._nonlinear_cache) >= NONLINEAR_CACHE:
                self._nonlinear_cache.pop(next(iter(self._nonlinear_cache)))
            self._nonlinear_cache[key] = replay
        return replay

    # --- linear models ---------------------------------------------------------------
    def _linear(self, vehicle: Vehicle, gain: float, delay: float = 0.0, sampled: bool = False
                ) -> tuple[Replay, list[np.ndarray]]:
        key = _key(vehicle, gain, delay, sampled)
        if key in self._linear_cache:
            return self._linear_cache[key], self._state_cache[key]
        model = vehicle.build()
        outputs: list[np.ndarray | None] = [None] * len(self.logs)
        states: list[np.ndarray | None] = [None] * len(self.logs)
        lag = model.effects.actuator_lag
        needs_step = (lag is not None and lag.delay > 0) or model.effects.actuator_limits is not None
        for dt, idx in self._groups:
            if needs_step:
                # The delay is realised per substep: keep the core's default substeps.
                sim = Simulator(model, dt, method="exact")
                ys, xs = self._sequential_step(sim, idx, gain, keep_states=True, delay=delay, sampled=sampled)
            else:
                sim = Simulator(model, dt, substeps=1, method="exact")
                ys, xs = self._sequential_exact(sim, idx, gain, delay, sampled)
            for i, y, x in zip(idx, ys, xs):
                outputs[i], states[i] = y, x
        replay = Replay(tuple(model.output_names), outputs)
        if len(self._linear_cache) > 64:
            self._linear_cache.clear()
            self._state_cache.clear()
        self._linear_cache[key], self._state_cache[key] = replay, states
        return replay, states

    def _inputs(self, i: int, gain: float, delay: float, sampled: bool
                ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, ...] | None]:
        """Log ``i``'s road nodes and held force driving the states (delayed, scaled by ``gain``),
        and for sampled inputs the same-instant road, road rate and force of the direct terms."""
        log = self.logs[i]
        if not sampled:
            return log.road, gain * delayed_command(log.force, delay, log.dt), None
        s = sampled_inputs(log.road, log.force, log.dt, delay)
        return s.road, gain * s.force, (s.road_now, s.rate_now, gain * s.force_now)

    def _batch(self, idx: list[int], gain: float, delay: float = 0.0, sampled: bool = False
               ) -> tuple[np.ndarray, np.ndarray, list[int], tuple[np.ndarray, ...] | None]:
        """Road (B, T, n_road) and force (B, T, n_act) padded to the longest log, and for sampled
        inputs the same-instant road, rate and force (else None)."""
        lengths = [self.logs[i].n_samples for i in idx]
        t_max = max(lengths)
        nr, na = self.logs[idx[0]].road.shape[1], self.logs[idx[0]].force.shape[1]
        road = np.empty((len(idx), t_max, nr))
        force = np.zeros((len(idx), t_max, na))
        now = (np.empty((len(idx), t_max, nr)), np.zeros((len(idx), t_max, nr)),
               np.zeros((len(idx), t_max, na))) if sampled else None
        for b, i in enumerate(idx):
            n = lengths[b]
            r, f, direct = self._inputs(i, gain, delay, sampled)
            road[b, :n], road[b, n:] = r, r[-1]
            force[b, :n] = f
            if direct is not None:
                now[0][b, :n], now[0][b, n:] = direct[0], direct[0][-1]
                now[1][b, :n], now[2][b, :n] = direct[1], direct[2]
        return road, force, lengths, now

    def _sequential_exact(self, sim: Simulator, idx: list[int], gain: float, delay: float = 0.0,
                          sampled: bool = False):
        road, force, lengths, now = self._batch(idx, gain, delay, sampled)
        n = road.shape[0]
        state = sim.equilibrium_state(road[:, 0])
        # One control step per log interval with substeps=1: the lifted input of step k is
        # [road_k, road_k+1] and the held command u_k (see Simulator.step, exact branch).
        pairs = np.concatenate([road[:, :-1], road[:, 1:]], axis=2)
        drive = pairs @ sim.RT + force[:, :-1] @ sim.UT
        x = propagate(state.x, sim.PhiT, drive)
        if now is None:
            rate = np.zeros_like(road)
            rate[:, 1:] = (road[:, 1:] - road[:, :-1]) / sim.h
            applied = np.zeros_like(force)
            applied[:, 1:] = force[:, :-1]
            direct = np.concatenate([road, rate, applied], axis=2)
        else:
            direct = np.concatenate(now, axis=2)
        y = x @ sim.CT + direct @ sim.DT
        return [y[b, :lengths[b]] for b in range(n)], [x[b, :lengths[b]] for b in range(n)]

    def _sequential_step(self, sim: Simulator, idx: list[int], gain: float, keep_states: bool = False,
                         delay: float = 0.0, sampled: bool = False):
        road, force, lengths, now = self._batch(idx, gain, delay, sampled)
        n, t_max, nr = road.shape
        state = sim.equilibrium_state(road[:, 0])
        y = np.empty((n, t_max, len(sim.output_names)))
        y[:, 0] = sim.outputs(state.x, road[:, 0], np.zeros((n, nr)), np.zeros((n, force.shape[2])))
        x, applied = sim.trajectory(state, road, force[:, :-1])
        if now is not None and _direct_inputs(sim):
            y[:, 1:] = _direct_outputs(sim, x[:, 1:], [a[:, 1:] for a in now])
        else:
            # The road and rate at the end of each step exactly as Simulator.step forms them
            # from the substep points (r + frac (r' - r)), so both paths give the same numbers.
            frac = np.arange(sim.substeps + 1) / sim.substeps
            rise = road[:, 1:] - road[:, :-1]
            end, before = road[:, :-1] + frac[-1] * rise, road[:, :-1] + frac[-2] * rise
            y[:, 1:] = _direct_outputs(sim, x[:, 1:], [end, (end - before) / sim.h, applied])
        ys = [y[b, :lengths[b]] for b in range(n)]
        return (ys, [x[b, :lengths[b]] for b in range(n)]) if keep_states else ys

    # --- nonlinear models ------------------------------------------------------------
    def _segmented(self, sim: Simulator, vehicle: Vehicle, gain: float, idx: list[int],
                   delay: float = 0.0, sampled: bool = False) -> list[np.ndarray]:
        _, ref_states = self._linear(linear_part(vehicle), gain, delay, sampled)
        inputs = {i: self._inputs(i, gain, delay, sampled) for i in idx}
        dt = sim.dt
        keep, lead = max(1, round(self.segment / dt)), max(0, round(self.warmup / dt))
        segs = []  # (log index, start step, first kept step, end step)
        for i in idx:
            steps = self.logs[i].n_samples - 1
            for a in range(0, steps, keep):
                segs.append((i, max(0, a - lead), a, min(a + keep, steps)))
        n_seg = len(segs)
        n_max = max(b - s for _, s, _, b in segs)
        nr, na = self.logs[idx[0]].road.shape[1], self.logs[idx[0]].force.shape[1]
        r0 = np.empty((n_seg, n_max + 1, nr))
        u = np.zeros((n_seg, n_max, na))
        x0 = np.empty((n_seg, sim.n_states))
        direct = sampled and _direct_inputs(sim)
        now = ((np.empty((n_seg, n_max + 1, nr)), np.empty((n_seg, n_max + 1, nr)),
                np.empty((n_seg, n_max + 1, na))) if direct else None)
        for j, (i, s, _, _) in enumerate(segs):
            log = self.logs[i]
            g = np.minimum(s + np.arange(n_max + 1), log.n_samples - 1)
            road_i, force_i, direct_i = inputs[i]
            r0[j] = road_i[g]
            u[j] = force_i[g[:-1]]
            x0[j] = ref_states[i][s]
            if direct:
                for a, b in zip(now, direct_i):
                    a[j] = b[g]
        state = sim.initial_state(n_seg, x0)
        frac = np.arange(sim.substeps + 1) / sim.substeps
        y = np.empty((n_seg, n_max + 1, len(sim.output_names)))
        y[:, 0] = sim.outputs(state.x, r0[:, 0], np.zeros((n_seg, nr)), np.zeros((n_seg, na)))
        xs = np.empty((n_seg, n_max, sim.n_states)) if direct else None
        for k in range(n_max):
            seg = r0[:, k, None] + frac[None, :, None] * (r0[:, k + 1] - r0[:, k])[:, None]
            y[:, k + 1] = sim.step(state, seg, u[:, k])
            if direct:
                xs[:, k] = state.x
        if direct:
            y[:, 1:] = _direct_outputs(sim, xs, [a[:, 1:] for a in now])
        out = {i: np.empty((self.logs[i].n_samples, y.shape[2])) for i in idx}
        for j, (i, s, a, b) in enumerate(segs):
            if a == 0:
                out[i][0] = y[j, 0]
            out[i][a + 1:b + 1] = y[j, a - s + 1:b - s + 1]
        return [out[i] for i in idx]


def _direct_outputs(sim: Simulator, x: np.ndarray, now: list[np.ndarray]) -> np.ndarray:
    """Outputs at states ``x`` (B, T, n) with the same-instant road, rate and force (B, T, .) of
    sampled inputs, in one batched call."""
    b, t = x.shape[:2]
    y = sim.outputs(x.reshape(b * t, -1), *(a.reshape(b * t, -1) for a in now))
    return y.reshape(b, t, -1)


def propagate(x0: np.ndarray, phi_t: np.ndarray, drive: np.ndarray) -> np.ndarray:
    """States of the recurrence ``x[k+1] = x[k] @ phi_t + drive[:, k]``, shape (N, T, n).

    Evaluated in the modes of ``phi_t``, one first-order filter per real mode or conjugate
    pair (:func:`scipy.signal.lfilter`), instead of a Python loop over samples. Equals the loop
    to rounding when the eigenvectors are well conditioned; otherwise the loop is used.
    """
    from scipy.signal import lfilter

    n, steps, nx = drive.shape
    x = np.empty((n, steps + 1, nx))
    x[:, 0] = x0
    lam, vec = np.linalg.eig(phi_t)
    # LAPACK returns a conjugate pair as adjacent columns, positive imaginary part first.
    pairs_ok = all(i + 1 < nx and lam[i + 1] == np.conj(lam[i]) for i in np.flatnonzero(lam.imag > 0))
    if not pairs_ok or np.linalg.cond(vec) > MODAL_CONDITION_LIMIT:
        for k in range(steps):
            x[:, k + 1] = x[:, k] @ phi_t + drive[:, k]
        return x
    inv = np.linalg.inv(vec)
    d2 = drive.reshape(-1, nx)
    # Real GEMMs on the real and imaginary parts: complex matmuls of this shape are ~100x slower.
    er, ei = (d2 @ vec.real).reshape(n, steps, nx), (d2 @ vec.imag).reshape(n, steps, nx)
    z0r, z0i = x0 @ vec.real, x0 @ vec.imag
    zr, zi = np.zeros_like(er), np.zeros_like(er)
    for i, li in enumerate(lam):
        if li.imag == 0:
            zr[:, :, i] = lfilter([1.0], [1.0, -li.real], er[:, :, i], axis=1,
                                  zi=(li.real * z0r[:, i])[:, None])[0]
        elif li.imag > 0:
            z = lfilter([1.0], [1.0, -li], er[:, :, i] + 1j * ei[:, :, i], axis=1,
                        zi=(li * (z0r[:, i] + 1j * z0i[:, i]))[:, None])[0]
            zr[:, :, i], zi[:, :, i] = z.real, z.imag
            zr[:, :, i + 1], zi[:, :, i + 1] = z.real, -z.imag
    x[:, 1:] = (zr.reshape(-1, nx) @ inv.real - zi.reshape(-1, nx) @ inv.imag).reshape(n, steps, nx)
    return x


def with_variant(vehicle: Vehicle, params=None, effects: Effects | dict | None = None) -> Vehicle:
    """``vehicle`` with replaced parameters and extra effects (catalogue mapping or Effects)."""
    out = vehicle if params is None else vehicle.replace(params=params)
    return out.with_effects(effects) if effects else out
