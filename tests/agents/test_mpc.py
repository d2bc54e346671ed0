"""Constrained MPC: equal to the (preview) LQR where no limit binds, within its limits where they do."""

import numpy as np
import pytest

pytest.importorskip("daqp")

from suspension_gym.agents import envtools
from suspension_gym.agents.mpc import MPCController, MPCPolicy, env_limits
from suspension_gym.agents.preview import PreviewProblem, env_objective
from suspension_gym.agents.rollout import rollout

ENV = "suspension_gym/QuarterCar-v0"
LIMITS = {"effects": {"actuator_limits": {"max_force": 1000.0, "max_rate": 20000.0},
                      "bump_stop": {"clearance": 0.05, "stiffness": 100000.0}, "tire_liftoff": {}},
          "termination": {"travel_limit": 0.08}}


@pytest.fixture(scope="module")
def model():
    env = envtools.make_env(ENV, 1)
    objective = env_objective(env)
    outputs = list(dict.fromkeys([*objective.outputs, "susp_defl"]))
    return envtools.system_of(env), objective, outputs


@pytest.mark.parametrize("steps", [0, 10])
@pytest.mark.parametrize("limited", [False, True])
def test_unconstrained_mpc_is_the_lqr(model, steps, limited):
    """Long horizon, the LQR's cost-to-go as terminal cost, no limit active: the first move is
    the (preview) LQR action, through the plain solve and through DAQP with slack limits."""
    system, objective, outputs = model
    problem = PreviewProblem(system, outputs, 1.0, 0.01, steps)
    K = problem.gain(objective)
    limits = {"max_force": 1e9, "max_rate": 1e12, "travel": (-10.0, 10.0)} if limited else {}
    mpc = MPCController(problem, objective, 50, **limits)
    X = np.random.default_rng(1).normal(0.0, 0.01, (6, problem.Phi.shape[0]))
    u = np.array([mpc.solve(x, 0.0)[0] for x in X])
    lqr = -X @ K.T
    np.testing.assert_allclose(u, lqr, rtol=1e-7, atol=1e-9 * np.abs(lqr).max())


def test_moves_respect_force_and_rate_and_travel(model):
    system, objective, outputs = model
    problem = PreviewProblem(system, outputs, 1.0, 0.01, 5)
    mpc = MPCController(problem, objective, 20, max_force=1000.0, max_rate=20000.0, travel=(-0.05, 0.05))
    K = problem.gain(objective)
    rng = np.random.default_rng(2)
    hits = 0
    for x in rng.normal(0.0, 0.05, (40, problem.Phi.shape[0])):
        f_prev = float(rng.uniform(-1000.0, 1000.0))
        plan = mpc.plan(x, f_prev)
        assert plan["flag"] == 1
        u = plan["moves"][:, 0]
        assert np.all(np.abs(u) <= 1000.0 * (1 + 1e-9))
        assert np.all(np.abs(np.diff(u, prepend=f_prev)) <= 200.0 * (1 + 1e-9))
        assert np.all(plan["travel"] <= 0.05 + plan["slack"] + 1e-9)
        assert np.all(plan["travel"] >= -0.05 - plan["slack"] - 1e-9)
        hits += abs(u[0] - float(-(K @ x)[0])) > 1.0
    assert hits > 20  # these states make the limits bind (else the test would prove nothing)


def test_policy_in_the_limits_env_commands_within_the_limits():
    """On the limits task (1000 N, 20 kN/s, bump stop, lift-off) the MPC with preview commands
    forces within the force limit and one slew step of the force delivered before."""
    pol = MPCPolicy(horizon=10, preview=0.1)
    kw = {**LIMITS, "episode_length": 1.0, "road": {"iso_classes": ["C"], "speed": [25.0, 25.0],
                                                      "obstacle_probability": 1.0}}
    commands, delivered = [], []

    class Recording(MPCPolicy):
        def act(self, obs, info=None):
            a = super().act(obs, info)
            commands.append(a[:, 0] * 1500.0)
            delivered.append(np.asarray(obs)[:, self._f_idx])
            return a

    rec = Recording(horizon=10, preview=0.1)
    rec.env_kwargs = pol.env_kwargs
    rollout(ENV, rec, [3, 4], kw)
    env = envtools.make_env(ENV, 1, **kw)
    assert env_limits(env) == {"max_force": 1000.0, "max_rate": 20000.0, "travel": (-0.05, 0.05)}
    c, d = np.array(commands), np.array(delivered)
    assert np.all(np.abs(c) <= 1000.0 + 1e-3)
    assert np.all(np.abs(c - d) <= 200.0 + 1e-3)
    assert np.abs(c - d).max() > 150.0  # the slew limit binds somewhere on these obstacles
    assert rec.fallbacks == 0
