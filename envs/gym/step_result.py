"""``StepResult``: what one step of :class:`~suspension_gym.envs.gym.core.BatchedSuspension` produced."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .task import TERMS


@dataclass(slots=True)
class StepResult:
    """What one batched step produced (arrays over the N vehicles; treat them as read-only)."""

    obs: np.ndarray
    """(N, n_obs) float32"""
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    quad: np.ndarray
    """(len(TERMS) + 1, N): the quadratic costs by term (positive), then the reward before
    the lift-off and termination penalties."""
    penalties: dict[str, np.ndarray] | None
    """``{"liftoff": ..., "termination": ...}`` signed contributions, None when both are 0."""
    clipped: np.ndarray
    """(N,) action elements clipped this step."""
    metrics: dict[str, np.ndarray] | None
    """Episode metrics of the vehicles whose episode ended (rows ``ended``), else None."""
    ended: np.ndarray | None

    @property
    def terms(self) -> dict[str, np.ndarray]:
        """Signed reward contributions by name; they sum to :attr:`reward`."""
        out = {name: -self.quad[k] for k, name in enumerate(TERMS)}
        pen = self.penalties
        out["liftoff"] = np.array(pen["liftoff"]) if pen else np.zeros_like(self.reward)
        out["termination"] = np.array(pen["termination"]) if pen else np.zeros_like(self.reward)
        return out
