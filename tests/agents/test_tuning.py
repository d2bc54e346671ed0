"""Optimised passive damping and hook-gain tuning on the environment's own scenario."""

import numpy as np

from suspension_gym.agents import envtools
from suspension_gym.agents.baselines import HookPolicy
from suspension_gym.agents.catalog import make_policies
from suspension_gym.agents.rollout import rollout
from suspension_gym.agents.tuning import TUNING_SEED, frf_target_cost, optimise_env_passive, tune_hook

ENV = "suspension_gym/QuarterCar-v0"


def test_optimised_passive_is_a_minimum_and_keeps_the_reward_scale():
    opt, policy = optimise_env_passive(ENV, target="reward")
    base = envtools.make_env(ENV, 1)
    cost = frf_target_cost(base, "reward")
    c = opt.values["damping"]
    params = opt.params
    assert cost(params.replace(damping=0.85 * c)) > opt.cost < cost(params.replace(damping=1.15 * c))
    assert policy.env_kwargs["vehicle"].params.damping == c
    assert policy.env_kwargs["reward"] == envtools.reward_refs(base)
    # Simulated episodes agree: the optimum beats the nominal 2388 N s/m on the same roads.
    seeds = list(range(TUNING_SEED + 100, TUNING_SEED + 108))
    r_opt = rollout(ENV, policy, seeds).reward.mean()
    r_nom = rollout(ENV, make_policies("passive", ENV)[0], seeds).reward.mean()
    assert r_opt > r_nom


def test_comfort_and_road_holding_optima_bracket_the_reward_optimum():
    c = {t: optimise_env_passive(ENV, target=t)[0].values["damping"] for t in ("comfort", "road_holding")}
    r = optimise_env_passive(ENV, target="reward")[0].values["damping"]
    assert c["comfort"] < r < c["road_holding"]


def test_tuned_hook_beats_untuned_gains():
    tuned = tune_hook(ENV, "skyhook", n_episodes=4)
    seeds = list(range(TUNING_SEED, TUNING_SEED + 4))
    bad = HookPolicy(2e4, 0.0, 2e3, name="bad")
    bad.env_kwargs = tuned.env_kwargs
    assert rollout(ENV, tuned, seeds).reward.mean() > rollout(ENV, bad, seeds).reward.mean()
    assert tuned.c_ground == 0.0 and np.isfinite(tuned.c_sky)
