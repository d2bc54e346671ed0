"""A set of logs of one diagnosis (fit or holdout): measured channels, replay and gap."""

from __future__ import annotations

import math

import numpy as np

from ..config import Vehicle
from .gap import gap_dict, pooled_nrmse
from .logs import MeasuredLog
from .replay import Replay, Replayer
from .variant import Variant, chain_filtered

WINDOW = 2.0
"""Length of the time windows that cluster residuals for parameter uncertainty [s]."""


class LogSet:
    """Logs compared over the same channels, the first ``skip`` seconds of each excluded.

    ``skip`` [s] drops the start of every log, where the replay's at-rest initial state may
    differ from the real car's; ``segment``/``warmup`` go to the :class:`Replayer`.
    """

    def __init__(self, logs: list[MeasuredLog], channels: tuple[str, ...], skip: float = 1.0,
                 segment: float = 0.5, warmup: float = 1.5) -> None:
        self.logs = list(logs)
        self.channels = tuple(channels)
        self.replayer = Replayer(self.logs, segment=segment, warmup=warmup)
        self.start = []
        for log in self.logs:
            s = int(np.searchsorted(log.time, log.time[0] + skip - 1e-9))
            if log.n_samples - s < 64:
                raise ValueError(f"{log.path}: too few samples after skipping the first {skip} s")
            self.start.append(s)
        self.measured = {c: [log.outputs[c][s:] for log, s in zip(self.logs, self.start)]
                         for c in self.channels}
        self.scale = {c: float(np.sqrt(sum(float(np.sum(m ** 2)) for m in ms) / sum(m.size for m in ms)))
                      for c, ms in self.measured.items()}
        for c, s in self.scale.items():
            if not s > 0:
                raise ValueError(f"{self.logs[0].path}: column {c!r} is zero throughout; nothing to compare")
        self.n_samples = sum(m.size for m in next(iter(self.measured.values())))
        # Window index of every kept sample (logs one after another), tiled over channels in
        # objective order: residuals inside a window are correlated (coloured noise, model-form
        # error), residuals of different windows nearly independent.
        ids, base = [], 0
        for log, s in zip(self.logs, self.start):
            w = np.floor((log.time[s:] - log.time[s]) / WINDOW).astype(int)
            ids.append(base + w)
            base += int(w[-1]) + 1
        per_channel = np.concatenate(ids)
        self.n_windows = base
        self.window_ids = np.tile(per_channel, len(self.channels))

    def predict(self, vehicle: Vehicle, gain: float = 1.0, mode: str = "auto",
                max_step: float | None = None) -> Replay:
        """Replay of every log (see :meth:`Replayer.run`)."""
        return self.replayer.run(vehicle, gain=gain, mode=mode, max_step=max_step)

    def predict_variant(self, variant: Variant, mode: str = "auto", max_step: float | None = None) -> Replay:
        """Replay of a :class:`Variant`: input maps in the replay, sensor maps on its channels."""
        replay = self.replayer.run(variant.vehicle, gain=variant.gain, mode=mode, max_step=max_step,
                                   delay=variant.delay, sampled=variant.sampled_inputs)
        chain = variant.output_delay > 0 or math.isfinite(variant.output_cutoff)
        if not variant.sensors and not chain:
            return replay
        outputs = []
        for log, y in zip(self.logs, replay.outputs):
            y = chain_filtered(y, log.dt, variant.output_delay, variant.output_cutoff) if chain else y.copy()
            for name, g, b in variant.sensors:
                j = replay.names.index(name)
                y[:, j] = g * y[:, j] + b
            outputs.append(y)
        return Replay(replay.names, outputs)

    def predicted(self, replay: Replay, channel: str) -> list[np.ndarray]:
        """Replayed ``channel`` of every log, skip removed."""
        return [replay.channel(i, channel)[s:] for i, s in enumerate(self.start)]

    def residuals(self, replay: Replay) -> dict[str, list[np.ndarray]]:
        """Replay minus measurement per channel and log, skip removed."""
        return {c: [p - m for p, m in zip(self.predicted(replay, c), self.measured[c])]
                for c in self.channels}

    def gap(self, replay: Replay) -> dict:
        """``{"overall", "channels"}`` NRMSE of the replay."""
        res = self.residuals(replay)
        return gap_dict({c: pooled_nrmse(res[c], self.measured[c]) for c in self.channels})

    def objective(self, replay: Replay) -> np.ndarray:
        """Residuals normalised so their sum of squares is the mean squared channel NRMSE."""
        res = self.residuals(replay)
        n_ch = len(self.channels)
        parts = [np.concatenate(res[c]) / (self.scale[c] * np.sqrt(self.n_samples * n_ch))
                 for c in self.channels]
        return np.concatenate(parts)
