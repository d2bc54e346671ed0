"""``BatchedSuspension``: N vehicles, their episodes, observations, rewards and metrics.

The single environment is this class with ``N = 1`` and the native vector environment is
the same class with ``N`` vehicles, so both run identical code. Dynamics come from the
:class:`~suspension_gym.envs.sim.simulator.Simulator` (through :mod:`.plant`); this module
adds the task: actions to actuator inputs, the reward terms, termination, truncation,
sensor noise and delay, road preview and the episode records behind the metrics.

Randomness is drawn only at reset, from each vehicle's own generator and in a fixed order
(road class, speed, road phases, obstacle, randomised parameters, sensor noise for the whole
episode), so vehicle ``i`` of a batch reproduces a single environment seeded alike.

Arrays are feature-major, ``(n_rows, N)``; a shared ``tick`` indexes the road ring and the
time-major episode records, so every per-step access is a contiguous slice.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .assembly import assemble, make_simulator, randomized_vehicle
from .bank_reader import BankReader
from .bank_reset import BankReset
from .compiled_step import CompiledStep
from .config import EnvDefaults, EnvOptions
from .contact_plant import ContactPlant
from .episode_queries import EpisodeQueries
from .episode_roads import GRID, EpisodeRoads
from .episode_sums import EpisodeSums
from .layout import build_layout
from .plant import LinearPlant, SimulatorPlant, equilibrium_map, initial_block, matmul_columns
from .records import EpisodeRecords
from .road_ring import RoadRing
from .step_result import StepResult
from .task import PENALTIES, TERMS, build_task


class BatchedSuspension(EpisodeQueries):
    """N vehicles of one environment configuration (see module docstring)."""

    def __init__(self, defaults: EnvDefaults, options: EnvOptions, n: int, render: bool = False,
                 plant: str = "auto") -> None:
        if not (isinstance(n, int) and n >= 1):
            raise ValueError(f"the number of vehicles must be a positive integer, got {n!r}")
        self.n = n
        self.options = options
        self.defaults = defaults
        asm = self.asm = assemble(defaults, options)
        self.task = build_task(asm, options)
        """The reward and termination (:class:`~.task.Task`)."""
        sim = asm.sim
        lay = self.layout = build_layout(asm, self.task, options, render)
        self.T = options.episode_steps
        self.dt = options.dt
        self.na = asm.model.n_actuators
        self.nr = asm.model.n_road
        if plant not in ("auto", "simulator"):
            raise ValueError(f"plant must be 'auto' or 'simulator', got {plant!r}")
        # "simulator" forces Simulator.step even where the lifted map is exact (for tests).
        linear = asm.fast and plant == "auto"
        # The lifted map interpolates the front road between its grid points itself.
        front_rate = GRID if linear and sim.substeps % GRID == 0 else 1  # EpisodeRoads may lower it
        self.roads = EpisodeRoads(options.road, asm.model.road_offsets, sim.h, sim.substeps, self.T,
                                  max(max(options.preview, default=0.0),
                                      max(options.preview_times, default=0.0) * options.road.speed[0])
                                  + max(options.preview_sensor.distance_error, 0.0), front_rate)
        # A road bank: episodes are windows of long realisations, read at every step (a reset
        # writes nothing); else each episode's road is drawn and stored in the ring at reset.
        self._bank = options.road_bank is not None
        self.ring = (BankReader(self.roads, options.road_bank, n, sim.substeps) if self._bank else
                     RoadRing(n, sim.substeps, self.roads.samples, self.roads.lookahead, self.roads.rates))
        self.semi = asm.damping_range is not None
        per_vehicle = bool(options.domain_randomization)
        u_scale = 1.0 if self.semi else options.actuator.max_force
        plant_cls = (ContactPlant if asm.contact is not None else LinearPlant) if linear else SimulatorPlant
        self.plant = plant_cls(asm, lay, n, u_scale, per_vehicle, self.roads.rates)
        self._eq = equilibrium_map(sim, lay) if linear and not per_vehicle else None
        if self.semi:
            lo, hi = asm.damping_range[:, :1], asm.damping_range[:, 1:]
            self._c_lo, self._c_half = lo, 0.5 * (hi - lo)
            self._vel_rows = lay.rows("susp_vel", asm.corners)
        self._term_w = lay.term_weights
        self.term_names = (*TERMS, *PENALTIES)
        self.records = EpisodeRecords(lay, n, self.T)
        self.trec = self.records.rows
        """Rows of the per-tick rings (records, sensor noise): one episode and its autoreset."""
        # A batch keeps running sums, so an episode end costs O(1) (scattered early ends would
        # otherwise gather whole records); a single env computes them from its records at the
        # end, one pass an episode instead of a few operations every step.
        self.sums = EpisodeSums(lay, asm.comfort_outputs, asm.corners, n) if n > 1 else None
        self.tick = 0
        self.first_tick = np.zeros(n, dtype=np.int64)
        self.end_tick = np.zeros(n, dtype=np.int64)
        """First tick after each vehicle's time limit."""
        self._next_end = 0
        self.clipped = np.zeros(n, dtype=np.int64)
        self._false = np.zeros(n, dtype=bool)
        self._false.setflags(write=False)
        self._zero_f = np.zeros(n)
        self._zero_f.setflags(write=False)
        self._small = n * self.na <= 8
        self.static_loads = np.repeat(asm.model.static_tire_loads[:, None], n, axis=1)
        self.draws: list = [None] * n
        self._zeros = np.zeros(n, dtype=np.int64)
        self._zeros.setflags(write=False)
        self.n_obs = lay.n_obs
        self._n_lin = lay.obs_rows.size
        self._low_col = lay.obs_low.astype(float)[:, None]
        self._high_col = lay.obs_high.astype(float)[:, None]
        k = lay.obs_rows.size
        self._low_1d, self._high_1d = self._low_col[:k, 0], self._high_col[:k, 0]
        self._obs_buf = np.empty((self.n_obs, n))
        # Preview: per vehicle, ring offset (whole samples) and fraction of each distance;
        # distances [m] first, then the times [s] (distance = time * the episode's speed).
        self._prev = np.asarray((*options.preview, *options.preview_times), dtype=float)
        self._prev_timed = np.arange(self._prev.size) >= len(options.preview)
        self._prev_i = np.zeros((self._prev.size, n), dtype=np.int64)
        self._prev_t = np.zeros((self._prev.size, n))
        self._q0 = self.ring.rates[0]
        self._end_offset = sim.substeps // self._q0  # channel-0 columns from start to end of a step
        self._sq = np.empty((lay.cost.stop - lay.cost.start, n))
        self._n_travel = lay.travel.stop - lay.travel.start
        self._cost_quad = slice(lay.cost.start, lay.travel.start)  # the cost rows before the ramps
        self._term_w_quad = np.ascontiguousarray(lay.term_weights[:, :lay.travel.start - lay.cost.start])
        std = dict(options.sensor_noise)
        bad = sorted(set(std) - set(lay.obs_names))
        if bad:
            raise ValueError(f"sensor_noise: unknown observation(s) {bad}; valid: {list(lay.obs_names)}")
        self._std = np.array([std.get(k, 0.0) for k in lay.obs_names], dtype=np.float32)
        sensor = options.preview_sensor
        k_prev = lay.obs_rows.size  # the preview elements follow the others
        self._std[k_prev:] = np.hypot(self._std[k_prev:], sensor.height_noise)
        self._prev_lag = round(sensor.latency / options.dt) if self._prev.size else 0
        # Preview latency: a delay line of the preview elements alone (the full-observation
        # sensor_delay comes on top of it).
        self._prev_hist = (np.zeros((self._prev_lag + 1, n, self._prev.size), dtype=np.float32)
                           if self._prev_lag else None)
        self.noise = None
        if np.any(self._std > 0):
            self.noise = np.empty((self.trec, self.n_obs, n))
            self.noise.fill(0.0)
        self._plain_obs = self.noise is None and not self._prev.size
        self.D = options.delay_steps
        self.hist = np.zeros((self.D + 1, n, self.n_obs), dtype=np.float32) if self.D else None
        self.compiled = True
        """Step a batch through the compiled kernel (:mod:`.compiled_step`) where numba is installed."""
        self._compiled = CompiledStep(self) if CompiledStep.applies(self) else None
        self._reset_compiled = BankReset(self) if BankReset.applies(self) else None

    # --- reset ---------------------------------------------------------------------------
    def reset(self, cols: np.ndarray, rngs: list[np.random.Generator], first_tick: int,
              steps: int | None = None) -> tuple[np.ndarray, dict[str, list]]:
        """Start new episodes for vehicles ``cols`` whose first step is tick ``first_tick``.

        ``steps``: truncate these episodes after that many steps when it is fewer than the
        configured ``T`` (an outer time limit). Returns their observations (M, n_obs) and
        reset info lists (speed, road class, obstacle).
        """
        cols = np.asarray(cols, dtype=np.int64)
        if self._reset_compiled is not None and self.compiled:  # the same, in a few passes
            done = self._reset_compiled.reset(cols, rngs, first_tick, steps)
            if done is not None:
                return done
        if self._bank:
            draws = self.ring.draws(rngs)
            r0 = self.ring.start(cols, first_tick, draws)
        else:
            drawn = [self.roads.draw(rng) for rng in rngs]
            draws = [d for d, _ in drawn]
            r0 = self.roads.fill(self.ring, cols, first_tick, draws, [p for _, p in drawn])
        speeds = np.array([d.speed for d in draws])
        opts = self.options
        if opts.domain_randomization:
            for k, (i, rng) in enumerate(zip(cols, rngs)):
                values = {name: float(rng.uniform(lo, hi)) for name, lo, hi in opts.domain_randomization}
                vehicle = randomized_vehicle(self.asm.vehicle, values)
                sim = make_simulator(vehicle, opts, self.asm.sim.substeps)
                asm_i = dataclasses.replace(self.asm, vehicle=vehicle, model=sim.model, sim=sim)
                state, block = initial_block(sim, self.layout, r0[k:k + 1], speeds[k:k + 1])
                self.plant.set_rows(slice(i, i + 1), state, speeds[k:k + 1], block, asm_i)
                self.static_loads[:, i] = sim.model.static_tire_loads
        elif self._eq is not None:
            g = np.empty((self.nr + 2, cols.size))  # [r0; speed; 1]
            g[:self.nr] = r0.T
            g[self.nr] = speeds
            g[self.nr + 1] = 1.0
            block = matmul_columns(self._eq, g, np.empty((self._eq.shape[0], cols.size)))
            self.plant.set_rows(cols, None, speeds, block)
        else:
            state, block = initial_block(self.asm.sim, self.layout, r0, speeds)
            self.plant.set_rows(cols, state, speeds, block)
        for k, i in enumerate(cols):
            self.draws[i] = draws[k]
        self.first_tick[cols] = first_tick
        self.end_tick[cols] = first_tick + (self.T if steps is None else min(self.T, steps))
        self._next_end = int(self.end_tick.min())
        self.clipped[cols] = 0
        if self.sums is not None:
            self.sums.clear(cols)
        if self._prev.size:
            # Distances in channel-0 samples (the front road, one every q0 physics steps).
            dist = np.where(self._prev_timed[:, None], self._prev[:, None] * speeds[None, :],
                            self._prev[:, None]) + self.options.preview_sensor.distance_error
            off = dist / (speeds[None, :] * self.asm.sim.h * self._q0)
            whole = np.floor(off)
            self._prev_i[:, cols] = whole.astype(np.int64)
            self._prev_t[:, cols] = off - whole
        if self.noise is not None:
            rows = (first_tick - 1 + np.arange(self.T + 1)) % self.trec
            for i, rng in zip(cols, rngs):
                z = rng.standard_normal((self.T + 1, self.n_obs)).astype(np.float32)
                self.noise[rows, :, i] = z * self._std
        col0 = self.ring.column(first_tick)
        obs = self._observe(self.plant.out[:, cols], cols, col0, (first_tick - 1) % self.trec)
        if self._prev_hist is not None:
            self._prev_hist[:, cols] = obs[:, self._n_lin:]
        if self.hist is not None:
            self.hist[:, cols] = obs
        info = {"speed": [float(v) for v in speeds],
                "road_class": [d.road_class or "none" for d in draws],
                "obstacle": [d.obstacle[0] if d.obstacle else "none" for d in draws]}
        return obs, info

    def _observe(self, block: np.ndarray, cols, col_now: int, noise_row: int) -> np.ndarray:
        """Observations (M, n_obs) float32 from output columns ``block`` of vehicles ``cols``.

        Built feature-major (each element a contiguous row over the vehicles): value, plus
        sensor noise, clipped to the sensor range, then one transposing cast.
        """
        m, k = block.shape[1], self._n_lin
        if self._plain_obs and m == 1:  # a single environment: 1-D, the fewest calls
            s = block.take(self.layout.obs_rows)  # (n_out, 1): flat index = row
            np.minimum(s, self._high_1d, out=s)
            np.maximum(s, self._low_1d, out=s)
            return s.astype(np.float32)[None]
        if self._plain_obs:  # the common case, in as few calls as possible
            s = block[self.layout.obs_rows]
            if m > 64:
                np.clip(s, self._low_col, self._high_col, out=s)
            else:
                np.minimum(s, self._high_col, out=s)
                np.maximum(s, self._low_col, out=s)
            return s.T.astype(np.float32, order="C")
        s = self._obs_buf if m == self.n else np.empty((self.n_obs, m))
        if self._prev.size:
            ring = self.ring
            flat = ring.data[0].reshape(-1)
            vehicles = np.arange(self.n)[cols]
            ahead = col_now + self._prev_i[:, cols]
            z0 = flat[ring.flat_index(0, vehicles, ahead)]
            z1 = flat[ring.flat_index(0, vehicles, ahead + 1)]
            np.subtract(z0 + self._prev_t[:, cols] * (z1 - z0), flat[ring.flat_index(0, vehicles, col_now)],
                        out=s[k:])
        if self.noise is not None:
            noise = self.noise[noise_row]  # (n_obs, N) view, then the columns
            np.add(block[self.layout.obs_rows], noise[:k, cols], out=s[:k])
            s[k:] += noise[k:, cols]
        else:
            s[:k] = block[self.layout.obs_rows]
        if m > 64:  # sensor range: one pass for a batch, two cheap calls for a few vehicles
            np.clip(s, self._low_col, self._high_col, out=s)
        else:
            np.minimum(s, self._high_col, out=s)
            np.maximum(s, self._low_col, out=s)
        return s.T.astype(np.float32, order="C")

    # --- step ----------------------------------------------------------------------------
    def step(self, action: np.ndarray, active: np.ndarray | None = None) -> StepResult:
        """Advance every vehicle one control step with ``action`` (N, n_act) in [-1, 1].

        ``active`` (N,) bool marks vehicles in an episode; the others (about to be reset)
        are stepped too, but no episode end is reported for them.

        The step: observe what the actuator acts on and act, integrate the plant over the
        step, reward (the task's terms on the outputs at its end), terminate, then the
        observation of the new state and the metrics of the episodes that ended.
        """
        if self._compiled is not None and self.compiled:
            return self._compiled.step(action, active)
        a, clipped = self._checked(action)
        t = self.tick
        out = self._integrate(self._actuator_input(a), t)
        quad, hit = self._cost_terms(out)
        rec = out[self.layout.rec]
        self.records.write(t, rec)
        if self.sums is not None:
            self.sums.add(rec)
        self.tick = t + 1
        terminated, truncated, penalties = self._terminate(out, hit, t + 1)
        reward = quad[-1] if penalties is None else quad[-1] + penalties["liftoff"] + penalties["termination"]
        obs = self._observe_step(out, t)
        metrics, idx = None, None
        if hit or truncated is not self._false:
            metrics, idx = self._episode_ends(terminated | truncated, active)
        return StepResult(obs, reward, terminated, truncated, quad, penalties, clipped, metrics, idx)

    def _checked(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The action clipped to [-1, 1] and the elements clipped per vehicle; ValueError if
        not finite."""
        if self._small:
            # NaN or inf make the sum non-finite (a huge finite action too: the slow path sorts
            # that out); min/max are plain Python on a handful of floats.
            vals = a.ravel().tolist()
            if math.isfinite(sum(vals)) and min(vals) >= -1.0 and max(vals) <= 1.0:
                return a, self._zeros
        elif a.min() >= -1.0 and a.max() <= 1.0:
            return a, self._zeros
        if not np.isfinite(a).all():
            raise ValueError(f"actions must be finite, got {a.tolist()}")
        clipped = np.count_nonzero((a < -1.0) | (a > 1.0), axis=1)
        self.clipped += clipped
        return np.clip(a, -1.0, 1.0), clipped

    def _actuator_input(self, a: np.ndarray) -> np.ndarray:
        """Actuator input (n_act, N): the force command / max_force, or for the semi-active
        damper the force of the commanded damping at the strut velocity at the start of the step."""
        if self.semi:
            return -(self._c_lo + (a.T + 1.0) * self._c_half) * self.plant.out[self._vel_rows]
        return a.T

    def _integrate(self, u: np.ndarray, t: int) -> np.ndarray:
        """The plant over step ``t`` with this step's road samples; its output block at the end."""
        plant = self.plant
        self.ring.read(t, plant.window)
        plant.step(u)
        return plant.out

    def _cost_terms(self, out: np.ndarray) -> tuple[np.ndarray, bool]:
        """Per-step costs by term (rows of :data:`~.task.TERMS`, then minus their sum: the
        reward before penalties) and whether any vehicle reached a travel or lift-off limit.

        Squares the cost rows of ``out`` (the travel ramps clamped at 0 first, in place)."""
        lay = self.layout
        if self.n == 1:
            # One vehicle: the limit rows as Python floats tell whether any travel ramp is
            # positive (else its penalty is 0 and the ramps can stay out of the squares) and
            # whether a limit is reached.
            lim = out[lay.limits, 0].tolist()
            if max(lim[:self._n_travel]) > 0.0:
                np.maximum(out[lay.travel], 0.0, out=out[lay.travel])
                return self._term_w @ np.square(out[lay.cost]), max(lim) > 1.0
            return self._term_w_quad @ np.square(out[self._cost_quad]), max(lim) > 1.0
        travel = out[lay.travel]
        np.maximum(travel, 0.0, out=travel)
        sq = np.square(out[lay.cost], out=self._sq)
        quad = matmul_columns(self._term_w, sq, np.empty((self._term_w.shape[0], self.n)))
        return quad, out[lay.limits].max() > 1.0

    def _terminate(self, out: np.ndarray, hit: bool, tick: int
                   ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray] | None]:
        """(terminated, truncated, penalties or None) after the step that ends at ``tick``."""
        terminated = truncated = self._false
        penalties = None
        if hit:  # which limits, and the task's rules (:meth:`~.task.Task.end`)
            lay = self.layout
            lift = out[lay.travel.stop:lay.limits.stop]
            lift_hit = (lift.max(axis=0) if lift.shape[0] > 1 else lift[0]) > 1.0
            travel_hit = out[lay.travel].max(axis=0) > 1.0 if self.task.travel_terminates else None
            remaining = self.T - (tick - self.first_tick)
            terminated, penalties = self.task.end(travel_hit, lift_hit, remaining, self._zero_f, self._false)
        if tick >= self._next_end:
            truncated = self.end_tick <= tick
        return terminated, truncated, penalties

    def _observe_step(self, out: np.ndarray, t: int) -> np.ndarray:
        """Observations (N, n_obs) at the end of step ``t``, through the sensor delay line."""
        if self._plain_obs:
            obs = self._observe(out, slice(None), 0, 0)
        else:
            obs = self._observe(out, slice(None), self.ring.column(t) + self._end_offset, t % self.trec)
        if self._prev_hist is not None:
            lag = self._prev_lag
            self._prev_hist[t % (lag + 1)] = obs[:, self._n_lin:]
            obs[:, self._n_lin:] = self._prev_hist[(t - lag) % (lag + 1)]
        return obs if self.hist is None else self._delayed(obs, t)

    def _delayed(self, obs: np.ndarray, t: int) -> np.ndarray:
        """The observations of step ``t - D`` (the sensor delay line), ``obs`` stored."""
        self.hist[t % (self.D + 1)] = obs
        return self.hist[(t - self.D) % (self.D + 1)].copy()

    def _episode_ends(self, ended: np.ndarray, active: np.ndarray | None
                      ) -> tuple[dict[str, np.ndarray] | None, np.ndarray | None]:
        """Metrics and rows of the vehicles whose episode ``ended`` (among the ``active``)."""
        if active is not None:
            ended &= active
        if not ended.any():
            return None, None
        idx = np.flatnonzero(ended)
        return self._metrics(idx), idx
