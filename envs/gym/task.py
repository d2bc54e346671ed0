"""The task of every suspension environment: reward terms, their scales, the travel ramp, the end.

Everything an environment rewards or stops on is defined here; :mod:`.layout` only places
the signals in rows and :mod:`.core` evaluates them on the step's output block.

Reward per control step (``reward = -sum(terms)``, each term >= 0; see :class:`Task`):

===============  ===========================================================================
term             cost
===============  ===========================================================================
``comfort``      ``w_c * mean_k (a_w,k / comfort_ref)^2`` over the Wk-weighted comfort outputs
``road_holding`` ``w_r * mean_k (tire_load_ratio_k / road_holding_ref)^2`` over the tyres
``effort``       ``w_e * mean_k (actuator_force_k / effort_scale)^2`` over the actuators
``travel``       ``w_t * mean over 2 ramps per strut of max(0, p)^2``, ``p`` the travel ramp
===============  ===========================================================================

then the penalties (not quadratic): ``liftoff_penalty`` per step with a tyre off the road
(``tire_load_ratio <= -1``) and, on termination, ``termination_penalty`` per remaining step.

The normalisers ``comfort_ref`` [m/s^2] and ``road_holding_ref`` [-] default to the RMS values
of the passive vehicle on :data:`REFERENCE_ROAD` (:func:`passive_reference`), so the passive
vehicle scores about 1 per term and weights compare across vehicles.

The first three terms are exactly quadratic in the outputs of the simulator's linear system
(:meth:`Task.quadratic_objective` on :attr:`Task.system`); that objective is what the LQR,
the Pareto frontiers, the tuned baselines and model-based controllers optimise.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..config import Vehicle
from ..physics.statespace import StateSpace
from ..roads import ISO8608_CLASSES, iso8608_psd
from ..roads.iso8608 import road_velocity_intensity
from ..sim.weighting import weighted_name, weighting_filter
from .config import EnvOptions, RewardConfig, TerminationConfig

TERMS: tuple[str, ...] = ("comfort", "road_holding", "effort", "travel")
"""Reward terms of the per-step cost, in this order everywhere (``info["reward_<term>"]``)."""
QUADRATIC_TERMS: tuple[str, ...] = ("comfort", "road_holding", "effort")
"""Terms that are quadratic in the linear system's outputs (the travel ramp is not)."""
PENALTIES: tuple[str, ...] = ("liftoff", "termination")
"""Non-quadratic reward contributions (<= 0), after :data:`TERMS`."""
REFERENCE_ROAD = ("C", 20.0)
"""ISO 8608 class and speed [m/s] on which the passive vehicle defines the reward scales."""


# --- the objective -------------------------------------------------------------------------

@dataclass(frozen=True)
class QuadraticObjective:
    """Per-step cost ``sum_o w_o y_o^2 + sum_a e_a u_a^2`` (the negative reward's quadratic part).

    ``outputs`` maps a system output name to its weight [1/unit^2] (the reward weight divided
    by the square of the term's normalising scale and by the number of signals averaged);
    ``effort`` holds one weight [1/N^2] per actuator command ``u_a`` (the environments put
    their effort term on the ``actuator_force`` outputs instead, so it is 0 there).
    """

    outputs: Mapping[str, float]
    effort: Sequence[float]

    def matrices(self, system: StateSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(rows, W, R_u)``: output rows of ``system`` in the cost, their weights (diagonal)
        and the command weights (diagonal), so the cost is ``y[rows]' W y[rows] + u' R_u u``."""
        names = list(self.outputs)
        missing = [n for n in names if n not in system.outputs]
        if missing:
            raise ValueError(f"objective outputs {missing} not in the system; have {system.outputs}")
        rows = np.array([system.outputs.index(n) for n in names], dtype=int)
        W = np.diag([float(self.outputs[n]) for n in names])
        return rows, W, np.diag(np.asarray(self.effort, dtype=float))


@dataclass(frozen=True, eq=False)
class LinearProblem:
    """The environment's quadratic objective and the linear system it applies to.

    Continuous time, ``x' = A x + B [r; r'; u]``, ``y = C x + D [r; r'; u]`` (:attr:`system`):

    * ``x``: the vehicle's states, then the ISO 2631 weighting-filter states (so the weighted
      accelerations ``*_w`` are ordinary outputs) - :attr:`StateSpace.states` names them;
    * ``r`` [m]: road elevation under each wheel (:attr:`road_inputs`), ``r'`` [m/s] its rate;
      wheel ``k`` sees the road ``road_offsets[k]`` [m] after the front one (0 or minus the
      wheelbase), i.e. delayed by ``-road_offsets[k] / speed`` [s];
    * ``u`` [N]: actuator force commands, ``u = action * max_force`` for the force actuator,
      held constant over the control step :attr:`dt` [s].

    The cost of one control step is ``objective`` on the outputs at the *end* of the step
    (the reward's sampling). For stochastic design, an ISO 8608 road of class value
    ``Gd(n0)`` seen at speed ``v`` has white road velocity ``r' = w`` with
    ``E[w(t) w(t + tau)] = q delta(tau)``, ``q`` from :meth:`road_velocity_intensity`; a
    preview controller can instead use the road elevation ahead (``preview=`` observations).
    """

    system: StateSpace
    objective: QuadraticObjective
    dt: float
    """Control step [s]."""
    road_inputs: tuple[str, ...]
    road_offsets: tuple[float, ...]
    """Position of each wheel's road relative to the front wheel [m] (<= 0)."""
    max_force: float | None
    """Force at action 1 [N] (force actuator); None for the semi-active actuator."""

    @staticmethod
    def road_velocity_intensity(road_class: str, speed: float) -> float:
        """Intensity ``q`` [m^2/s] of the white road velocity of ISO class ``road_class`` at
        ``speed`` [m/s]: ``q = 2 pi^2 Gd(n0) n0^2 v`` (:func:`~..roads.iso8608.road_velocity_intensity`)."""
        if road_class not in ISO8608_CLASSES:
            raise ValueError(f"unknown ISO 8608 class {road_class!r}; valid: {list(ISO8608_CLASSES)}")
        return road_velocity_intensity(ISO8608_CLASSES[road_class], speed)


# --- reference scales ----------------------------------------------------------------------

@functools.lru_cache(maxsize=64)
def passive_reference(nominal: Vehicle, weighting: str, signals: tuple[str, ...]
                      ) -> tuple[float, float]:
    """(RMS a_w [m/s^2], RMS tyre-load ratio [-]) of ``nominal`` on :data:`REFERENCE_ROAD`.

    From the linear model's frequency response and the ISO 8608 PSD over its 0.011-2.83
    cycles/m band; the rear wheel sees the front road delayed by ``wheelbase / speed``.
    Averages of squares over the comfort signals and over the tyres.
    """
    road_class, speed = REFERENCE_ROAD
    filt = weighting_filter(weighting)
    model = nominal.build()
    ss = model.state_space()
    for s in signals:
        ss = ss.series_filter(s, filt, weighted_name(s))
    suffix = ("_front", "_rear") if model.n_road == 2 else ("",)
    outputs = [weighted_name(s) for s in signals] + [f"tire_load_ratio{c}" for c in suffix]
    f = np.geomspace(0.011 * speed, 2.83 * speed, 600)
    frf = ss.select(outputs=outputs).road_frf(f)
    psd = iso8608_psd(f / speed, road_class) / speed
    ms = {}
    for out in outputs:
        h = sum(frf[f"{out}/{r}"] * np.exp(2j * np.pi * f * off / speed)
                for r, off in zip(model.road_inputs, model.road_offsets))
        ms[out] = float(np.trapezoid(np.abs(h) ** 2 * psd, f))
    comfort = math.sqrt(np.mean([ms[weighted_name(s)] for s in signals]))
    tyre = math.sqrt(np.mean([ms[f"tire_load_ratio{c}"] for c in suffix]))
    return comfort, tyre


def travel_limits(vehicle: Vehicle, termination: TerminationConfig, default: float) -> tuple[float, float]:
    """(compression, rebound) travel to the limits [m]: the termination's, else the vehicle's
    ``bump_stop`` clearances, else ``default`` (the environment's)."""
    bump = vehicle.effects.bump_stop
    if termination.travel_limit is not None:
        return termination.travel_limit, termination.rebound_limit or termination.travel_limit
    if bump is not None:
        return bump.clearance, termination.rebound_limit or bump.rebound_clearance
    return default, termination.rebound_limit or default


# --- the task ------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Task:
    """Reward and termination of one environment configuration (see the module docstring).

    Built by :func:`build_task` from the assembled plant; shared by all vehicles of a batch.
    """

    reward: RewardConfig
    termination: TerminationConfig
    comfort_outputs: tuple[str, ...]
    """Weighted acceleration outputs of the comfort term, e.g. ``("body_acc_w",)``."""
    corners: tuple[str, ...]
    """Output suffix of each strut / tyre: ``("",)`` or ``("_front", "_rear")``."""
    n_actuators: int
    comfort_ref: float
    """Normaliser of a_w [m/s^2]."""
    road_holding_ref: float
    """Normaliser of the dynamic tyre-load ratio [-]."""
    effort_scale: float
    """Normaliser of the actuator force [N]: ``max_force``; semi-active: the largest damping
    [N s/m] at 1 m/s."""
    travel_limits: tuple[float, float]
    """(compression, rebound) travel to the limits [m]."""
    episode_steps: int
    problem: LinearProblem
    """The quadratic objective and the linear system it applies to."""
    _vehicle: Vehicle
    _options: EnvOptions

    # --- reward terms ------------------------------------------------------------------
    @property
    def tyre_outputs(self) -> tuple[str, ...]:
        return tuple(f"tire_load_ratio{c}" for c in self.corners)

    @property
    def force_outputs(self) -> tuple[str, ...]:
        return tuple(f"actuator_force{c}" for c in self.corners)

    def quadratic_weights(self) -> list[tuple[str, str, float]]:
        """``(term, output, weight)`` of every squared output of the quadratic terms, in the
        order of :data:`QUADRATIC_TERMS` (weight [1/unit^2], normalisation and averaging
        folded in)."""
        rw = self.reward
        n_c, n_k, n_a = len(self.comfort_outputs), len(self.corners), self.n_actuators
        out = [("comfort", o, rw.comfort / (n_c * self.comfort_ref ** 2)) for o in self.comfort_outputs]
        out += [("road_holding", o, rw.road_holding / (n_k * self.road_holding_ref ** 2))
                for o in self.tyre_outputs]
        out += [("effort", o, rw.effort / (n_a * self.effort_scale ** 2)) for o in self.force_outputs]
        return out

    @property
    def travel_weight(self) -> float:
        """Weight of each squared travel ramp (two ramps per strut)."""
        return self.reward.travel / len(self.corners)

    def travel_ramps(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """``((slope, offset) rebound, (slope, offset) compression)``: ramp ``p = slope * d +
        offset`` of the suspension deflection ``d`` [m] (positive in rebound); ``p`` is 0 at
        ``1 - travel_margin`` of the limit and 1 at the limit, the penalty is ``max(p, 0)^2``
        and ``p > 1`` is a travel limit reached."""
        m = self.reward.travel_margin
        comp, reb = self.travel_limits
        offset = -(1.0 - m) / m
        return (1.0 / (m * reb), offset), (-1.0 / (m * comp), offset)

    def quadratic_objective(self) -> QuadraticObjective:
        """The quadratic part of the per-step cost as weights on :attr:`system` outputs.

        ``comfort``, ``road_holding`` and ``effort`` exactly (outputs whose weight is 0 are
        left out); the travel ramp (zero until the last ``travel_margin`` of the travel) and
        the lift-off and termination penalties are not quadratic and are not included.
        """
        weights: dict[str, float] = {}
        for _, name, w in self.quadratic_weights():
            weights[name] = weights.get(name, 0.0) + w
        return QuadraticObjective({k: v for k, v in weights.items() if v > 0}, [0.0] * self.n_actuators)

    @property
    def system(self) -> StateSpace:
        """The simulator's linear system (vehicle, then weighting-filter states); see
        :class:`LinearProblem` for its inputs and outputs."""
        return self.problem.system

    def linear_system(self, params=None) -> StateSpace:
        """:attr:`system`, or that of the simulated vehicle with parameter dataclass ``params``
        (same effects, actuator, weighting filters and control step)."""
        if params is None:
            return self.system
        from .assembly import make_simulator

        return make_simulator(self._vehicle.replace(params=params), self._options).system

    # --- termination ---------------------------------------------------------------------
    @property
    def travel_terminates(self) -> bool:
        return self.termination.travel == "terminate"

    @property
    def liftoff_terminates(self) -> bool:
        return self.termination.liftoff == "terminate"

    @property
    def liftoff_penalty(self) -> float:
        """Per step with a tyre off the road (0 when lift-off terminates instead)."""
        return 0.0 if self.liftoff_terminates else self.termination.liftoff_penalty

    def end(self, travel_hit: np.ndarray, lift_hit: np.ndarray, remaining: np.ndarray,
            zero: np.ndarray, false: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Termination flags and the penalties (signed, <= 0) given which vehicles reached a
        travel limit (``travel_hit``, or None when travel does not terminate) or lifted a tyre
        (``lift_hit``) and how many steps their episodes had left; ``zero`` / ``false`` are
        shared read-only arrays returned when nothing applies."""
        terminated = travel_hit if self.travel_terminates else false
        if self.liftoff_terminates:
            terminated = terminated | lift_hit
        term = zero
        if terminated.any():
            term = np.where(terminated, -self.termination.termination_penalty * remaining, 0.0)
        pen = self.liftoff_penalty
        liftoff = lift_hit * -pen if pen > 0 else zero
        return terminated, {"liftoff": liftoff, "termination": term}


def build_task(asm, options: EnvOptions) -> Task:
    """The :class:`Task` of an assembled plant ``asm`` (:class:`~.assembly.Assembly`)."""
    rw = options.reward
    c_ref, t_ref = rw.comfort_ref, rw.road_holding_ref
    if c_ref is None or t_ref is None:
        auto = passive_reference(asm.nominal, rw.weighting, rw.comfort_signals)
        c_ref = c_ref or auto[0]
        t_ref = t_ref or auto[1]
    semi = asm.damping_range is not None
    effort_scale = float(asm.damping_range.max()) if semi else options.actuator.max_force
    model = asm.model
    problem = LinearProblem(asm.sim.system, QuadraticObjective({}, ()), options.dt, tuple(model.road_inputs),
                            tuple(float(o) for o in model.road_offsets),
                            None if semi else float(options.actuator.max_force))
    task = Task(rw, options.termination, tuple(asm.comfort_outputs), tuple(asm.corners), model.n_actuators,
                c_ref, t_ref, effort_scale, asm.travel_limits, options.episode_steps, problem,
                asm.vehicle, options)
    object.__setattr__(task, "problem", dataclasses.replace(problem, objective=task.quadratic_objective()))
    return task
