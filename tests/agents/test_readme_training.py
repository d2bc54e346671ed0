"""The README's Python quick start for training and evaluation runs as written, with a tiny
budget (so the documentation cannot drift from the API)."""

import re
from pathlib import Path

README = (Path(__file__).resolve().parents[2] / "README.md").read_text()


def test_training_quick_start_runs(tmp_path, monkeypatch, capsys):
    block = re.search(r"## Quick start: training and evaluation \(Python\)\n\n```python\n(.*?)```",
                      README, re.S).group(1)
    budget = {"steps = 20_000": "steps = 300", "seeds = 5": "seeds = 1"}
    for text, tiny in budget.items():
        assert text in block, f"the quick start no longer sets {text!r}"
        block = block.replace(text, tiny)
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README training quick start", "exec"), {})
    out = capsys.readouterr().out
    assert "finished 300" in out.replace("\n", " ")
    assert "| sac_quick |" in out and "| lqr |" in out
    assert (tmp_path / "runs" / "sac_quick" / "model.zip").is_file()


def test_readme_says_how_long_the_suite_takes_and_how_to_get_a_cpu_torch():
    intro = README[:README.index("## What it is")]
    assert re.search(r"about \d+ minutes on an idle 2-core machine", intro)
    assert "pip install torch --index-url https://download.pytorch.org/whl/cpu" in intro
    assert "https://pytorch.org/get-started/locally/" in intro  # a CUDA build on purpose
    assert "CPU build on disk" not in intro  # true only where such a wheel is provided
