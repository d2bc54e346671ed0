"""Independent high-accuracy quarter-car simulator: the hidden "real car" of the benchmark.

Written from the effect laws as documented in the catalogue
(:mod:`suspension_gym.envs.physics.effects`), *without* calling the core model
(``VehicleModel.rhs``) or the :class:`~suspension_gym.envs.sim.simulator.Simulator`, and
integrated with :func:`scipy.integrate.solve_ivp` (DOP853, ``rtol=1e-8``). A benchmark that
generated its "measurements" with the diagnosis's own replay path would only check itself.

Inputs are those of a log: the road is piecewise linear between samples and the force command
is held over each interval (zero-order hold), delayed by ``delay``, scaled by ``gain``. Each
interval between input breakpoints (samples, and samples + delay) is integrated separately,
so the integrator never steps across a kink of the road or a jump of the command.

State (deviations from static equilibrium): body and wheel displacement, optional motor
displacement (mount), their velocities, optional mount branch deflection, optional actuator
force (lag). Outputs follow the log conventions: dynamic tyre load positive in compression,
deflection = body - wheel, accelerations at a sample are the left limits (the command of the
interval that ends there).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ..physics.effects import Effects
from ..physics.params import GRAVITY, QuarterCarParams

TRUTH_RTOL = 1e-8
"""Relative tolerance of the truth integration."""
TRUTH_OUTPUTS = ("body_acc", "wheel_acc", "susp_defl", "susp_vel", "body_disp", "wheel_disp",
                 "tire_force", "tire_load_ratio", "actuator_force")
"""Outputs of :func:`simulate_truth`."""
UNSUPPORTED_EFFECTS = ("tire_contact", "actuator_limits")
"""Catalogue effects this truth does not simulate (no diagnosis candidate either)."""


@dataclass(frozen=True)
class TruthCar:
    """The hidden car: quarter-car parameters, catalogue effects (read as data) and actuator gain."""

    params: QuarterCarParams
    """True parameters (possibly off the nominal ones)."""
    effects: Effects = field(default_factory=Effects)
    """True effects; ``tire_contact`` and ``actuator_limits`` are not supported."""
    gain: float = 1.0
    """Actual actuator force per unit command [-] (negative: the command is reversed)."""

    def __post_init__(self) -> None:
        present = [n for n in UNSUPPORTED_EFFECTS if getattr(self.effects, n) is not None]
        if present:
            raise ValueError(f"the truth simulator supports every benchmark effect but "
                             f"{' and '.join(UNSUPPORTED_EFFECTS)} (got {', '.join(present)})")
        if not (self.gain != 0 and math.isfinite(self.gain)):
            raise ValueError(f"gain must be non-zero and finite (negative = reversed command), "
                             f"got {self.gain!r}")


class _Plant:
    """Scalar right-hand side of the truth car (plain floats: faster than numpy for 1 state)."""

    def __init__(self, car: TruthCar) -> None:
        p, fx = car.params, car.effects
        self.ms, self.k, self.c = p.sprung_mass, p.spring_stiffness, p.damping
        self.kt, self.ct = p.tire_stiffness, p.tire_damping
        self.weight = (p.sprung_mass + p.unsprung_mass) * GRAVITY
        self.gain = car.gain
        mv = fx.mount_viscoelasticity
        self.mount = mv is not None
        self.mw = p.unsprung_mass - (mv.mounted_mass if mv else 0.0)
        if mv:
            if self.mw <= 0:
                raise ValueError("mounted_mass must be smaller than the unsprung mass")
            self.mm = mv.mounted_mass
            z = mv.mount
            self.k0, self.k1, self.rate = z.alpha * z.E0, z.alpha * z.E1, z.E1 / z.C1
        da = fx.damper_asymmetry
        self.asym = (da.rebound_damping, da.compression_damping) if da else None
        kn = fx.damper_knee
        self.knee = (kn.knee_velocity, kn.high_speed_ratio) if kn else None
        cf = fx.coulomb_friction
        self.friction = (cf.friction_force, cf.smoothing_velocity) if cf else None
        bs = fx.bump_stop
        self.stop = (bs.clearance, bs.rebound_clearance, bs.stiffness, bs.rebound_stiffness) if bs else None
        self.liftoff = fx.tire_liftoff is not None
        lag = fx.actuator_lag
        self.tau = lag.time_constant if lag and lag.time_constant > 0 else 0.0
        self.delay = lag.delay if lag else 0.0
        nq = 3 if self.mount else 2
        self.nq = nq
        self.n = 2 * nq + (1 if self.mount else 0) + (1 if self.tau else 0)

    def strut_tension(self, d: float, dd: float) -> float:
        c = self.c if self.asym is None else (self.asym[0] if dd > 0 else self.asym[1])
        if self.knee is not None and abs(dd) > self.knee[0]:
            rate = math.copysign(self.knee[0] + self.knee[1] * (abs(dd) - self.knee[0]), dd)
        else:
            rate = dd
        f = self.k * d + c * rate
        if self.friction is not None:
            f += self.friction[0] * math.tanh(dd / self.friction[1])
        if self.stop is not None:
            comp, reb, ks, kr = self.stop
            if d < -comp:
                f += ks * (d + comp)
            elif d > reb:
                f += kr * (d - reb)
        return f

    def evaluate(self, y, r: float, rd: float, u: float):
        """(state derivative, outputs) at state ``y`` with road ``r``, rate ``rd``, command ``u``."""
        nq = self.nq
        zs, zw, vs, vw = y[0], y[1], y[nq], y[nq + 1]
        d, dd = zs - zw, vs - vw
        tension = self.strut_tension(d, dd)
        load = -(self.kt * (zw - r) + self.ct * (vw - rd))
        if self.liftoff and load < -self.weight:
            load = -self.weight
        fa = y[-1] if self.tau else self.gain * u
        a_s = (-tension + fa) / self.ms
        f_w = tension - fa + load
        deriv = [vs, vw]
        if self.mount:
            zm, vm, s = y[2], y[nq + 2], y[2 * nq]
            dm = zm - zw
            f_m = self.k0 * dm + self.k1 * (dm - s)
            a_w = (f_w + f_m) / self.mw
            deriv += [vm, a_s, a_w, -f_m / self.mm, self.rate * (dm - s)]
        else:
            a_w = f_w / self.mw
            deriv += [a_s, a_w]
        if self.tau:
            deriv.append((self.gain * u - fa) / self.tau)
        outputs = (a_s, a_w, d, dd, zs, zw, load, load / self.weight, fa)
        return deriv, outputs


def simulate_truth(car: TruthCar, time: np.ndarray, road: np.ndarray, force: np.ndarray | None = None,
                   rtol: float = TRUTH_RTOL) -> dict[str, np.ndarray]:
    """Outputs of the truth car at every sample of ``time`` (uniform) [SI].

    ``road`` (T,) elevation [m], linear between samples; ``force`` (T,) command [N] held from
    each sample to the next. Starts at rest in static equilibrium over ``road[0]``.
    Returns ``{name: (T,)}`` for :data:`TRUTH_OUTPUTS`.
    """
    plant = _Plant(car)
    t = np.asarray(time, dtype=float)
    r = np.asarray(road, dtype=float)
    u = np.zeros_like(t) if force is None else np.asarray(force, dtype=float)
    if not (t.shape == r.shape == u.shape and t.ndim == 1 and t.size >= 2):
        raise ValueError("time, road and force must be 1-D arrays of the same length >= 2")
    nq = plant.nq
    y = np.zeros(plant.n)
    y[:nq] = r[0]  # a rigid shift of the whole car: equilibrium over the first road sample
    atol = np.full(plant.n, 1e-11)
    atol[nq:2 * nq] = 1e-10
    if plant.tau:
        atol[-1] = 1e-7
    rate = np.diff(r) / np.diff(t)
    delay = plant.delay

    def command(tq: float, k: int) -> float:
        """Command in effect at time ``tq`` inside interval ``k`` (delayed zero-order hold)."""
        if delay == 0.0:
            return float(u[k])
        j = int(np.searchsorted(t, tq - delay, side="right")) - 1
        return float(u[j]) if j >= 0 else 0.0

    out = np.empty((t.size, len(TRUTH_OUTPUTS)))
    out[0] = plant.evaluate(y, r[0], 0.0, 0.0)[1]
    for k in range(t.size - 1):
        t0, t1, r0, rd = t[k], t[k + 1], r[k], rate[k]
        cuts = [t0, t1]
        if delay:
            inner = t[(t + delay > t0) & (t + delay < t1)] + delay
            cuts = [t0, *inner.tolist(), t1]
        for a, b in itertools.pairwise(cuts):
            uk = command(0.5 * (a + b), k)

            def fun(tq, yq, uk=uk, r0=r0, rd=rd, t0=t0):
                return plant.evaluate(yq, r0 + rd * (tq - t0), rd, uk)[0]

            sol = solve_ivp(fun, (a, b), y, method="DOP853", rtol=rtol, atol=atol)
            if not sol.success:
                raise RuntimeError(f"truth integration failed at t={a:.6g} s: {sol.message}")
            y = sol.y[:, -1]
        out[k + 1] = plant.evaluate(y, r[k + 1], rd, command(0.5 * (cuts[-2] + t1), k))[1]
    return {name: out[:, i] for i, name in enumerate(TRUTH_OUTPUTS)}
