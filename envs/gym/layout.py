"""Row layout of the per-step output block and the linear maps that fill it.

Every quantity an environment needs after a step (next state, observation elements, the
normalised reward terms, the travel-penalty ramps, the raw signals kept for episode metrics)
is affine in ``g = [x_new, y, r_end, speed, 1]``: the simulator state and outputs at the end
of the step, the road under each wheel, the speed and a constant. :class:`Layout` holds that
map as one matrix ``G`` (rows = named blocks), so both plant paths fill the block the same way
with one product, and the exact linear path folds the simulator's lifted step into it (see
:func:`fast_map`). Arrays are feature-major, ``(n_rows, N)``, so each signal is a contiguous
row over the vehicles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import Assembly
from .config import EnvOptions
from .task import TERMS, Task

UNIT_RANGE: dict[str, float] = {"m/s^2": 500.0, "rad/s^2": 500.0, "m": 2.0, "rad": 1.5,
                                "m/s": 50.0, "rad/s": 50.0, "N": 1e6, "-": 100.0}
"""Sensor range (+-) per unit; observations are clipped to it, so spaces are bounded."""



def output_unit(name: str) -> str:
    """SI unit of a simulator output (model output or weighted acceleration)."""
    if name.endswith("_w") or "_acc" in name:
        return "rad/s^2" if name.startswith("pitch") else "m/s^2"
    if name == "pitch":
        return "rad"
    if name.startswith(("tire_force", "actuator_force")):
        return "N"
    if name.startswith("tire_load_ratio"):
        return "-"
    return "m/s" if "_vel" in name else "m"


def state_unit(name: str) -> str:
    """SI unit of a simulator state (plant coordinate, its rate, mount, lag or filter state)."""
    if "_filter_" in name:
        return "m/s^2"
    if name.endswith("_force"):
        return "N"
    if name.endswith("_branch_deflection"):
        return "m"
    rate = name.endswith("_rate")
    base = name[:-5] if rate else name
    unit = "rad" if base == "pitch" else "m"
    return f"{unit}/s" if rate else unit


@dataclass(frozen=True, eq=False)
class Layout:
    """Row blocks of the output array and the affine map ``out = G @ g`` (see module doc).

    Rows: the next state, observation-only rows, ``[tyre force..., deflection...,
    deflection rate..., a_w..., tyre-load ratio..., actuator force..., travel ramps,
    lift-off rows]``, then render rows. The recorded block :attr:`rec` runs to the actuator
    forces; :attr:`cost` (squared for the reward terms, the normalisations folded into
    :attr:`term_weights`) from a_w to the ramps; :attr:`limits` over the ramps and lift-off
    rows. Observation elements that are recorded signals read those rows.
    """

    nx: int
    ny: int
    nr: int
    G: np.ndarray
    """(n_out, n_g) with ``g = [x_new (nx), y (ny), r_end (nr), speed, 1]``."""
    obs_rows: np.ndarray
    """Row of each observation element except the preview."""
    rec: slice
    cost: slice
    """Rows squared for the quadratic terms: comfort, tyre load, actuator force, travel ramps."""
    travel: slice
    """Travel ramps ``p`` (rebound, compression per corner); penalty ``max(p, 0)^2``, p > 1 = stop."""
    limits: slice
    """Travel ramps then lift-off rows ``-tlr + 1e-12`` per tyre: a row > 1 is a limit reached."""
    extra: slice
    term_weights: np.ndarray
    """(len(TERMS) + 1, rows of :attr:`cost`): weighted sums of the squared rows per term;
    the last row is minus their total (the reward before penalties)."""
    rec_names: tuple[str, ...]
    """Physical signals recorded each step (info raw signals, episode metrics)."""
    rec_rows: tuple[int, ...]
    """Their rows in the output block."""
    extra_names: tuple[str, ...]
    obs_names: tuple[str, ...]
    obs_units: tuple[str, ...]
    preview: tuple[float, ...]

    @property
    def n_out(self) -> int:
        return self.G.shape[0]

    @property
    def n_g(self) -> int:
        return self.G.shape[1]

    def row(self, name: str) -> int:
        """Output row of recorded signal ``name``."""
        return self.rec_rows[self.rec_names.index(name)]

    def rows(self, prefix: str, corners: tuple[str, ...]) -> list[int]:
        return [self.row(f"{prefix}{c}") for c in corners]

    @property
    def n_obs(self) -> int:
        return len(self.obs_names)

    @property
    def obs_high(self) -> np.ndarray:
        high = [200.0 if u == "speed" else UNIT_RANGE[u] for u in self.obs_units]
        return np.array(high, dtype=np.float32)

    @property
    def obs_low(self) -> np.ndarray:
        return np.where(np.array(self.obs_units) == "speed", 0.0, -self.obs_high).astype(np.float32)


def build_layout(asm: Assembly, task: Task, options: EnvOptions, render: bool = False) -> Layout:
    """Rows for the observation, reward, termination and episode-metric signals of ``asm``.

    The reward's signals, weights and travel ramps come from ``task``; this only places them.
    """
    sim, model = asm.sim, asm.model
    outs, states = sim.output_names, sim.system.states
    nx, ny, nr = sim.n_states, len(outs), model.n_road
    gy, gr, g_speed, g_one = nx, nx + ny, nx + ny + nr, nx + ny + nr + 1
    rows: list[dict[int, float]] = [{i: 1.0} for i in range(nx)]

    def y(name: str) -> int:
        if name not in outs:
            raise ValueError(f"unknown signal {name!r}; valid: {[*outs, *model.road_inputs, 'speed']}")
        return gy + outs.index(name)

    corners = asm.corners
    quadratic = task.quadratic_weights()
    signals = {"cost": [name for _, name, _ in quadratic],
               "other": [f"tire_force{c}" for c in corners] + [f"susp_defl{c}" for c in corners]
               + [f"susp_vel{c}" for c in corners]}
    recorded = signals["cost"] + signals["other"]

    # Observation elements that are not recorded signals get rows of their own.
    names, units, sources = [], [], []
    for name in options.observations:
        if name == "speed":
            sources.append({g_speed: 1.0})
            units.append("speed")
        elif name in model.road_inputs:
            sources.append({gr + model.road_inputs.index(name): 1.0})
            units.append("m")
        else:
            sources.append(name if name in recorded else {y(name): 1.0})
            units.append(output_unit(name))
        names.append(name)
    if len(set(names)) != len(names):
        raise ValueError(f"observations contain duplicates: {names}")
    if options.full_state:
        for i, s in enumerate(states):
            sources.append(i)  # the state rows themselves
            names.append(f"x_{s}")
            units.append(state_unit(s))
        for k, r in enumerate(model.road_inputs):
            if r not in names:
                sources.append({gr + k: 1.0})
                names.append(r)
                units.append("m")
    obs_rows = []
    for src in sources:
        if isinstance(src, dict):
            obs_rows.append(len(rows))
            rows.append(src)
        else:
            obs_rows.append(src)  # resolved below (state index or recorded name)

    # [other recorded | cost recorded | travel ramps | lift-off]: the recorded block, the cost
    # block (squared) and the limit block are each one slice.
    rec_start = len(rows)
    rows += [{y(n): 1.0} for n in signals["other"]]
    cost_start = len(rows)
    rows += [{y(n): 1.0} for n in signals["cost"]]
    rec = slice(rec_start, len(rows))
    travel_start = len(rows)
    ramps = task.travel_ramps()
    for c in corners:
        d = y(f"susp_defl{c}")
        rows += [{d: slope, g_one: offset} for slope, offset in ramps]
    travel = slice(travel_start, len(rows))
    # Lift-off rows -tlr + eps: with the travel ramps they form one block that exceeds 1
    # exactly when a limit is reached, so a single max() tells whether anything happened.
    for c in corners:
        rows.append({y(f"tire_load_ratio{c}"): -1.0, g_one: 1e-12})
    limits = slice(travel_start, len(rows))
    rec_rows = [cost_start + k for k in range(len(signals["cost"]))]
    rec_rows += [rec_start + k for k in range(len(signals["other"]))]
    where = dict(zip(recorded, rec_rows))
    obs_rows = [where[r] if isinstance(r, str) else r for r in obs_rows]

    # Weights of the squared cost rows (the task's, normalisations folded in).
    weights = [(TERMS.index(term), w) for term, _, w in quadratic]
    weights += [(TERMS.index("travel"), task.travel_weight)] * (2 * len(corners))
    cost = slice(cost_start, travel.stop)
    term_weights = np.zeros((len(TERMS) + 1, cost.stop - cost.start))
    for j, (t, w) in enumerate(weights):
        term_weights[t, j] = w
    term_weights[-1] = -term_weights[:-1].sum(axis=0)

    extra_names = []
    if render:
        extra_names = [n for n in outs if n.startswith(("body_disp", "pitch", "wheel_disp", "seat_disp"))
                       and n != "pitch_acc"]
        rows += [{y(n): 1.0} for n in extra_names]
        extra_names += list(model.road_inputs)
        rows += [{gr + k: 1.0} for k in range(nr)]
    extra = slice(limits.stop, len(rows))
    names += [f"preview_{d:g}m" for d in options.preview]
    names += [f"preview_{t:g}s" for t in options.preview_times]
    units += ["m"] * (len(options.preview) + len(options.preview_times))

    G = np.zeros((len(rows), nx + ny + nr + 2))
    for i, terms in enumerate(rows):
        for j, coef in terms.items():
            G[i, j] += coef
    return Layout(nx, ny, nr, G, np.array(obs_rows, dtype=np.intp), rec, cost, travel, limits, extra,
                  term_weights, tuple(recorded), tuple(rec_rows), tuple(extra_names), tuple(names),
                  tuple(units), options.preview)


def fast_map(asm: Assembly, layout: Layout, u_scale: float) -> np.ndarray:
    """``M`` with ``out = M @ [x, road window, u, speed, 1]`` for one exact control step.

    The window holds the ``S + 1`` road samples of the step (sample-major, all road inputs
    each), ``u`` the actuator input held over the step times ``u_scale`` [N]. Composes the
    simulator's lifted map (``Phi``, ``R``, ``U``) with its output equation and ``G``; exact
    whenever :attr:`Assembly.fast` holds.
    """
    sim = asm.sim
    nx, nr, na, S = layout.nx, layout.nr, asm.model.n_actuators, sim.substeps
    nw = (S + 1) * nr
    nin = nx + nw + na + 2
    lifted = sim.lifted
    u_sum = lifted.U.reshape(nx, S, na).sum(axis=1) if na else np.zeros((nx, 0))
    X = np.zeros((nx, nin))
    X[:, :nx] = lifted.Phi
    X[:, nx:nx + nw] = lifted.R
    X[:, nx + nw:nx + nw + na] = u_sum * u_scale
    last = np.zeros((nr, nin))
    prev = np.zeros((nr, nin))
    last[:, nx + nw - nr:nx + nw] = np.eye(nr)
    prev[:, nx + nw - 2 * nr:nx + nw - nr] = np.eye(nr)
    U = np.zeros((na, nin))
    U[:, nx + nw:nx + nw + na] = np.eye(na) * u_scale
    C, D = sim.system.C, sim.system.D
    Y = C @ X + D[:, :nr] @ last + D[:, nr:2 * nr] @ ((last - prev) / sim.h) + D[:, 2 * nr:] @ U
    speed = np.zeros((1, nin))
    speed[0, nin - 2] = 1.0
    one = np.zeros((1, nin))
    one[0, nin - 1] = 1.0
    Q = np.vstack([X, Y, last, speed, one])
    return layout.G @ Q
