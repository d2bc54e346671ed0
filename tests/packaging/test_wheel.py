"""The built wheel works on its own: installed into a fresh venv, run from outside the repo."""

import os
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = """
import os, sys
import numpy as np
import suspension_gym
from suspension_gym.envs.config import load_vehicle, list_vehicles
from suspension_gym.envs.sim.run import simulate
from suspension_gym.envs.roads import iso8608_road
here = os.path.dirname(suspension_gym.__file__)
assert "site-packages" in here, here
assert {"ford_ka_ev_half_car", "carsim_class_a_quarter_car"} <= set(list_vehicles())
model = load_vehicle("carsim_class_a_quarter_car").build()
road = iso8608_road("C", 120.0, np.random.default_rng(0))
res = simulate(model, road, 20.0, 2.0, dt=1e-3)
from suspension_gym.agents.catalog import shipped_agents  # no SB3 needed to list them
assert shipped_agents("suspension_gym/QuarterCar-v0"), "shipped agents missing from the wheel"
import gymnasium as gym
import suspension_gym.envs.gym.step_kernel as kernel
assert not kernel.AVAILABLE, "the core install has no numba: the numpy step runs"
envs = gym.make_vec("suspension_gym/QuarterCar-v2", num_envs=70, vectorization_mode="vector_entry_point")
envs.reset(seed=0)
for _ in range(20):
    obs, reward, *_ = envs.step(envs.action_space.sample())
assert np.isfinite(obs).all() and np.isfinite(reward).all()
print("OK", here, float(np.sqrt(np.mean(res["body_acc"] ** 2))))
"""


@pytest.mark.slow
def test_wheel_installs_and_runs_without_the_checkout(tmp_path):
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "build", "--wheel", "--outdir", str(dist), str(ROOT)],
                   check=True, capture_output=True, text=True)
    wheel = next(dist.glob("suspension_gym-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert "suspension_gym/envs/physics/network.py" in names
    assert "suspension_gym/configs/vehicles/ford_ka_ev_half_car.yaml" in names
    assert any(n.startswith("suspension_gym/agents/models/") and n.endswith("/model.zip") for n in names)
    assert not any(n.startswith(("envs/", "agents/", "tests/")) for n in names), "bare top-level package"
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    install = subprocess.run([str(py), "-m", "pip", "install", "-q", str(wheel)],
                             capture_output=True, text=True)
    assert install.returncode == 0, install.stderr[-2000:]
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    clean_env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    out = subprocess.run([str(py), "-c", SCRIPT], cwd=outside, capture_output=True, text=True,
                         env=clean_env)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.startswith("OK")
    cli = subprocess.run([str(env_dir / "bin" / "suspension-gym"), "simulate", "--iso-class", "B",
                          "--duration", "2"], cwd=outside, capture_output=True, text=True, env=clean_env)
    assert cli.returncode == 0, cli.stderr[-3000:]
    assert "a_w RMS" in cli.stdout
