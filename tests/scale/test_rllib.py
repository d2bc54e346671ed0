"""The suspension envs in RLlib: registered with ray.tune.register_env, a few PPO iterations."""

import math
import pickle
import re
from pathlib import Path

import numpy as np

from suspension_gym.envs.gym.registration import ENV_IDS
from suspension_gym.envs.gym.rllib import EnvCreator, register_rllib_envs

README = (Path(__file__).resolve().parents[2] / "README.md").read_text()


def test_creator_passes_env_config_as_keywords_and_pickles():
    creator = pickle.loads(pickle.dumps(EnvCreator("suspension_gym/HalfCar-v0")))
    env = creator({"episode_length": 0.2})
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        steps, done = steps + 1, terminated or truncated
    assert steps == 20 and env.unwrapped.spec.id == "suspension_gym/HalfCar-v0"
    env.close()


def test_readme_rllib_example_trains_a_few_ppo_iterations(ray_local, capsys):
    from ray.tune.registry import ENV_CREATOR, _global_registry

    section = README.split("## Sweeps, clusters and RLlib (Ray)", 1)[1]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    scope: dict = {}
    exec(compile(block, "README RLlib example", "exec"), scope)
    assert all(_global_registry.contains(ENV_CREATOR, e) for e in ENV_IDS)
    result = scope["result"]
    assert result["training_iteration"] == 3
    assert result["env_runners"]["num_env_steps_sampled_lifetime"] == 3 * 128
    episode_return = result["env_runners"]["episode_return_mean"]  # 50-step episodes ended
    assert math.isfinite(episode_return) and episode_return < 0
    assert capsys.readouterr().out.strip() == str(episode_return)
    assert register_rllib_envs(("suspension_gym/HalfCar-v0",)) == ("suspension_gym/HalfCar-v0",)
