"""Every shipped agent's command.txt is a command that runs as written."""

import shlex
from pathlib import Path

import pytest

import suspension_gym.agents as agents_pkg
from suspension_gym.agents.cli import build_parser
from suspension_gym.agents.training import resolve_config

COMMANDS = sorted((Path(agents_pkg.__file__).parent / "models").glob("*/*/command.txt"))


def test_every_shipped_agent_has_its_command():
    assert len(COMMANDS) >= 9


@pytest.mark.parametrize("path", COMMANDS, ids=lambda p: f"{p.parent.parent.name}/{p.parent.name}")
def test_command_parses_and_resolves_its_config(path):
    tokens = shlex.split(path.read_text().strip())
    assert tokens[:2] == ["suspension-gym", "train"]
    parser, _ = build_parser()
    args = parser.parse_args(tokens[1:])
    assert args.env is not None, f"{path}: train needs --env (or --resume)"
    # The env id the agent was trained on is the folder it ships in.
    assert args.env.split("/")[-1] == path.parent.parent.name
    overrides = {"n_timesteps": None, "n_envs": None}
    hp = resolve_config(args.algo, args.env, args.config, args.experiment, overrides)
    assert hp["n_timesteps"] > 0
