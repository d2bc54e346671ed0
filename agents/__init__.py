"""Baselines, training, evaluation and the ``suspension-gym`` command line.

Layers: :mod:`.lqr` and :mod:`.passive` work on the core's linear systems; everything else
drives the Gymnasium environments (never a second model of the dynamics).

* :class:`Policy` - the one interface of every baseline and learned agent
  (``act(obs, info) -> action``), :func:`passive_policy`;
* :class:`LQRPolicy`, :class:`HookPolicy` (:mod:`.baselines`), tuned by :mod:`.tuning`
  (:func:`optimise_env_passive`, :func:`tune_hook`); :func:`design_lqr` (:mod:`.lqr`);
* :func:`load_agent` - a trained SB3 agent from its run directory, in one call;
* :func:`evaluate` on a :class:`Suite` (:func:`load_suite`), :func:`make_policies` by name;
* :class:`Trainer` (:mod:`.training`), used by ``suspension-gym train``.

Names load on first use, so the command-line parser does not import torch or SB3.
"""

from __future__ import annotations

from .._lazy import lazy_exports

_EXPORTS: dict[str, str] = {
    "Policy": "policy", "ConstantPolicy": "policy", "passive_policy": "policy",
    "LQRPolicy": "baselines", "HookPolicy": "baselines", "FullStatePolicy": "baselines",
    "design_lqr": "lqr", "expected_cost": "lqr", "QuadraticObjective": "lqr",
    "road_velocity_intensity": "lqr", "optimise_passive": "passive", "seed003_damping_study": "passive",
    "optimise_env_passive": "tuning", "tune_hook": "tuning", "load_agent": "learned",
    "SB3Policy": "learned", "evaluate": "evaluation", "damping_sweep": "evaluation",
    "load_suite": "suite", "Suite": "suite", "make_policies": "catalog", "Trainer": "training",
    "rollout": "rollout",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS, globals())
