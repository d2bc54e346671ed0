"""Open-loop simulation of vehicles over roads: the entry point for scripts and reproductions."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..physics.network import VehicleModel
from ..physics.statespace import StateSpace
from .simulator import Simulator


@dataclass(frozen=True, eq=False)
class SimResult:
    """Sampled outputs of a batched run.

    ``time`` (T,) [s] starts at 0 (the state at rest); ``outputs`` (N, T, n_outputs) in SI
    units; ``road`` (N, T, n_road) elevations under each wheel [m]; ``position`` (T,)
    distance travelled by the front axle [m].
    """

    time: np.ndarray
    outputs: np.ndarray
    output_names: tuple[str, ...]
    road: np.ndarray
    road_names: tuple[str, ...]
    position: np.ndarray
    dt: float

    def __getitem__(self, name: str) -> np.ndarray:
        """Output or road signal by name, shape (N, T)."""
        if name in self.output_names:
            return self.outputs[:, :, self.output_names.index(name)]
        if name in self.road_names:
            return self.road[:, :, self.road_names.index(name)]
        raise KeyError(f"no signal {name!r}; available: {', '.join(self.output_names + self.road_names)}")

    @property
    def names(self) -> tuple[str, ...]:
        return self.output_names + self.road_names


RoadLike = Callable[[np.ndarray], np.ndarray]


def _elevation_fn(road) -> RoadLike:
    if hasattr(road, "elevation"):
        return road.elevation
    if callable(road):
        return road
    raise ValueError("road must have an elevation(x) method or be a callable of distance [m]")


def sample_roads(roads: Sequence, positions: np.ndarray, offsets: Sequence[float]) -> np.ndarray:
    """Elevations (N, len(positions), n_road) of each vehicle's road under each wheel."""
    out = np.empty((len(roads), positions.size, len(offsets)))
    for i, road in enumerate(roads):
        f = _elevation_fn(road)
        for j, off in enumerate(offsets):
            out[i, :, j] = f(positions + off)
    return out


def simulate(model: VehicleModel, road, speed: float | Callable[[np.ndarray], np.ndarray],
             duration: float, dt: float = 1e-3, substeps: int | None = None,
             force: np.ndarray | None = None, weightings: dict[str, tuple[str, StateSpace]] | None = None,
             start: float = 0.0, method: str = "auto", simulator: Simulator | None = None
             ) -> SimResult:
    """Drive ``model`` over ``road`` and record every output at ``dt``.

    Parameters
    ----------
    road:
        A road (object with ``elevation(x)``, x in m), a callable, or a sequence of them
        (one per vehicle of the batch).
    speed:
        Constant forward speed [m/s], or a function of time [s] -> position [m] for a
        varying speed (the road is sampled at each wheel's exact position either way).
    duration:
        Simulated time [s].
    force:
        Optional actuator commands (T-1, N, n_act) [N], one per control step.
    start:
        Front-axle position at t = 0 [m].
    """
    roads = list(road) if isinstance(road, list | tuple) else [road]
    sim = simulator or Simulator(model, dt, substeps=substeps, weightings=weightings, method=method)
    n_steps = round(duration / sim.dt)
    S = sim.substeps
    t_fine = np.arange(n_steps * S + 1) * sim.h
    if callable(speed):
        pos_fine = start + np.asarray(speed(t_fine), dtype=float)
    else:
        if not speed >= 0:
            raise ValueError(f"speed must be non-negative [m/s], got {speed!r}")
        pos_fine = start + speed * t_fine
    road_fine = sample_roads(roads, pos_fine, model.road_offsets)
    n = len(roads)
    r0 = road_fine[:, 0]
    state = sim.equilibrium_state(r0)
    ny = len(sim.output_names)
    outputs = np.empty((n, n_steps + 1, ny))
    outputs[:, 0] = sim.outputs(state.x, r0, np.zeros_like(r0), np.zeros((n, model.n_actuators)))
    if force is not None:
        force = np.asarray(force, dtype=float)
        if force.shape != (n_steps, n, model.n_actuators):
            raise ValueError(f"force must have shape {(n_steps, n, model.n_actuators)}, "
                             f"got {force.shape}")
    for k in range(n_steps):
        seg = road_fine[:, k * S:(k + 1) * S + 1]
        cmd = None if force is None else force[k]
        outputs[:, k + 1] = sim.step(state, seg, cmd)
    return SimResult(
        time=t_fine[::S], outputs=outputs, output_names=sim.output_names,
        road=road_fine[:, ::S], road_names=model.road_inputs, position=pos_fine[::S], dt=sim.dt,
    )
