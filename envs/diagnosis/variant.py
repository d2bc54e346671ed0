"""A model variant the diagnosis replays: vehicle, actuator input map and sensor maps.

Not every explanation of a gap lives in the vehicle config. A reversed or rescaled force
command (``gain``, signed), an actuator dead time (``delay``) and a sensor's gain, polarity or
offset (an accelerometer that includes gravity) act on the logged inputs and outputs:

* the force the model receives is ``gain * u(t - delay)``; the delayed zero-order-hold command
  is realised exactly on average over each log interval (the interval's held value is the
  time-weighted mix of the two commands it overlaps), so the replay stays on the exact linear
  path and the objective is smooth in ``delay``;
* with ``sampled_inputs`` the logged road and force are samples of band-limited signals
  measured through the data acquisition, not a held command (:mod:`.reconstruction`);
* a measured channel is modelled as ``sensor_gain * model_output + sensor_offset``;
* the measurement chain passes every output through an anti-alias filter and a delay before
  sampling: the replayed outputs are multiplied in the frequency domain by
  ``exp(-2 pi i f output_delay) B(f / output_cutoff)``, ``B`` the 4th-order Butterworth low-pass
  of data-acquisition systems (a linear-phase FIR or a clock offset is the delay alone). The
  product is applied to the whole log with one FFT; its circular wrap only touches the first
  milliseconds, which the diagnosis skips anyway.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..config import Vehicle


@dataclass(frozen=True)
class Variant:
    """What one replay runs: a vehicle plus input and output maps (SI units)."""

    vehicle: Vehicle
    gain: float = 1.0
    """Actuator force per unit logged command [-]; negative = reversed command."""
    delay: float = 0.0
    """Actuator dead time between logged command and force [s]."""
    sensors: tuple[tuple[str, float, float], ...] = ()
    """``(channel, gain [-], offset [channel unit])`` of the channels whose sensor is corrected."""
    output_delay: float = 0.0
    """Delay of every measured output behind the model (measurement chain) [s]."""
    output_cutoff: float = math.inf
    """Cut-off of the measurement chain's 4th-order Butterworth anti-alias filter [Hz] (inf: none)."""
    sampled_inputs: bool = False
    """Whether the logged road and force are replayed as samples of band-limited signals (measured
    through the same acquisition as the outputs) instead of a held command and a linear road."""

    def __post_init__(self) -> None:
        if not math.isfinite(self.gain):
            raise ValueError(f"actuator gain must be finite, got {self.gain!r}")
        if not (math.isfinite(self.delay) and self.delay >= 0):
            raise ValueError(f"actuator delay must be a non-negative finite time [s], got {self.delay!r}")
        if not (math.isfinite(self.output_delay) and self.output_delay >= 0):
            raise ValueError(f"output delay must be a non-negative finite time [s], "
                             f"got {self.output_delay!r}")

    def sensor(self, channel: str) -> tuple[float, float]:
        """``(gain, offset)`` of ``channel``'s sensor (``(1, 0)`` if uncorrected)."""
        for name, g, b in self.sensors:
            if name == channel:
                return g, b
        return 1.0, 0.0

    def with_sensor(self, channel: str, gain: float | None = None, offset: float | None = None) -> Variant:
        """A copy with ``channel``'s sensor gain and/or offset replaced."""
        g, b = self.sensor(channel)
        g = g if gain is None else float(gain)
        b = b if offset is None else float(offset)
        rest = tuple(s for s in self.sensors if s[0] != channel)
        return self.replace(sensors=(*rest, (channel, g, b)))

    def replace(self, **changes) -> Variant:
        return dataclasses.replace(self, **changes)

    @property
    def key(self) -> str:
        """Key of what the vehicle replay depends on (sensor and measurement-chain maps act on its
        outputs and are excluded)."""
        return repr((self.vehicle.model, self.vehicle.params, self.vehicle.effects.to_mapping(),
                     float(self.gain), float(self.delay), bool(self.sampled_inputs)))

    def augmented_vehicle(self) -> Vehicle:
        """The vehicle config to save: the dead time goes into ``actuator_lag.delay``."""
        if self.delay <= 0:
            return self.vehicle
        lag = self.vehicle.effects.actuator_lag
        tau, m = (lag.time_constant, lag.second_order) if lag is not None else (0.0, 0.0)
        return self.vehicle.with_effects({"actuator_lag": {"time_constant": tau, "delay": self.delay,
                                                           "second_order": m}})


def delayed_command(force: np.ndarray, delay: float, dt: float) -> np.ndarray:
    """Held commands ``(T, n)`` delayed by ``delay`` [s], as interval means (see module docstring).

    With ``delay = (m + f) dt``, interval ``k`` sees ``u[k-m-1]`` for a fraction ``f`` and
    ``u[k-m]`` for the rest; commands before the log starts are 0.
    """
    if delay <= 0:
        return force
    steps = delay / dt
    m = math.floor(steps)
    f = steps - m
    out = np.zeros_like(force)
    t = force.shape[0]
    if m < t:
        out[m:] += (1.0 - f) * force[:t - m]
    if m + 1 < t:
        out[m + 1:] += f * force[:t - m - 1]
    return out


ANTI_ALIAS_ORDER = 4
"""Order of the Butterworth low-pass of the measurement-chain model."""


def chain_filtered(y: np.ndarray, dt: float, delay: float, cutoff: float) -> np.ndarray:
    """Samples ``(T, n)`` after the measurement chain: delay [s] and Butterworth cut-off [Hz]."""
    from scipy.signal import butter, freqs

    if delay <= 0 and not math.isfinite(cutoff):
        return y
    t = y.shape[0]
    f = np.fft.rfftfreq(t, dt)
    h = np.exp(-2j * np.pi * f * delay)
    if math.isfinite(cutoff):
        b, a = butter(ANTI_ALIAS_ORDER, 1.0, analog=True)
        h = h * freqs(b, a, 2 * np.pi * f / cutoff)[1]
    return np.fft.irfft(np.fft.rfft(y, axis=0) * h[:, None], n=t, axis=0)
