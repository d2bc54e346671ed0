"""Training callbacks: progress bar, periodic evaluation against passive, atomic checkpoints."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from ..envs.io import write_json_atomic


class ProgressCallback(BaseCallback):
    """tqdm bar over environment steps: mean training episode reward, last evaluation vs passive."""

    def __init__(self, total: int, evaluator: EvalCallback | None = None, disable: bool = False) -> None:
        super().__init__()
        self.total = int(total)
        self.evaluator = evaluator
        self.disable = disable
        self.bar = None

    def _on_training_start(self) -> None:
        from tqdm.auto import tqdm

        self.bar = tqdm(total=self.total, initial=min(self.num_timesteps, self.total), unit="step",
                        dynamic_ncols=True, disable=self.disable, desc="train")

    def _on_step(self) -> bool:
        if self.bar is None:
            return True
        self.bar.update(max(0, min(self.num_timesteps, self.total) - self.bar.n))
        if self.n_calls % 50 == 0:
            post = {}
            buf = self.model.ep_info_buffer
            if buf:
                post["ep_rew"] = f"{np.mean([e['r'] for e in buf]):.1f}"
            if self.evaluator is not None and self.evaluator.history:
                post["vs_passive"] = f"{100 * self.evaluator.history[-1]['improvement']:+.1f}%"
            self.bar.set_postfix(post, refresh=False)
        return True

    def _on_training_end(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


class EvalCallback(BaseCallback):
    """Every ``freq`` environment steps: deterministic episodes on held-out seeds vs passive.

    ``evaluate(model) -> (mean reward, metrics dict)`` runs the agent; ``passive`` is the
    passive vehicle's mean reward on the same seeds. Appends to ``history`` and rewrites
    ``evaluations.json`` atomically; saves ``best_model.zip`` (+ its observation statistics)
    when the mean reward improves.
    """

    def __init__(self, freq: int, evaluate: Callable[[Any], tuple[float, dict]], passive: float,
                 run_dir: Path, save_best: Callable[[Path], None], history: list | None = None) -> None:
        super().__init__()
        self.freq = int(freq)
        self.evaluate = evaluate
        self.passive = float(passive)
        self.run_dir = Path(run_dir)
        self.save_best = save_best
        self.history: list[dict] = list(history or [])
        self.best = max((h["reward"] for h in self.history), default=-np.inf)
        self._last = self.history[-1]["timesteps"] if self.history else 0
        self._t0 = time.time()

    def run_now(self) -> dict:
        self.num_timesteps = self.model.num_timesteps  # also when called outside learn()
        reward, metrics = self.evaluate(self.model)
        entry = {"timesteps": int(self.num_timesteps), "wall_time_s": time.time() - self._t0,
                 "reward": float(reward), "passive_reward": self.passive,
                 "improvement": float((reward - self.passive) / abs(self.passive)) if self.passive else 0.0,
                 **{k: float(v) for k, v in metrics.items()}}
        self.history.append(entry)
        if reward > self.best:
            self.best = reward
            self.save_best(self.run_dir)
        write_json_atomic(self.run_dir / "evaluations.json", {"passive_reward": self.passive,
                                                              "evaluations": self.history})
        self.logger.record("eval/mean_reward", float(reward))
        self.logger.record("eval/improvement_vs_passive", entry["improvement"])
        for k, v in metrics.items():
            self.logger.record(f"eval/{k}", float(v))
        return entry

    def _on_step(self) -> bool:
        if self.freq > 0 and self.num_timesteps - self._last >= self.freq:
            self._last = self.num_timesteps
            self.run_now()
        return True


class CheckpointCallback(BaseCallback):
    """Every ``freq`` environment steps: ``save(run_dir, timesteps)`` (atomic files)."""

    def __init__(self, freq: int, save: Callable[[int], None]) -> None:
        super().__init__()
        self.freq = int(freq)
        self.save = save
        self._last = 0

    def _on_training_start(self) -> None:
        self._last = self.num_timesteps

    def _on_step(self) -> bool:
        if self.freq > 0 and self.num_timesteps - self._last >= self.freq:
            self._last = self.num_timesteps
            self.save(int(self.num_timesteps))
        return True


class FreezeNormalization(BaseCallback):
    """Stops the VecNormalize observation statistics from updating once ``steps`` environment
    steps have run (also when a resumed run is already past them).

    The running statistics weigh every sample since the start equally, the random-action
    warm-up included, so they keep shrinking towards the learned policy's smaller state
    variances all run long; a linear actor in those coordinates then raises its effective
    gains without any gradient step (the preview agent's drift)."""

    def __init__(self, steps: int, venv: Any) -> None:
        super().__init__()
        self.steps = int(steps)
        self.venv = venv

    def _on_step(self) -> bool:
        if self.venv.training and self.num_timesteps >= self.steps:
            self.venv.training = False
        return True


class CriticBurnIn(BaseCallback):
    """Keeps the actor's weights fixed until ``steps`` environment steps have run, so only the
    critic (and the entropy coefficient) learn: the burn-in of residual policy learning
    (Silver et al. 2018). A zero-initialised residual actor then acts as its base plus the
    exploration noise while the critic learns the base's values, and its first updates follow
    a critic fitted to its own behaviour rather than the random warm-up's."""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = int(steps)
        self.frozen = False

    def _set(self, trainable: bool) -> None:
        for p in self.model.actor.parameters():
            p.requires_grad_(trainable)
        self.frozen = not trainable

    def _on_training_start(self) -> None:
        if self.num_timesteps < self.steps:
            self._set(False)

    def _on_step(self) -> bool:
        if self.frozen and self.num_timesteps >= self.steps:
            self._set(True)
        return True
