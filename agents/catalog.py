"""Policies by name, as the ``evaluate`` and ``demo`` commands accept them.

=================================  ===========================================================
name                               policy
=================================  ===========================================================
``passive``                        the vehicle's own spring and damper, actuator off
``optimised-passive``              damping minimising the env's reward (frequency response,
                                   or simulation for nonlinear models)
``optimised-passive-comfort``      damping minimising RMS a_w
``optimised-passive-road-holding`` damping minimising the RMS dynamic tyre-load ratio
``skyhook`` / ``groundhook`` /     hook laws with tuned gains (strut damping tuned too)
``hybrid``
``lqr``                            sampled-data LQR of the env's objective (clipped to the
                                   actuator: force limit or semi-active dissipativity); optimal
                                   for the linear, unconstrained problem without road preview
``lqr-preview``                    sampled-data preview LQR of the env's objective, road 0.25 s
                                   ahead (``preview_times``, :mod:`.preview`), force clipped
``mpc`` / ``mpc-preview``          constrained MPC of the same objective (force, slew-rate and
                                   travel limits of the env; 0.2 s horizon; ``mpc-preview``
                                   with 0.25 s of preview), :mod:`.mpc`, needs the ``mpc`` extra
a run directory / ``model.zip``    a trained agent (:func:`~.learned.load_agent`)
``shipped``                        the agents shipped for this env id (``agents/models``)
                                   and trained on the evaluated task; the others are skipped
                                   with a message saying how to evaluate them
=================================  ===========================================================
"""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .policy import Policy, passive_policy

BASELINES = ("passive", "optimised-passive", "optimised-passive-comfort", "optimised-passive-road-holding",
             "skyhook", "groundhook", "hybrid", "lqr", "lqr-preview", "mpc", "mpc-preview")
"""Baseline names accepted by :func:`make_policy`."""
_TARGETS = {"optimised-passive": "reward", "optimised-passive-comfort": "comfort",
            "optimised-passive-road-holding": "road_holding"}


def models_dir() -> Path:
    """Directory of the shipped trained models (``agents/models``)."""
    return Path(__file__).resolve().parent / "models"


def env_slug(env_id: str) -> str:
    """``suspension_gym/QuarterCar-v0`` -> ``QuarterCar-v0`` (directory name of shipped models)."""
    return env_id.split("/")[-1]


def trained_for(trained: str, env_id: str) -> bool:
    """Whether an agent trained on ``trained`` runs on ``env_id``: the same id, or ``env_id``
    is the -v1 of a -v0 (same observation and action spaces; only the tyre contact changed)."""
    return trained == env_id or (env_id.endswith("-v1") and trained == env_id[:-3] + "-v0")


def shipped_agents(env_id: str) -> list[Path]:
    """Run directories of the shipped agents for ``env_id`` (sorted by name); a -v1 id without
    agents of its own gets its -v0's (:func:`trained_for`)."""
    base = models_dir() / env_slug(env_id)
    if not base.is_dir() and env_id.endswith("-v1"):
        base = models_dir() / env_slug(env_id[:-3] + "-v0")
    return sorted(p for p in base.iterdir() if (p / "model.zip").is_file()) if base.is_dir() else []


OBSERVATION_KEYS = ("observations", "full_state")
"""Env keywords that only change what an agent observes; every other keyword changes the task."""


def task_kwargs(env_kwargs: Mapping[str, Any] | None) -> dict[str, Any]:
    """The keywords of ``env_kwargs`` that define the task (not :data:`OBSERVATION_KEYS`)."""
    return {k: v for k, v in (env_kwargs or {}).items() if k not in OBSERVATION_KEYS}


def shipped_for_task(env_id: str, env_kwargs: Mapping[str, Any] | None = None
                     ) -> tuple[list[Path], list[tuple[Path, dict[str, Any]]]]:
    """Shipped agents of ``env_id`` trained on the task ``env_kwargs`` defines, and the others
    with their own task keywords."""
    wanted = task_kwargs(env_kwargs)
    same, other = [], []
    for run in shipped_agents(env_id):
        own = task_kwargs(json.loads((run / "config.json").read_text()).get("env_kwargs"))
        if own == wanted:
            same.append(run)
        else:
            other.append((run, own))
    return same, other


def skipped_message(run: Path, own: Mapping[str, Any], evaluated: Mapping[str, Any] | None) -> str:
    """Why a shipped agent is left out, and how to evaluate it on its own task."""
    return (f"skipping shipped agent {run.name!r}: trained with the task keywords "
            f"{json.dumps(dict(own)) if own else 'of the defaults'}, not "
            f"{json.dumps(task_kwargs(evaluated)) if task_kwargs(evaluated) else 'the defaults'}; "
            f"to evaluate it: --env-kwargs '{json.dumps(dict(own))}'")


def make_policy(name: str, env_id: str, env_kwargs: Mapping[str, Any] | None = None) -> list[Policy]:
    """The policy (or, for ``shipped``, policies) called ``name`` for ``env_id`` + ``env_kwargs``."""
    from .baselines import LQRPolicy
    from .learned import load_agent
    from .tuning import optimise_env_passive, tune_hook

    if name == "passive":
        pol = passive_policy()
        actuator = (env_kwargs or {}).get("actuator")
        if actuator not in (None, "force") and not (isinstance(actuator, Mapping)
                                                    and actuator.get("type", "force") == "force"):
            pol.env_kwargs = {"actuator": "force"}  # the passive car is the one with its own damper
        return [pol]
    if name in _TARGETS:
        kw = dict(env_kwargs or {})
        if "actuator" in kw:
            kw["actuator"] = "force"
        return [optimise_env_passive(env_id, kw, _TARGETS[name])[1]]
    if name in ("skyhook", "groundhook", "hybrid"):
        return [tune_hook(env_id, name, env_kwargs)]
    if name == "lqr":
        return [LQRPolicy()]
    if name == "lqr-preview":
        from .preview import PREVIEW_HORIZON, LQRPreviewPolicy

        dt = float((env_kwargs or {}).get("dt", 0.01))
        return [LQRPreviewPolicy(horizon=dt * max(1, round(PREVIEW_HORIZON / dt)), dt=dt)]
    if name in ("mpc", "mpc-preview"):
        from .mpc import MPCPolicy
        from .preview import PREVIEW_HORIZON

        dt = float((env_kwargs or {}).get("dt", 0.01))
        preview = dt * max(1, round(PREVIEW_HORIZON / dt)) if name == "mpc-preview" else 0.0
        return [MPCPolicy(horizon=max(1, round(0.2 / dt)), preview=preview, dt=dt)]
    if name == "shipped":
        runs, others = shipped_for_task(env_id, env_kwargs)
        for run, own in others:
            print(skipped_message(run, own, env_kwargs), file=sys.stderr)
        if not runs:
            raise ValueError(f"no shipped agents for {env_id} trained on this task in {models_dir()}")
        return [load_agent(r, name=f"sac-{r.name}") for r in runs]
    path = Path(name)
    if path.exists():
        agent = load_agent(path)
        if agent.env_id and not trained_for(agent.env_id, env_id):
            raise ValueError(f"{name} was trained on {agent.env_id}, not {env_id}")
        return [agent]
    raise ValueError(f"unknown policy {name!r}: use one of {', '.join(BASELINES)}, 'shipped' "
                     "or a run directory")


def make_policies(names: str | list[str], env_id: str, env_kwargs: Mapping[str, Any] | None = None
                  ) -> list[Policy]:
    """Comma-separated (or listed) names -> policies, in order."""
    items = [n.strip() for n in names.split(",")] if isinstance(names, str) else list(names)
    out: list[Policy] = []
    for n in items:
        if n:
            out.extend(make_policy(n, env_id, env_kwargs))
    return out
