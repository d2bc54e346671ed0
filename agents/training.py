"""SB3 training on the native vector environment (``suspension-gym train``).

A run directory holds:

=========================  ====================================================================
``config.json``            resolved configuration: algo, env id and keywords, hyperparameters,
                           seed, timesteps, package versions
``command.txt``            the exact command lines, one per start (a resume appends its own)
``model.zip``              final model (also written on Ctrl-C)
``vecnormalize.pkl``       SB3 VecNormalize statistics (for ``--resume``)
``obs_stats.json``         the same observation statistics as JSON (for evaluation)
``best_model.zip``         best periodic evaluation (+ ``best_obs_stats.json``)
``evaluations.json``       periodic evaluation vs the passive vehicle on held-out seeds
``checkpoints/``           ``model_<steps>.zip``, ``vecnormalize_<steps>.pkl``, replay buffer
``tb/``                    TensorBoard logs; ``progress.csv``, appended to by every resume
``train_log.json``         wall time, steps, status (finished / interrupted)
=========================  ====================================================================

Every file is written atomically (temporary file + rename).
"""

from __future__ import annotations

import json
import platform
import signal
import sys
import threading
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.io import write_atomic, write_json_atomic, write_text_atomic
from .actions import (
    PASSIVE_BASE_MODES,
    ZERO_START_MODES,
    action_transform,
    check_mode,
    passive_base,
    passive_base_kwargs,
    wrap_vec_env,
    zero_residual,
)
from .envtools import merge_kwargs
from .hyperparams import RUN_KEYS, algorithm_class, load_hyperparams, validate
from .learned import CONFIG_FILE, MODEL_FILE, NORMALIZE_FILE, STATS_FILE, SB3Policy, normalize_stats
from .preview_fusion import check_observation, wrap_vec_env_observation

EVAL_SEED = 9_000_000
"""First reset seed of the periodic evaluation episodes (the training envs are seeded from
``seed``; the final benchmark uses the evaluation suite or :data:`TEST_SEED`)."""
TEST_SEED = 8_000_000
"""First reset seed of held-out test episodes of the benchmark."""


def _versions() -> dict[str, str]:
    import gymnasium
    import stable_baselines3
    import torch

    from suspension_gym import __version__

    return {"suspension_gym": __version__, "stable_baselines3": stable_baselines3.__version__,
            "torch": torch.__version__, "gymnasium": gymnasium.__version__,
            "numpy": np.__version__, "python": platform.python_version()}


def resolve_config(algo: str, env_id: str, config: str | None = None, key: str | None = None,
                   overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Hyperparameters of ``key`` (default ``env_id``) with command-line ``overrides`` applied."""
    hp = load_hyperparams(algo, key or env_id, config)
    hp = {**hp, **{k: v for k, v in (overrides or {}).items() if v is not None}}
    hp["env"] = hp.get("env", env_id) if key else env_id
    return validate(algo, hp, "resolved config")


def make_vec_env(env_id: str, n_envs: int, env_kwargs: Mapping[str, Any], seed: int):
    """Native vector env behind the environment's SB3 adapter, with episode statistics."""
    from stable_baselines3.common.vec_env import VecMonitor

    import suspension_gym  # noqa: F401  (registers the ids)
    from suspension_gym.envs.gym.sb3 import SB3VecEnv

    venv = SB3VecEnv(env_id, num_envs=n_envs, step_info=False, **dict(env_kwargs))
    venv.seed(seed)
    return VecMonitor(venv)


def _action_noise(spec: Mapping[str, Any] | None, n_actions: int):
    if not spec:
        return None
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    kind, sigma = spec.get("type", "normal"), float(spec.get("sigma", 0.1))
    cls = {"normal": NormalActionNoise, "ornstein_uhlenbeck": OrnsteinUhlenbeckActionNoise}.get(kind)
    if cls is None:
        raise ValueError(f"action_noise.type must be normal or ornstein_uhlenbeck, got {kind!r}")
    return cls(np.zeros(n_actions), sigma * np.ones(n_actions))


class LinearSchedule:
    """rl-baselines3-zoo's ``lin_<value>``: ``value`` decaying linearly to 0 over the run."""

    def __init__(self, initial: float) -> None:
        self.initial = float(initial)

    def __call__(self, progress_remaining: float) -> float:
        return progress_remaining * self.initial

    def __repr__(self) -> str:
        return f"lin_{self.initial:g}"


def linear_schedule(spec: str) -> LinearSchedule:
    """Parse ``"lin_<value>"`` (e.g. ``lin_1e-3``) into a :class:`LinearSchedule`."""
    if not (isinstance(spec, str) and spec.startswith("lin_")):
        raise ValueError(f"a schedule must be written lin_<value>, got {spec!r}")
    try:
        return LinearSchedule(float(spec[4:]))
    except ValueError:
        raise ValueError(f"a schedule must be written lin_<value>, got {spec!r}") from None


class Trainer:
    """One training run (new or resumed) in ``run_dir``."""

    def __init__(self, algo: str, hp: Mapping[str, Any], run_dir: str | Path, seed: int = 0,
                 command: str | None = None, progress: bool = True) -> None:
        self.algo = algo
        self.hp = dict(hp)
        self.env_id = self.hp["env"]
        self.env_kwargs = dict(self.hp.get("env_kwargs") or {})
        self.train_kwargs = merge_kwargs(self.env_kwargs, self.hp.get("train_env_kwargs"))
        self.run_dir = Path(run_dir)
        self.seed = int(seed)
        self.command = command or " ".join(sys.argv)
        self.progress = progress
        self.total = int(self.hp.get("n_timesteps", 200_000))
        self.action_mode = check_mode(self.hp.get("action"))
        observation = check_observation(self.hp.get("observation"))
        if self.action_mode == "fused_preview_residual" and observation != "fused_preview":
            raise ValueError("action: fused_preview_residual needs observation: fused_preview")
        self.base_damper: dict[str, Any] | None = None
        """``passive_*residual``: the optimised damper the agent acts on (:func:`.actions.passive_base`)."""
        self.agent_kwargs = self.env_kwargs
        """The task keywords plus what the agent's own hardware changes (the base damper)."""
        self.model = None
        self.venv = None
        self.history: list[dict] = []
        self.wall_before = 0.0
        self.resumed = False

    # --- construction ------------------------------------------------------------------
    def _normalize(self, venv, load_from: Path | None):
        from stable_baselines3.common.vec_env import VecNormalize

        norm = self.hp.get("normalize", True)
        if not norm:
            return venv
        if load_from is not None and load_from.is_file():
            vn = VecNormalize.load(str(load_from), venv)
            vn.training = True
            return vn
        kwargs = {"norm_obs": True, "norm_reward": False, "gamma": self.hp.get("gamma", 0.99)}
        if isinstance(norm, Mapping):
            kwargs.update(norm)
        return VecNormalize(venv, **kwargs)

    def _algo_kwargs(self) -> dict[str, Any]:
        kw = {k: v for k, v in self.hp.items() if k not in RUN_KEYS}
        if "policy_kwargs" in kw:
            kw["policy_kwargs"] = dict(kw["policy_kwargs"])
        for key in ("learning_rate", "clip_range"):
            if isinstance(kw.get(key), str):
                kw[key] = linear_schedule(kw[key])
        return kw

    def setup(self, resume: bool = False) -> None:
        """Build (or load) the vector env, VecNormalize and the model."""
        import torch

        torch.set_num_threads(1)
        cls = algorithm_class(self.algo)
        n_envs = int(self.hp.get("n_envs", 1))
        if self.action_mode in PASSIVE_BASE_MODES:
            self._bind_base_damper(resume)
        venv = make_vec_env(self.env_id, n_envs, self.train_kwargs, self.seed)
        venv = wrap_vec_env_observation(venv, self.hp.get("observation"))
        venv = wrap_vec_env(venv, action_transform(self.action_mode, venv, self.hp.get("residual_scale")))
        ckpt = self._latest_checkpoint() if resume else None
        stats = None
        if resume:
            stats = ckpt[1] if ckpt else self.run_dir / NORMALIZE_FILE
        self.venv = self._normalize(venv, stats)
        if resume:
            self.resumed = True
            model_file = ckpt[0] if ckpt else self.run_dir / MODEL_FILE
            if not model_file.is_file():
                raise FileNotFoundError(f"nothing to resume in {self.run_dir}")
            self.model = cls.load(str(model_file), env=self.venv, device="cpu")
            buffer = self.run_dir / "checkpoints" / "replay_buffer.pkl"
            if hasattr(self.model, "load_replay_buffer") and buffer.is_file():
                self.model.load_replay_buffer(str(buffer))
            self.model.set_logger(self._logger())
            evals = self.run_dir / "evaluations.json"
            if evals.is_file():
                self.history = json.loads(evals.read_text())["evaluations"]
            log = self.run_dir / "train_log.json"
            if log.is_file():
                self.wall_before = float(json.loads(log.read_text()).get("wall_time_s", 0.0))
            return
        kw = self._algo_kwargs()
        noise = _action_noise(self.hp.get("action_noise"), venv.action_space.shape[0])
        if noise is not None:
            kw["action_noise"] = noise
        self.model = cls(self.hp.get("policy", "MlpPolicy"), self.venv, seed=self.seed, device="cpu",
                         verbose=0, **kw)
        if self.action_mode in ZERO_START_MODES:
            zero_residual(self.model)  # the untrained agent is its base (damper, MPC, noisy-preview)
        self.model.set_logger(self._logger())

    def _bind_base_damper(self, resume: bool) -> None:
        """The optimised damper of ``passive_*residual``: the resumed run's own, or optimised now."""
        cfg = self.run_dir / CONFIG_FILE
        if resume and cfg.is_file() and json.loads(cfg.read_text()).get("base_damper"):
            self.base_damper = json.loads(cfg.read_text())["base_damper"]
        elif self.base_damper is None:
            self.base_damper = passive_base(self.env_id, self.env_kwargs)
        base = passive_base_kwargs(self.base_damper)
        self.train_kwargs = merge_kwargs(self.train_kwargs, base)
        self.agent_kwargs = merge_kwargs(self.env_kwargs, base)

    def _logger(self):
        from stable_baselines3.common.logger import Logger, make_output_format

        folder = self.run_dir / "tb"
        folder.mkdir(parents=True, exist_ok=True)
        return Logger(str(folder), [appending_csv(str(folder / "progress.csv")),
                                    make_output_format("tensorboard", str(folder))])

    def rollout_steps(self) -> int:
        """Environment steps of one SB3 rollout: SB3 checks the step budget only between
        rollouts, so it trains a whole number of them (at least one)."""
        m = self.model
        if hasattr(m, "n_steps"):  # on-policy (PPO): n_steps per sub-environment
            return int(m.n_steps * m.n_envs)
        freq = m.train_freq  # off-policy: train_freq vector steps (or whole episodes)
        return int(freq.frequency * m.n_envs) if freq.unit.value == "step" else int(m.n_envs)

    def planned_total(self) -> int:
        """The step count the run will reach: ``n_timesteps`` rounded up to whole rollouts."""
        done, chunk = int(self.model.num_timesteps), self.rollout_steps()
        remaining = self.total - done
        return done if remaining <= 0 else done + -(-remaining // chunk) * chunk

    def _latest_checkpoint(self) -> tuple[Path, Path] | None:
        ck = self.run_dir / "checkpoints"
        models = []
        if ck.is_dir():
            models = sorted(ck.glob("model_*.zip"), key=lambda p: int(p.stem.split("_")[1]))
        final = self.run_dir / MODEL_FILE
        if final.is_file() and (not models or final.stat().st_mtime >= models[-1].stat().st_mtime):
            return None  # the final / interrupted model is the newest
        if not models:
            return None
        steps = models[-1].stem.split("_")[1]
        return models[-1], ck / f"vecnormalize_{steps}.pkl"

    # --- saving ------------------------------------------------------------------------
    def policy(self) -> SB3Policy:
        """The current model as a policy with the current observation statistics."""
        vn = self.venv if hasattr(self.venv, "obs_rms") else None
        if vn is None:
            return SB3Policy(self.model, env_kwargs=self.agent_kwargs, env_id=self.env_id,
                             action_mode=self.action_mode, residual_scale=self.hp.get("residual_scale"),
                             observation=self.hp.get("observation"))
        return SB3Policy(self.model, vn.obs_rms.mean.copy(), vn.obs_rms.var.copy(), vn.clip_obs, vn.epsilon,
                         env_kwargs=self.agent_kwargs, env_id=self.env_id, name=self.run_dir.name,
                         action_mode=self.action_mode, residual_scale=self.hp.get("residual_scale"),
                             observation=self.hp.get("observation"))

    def save(self, model_name: str = MODEL_FILE, stats_name: str = NORMALIZE_FILE,
             json_name: str = STATS_FILE) -> None:
        write_atomic(self.run_dir / model_name, self.model.save)
        if hasattr(self.venv, "obs_rms"):
            write_atomic(self.run_dir / stats_name, self.venv.save)
            write_json_atomic(self.run_dir / json_name, normalize_stats(self.venv))

    def checkpoint(self, steps: int) -> None:
        self.save(f"checkpoints/model_{steps}.zip", f"checkpoints/vecnormalize_{steps}.pkl",
                  f"checkpoints/obs_stats_{steps}.json")
        if hasattr(self.model, "save_replay_buffer"):
            write_atomic(self.run_dir / "checkpoints" / "replay_buffer.pkl", self.model.save_replay_buffer)

    def write_config(self) -> None:
        cfg = {"algo": self.algo, "env_id": self.env_id, "env_kwargs": self.env_kwargs, "seed": self.seed,
               "n_timesteps": self.total, "hyperparams": self.hp, "versions": _versions(),
               "name": self.run_dir.name}
        if self.base_damper is not None:
            cfg["base_damper"] = self.base_damper
        write_json_atomic(self.run_dir / CONFIG_FILE, cfg)
        history = self.run_dir / "command.txt"
        before = history.read_text() if self.resumed and history.is_file() else ""
        write_text_atomic(history, before + self.command + "\n")

    # --- running -----------------------------------------------------------------------
    def _evaluator(self):
        from .policy import passive_policy
        from .rollout import rollout

        n = int(self.hp.get("eval_episodes", 16))
        seeds = list(range(EVAL_SEED, EVAL_SEED + n))
        passive = float(np.mean(rollout(self.env_id, passive_policy(), seeds, self.env_kwargs).reward))

        def evaluate(model) -> tuple[float, dict]:
            res = rollout(self.env_id, self.policy(), seeds, self.env_kwargs)
            keys = ("a_w_rms", "tire_load_ratio_rms", "max_travel")
            m = {k: float(np.nanmean(res.metrics[k])) for k in keys}
            m["terminated"] = float(np.mean(res.terminated))
            return float(np.mean(res.reward)), m

        return evaluate, passive

    def learn(self) -> str:
        """Train up to ``n_timesteps``; returns ``"finished"`` or ``"interrupted"`` (Ctrl-C, SIGTERM)."""
        from stable_baselines3.common.callbacks import CallbackList

        from .callbacks import (
            CheckpointCallback,
            CriticBurnIn,
            EvalCallback,
            FreezeNormalization,
            ProgressCallback,
        )

        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.write_config()
        callbacks = []
        if self.hp.get("normalize_until") is not None and hasattr(self.venv, "training"):
            callbacks.append(FreezeNormalization(int(self.hp["normalize_until"]), self.venv))
        if self.hp.get("critic_burn_in"):
            callbacks.append(CriticBurnIn(int(self.hp["critic_burn_in"])))
        evaluator = None
        freq = int(self.hp.get("eval_freq", 10_000))
        if freq > 0:
            evaluate, passive = self._evaluator()
            evaluator = EvalCallback(freq, evaluate, passive, self.run_dir,
                                     lambda _: self.save("best_model.zip", "best_vecnormalize.pkl",
                                                         "best_obs_stats.json"), self.history)
            callbacks.append(evaluator)
        callbacks.append(CheckpointCallback(int(self.hp.get("checkpoint_freq", 50_000)), self.checkpoint))
        callbacks.append(ProgressCallback(self.planned_total(), evaluator, disable=not self.progress))
        remaining = self.total - int(self.model.num_timesteps)
        status = "finished"
        t0 = time.time()
        previous = _sigterm_as_interrupt()
        try:
            if remaining > 0:
                self.model.learn(remaining, callback=CallbackList(callbacks), reset_num_timesteps=False,
                                 tb_log_name="run")
            if evaluator is not None and (not evaluator.history
                                          or evaluator.history[-1]["timesteps"] != self.model.num_timesteps):
                # Bound here too: when nothing was left to train, learn() never bound it.
                evaluator.init_callback(self.model)
                evaluator.run_now()
        except KeyboardInterrupt:
            status = "interrupted"
        finally:
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)
            wall = self.wall_before + time.time() - t0
            self.save()
            if status == "interrupted":
                self.checkpoint(int(self.model.num_timesteps))
            write_json_atomic(self.run_dir / "train_log.json", {
                "status": status, "timesteps": int(self.model.num_timesteps), "wall_time_s": wall,
                "steps_per_s": self.model.num_timesteps / wall if wall > 0 else None,
                "seed": self.seed, "algo": self.algo, "env_id": self.env_id})
        return status


def appending_csv(filename: str):
    """SB3's CSV output (``tb/progress.csv``) continuing an existing file: its rows are kept
    and its header's columns come first. (SB3's own constructor truncates the file, so the
    writer is set up here with the four attributes its constructor sets.)"""
    from stable_baselines3.common.logger import CSVOutputFormat

    path = Path(filename)
    if not (path.is_file() and path.stat().st_size):
        return CSVOutputFormat(filename)
    out = CSVOutputFormat.__new__(CSVOutputFormat)
    out.file = open(filename, "r+")  # the writer owns it and closes it
    header = out.file.readline().rstrip("\n")
    out.keys = header.split(",") if header else []
    out.separator, out.quotechar = ",", '"'
    out.file.seek(0, 2)  # append after the existing rows
    return out


def _sigterm_as_interrupt():
    """Make SIGTERM raise ``KeyboardInterrupt`` (saved like Ctrl-C); returns the old handler.

    Schedulers and ``kill`` send SIGTERM, and background jobs of a non-interactive shell
    ignore SIGINT, so Ctrl-C alone would not cover runs started with ``&`` or by a queue.
    Only the main thread may install handlers: elsewhere this is a no-op (``None``).
    """
    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    return signal.signal(signal.SIGTERM, handler)
