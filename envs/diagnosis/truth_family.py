"""Independent truth simulators of the benchmark's truth family: quarter car and seed 001 half car.

Own state equations (written from Newton's law on each mass, not from the model code), own
laws (:mod:`.truth_laws`) and own integrator: a fixed-step classical Runge-Kutta at a high
internal rate (2 kHz by default, 10 steps per 200 Hz log sample: stable for the family's fastest
mode, the friction regularisation, with negligible error below 100 Hz), with the road sampled at
every half step so each RK stage sees the true road. Nothing here calls ``envs.physics``
or the project's ``Simulator``.

All displacements are deviations from static equilibrium [m], up positive. The actuator
acts across each strut: it pushes the body up and the wheel down. The force command [N]
arrives at the log rate and is held (zero-order hold), then delayed and shaped by the
corner's :class:`~.truth_laws.SecondOrderActuator`.

Returned signals are at the internal rate (``dict`` of ``(N,)`` arrays): the log outputs
(``body_acc``, ``wheel_acc``, ``susp_defl``, ``body_disp``, ``wheel_disp``, ``tire_force``;
``_front``/``_rear`` and ``seat_acc_*`` for the half car) plus internal ones used to derive
the expected catalogue answers (``susp_vel``, ``tire_total`` = contact force [N]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .truth_laws import MaxwellMount, SecondOrderActuator, StrutLaw, Tyre

G = 9.80665
"""Standard gravity [m/s^2] (kept here so the truth does not import the model's constant)."""
INTERNAL_RATE = 2000.0
"""Default internal integration rate [Hz]."""


@dataclass(frozen=True)
class Corner:
    """One axle corner: strut, tyre, unsprung mass, optional mount and actuator."""

    strut: StrutLaw
    tyre: Tyre
    unsprung_mass: float
    """Whole unsprung mass including any mounted part [kg]."""
    actuator: SecondOrderActuator = field(default_factory=lambda: SecondOrderActuator(math.inf, 1.0))
    """Actuator across the strut (default: ideal, unit gain, no delay)."""
    mount: MaxwellMount | None = None
    """Rubber mount carrying ``mounted_mass`` of the unsprung mass (quarter car only)."""
    mounted_mass: float = 0.0
    """Mass hung on the mount [kg]."""


@dataclass(frozen=True)
class QuarterTruth:
    """Quarter car: body over one corner; optional flexible body appendage (unexplainable)."""

    sprung_mass: float
    """Body mass including any appendage [kg]."""
    corner: Corner
    appendage: tuple[float, float, float] | None = None
    """``(mass [kg], stiffness [N/m], damping [N s/m])`` of a body-borne resonator."""


@dataclass(frozen=True)
class HalfTruth:
    """Seed 001 6-DOF half car: body (heave, pitch), two wheels, two seats (eqs 7-12)."""

    body_mass: float
    pitch_inertia: float
    """[kg m^2]."""
    front: Corner
    rear: Corner
    seat_mass: tuple[float, float]
    seat_stiffness: tuple[float, float]
    seat_damping: tuple[float, float]
    geometry: tuple[float, float, float, float]
    """``(a, b, c, d)`` [m]: CG to front axle, to rear axle, seat offsets (seats at ``z - c theta``,
    ``z - d theta`` as in seed 001's Z3, Z4)."""

    def axle_static_loads(self) -> tuple[float, float]:
        """Static strut forces (front, rear) [N] carrying body and seats (moment balance about the CG)."""
        a, b, c, d = self.geometry
        w = (self.body_mass + sum(self.seat_mass)) * G
        front = (w * b - G * (self.seat_mass[0] * c + self.seat_mass[1] * d)) / (a + b)
        return front, w - front


def _command(u: list[float], dt: float, t: float) -> float:
    """Held command at time ``t`` [s] (0 before the log starts).

    Sample ``k``'s command takes effect just *after* the sample instant ``k dt`` (the log
    convention: outputs at a sample precede its command), so at ``t = k dt`` the previous
    command is still in effect.
    """
    k = math.ceil(t / dt - 1e-9) - 1
    return u[k] if 0 <= k < len(u) else (0.0 if k < 0 else u[-1])


def _steps_per_sample(rate: float, log_dt: float) -> int:
    every = round(rate * log_dt)
    if every < 1 or abs(every - rate * log_dt) > 1e-6 * every:
        raise ValueError(f"the internal rate {rate} Hz must be a multiple of the log rate {1 / log_dt:g} Hz")
    return every


def _check_start(road: np.ndarray) -> None:
    if np.any(np.abs(np.asarray(road, dtype=float)[0]) > 1e-12):
        raise ValueError("the truth starts at rest in equilibrium: the road must start at 0 m")


def _rk4(rhs, y0: list[float], n: int, h: float, every: int, on_sample=None) -> None:
    """Classical RK4; ``rhs(y, t, j, record, side)`` (``j``: half-step index of ``t``).

    A command step at a log sample falls on a step boundary: the first stage sees the new
    command (``side=+eps``), the last the old one (``-eps``). Outputs are recorded at every
    step; at log samples (every ``every`` steps) with the old command, the log convention.
    ``on_sample(k, y)``, if given, runs at log sample ``k`` after its outputs are recorded and
    before the new command acts (closed loop: it issues command ``k``).
    """
    y = list(y0)
    eps = 1e-6 * h
    for i in range(n):
        t = i * h
        if i % every == 0:
            rhs(y, t, 2 * i, record=i, side=-eps)
            if on_sample is not None:
                on_sample(i // every, y)
            k1 = rhs(y, t, 2 * i, side=eps)
        else:
            k1 = rhs(y, t, 2 * i, record=i, side=eps)
        y2 = [a + 0.5 * h * b for a, b in zip(y, k1)]
        k2 = rhs(y2, t + 0.5 * h, 2 * i + 1)
        y3 = [a + 0.5 * h * b for a, b in zip(y, k2)]
        k3 = rhs(y3, t + 0.5 * h, 2 * i + 1)
        y4 = [a + h * b for a, b in zip(y, k3)]
        k4 = rhs(y4, t + h, 2 * i + 2, side=-eps)
        y = [a + h / 6.0 * (b + 2.0 * c + 2.0 * d + e) for a, b, c, d, e in zip(y, k1, k2, k3, k4)]
    rhs(y, n * h, 2 * n, record=n, side=-eps)


def _actuator_state(act: SecondOrderActuator) -> int:
    return 2 if act.dynamic else 0


def simulate_quarter(
    car: QuarterTruth,
    road_half: np.ndarray,
    command: np.ndarray | None,
    log_dt: float,
    rate: float = INTERNAL_RATE,
    controller=None,
) -> dict[str, np.ndarray]:
    """Integrate the quarter car; ``road_half`` is the road [m] at every half internal step.

    ``road_half`` has ``2 N + 1`` samples for ``N`` internal steps of ``1/rate`` [s];
    ``command`` [N] is at the log rate (``log_dt`` [s]), held. Starts at rest in static
    equilibrium, so the road must start at 0. Signals at every internal step; ``mount_defl``
    [m] is the mounted mass relative to the wheel (0 without a mount).

    Closed loop: with a ``controller`` the commands come from it (``command`` is ignored).
    It carries ``n_filter`` states of its own, integrated here with the car and driven by the
    body acceleration [m/s^2] (``filter_rates(z, (body_acc,)) -> list``: a measuring filter such
    as a comfort weighting), and at every log sample ``k`` it is called as
    ``controller.command(k, signals, z) -> float`` [N], ``signals`` the truth's physical states
    at that instant (``body_disp``, ``wheel_disp`` [m], ``body_vel``, ``wheel_vel`` [m/s],
    ``actuator_force`` [N] and its rate ``actuator_force_rate`` [N/s], ``body_acc`` [m/s^2],
    ``road`` [m] under the tyre) and ``z`` its
    filter states. The command then passes through the corner's actuator law. The issued
    commands are returned as ``command``.
    """
    h = 1.0 / rate
    _check_start(road_half)
    n = (road_half.size - 1) // 2
    cn = car.corner
    strut, tyre, act, mount = cn.strut, cn.tyre, cn.actuator, cn.mount
    tension_of, load_of, dynamic, delay, gain = (
        strut.tension,
        tyre.compiled(),
        act.dynamic,
        act.delay,
        act.gain,
    )
    mm = cn.mounted_mass if mount is not None else 0.0
    app = car.appendage
    mb = car.sprung_mass - (app[0] if app else 0.0)
    mw = cn.unsprung_mass - mm
    if mb <= 0 or mw <= 0:
        raise ValueError("appendage / mounted mass must be smaller than the mass carrying it")
    road = np.asarray(road_half, dtype=float).tolist()
    road_rate = np.gradient(np.asarray(road_half, dtype=float), 0.5 * h).tolist()
    nb = len(mount.branches) if mount is not None else 0
    # state: zs, zw, vs, vw, [za, va], [zm, vm, s_1..s_nb], [f, fdot]
    ia = 4
    im = ia + (2 if app else 0)
    ix = im + ((2 + nb) if mount is not None else 0)
    iz = ix + _actuator_state(act)
    nf = controller.n_filter if controller is not None else 0
    nstate = iz + nf
    out = np.zeros((n + 1, 10))
    command = [] if controller is not None else np.asarray(command, dtype=float).tolist()

    def rhs(y, t, j, record=None, side=0.0):
        zs, zw, vs, vw = y[0], y[1], y[2], y[3]
        d, v = zs - zw, vs - vw
        tension = tension_of(d, v)
        load = load_of(road[j] - zw, road_rate[j] - vw)
        uc = _command(command, log_dt, t - delay + side)
        if dynamic:
            fa, fd = y[ix], y[ix + 1]
        else:
            fa = gain * uc
        fb = fa - tension
        der = [vs, vw, 0.0, 0.0]
        if app:
            za, va = y[ia], y[ia + 1]
            fr = app[1] * (za - zs) + app[2] * (va - vs)
            fb += fr
            der += [va, -fr / app[0]]
        fw = tension - fa + load
        if mount is not None:
            zm, vm = y[im], y[im + 1]
            states = y[im + 2 : im + 2 + nb]
            fm = mount.force(zm - zw, states)
            fw += fm
            der += [vm, -fm / mm, *mount.rates(zm - zw, states)]
        a_s, a_w = fb / mb, fw / mw
        dm = zm - zw if mount is not None else 0.0
        der[2], der[3] = a_s, a_w
        if dynamic:
            der += [fd, act.acceleration(fa, fd, uc)]
        if nf:
            der += controller.filter_rates(y[iz:], (a_s,))
        if record is not None:
            out[record] = (a_s, a_w, d, v, zs, zw, load, load + tyre.static_load, fa, dm)
        return der

    every = _steps_per_sample(rate, log_dt)
    on_sample = None
    if controller is not None:

        def on_sample(k, y):
            i = k * every
            row = out[i]
            signals = {
                "body_disp": y[0],
                "wheel_disp": y[1],
                "body_vel": y[2],
                "wheel_vel": y[3],
                "actuator_force": float(row[8]),
                "actuator_force_rate": y[ix + 1] if dynamic else 0.0,
                "body_acc": float(row[0]),
                "road": road[2 * i],
            }
            command.append(float(controller.command(k, signals, y[iz:])))

    _rk4(rhs, [0.0] * nstate, n, h, every, on_sample)
    names = (
        "body_acc",
        "wheel_acc",
        "susp_defl",
        "susp_vel",
        "body_disp",
        "wheel_disp",
        "tire_force",
        "tire_total",
        "actuator_force",
        "mount_defl",
    )
    signals = {k: out[:, i] for i, k in enumerate(names)}
    if controller is not None:
        signals["command"] = np.asarray(command)
    return signals


def simulate_half(
    car: HalfTruth,
    road_half: np.ndarray,
    command: np.ndarray | None,
    log_dt: float,
    rate: float = INTERNAL_RATE,
    controller=None,
) -> dict[str, np.ndarray]:
    """Integrate the half car; ``road_half`` ``(2 N + 1, 2)`` front/rear road [m], ``command``
    ``(T, 2)`` front/rear force commands [N] at the log rate (see :func:`simulate_quarter`).

    Closed loop as in :func:`simulate_quarter`: the controller's filters are driven by the two
    seat accelerations (``filter_rates(z, (seat_acc_front, seat_acc_rear))``), its ``command``
    returns the (front, rear) commands and ``signals`` holds ``body_disp`` [m], ``pitch`` [rad],
    ``wheel_disp_*``, ``seat_disp_*`` [m], their rates ``body_vel``, ``pitch_rate``,
    ``wheel_vel_*``, ``seat_vel_*``, ``actuator_force_*`` [N], ``actuator_force_rate_*`` [N/s],
    ``seat_acc_*`` [m/s^2] and ``road_*`` [m] (``*`` = ``front``, ``rear``).
    """
    h = 1.0 / rate
    _check_start(road_half)
    road_arr = np.asarray(road_half, dtype=float)
    n = (road_arr.shape[0] - 1) // 2
    road = road_arr.tolist()
    road_rate = np.gradient(road_arr, 0.5 * h, axis=0).tolist()
    a, b, c, d = car.geometry
    corners = (car.front, car.rear)
    arms = (a, -b)
    for cn in corners:
        if cn.mount is not None:
            raise ValueError("the half-car truth has no mounts")
    ix = [12, 12 + _actuator_state(car.front.actuator)]
    iz = ix[1] + _actuator_state(car.rear.actuator)
    nf = controller.n_filter if controller is not None else 0
    nstate = iz + nf
    ks, cs, ms = car.seat_stiffness, car.seat_damping, car.seat_mass
    seat_arm = (-c, -d)
    out = np.zeros((n + 1, 20))
    cmd = [[], []] if controller is not None else np.asarray(command, dtype=float).T.tolist()
    laws = [
        (
            cn.strut.tension,
            cn.tyre.compiled(),
            cn.actuator,
            cn.actuator.dynamic,
            cn.unsprung_mass,
            cn.tyre.static_load,
        )
        for cn in corners
    ]

    def rhs(y, t, j, record=None, side=0.0):
        z, th, y1, y2, s1, s2 = y[0:6]
        vz, vth, w1, w2, vs1, vs2 = y[6:12]
        wheels, wvel, seats, svel = (y1, y2), (w1, w2), (s1, s2), (vs1, vs2)
        fz, mth = 0.0, 0.0
        acc_w, rec = [], []
        der_act = []
        for k, (tension_of, load_of, act, dynamic, mu, static) in enumerate(laws):
            zb, vb = z + arms[k] * th, vz + arms[k] * vth
            dk, vk = zb - wheels[k], vb - wvel[k]
            tension = tension_of(dk, vk)
            load = load_of(road[j][k] - wheels[k], road_rate[j][k] - wvel[k])
            uc = _command(cmd[k], log_dt, t - act.delay + side)
            if dynamic:
                fa, fd = y[ix[k]], y[ix[k] + 1]
                der_act += [fd, act.acceleration(fa, fd, uc)]
            else:
                fa = act.gain * uc
            fz += fa - tension
            mth += arms[k] * (fa - tension)
            acc_w.append((tension - fa + load) / mu)
            rec.append((dk, vk, zb, wheels[k], load, load + static))
        acc_s = []
        for k in range(2):
            zc, vc = z + seat_arm[k] * th, vz + seat_arm[k] * vth
            fs = ks[k] * (zc - seats[k]) + cs[k] * (vc - svel[k])  # on the seat, up
            fz -= fs
            mth -= seat_arm[k] * fs
            acc_s.append(fs / ms[k])
        az, ath = fz / car.body_mass, mth / car.pitch_inertia
        if record is not None:
            out[record] = (*acc_s, az + a * ath, az - b * ath, *acc_w, *rec[0], *rec[1], az, ath)
        der = [vz, vth, w1, w2, vs1, vs2, az, ath, acc_w[0], acc_w[1], acc_s[0], acc_s[1], *der_act]
        if nf:
            der += controller.filter_rates(y[iz:], acc_s)
        return der

    every = _steps_per_sample(rate, log_dt)
    on_sample = None
    if controller is not None:
        state_names = ("body_disp", "pitch", "wheel_disp_front", "wheel_disp_rear", "seat_disp_front",
                 "seat_disp_rear", "body_vel", "pitch_rate", "wheel_vel_front", "wheel_vel_rear",
                 "seat_vel_front", "seat_vel_rear")

        def on_sample(k, y):
            i = k * every
            signals = dict(zip(state_names, y[:12]))
            for e, (end, (_, _, act, dynamic, _, _)) in enumerate(zip(("front", "rear"), laws)):
                held = _command(cmd[e], log_dt, i * h - act.delay - 1e-6 * h)
                signals[f"actuator_force_{end}"] = y[ix[e]] if dynamic else act.gain * held
                signals[f"actuator_force_rate_{end}"] = y[ix[e] + 1] if dynamic else 0.0
                signals[f"seat_acc_{end}"] = float(out[i, e])
                signals[f"road_{end}"] = road[2 * i][e]
            for e, u in enumerate(controller.command(k, signals, y[iz:])):
                cmd[e].append(float(u))

    _rk4(rhs, [0.0] * nstate, n, h, every, on_sample)
    names = [
        "seat_acc_front",
        "seat_acc_rear",
        "body_acc_front",
        "body_acc_rear",
        "wheel_acc_front",
        "wheel_acc_rear",
    ]
    for end in ("front", "rear"):
        names += [
            f"{k}_{end}"
            for k in ("susp_defl", "susp_vel", "body_disp", "wheel_disp", "tire_force", "tire_total")
        ]
    names += ["body_acc", "pitch_acc"]
    signals = {k: out[:, i] for i, k in enumerate(names)}
    if controller is not None:
        signals["command"] = np.asarray(cmd).T
    return signals


STEP_LIMIT = 1.3
"""Largest ``h x lambda`` of the truth's fastest mode the RK4 step may reach (stable to 2.78;
at 1.3 the strongest Stribeck friction on the 11 kg half-car wheel stays within 0.3 % of a
step four times smaller)."""


def truth_rate(truth: QuarterTruth | HalfTruth, base: float = INTERNAL_RATE) -> float:
    """Internal rate [Hz]: ``base`` doubled until the fastest mode meets :data:`STEP_LIMIT`.

    The fastest mode is the stick-slip one of the friction's smooth sign (slope
    ``breakaway / regularization`` on the lightest wheel), or a mount branch's relaxation.
    """
    corners = [truth.corner] if isinstance(truth, QuarterTruth) else [truth.front, truth.rear]
    fastest = 0.0
    for cn in corners:
        wheel = cn.unsprung_mass - cn.mounted_mass
        slope = max(cn.strut.damper.rebound.c_low, cn.strut.damper.compression.c_low)
        fr = cn.strut.friction
        if fr is not None:
            slope += fr.breakaway / fr.regularization + fr.viscous
        fastest = max(fastest, slope / wheel)
        if cn.mount is not None:
            fastest = max(fastest, *(r for _, r in cn.mount.branches))
    rate = base
    while fastest / rate > STEP_LIMIT and rate < 16 * base:
        rate *= 2
    return rate
