"""``suspension-gym simulate``: a passive vehicle over a road, ISO 2631 comfort and road holding.

Examples::

    suspension-gym simulate --vehicle ford_ka_ev_half_car --iso-class C --speed 16.7 --duration 20
    suspension-gym simulate --vehicle my_car.yaml --obstacle seed001_speed_bump@20 --speed 16.7 \\
        --effects '{"damper_asymmetry": {"rebound_damping": 2200, "compression_damping": 650}}' --out run/

Writes ``OUT/simulation.csv`` (time and every output) and ``OUT/summary.json`` atomically
when ``--out`` is given; prints a summary table.

Checked before simulating: ``--effects`` is a JSON mapping; ``--dt`` samples the outputs at
160 Hz or faster (the Wk weighting of the comfort figures reaches 80 Hz); a ``--road-csv``
profile covers the distance driven; the run fits in the memory available.
"""

from __future__ import annotations

import argparse

MEMORY_SHARE = 0.8
"""Largest share of the available memory a run may need."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--vehicle", default="carsim_class_a_quarter_car",
                        help="shipped vehicle name or YAML path (default: carsim_class_a_quarter_car)")
    parser.add_argument("--effects", default=None, help="JSON mapping of extra effects")
    parser.add_argument("--iso-class", default=None, help="ISO 8608 class A-H of a random road")
    parser.add_argument("--obstacle", action="append", default=[],
                        help="TYPE@POSITION_M (e.g. seed001_speed_bump@20); repeatable")
    parser.add_argument("--road-csv", default=None, help="measured profile CSV (distance, elevation)")
    parser.add_argument("--speed", type=float, default=20.0, help="forward speed [m/s] (default 20)")
    parser.add_argument("--duration", type=float, default=20.0, help="simulated time [s] (default 20)")
    parser.add_argument("--dt", type=float, default=1e-3, help="output step [s] (default 0.001)")
    parser.add_argument("--seed", type=int, default=0, help="random road seed (default 0)")
    parser.add_argument("--weighting", default="Wk", help="ISO 2631 weighting (default Wk)")
    parser.add_argument("--out", default=None, help="directory for simulation.csv and summary.json")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def parse_effects(text: str | None) -> dict:
    """``--effects``: a JSON mapping of effect names to their parameters."""
    import json

    if not text:
        return {}
    try:
        effects = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"--effects is not valid JSON ({exc}): {text!r}; e.g. "
                         """--effects '{"bump_stop": {"clearance": 0.08}}'""") from None
    if not isinstance(effects, dict):
        raise ValueError(f"--effects must be a JSON mapping of effect names to parameters, got {text!r}")
    return effects


def check_request(args) -> None:
    """Usage errors for a run whose numbers would be wrong or that cannot finish."""
    from ..comfort.filtering import WEIGHTING_TOP_BAND_HZ

    for name, value in (("--duration", args.duration), ("--dt", args.dt)):
        if not value > 0:
            raise ValueError(f"{name} must be positive, got {value}")
    if not args.speed >= 0:
        raise ValueError(f"--speed must be non-negative [m/s], got {args.speed}")
    if args.dt > 1.0 / (2.0 * WEIGHTING_TOP_BAND_HZ):
        raise ValueError(f"--dt {args.dt:g} s samples the outputs at {1.0 / args.dt:.4g} Hz; the "
                         f"{args.weighting} weighting of the comfort figures reaches "
                         f"{WEIGHTING_TOP_BAND_HZ:g} Hz, so --dt must be at most "
                         f"{1.0 / (2.0 * WEIGHTING_TOP_BAND_HZ):g} s (default 0.001)")
    if args.road_csv:
        from ..roads.measured import load_profile_csv

        x0, x1 = load_profile_csv(args.road_csv).extent
        drive = args.speed * args.duration
        if x0 > 1e-9 or x1 < drive - 1e-9:
            raise ValueError(f"--road-csv {args.road_csv}: the profile covers {x0:g} to {x1:g} m, the "
                             f"drive 0 to {drive:g} m ({args.speed:g} m/s for {args.duration:g} s); "
                             f"use --duration {max(x1, 0.0) / args.speed if args.speed else 0:.4g} or less, "
                             "or a longer profile")


def memory_needed(args, sim, model) -> int:
    """Bytes a run needs at its peak, about: the road grid (an ISO road's FFT), the physics-rate
    positions and road samples, the outputs, and the CSV text when ``--out`` is given."""
    steps = round(args.duration / sim.dt) + 1
    fine = steps * sim.substeps
    length = args.speed * args.duration + 50.0
    road = length / 0.05 * (48 if args.iso_class else 8)  # FFT: complex spectrum and work arrays
    signals = len(sim.output_names) + model.n_road
    need = road + 8 * fine * (3 + 2 * model.n_road) + 8 * steps * (signals + 1) * 2
    if args.out:
        need += steps * (signals + 1) * 40  # ~16 characters a value, held as lines and joined
    return int(need)


def available_memory() -> int | None:
    """``MemAvailable`` of ``/proc/meminfo`` [bytes] (Linux), else None."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def _road_spec(args) -> dict:
    spec: dict = {}
    length = args.speed * args.duration + 50.0
    if args.iso_class:
        spec.update(iso_class=args.iso_class, length=length)
    if args.road_csv:
        spec["measured"] = args.road_csv
    obstacles = []
    for item in args.obstacle:
        kind, _, pos = item.partition("@")
        try:
            position = float(pos) if pos else 10.0
        except ValueError:
            raise ValueError(f"--obstacle {item!r}: position after '@' must be a number in m") from None
        obstacles.append({"type": kind, "position": position})
    if obstacles:
        spec["obstacles"] = obstacles
    if not spec:
        raise ValueError("give a road: --iso-class, --obstacle or --road-csv")
    spec.setdefault("length", length)
    return spec


def summarise(result, model, weighting: str = "Wk") -> dict:
    """Per-signal comfort and road-holding figures of a :class:`SimResult` (vehicle 0)."""
    import numpy as np

    from ..comfort import comfort_report
    from ..comfort.vehicle import suspension_travel_stats
    from .weighting import COMFORT_OUTPUTS

    fs = 1.0 / result.dt
    out: dict = {"comfort": {}, "road_holding": {}, "travel": {}}
    for name in COMFORT_OUTPUTS.get(model.name, ("body_acc",)):
        rep = comfort_report(result[name][0], fs, weighting)
        out["comfort"][name] = {k: rep[k] for k in ("rms", "vdv", "mtvv", "crest_factor", "comfort")}
    for name in result.output_names:
        if name.startswith("tire_load_ratio"):
            x = result[name][0]
            out["road_holding"][name] = {"rms": float(np.sqrt(np.mean(x**2))), "min": float(x.min())}
        if name.startswith("susp_defl"):
            out["travel"][name] = suspension_travel_stats(result[name][0]).as_dict()
    return out


def run(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    import numpy as np

    from ..config import load_vehicle
    from ..io import write_json_atomic, write_text_atomic
    from ..roads import road_from_spec
    from .run import simulate
    from .simulator import Simulator

    effects = parse_effects(args.effects)
    check_request(args)
    vehicle = load_vehicle(args.vehicle)
    try:
        vehicle = vehicle.with_effects(effects)
    except ValueError as exc:
        raise ValueError(f"--effects: {exc}") from None
    model = vehicle.build()
    sim = Simulator(model, args.dt)
    need, free = memory_needed(args, sim, model), available_memory()
    if free is not None and need > MEMORY_SHARE * free:
        raise ValueError(f"--duration {args.duration:g} s at --dt {args.dt:g} s needs about "
                         f"{need / 1e9:.3g} GB ({round(args.duration / sim.dt)} steps), "
                         f"{free / 1e9:.3g} GB are available: shorten --duration")
    road = road_from_spec(_road_spec(args), np.random.default_rng(args.seed))
    result = simulate(model, road, args.speed, args.duration, simulator=sim)
    summary = {"vehicle": vehicle.name, "effects": vehicle.effects.to_mapping(), "speed": args.speed,
               "duration": args.duration, "weighting": args.weighting,
               **summarise(result, model, args.weighting)}
    if args.out:
        out = Path(args.out)
        cols = ["time", *result.names]
        data = np.column_stack([result.time, result.outputs[0], result.road[0]])
        lines = [",".join(cols)] + [",".join(f"{v:.9g}" for v in row) for row in data]
        write_text_atomic(out / "simulation.csv", "\n".join(lines) + "\n")
        write_json_atomic(out / "summary.json", summary)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"{vehicle.name} at {args.speed:g} m/s for {args.duration:g} s, effects: "
          f"{', '.join(vehicle.effects.active) or 'none'}")
    for name, rep in summary["comfort"].items():
        print(f"  {name:<18} a_w RMS {rep['rms']:.3f} m/s^2  VDV {rep['vdv']:.3f} m/s^1.75  "
              f"MTVV {rep['mtvv']:.3f} m/s^2  ({rep['comfort']})")
    for name, rep in summary["road_holding"].items():
        print(f"  {name:<18} RMS {rep['rms']:.3f}  min {rep['min']:.3f}")
    for name, rep in summary["travel"].items():
        print(f"  {name:<18} RMS {1e3 * rep['rms']:.1f} mm  max |.| {1e3 * rep['max_abs']:.1f} mm")
    return 0
