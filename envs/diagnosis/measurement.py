"""Measurement chain of the truth family: what a data-acquisition system does to clean signals.

From the truth's internal-rate signals to a log, per channel:

1. **anti-alias filter**, causal (``scipy.signal.sosfilt`` at the internal rate): a
   Butterworth or Bessel low-pass of ``filter_order`` with its corner at
   ``cutoff_ratio x log rate`` [Hz]. Applied to the inputs (road, force) too, as a DAQ
   filters every channel it records: the logged input/output pairs then keep the car's
   input-output relation (filters commute with a linear plant), and what is left is model
   form, not an artefact of measuring only half of the loop;
2. **sampling with clock jitter**: sample ``k`` is taken at ``k dt + e_k`` with
   ``e_k ~ U(-jitter, +jitter) dt`` (linear interpolation of the filtered signal), while the
   log's ``time`` column still says ``k dt``;
3. **sensor gain and offset**: ``gain x (1 + g_err)`` with ``g_err ~ U(-gain_error, +gain_error)``
   and ``gain`` a per-channel override (e.g. -1: a reversed sensor), plus a bias
   ``b ~ U(-bias, +bias) x RMS`` and a per-channel offset override [channel unit] (e.g. an
   accelerometer that reads gravity, +9.81 m/s^2);
4. **noise**: white Gaussian plus coloured AR(1) noise (stationary standard deviation, pole
   ``ar_pole`` per log sample), each a fraction of the channel's clean RMS drawn uniformly
   from its range;
5. **quantisation** to an ADC step of ``lsb x RMS``.

Every random draw comes from the explicit ``numpy.random.Generator`` given.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import signal


@dataclass(frozen=True)
class MeasurementChain:
    """Settings of the chain (fractions are of each channel's clean RMS unless stated)."""

    log_rate: float = 200.0
    """Sample rate of the log [Hz]."""
    cutoff_ratio: float = 0.35
    """Anti-alias corner over the log rate [-] (0: no filter)."""
    filter_order: int = 4
    filter_kind: str = "butter"
    """``"butter"`` or ``"bessel"``."""
    filter_inputs: bool = True
    """Whether the road columns pass the same filter and jitter (see module docstring)."""
    filter_force: bool = True
    """Whether the force columns do too (False: the digital command is logged exactly)."""
    jitter: float = 0.02
    """Largest sampling-instant error as a fraction of the log step [-]."""
    white_noise: tuple[float, float] = (0.01, 0.02)
    coloured_noise: tuple[float, float] = (0.005, 0.015)
    ar_pole: float = 0.9
    """AR(1) pole of the coloured noise per log sample [-]."""
    bias: float = 0.002
    """Largest random bias [-]."""
    gain_error: float = 0.015
    """Largest random gain error [-]."""
    lsb: float = 5e-4
    """ADC step [-]."""
    gains: dict[str, float] = field(default_factory=dict)
    """Channel -> sensor gain override [-] (default 1)."""
    offsets: dict[str, float] = field(default_factory=dict)
    """Channel -> offset added [channel unit] (default 0)."""

    def __post_init__(self) -> None:
        if not (self.log_rate > 0 and 0 <= self.cutoff_ratio < 0.5 and self.filter_order >= 1):
            raise ValueError("MeasurementChain: log_rate > 0, 0 <= cutoff_ratio < 0.5, filter_order >= 1")
        if self.filter_kind not in ("butter", "bessel"):
            raise ValueError(
                f"MeasurementChain.filter_kind must be 'butter' or 'bessel', got {self.filter_kind!r}"
            )
        if not (0 <= self.jitter < 0.5 and 0 <= self.ar_pole < 1):
            raise ValueError("MeasurementChain: 0 <= jitter < 0.5 and 0 <= ar_pole < 1")
        for name in ("white_noise", "coloured_noise"):
            lo, hi = getattr(self, name)
            if not 0 <= lo <= hi:
                raise ValueError(f"MeasurementChain.{name} must be a range 0 <= low <= high")
        for name in ("bias", "gain_error", "lsb"):
            if getattr(self, name) < 0:
                raise ValueError(f"MeasurementChain.{name} must be >= 0")

    def sos(self, internal_rate: float) -> np.ndarray | None:
        """Second-order sections of the anti-alias filter at ``internal_rate`` [Hz] (None: off)."""
        if self.cutoff_ratio == 0:
            return None
        wn = self.cutoff_ratio * self.log_rate
        if self.filter_kind == "butter":
            return signal.butter(self.filter_order, wn, fs=internal_rate, output="sos")
        return signal.bessel(self.filter_order, wn, fs=internal_rate, output="sos", norm="mag")


def sample_instants(n: int, dt: float, jitter: float, rng: np.random.Generator) -> np.ndarray:
    """True sampling instants [s] of ``n`` nominal samples ``k dt`` with bounded jitter."""
    t = np.arange(n) * dt + rng.uniform(-jitter, jitter, n) * dt
    t[0] = max(t[0], 0.0)
    return t


def ar1(n: int, std: float, pole: float, rng: np.random.Generator) -> np.ndarray:
    """Stationary AR(1) noise of standard deviation ``std`` and pole ``pole`` (``n`` samples)."""
    drive = rng.normal(0.0, std * np.sqrt(1.0 - pole**2), n)
    first = rng.normal(0.0, std)
    zi = np.array([pole * first])
    return signal.lfilter([1.0], [1.0, -pole], drive, zi=zi)[0]


def measure_signals(
    chain: MeasurementChain,
    internal_rate: float,
    duration: float,
    outputs: dict[str, np.ndarray],
    inputs: dict[str, np.ndarray],
    rng: np.random.Generator,
) -> tuple[np.ndarray, dict[str, np.ndarray], dict]:
    """Log time [s], logged columns (inputs then outputs) and what the chain did.

    ``outputs``/``inputs``: clean signals at ``internal_rate`` [Hz] on ``0 .. duration`` [s];
    inputs get filter and jitter only (when :attr:`MeasurementChain.filter_inputs`).
    ``info[channel]`` holds ``noise_rms`` (white + coloured + quantisation actually added, in
    the channel unit), ``rms`` (of the clean sampled channel), ``gain``, ``bias``, ``offset``.
    """
    dt = 1.0 / chain.log_rate
    n = round(duration * chain.log_rate) + 1
    t_int = np.arange(next(iter(outputs.values())).size) / internal_rate
    instants = sample_instants(n, dt, chain.jitter, rng)
    sos = chain.sos(internal_rate)

    def sampled(x: np.ndarray, filt: bool) -> np.ndarray:
        y = signal.sosfilt(sos, x) if (filt and sos is not None) else x
        return np.interp(instants, t_int, y)

    columns: dict[str, np.ndarray] = {}
    for name, x in inputs.items():
        if name.startswith("force") and not chain.filter_force:
            columns[name] = np.asarray(x, float)[np.round(np.arange(n) * dt * internal_rate).astype(int)]
        else:
            columns[name] = sampled(np.asarray(x, float), chain.filter_inputs)
    info: dict[str, dict[str, float]] = {}
    for name, x in outputs.items():
        clean = sampled(np.asarray(x, float), True)
        rms = float(np.sqrt(np.mean(clean**2)))
        gain = chain.gains.get(name, 1.0) * (1.0 + rng.uniform(-chain.gain_error, chain.gain_error))
        bias = rng.uniform(-chain.bias, chain.bias) * rms
        offset = chain.offsets.get(name, 0.0)
        noise = rng.normal(0.0, rng.uniform(*chain.white_noise) * rms, n) + ar1(
            n, rng.uniform(*chain.coloured_noise) * rms, chain.ar_pole, rng
        )
        ideal = gain * clean + bias + offset
        value = ideal + noise
        if chain.lsb > 0 and rms > 0:
            step = chain.lsb * rms
            value = np.round(value / step) * step
        columns[name] = value
        info[name] = {
            "noise_rms": float(np.sqrt(np.mean((value - ideal) ** 2))),
            "rms": rms,
            "gain": float(gain),
            "bias": float(bias),
            "offset": float(offset),
        }
    return np.arange(n) * dt, columns, info
