"""No wording from the project's own issue tracking in the package, its help texts or the
README: they say what a benchmark reproduces, not which ticket asked for it."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TRACKING = re.compile(r"\bissue[- ]?#?\d+|\bthe issue(?:'s)?\b|\bissue spec\b|\bstop \d+\b", re.IGNORECASE)
SKIPPED = ("tests",)
"""The tests (they may quote what they guard against)."""


def shipped_text_files():
    for pattern in ("**/*.py", "**/*.yaml", "**/*.md", "pyproject.toml"):
        for path in ROOT.glob(pattern):
            rel = path.relative_to(ROOT).as_posix()
            if not rel.startswith((".", "build/", "dist/")) and not rel.startswith(SKIPPED) \
                    and ".egg-info" not in rel:
                yield rel, path


def test_no_issue_tracking_wording():
    hits = [f"{rel}:{n}: {line.strip()}" for rel, path in shipped_text_files()
            for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
            if TRACKING.search(line)]
    assert not hits, "\n".join(hits)
