"""The catalogue answer for a second-order actuator: its closest first-order lag with dead time."""

import math

import numpy as np
import pytest
from scipy import signal

from suspension_gym.envs.diagnosis.family_inputs import COMMAND_TONES, _multisine
from suspension_gym.envs.diagnosis.truth_cases import equivalent_lag


def test_a_fast_actuator_is_its_dead_time():
    tau, dead = equivalent_lag(2 * math.pi * 2000.0, 0.7, 0.006)
    assert tau == pytest.approx(0.0, abs=3e-4)
    assert dead == pytest.approx(0.006 + 2 * 0.7 / (2 * math.pi * 2000.0), abs=3e-4)


def test_an_overdamped_actuator_is_its_slow_pole():
    """Poles at 2 and 400 Hz: the slow one is the lag, the fast one adds ~its time constant of delay."""
    p1, p2 = 2 * math.pi * 2.0, 2 * math.pi * 400.0
    wn, zeta = math.sqrt(p1 * p2), (p1 + p2) / (2 * math.sqrt(p1 * p2))
    tau, dead = equivalent_lag(wn, zeta, 0.003)
    assert tau == pytest.approx(1 / p1, rel=0.02)
    assert dead == pytest.approx(0.003 + 1 / p2, abs=2e-4)


@pytest.mark.parametrize("wn_hz,zeta,delay", [(8.0, 0.5, 0.0), (12.0, 0.65, 0.008), (15.0, 0.8, 0.004)])
def test_equivalent_minimises_the_force_error_of_the_logged_command(wn_hz, zeta, delay):
    """Time simulation (scipy lsim, independent of the least squares): the equivalent's force error
    for the family's multisine command is below that of the first-moment answer (2 zeta / wn, delay)
    and of small changes of either parameter."""
    rate = 1000.0
    t = np.arange(int(20 * rate)) / rate
    cmd = _multisine(np.random.default_rng(5), t, 100.0)
    wn = 2 * math.pi * wn_hz

    def response(num, den, dead):
        y = signal.lsim((num, den), cmd, t)[1]
        k = round(dead * rate)
        return np.concatenate([np.zeros(k), y[: y.size - k]])

    truth = response([wn**2], [1.0, 2 * zeta * wn, wn**2], delay)

    def err(tau, dead):
        y = response([1.0], [tau, 1.0], dead)
        return float(np.sqrt(np.mean((y - truth)[int(2 * rate):] ** 2)))

    tau, dead = equivalent_lag(wn, zeta, delay)
    best = err(tau, dead)
    assert best < 0.8 * err(2 * zeta / wn, delay)
    for dt, dd in ((0.002, 0.0), (-0.002, 0.0), (0.0, 0.002), (0.0, -0.002)):
        if tau + dt >= 0 and dead + dd >= 0:
            assert best <= err(tau + dt, dead + dd) * 1.01
    assert COMMAND_TONES.min() == pytest.approx(0.3) and COMMAND_TONES.max() == pytest.approx(25.0)
