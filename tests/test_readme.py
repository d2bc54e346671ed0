"""The README's Python quick start runs as written, and the CI runs the README's test command."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_quick_start_block_runs(capsys):
    block = re.search(r"## Quick start \(Python\)\n\n```python\n(.*?)```", README, re.S).group(1)
    exec(compile(block, "README quick start", "exec"), {})
    assert "rms" in capsys.readouterr().out


def test_readme_starts_with_two_commands_and_ci_runs_the_test_one():
    commands = re.findall(r"```bash\n(.*?)\n```", README, re.S)[:2]
    assert README.index("```bash") < README.index("## What it is")
    assert "demo" in commands[0] and "pytest" in commands[1]
    ci = (ROOT / ".ci" / "run").read_text()
    assert commands[1] in ci
