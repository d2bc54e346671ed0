"""``python -m suspension_gym.agents.preview_sensitivity``: how the preview agent and the preview
LQR lose their gain as the road-preview sensor gets worse.

Every row drives ``QuarterCarPreview-v0`` (its defaults: ISO B/C roads at 10-30 m/s, random
obstacles) with one preview sensor (height noise, distance error, latency) on the same
held-out test episodes (reset seeds from :data:`~.training.TEST_SEED`), and scores the
passive car, the preview LQR (which knows its sensor's latency and realigns the old preview),
``noisy-preview`` (the best memoryless linear gain for the row's sensor: knows its noise and
latency), ``fused-preview`` (the preview LQR on the preview filtered over the episode,
:mod:`.preview_fusion`: knows the same) and a preview agent trained on the default sensor
only (``--agent``; default the shipped ``preview``). The task is the agent's own (its
``env_kwargs`` other than what it observes, e.g. a reweighted reward); a residual agent on
``noisy-preview`` carries its base, which is designed for each row's sensor, and an agent
reading the fused preview filters it for each row's sensor. Reported: mean reward with its
95 % interval, and each controller's share of the reward gain over passive that the preview
LQR reaches with an ideal sensor (no noise, no error, no latency).

Writes ``--out/preview_sensitivity.json`` and ``.md`` atomically.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

ENV_ID = "suspension_gym/QuarterCarPreview-v0"
SENSORS: dict[str, dict[str, float]] = {
    "ideal": {"height_noise": 0.0, "distance_error": 0.0, "latency": 0.0},
    "default (2 mm, +5 cm, 20 ms)": {"height_noise": 0.002, "distance_error": 0.05, "latency": 0.02},
    "noise 1 mm": {"height_noise": 0.001, "distance_error": 0.0, "latency": 0.0},
    "noise 2 mm": {"height_noise": 0.002, "distance_error": 0.0, "latency": 0.0},
    "noise 5 mm": {"height_noise": 0.005, "distance_error": 0.0, "latency": 0.0},
    "distance +20 cm": {"height_noise": 0.0, "distance_error": 0.2, "latency": 0.0},
    "latency 50 ms": {"height_noise": 0.0, "distance_error": 0.0, "latency": 0.05},
}
"""Preview sensors of the rows (``preview_sensor`` keywords: [m], [m], [s])."""


def run(agent_dir: Path | None, n_test: int, sensors: dict[str, dict[str, float]] = SENSORS,
        progress: bool = False) -> dict[str, Any]:
    """Scores per sensor row: ``{row: {policy: score}}`` plus the ideal preview gain."""
    from tqdm import tqdm

    from .benchmarks import score
    from .catalog import make_policies, models_dir, task_kwargs
    from .learned import load_agent
    from .preview_fusion import FusedPreviewPolicy
    from .preview_noise import NoisyPreviewPolicy

    agent_dir = agent_dir or models_dir() / ENV_ID.split("/")[-1] / "preview"
    agent = load_agent(agent_dir, name="agent")
    task = {k: v for k, v in task_kwargs(agent.env_kwargs).items() if k != "preview_sensor"}
    rows: dict[str, Any] = {}
    for label, sensor in tqdm(sensors.items(), disable=not progress, desc="preview sensors"):
        kwargs = {**task, "preview_sensor": dict(sensor)}
        policies = [*make_policies("passive,lqr-preview", ENV_ID, kwargs), NoisyPreviewPolicy(),
                    FusedPreviewPolicy(), agent]
        rows[label] = {"sensor": sensor,
                       "policies": {p.name: _brief(score(ENV_ID, p, kwargs, n_test)) for p in policies}}
    add_shares(rows)
    return {"env_id": ENV_ID, "task": task, "n_test": n_test, "agent": str(agent_dir), "rows": rows}


def add_shares(rows: dict[str, Any]) -> None:
    """Each score's ``share_of_ideal_preview_gain``: its reward gain over the row's passive car
    as a share of the first row's (the ideal sensor's) preview-LQR gain."""
    ideal = next(iter(rows.values()))["policies"]
    gain = ideal["lqr-preview"]["reward"]["mean"] - ideal["passive"]["reward"]["mean"]
    for row in rows.values():
        base = row["policies"]["passive"]["reward"]["mean"]
        for s in row["policies"].values():
            s["share_of_ideal_preview_gain"] = (s["reward"]["mean"] - base) / gain


def _brief(s: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in s.items() if k in ("reward", "a_w_rms", "tire_load_ratio_rms", "terminated")}


COLUMNS = ("passive", "lqr-preview", "noisy-preview", "fused-preview", "agent")


def markdown(res: dict[str, Any]) -> str:
    names = [n for n in COLUMNS if n in next(iter(res["rows"].values()))["policies"]]
    lines = [f"# Preview sensor sensitivity ({res['env_id']} {res.get('task') or ''}, "
             f"{res['n_test']} held-out episodes)", "",
             "Mean reward ± 95 % half-width (share of the ideal-sensor preview LQR's gain over passive).", "",
             "| preview sensor | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    for label, row in res["rows"].items():
        cells = []
        for name in names:
            s = row["policies"][name]
            r = s["reward"]
            half = 0.5 * (r["ci_high"] - r["ci_low"])
            share = "" if name == "passive" else f" ({100 * s['share_of_ideal_preview_gain']:.1f} %)"
            cells.append(f"{r['mean']:.1f} ±{half:.1f}{share}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    from ..envs.io import write_json_atomic, write_text_atomic

    parser = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    parser.add_argument("--agent", type=Path, default=None,
                        help="run directory of the agent, whose task is scored (default: the shipped "
                             "preview agent)")
    parser.add_argument("--test-episodes", type=int, default=32)
    parser.add_argument("--out", type=Path, default=Path("preview_sensitivity"))
    args = parser.parse_args(argv)
    if args.test_episodes < 2:
        parser.error("--test-episodes must be at least 2 (for an interval)")
    res = run(args.agent, args.test_episodes, progress=sys.stderr.isatty())
    text = markdown(res)
    write_json_atomic(args.out / "preview_sensitivity.json", res)
    write_text_atomic(args.out / "preview_sensitivity.md", text)
    print(text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
