"""Fusing the repeated readings of a noisy preview sensor: a Kalman filter in the road frame.

The env's preview (``preview_times = (dt, 2 dt, ..., N dt)``, one sample per control step
whatever the speed) moves one element per step: the point element ``k`` reports now is the
one element ``k + 1`` reported a step before. So every road point is measured up to ``N``
times on its way in, each time with fresh white height noise ``sigma`` (the
``preview_sensor``'s ``height_noise``), and a memoryless controller, reading only the latest
measurement, throws the earlier ones away.

:class:`PreviewFusion` keeps them. Its state is the window of ``N`` road increments
``d_j = h_j - h_{j-1}`` ahead of the measurement's reference point (the road under the wheel
``L = latency / dt`` steps ago), a shift register: a step drops the increment that passed
the reference point and takes in a new one at the far end, white with variance ``q dt``
(``q``: the road-velocity intensity [m^2/s], the road model of :mod:`.preview`). A
measurement is ``p = C d + n`` with ``C`` the lower-triangular matrix of ones (element ``k``
is the sum of the first ``k`` increments) and ``Cov(n) = sigma^2 I``. The gains of this
linear-Gaussian model do not depend on the data, so the exact time-varying Kalman gains
after an episode's first measurement are computed once (they converge within ~``N`` steps)
and the filter is a few small matrix products per step for a whole batch.

The output is the observation with the preview elements replaced by the filtered estimate,
realigned on the wheel now: element ``k`` is the estimated road ``k dt`` ahead of the wheel
now minus the road under it now (the sensor's reference point is ``L`` steps behind the
wheel, so the increments between them are summed away, as :class:`~.preview.LQRPreviewPolicy`
does with its latency compensation). The last ``L`` elements lie beyond what the sensor has
seen: they hold the farthest estimate (the future increments' mean is zero). So the fused
observation reads like an ideal sensor's preview whatever the sensor's noise and latency,
and the ideal-sensor preview LQR applied to it is the certainty-equivalent controller of
this model (``fused-preview``, :class:`FusedPreviewPolicy`). What the filter knows: the
sensor's height noise and latency (design inputs, as for :mod:`.preview_noise`) and a design
road intensity (default: :func:`.preview_noise.design_intensity`, the mean over the env's
road distribution). The distance error is not modelled. Without height noise the filter is
exact (the increments are the differences of one reading) and only realigns.

Latency at the episode start: the env fills the preview delay line with the first
measurement, so the first ``L`` steps repeat it; the filter holds its first estimate over
them and takes a new measurement from step ``L + 1`` on.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import envtools
from .policy import Policy

MAX_GAINS = 400
"""Time-varying gains kept; the last one (converged) serves every later step."""


def kalman_gains(n: int, sigma: float, increment_var: float, tol: float = 1e-12) -> np.ndarray:
    """Kalman gains ``(k, n, n)`` of the shift-register preview model, one per measurement
    since the episode's first (index 0: from the prior ``d ~ N(0, increment_var I)``).

    ``sigma`` [m]: height noise of each element (0: one gain, the exact inverse of the
    reading); ``increment_var`` [m^2]: variance of one road increment (``q dt``). The last gain
    is the stationary one (relative change below ``tol``).
    """
    if n < 1:
        raise ValueError(f"the preview needs at least one element, got {n}")
    if not (sigma >= 0 and np.isfinite(sigma)):
        raise ValueError(f"height noise sigma must be >= 0 [m], got {sigma!r}")
    if not (increment_var > 0 and np.isfinite(increment_var)):
        raise ValueError(f"increment_var must be positive [m^2], got {increment_var!r}")
    C = np.tril(np.ones((n, n)))
    if sigma == 0:  # an exact reading: the increments are its differences, whatever came before
        return np.linalg.inv(C)[None]
    R = sigma ** 2 * np.eye(n)
    P = increment_var * np.eye(n)  # prior of the first measurement: white increments
    gains = []
    for _ in range(MAX_GAINS):
        S = C @ P @ C.T + R
        K = np.linalg.solve(S, C @ P).T  # P C' S^-1 (S, P symmetric)
        gains.append(K)
        P = P - K @ C @ P
        P = 0.5 * (P + P.T)
        # Shift: the first increment passes the reference point, a new one enters at the end.
        P = np.pad(P[1:, 1:], ((0, 1), (0, 1)))
        P[-1, -1] = increment_var
        if len(gains) > 1 and np.max(np.abs(gains[-1] - gains[-2])) <= tol * np.max(np.abs(K)):
            break
    return np.array(gains)


class PreviewFusion:
    """Batched preview filter (module docstring) for observations whose columns ``index`` are
    the previews ``(dt, ..., N dt)`` of a sensor with ``latency_steps`` steps of latency.

    :meth:`reset` starts the episodes of some rows from their first observation, :meth:`__call__`
    takes each later observation; both return the observations with the previews filtered
    and, with ``align`` (default), realigned on the wheel now (else in the sensor's format:
    relative to the road under the wheel ``L`` steps ago). :attr:`d`: the estimated
    increments [m] of the window ahead of the sensor's reference point, per row.
    """

    def __init__(self, index: np.ndarray, sigma: float, increment_var: float, latency_steps: int,
                 align: bool = True) -> None:
        self.index = np.asarray(index, dtype=int)
        self.n = self.index.size
        if latency_steps < 0:
            raise ValueError(f"latency_steps must be >= 0, got {latency_steps}")
        self.lag = int(latency_steps)
        self.sigma, self.increment_var = float(sigma), float(increment_var)
        self.align = bool(align)
        self.gains = kalman_gains(self.n, self.sigma, self.increment_var)
        self._gains_t = np.ascontiguousarray(self.gains.transpose(0, 2, 1))
        self.d = np.zeros((0, self.n))
        self.age = np.zeros(0, dtype=np.int64)

    def _out(self, obs: np.ndarray, rows: np.ndarray | slice) -> np.ndarray:
        out = np.array(obs, dtype=np.float32, copy=True)
        d = self.d[rows]
        c = np.cumsum(d, axis=-1)
        if self.align:
            # The reference point is min(age, L) steps behind the wheel: the delay line starts
            # full of the first reading, taken at the wheel.
            behind = np.minimum(self.age[rows], self.lag)[:, None]
            c = np.concatenate([np.zeros((d.shape[0], 1)), c], axis=1)
            ahead = np.minimum(behind + np.arange(1, self.n + 1), self.n)
            c = np.take_along_axis(c, ahead, axis=1) - np.take_along_axis(c, behind, axis=1)
        out[..., self.index] = c
        return out

    def reset(self, obs: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Start episodes from their first observations ``obs`` (M, n_obs) for ``rows`` (default:
        all M rows, resizing the batch)."""
        obs = np.atleast_2d(np.asarray(obs, dtype=np.float64))
        if rows is None:
            self.d = np.zeros((obs.shape[0], self.n))
            self.age = np.zeros(obs.shape[0], dtype=np.int64)
            rows = np.arange(obs.shape[0])
        rows = np.asarray(rows, dtype=int)
        self.d[rows] = obs[:, self.index] @ self._gains_t[0]
        self.age[rows] = 0
        return self._out(obs, rows)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """The next observation of every row (M, n_obs) after a step, filtered."""
        obs = np.atleast_2d(np.asarray(obs, dtype=np.float64))
        if obs.shape[0] != self.d.shape[0]:
            raise ValueError(f"{obs.shape[0]} observations for a filter of {self.d.shape[0]} rows: "
                             "reset first")
        self.age += 1
        new = self.age > self.lag  # the first L steps repeat the first measurement
        if new.any():
            d = np.zeros((int(new.sum()), self.n))
            d[:, :-1] = self.d[new, 1:]  # prediction: the shift (the new increment's mean is 0)
            innov = obs[new][:, self.index] - np.cumsum(d, axis=1)
            j = np.minimum(self.age[new] - self.lag, len(self.gains) - 1)
            self.d[new] = d + np.einsum("mi,mij->mj", innov, self._gains_t[j])
        return self._out(obs, slice(None))


def preview_index(env: Any) -> np.ndarray:
    """Observation columns of the previews ``preview_{dt}s ... preview_{N dt}s`` of ``env``."""
    core = envtools.core_of(env)
    dt = float(core.options.dt)
    names = list(core.layout.obs_names)
    times = tuple(core.options.preview_times)
    n = len(times)
    expected = tuple(round(dt * k, 9) for k in range(1, n + 1))
    if n == 0 or tuple(round(t, 9) for t in times) != expected:
        raise ValueError(f"preview fusion needs preview_times = (dt, 2 dt, ..., N dt), got {times}")
    return np.array([names.index(f"preview_{t:g}s") for t in times], dtype=int)


def fusion_for_env(env: Any, road_intensity: float | None = None) -> PreviewFusion | None:
    """The filter of ``env``'s preview sensor (None for a sensor without height noise and
    latency: nothing to fuse or realign); ``road_intensity`` [m^2/s] defaults to
    :func:`.preview_noise.design_intensity`."""
    from .preview_noise import design_intensity

    core = envtools.core_of(env)
    sensor, dt = core.options.preview_sensor, float(core.options.dt)
    index = preview_index(env)
    if sensor.height_noise == 0 and sensor.latency == 0:
        return None
    q = design_intensity(env) if road_intensity is None else float(road_intensity)
    return PreviewFusion(index, float(sensor.height_noise), q * dt, round(sensor.latency / dt))


class FusedPreviewPolicy(Policy):
    """A preview controller reading the filtered, realigned preview (:class:`PreviewFusion`)
    instead of the raw one: the ideal-sensor ``lqr-preview`` of the whole horizon (no latency
    compensation: the filter realigns) by default, named ``fused-preview``. Its episodes
    start at :meth:`reset` (every row together, as in :func:`~.rollout.rollout`): the first
    :meth:`act` after it starts the filter."""

    def __init__(self, inner: Any = None, name: str = "fused-preview") -> None:
        from .preview import LQRPreviewPolicy

        self.inner = LQRPreviewPolicy(compensate_latency=False) if inner is None else inner
        self.name = name
        self.env_kwargs = dict(self.inner.env_kwargs)
        self.fusion: PreviewFusion | None = None
        self._fresh = True

    def reset(self, env: Any, seed: int | None = None) -> None:
        self.inner.reset(env)
        self.fusion = fusion_for_env(env)
        self._fresh = True

    def fuse(self, obs: np.ndarray) -> np.ndarray:
        """The observations with the preview filtered (unchanged without a filter)."""
        if self.fusion is None:
            return np.asarray(obs)
        out = self.fusion.reset(obs) if self._fresh else self.fusion(obs)
        self._fresh = False
        return out.reshape(np.shape(obs))

    def act(self, obs: np.ndarray, info: Any = None) -> np.ndarray:
        return self.inner.act(self.fuse(obs), info)

    def __repr__(self) -> str:
        return f"{self.name}({self.inner!r})"


OBSERVATION_MODES = ("raw", "fused_preview")
"""What a learned agent's network reads (hyperparameter ``observation``): the env's
observation (``raw``, default) or the same with the preview filtered (``fused_preview``)."""


def check_observation(mode: str | None) -> str:
    """The observation mode, validated (``None`` = ``"raw"``)."""
    mode = mode or "raw"
    if mode not in OBSERVATION_MODES:
        raise ValueError(f"observation must be one of {OBSERVATION_MODES}, got {mode!r}")
    return mode


def observation_filter(mode: str | None, env: Any) -> PreviewFusion | None:
    """The filter of ``mode`` for ``env`` (single, vector or SB3-adapted); None = raw."""
    if check_observation(mode) == "raw":
        return None
    from .actions import _suspension_env

    return fusion_for_env(_suspension_env(env))


def wrap_vec_env_observation(venv: Any, mode: str | None) -> Any:
    """An SB3 VecEnv whose observations are filtered by ``mode`` (``venv`` itself for raw).

    A sub-environment's filter restarts at its auto-reset; the last observation of the ended
    episode (``info["terminal_observation"]``, which SB3 bootstraps truncated episodes from)
    is filtered as that episode's last.
    """
    fusion = observation_filter(mode, venv)
    if fusion is None:
        return venv
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class _FusedPreviewVecEnv(VecEnvWrapper):
        def reset(self):
            return fusion.reset(self.venv.reset())

        def step_wait(self):
            obs, rewards, dones, infos = self.venv.step_wait()
            done = np.flatnonzero(dones)
            last = np.array(obs, copy=True)
            for i in done:
                if "terminal_observation" in infos[i]:
                    last[i] = infos[i]["terminal_observation"]
            out = fusion(last)
            if done.size:
                for i in done:
                    if "terminal_observation" in infos[i]:
                        infos[i]["terminal_observation"] = out[i].copy()  # out is overwritten below
                out[done] = fusion.reset(obs[done], done)
            return out, rewards, dones, infos

    return _FusedPreviewVecEnv(venv)
