"""Measured logs: a CSV of SI columns plus a JSON manifest with the same stem.

CSV: a header row, then one row per sample. ``time`` [s] (strictly increasing, uniform),
the road elevation under each tyre [m] (``road``; ``road_front``/``road_rear`` for the half
car), optionally the actuator force command [N] (``force``; ``force_front``/``force_rear``),
held from its sample to the next (zero-order hold), and any subset of the measurable outputs
of :mod:`.channels` (``body_acc``, ``wheel_acc`` [m/s^2], ``susp_defl``, ``body_disp``,
``wheel_disp`` [m], ``tire_force`` [N], the dynamic tyre load, static load removed).
Displacements are from static equilibrium, up positive; ``susp_defl`` is sprung minus
unsprung displacement.

Manifest (``LOG.json`` beside ``LOG.csv``)::

    {"model": "quarter_car", "parameters": {"sprung_mass": 187.5, ...},
     "speed": 15.0, "effects": {"bump_stop": {...}}, "channels": {"time": "s", "road": "m", ...}}

``"vehicle": "<shipped config name or YAML path>"`` may replace ``model`` + ``parameters``.
``effects`` are effects already known to be present (catalogue names); ``channels`` gives each
column's unit (SI or a unit of :data:`.channels.UNIT_FACTORS`) and must list exactly the CSV
columns. Every problem raises ``ValueError`` naming the file and, where it applies, the column
and the data row (1 = first row after the header).
"""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..config import Vehicle
from ..csv_cells import cell_location, parse_number
from ..io import write_json_atomic, write_text_atomic
from .channels import FORCE_COLUMNS, OUTPUT_COLUMNS, ROAD_COLUMNS, quantity
from .manifest import column_factors, manifest_path, read_manifest, vehicle_from_manifest

MIN_SAMPLES = 256
"""Fewest samples of a usable log (spectra need several 1/3-octave bands)."""
MIN_DURATION = 2.0
"""Shortest usable log [s]."""
UNIFORM_TOLERANCE = 0.01
"""Largest deviation of a time step from the median step, as a fraction of it."""
MAX_STEP = 0.05
"""Longest accepted sample period [s] (20 Hz); longer steps usually mean time in ms."""
MAX_ROAD_DEVIATION = 2.0
"""Largest road elevation off its linear trend [m]; more suggests mm written as m."""
MAX_DEFLECTION = 0.5
"""Largest suspension deflection [m]."""
MAX_REL_DISPLACEMENT = 1.0
"""Largest body/wheel displacement relative to the road under the same axle [m]."""
MAX_ACCELERATION = 1000.0
"""Largest acceleration [m/s^2] (about 100 g)."""
MAX_FORCE_RATIO = 20.0
"""Largest force (tyre or actuator) as a multiple of the static tyre load."""


@dataclass(frozen=True, eq=False)
class MeasuredLog:
    """One validated log, all columns in SI units, uniformly sampled."""

    path: str
    """CSV file the log came from."""
    vehicle: Vehicle
    """Nominal vehicle of the manifest, with its known effects."""
    time: np.ndarray
    """Sample times (T,) [s]."""
    road: np.ndarray
    """Road elevation under each tyre (T, n_road) [m], model road-input order."""
    force: np.ndarray
    """Actuator force command (T, n_act) [N], zero where the log has none."""
    outputs: dict[str, np.ndarray] = field(default_factory=dict)
    """Measured outputs by name, each (T,) in SI units."""
    has_force: bool = False
    """Whether the CSV had force columns."""
    speed: float | None = None
    """Forward speed from the manifest [m/s], if given."""

    @property
    def dt(self) -> float:
        """Sample period [s] (mean step)."""
        return float((self.time[-1] - self.time[0]) / (self.time.size - 1))

    @property
    def n_samples(self) -> int:
        return int(self.time.size)

    @property
    def duration(self) -> float:
        """``time[-1] - time[0]`` [s]."""
        return float(self.time[-1] - self.time[0])

    @property
    def channels(self) -> tuple[str, ...]:
        """Names of the measured outputs, in CSV order."""
        return tuple(self.outputs)

    @property
    def name(self) -> str:
        return Path(self.path).stem


def _check_header(path: str, header: list[str], model: str) -> None:
    roads, forces, outputs = ROAD_COLUMNS[model], FORCE_COLUMNS[model], OUTPUT_COLUMNS[model]
    valid = ("time", *roads, *forces, *outputs)
    for i, name in enumerate(header):
        if not name:
            raise ValueError(f"{path}: header column {i + 1} has no name")
        if header.index(name) != i:
            raise ValueError(f"{path}: column {name!r} appears twice in the header")
        if name not in valid:
            raise ValueError(f"{path}: unknown column {name!r} for a {model} log; valid columns: "
                             f"{', '.join(valid)}")
    for name in ("time", *roads):
        if name not in header:
            raise ValueError(f"{path}: missing column {name!r} (a {model} log needs "
                             f"{', '.join(('time', *roads))})")
    present_forces = [f for f in forces if f in header]
    if present_forces and len(present_forces) != len(forces):
        raise ValueError(f"{path}: missing column {sorted(set(forces) - set(present_forces))[0]!r} "
                         f"(give all of {', '.join(forces)} or none)")
    if not any(o in header for o in outputs):
        raise ValueError(f"{path}: no measured output column; give at least one of {', '.join(outputs)}")


def _parse_rows(path: str, text: str, header_len: int) -> tuple[np.ndarray, list[int]]:
    """Numeric table (rows, columns) and the file line of each row; errors name column/row."""
    reader = csv.reader(io.StringIO(text))
    header = next(reader)
    rows, lines = [], []
    for cells in reader:
        if not any(c.strip() for c in cells):
            continue
        row = len(rows) + 1
        if len(cells) != header_len:
            raise ValueError(f"{path}: row {row} (line {reader.line_num}) has {len(cells)} fields, "
                             f"the header has {header_len}")
        values = []
        for name, cell in zip(header, cells):
            values.append(parse_number(cell, cell_location(path, name, row, reader.line_num)))
        rows.append(values)
        lines.append(reader.line_num)
    return np.array(rows, dtype=float).reshape(-1, header_len), lines


def _check_time(path: str, t: np.ndarray, lines: list[int]) -> None:
    if t.size < MIN_SAMPLES:
        raise ValueError(f"{path}: too few samples: {t.size} rows, need at least {MIN_SAMPLES}")
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise ValueError(f"{path}: column 'time', row {k + 1} (line {lines[k]}): time is not "
                         f"increasing ({float(t[k]):.6g} s after {float(t[k - 1]):.6g} s)")
    step = float(np.median(steps))
    off = np.abs(steps - step) > UNIFORM_TOLERANCE * step
    if off.any():
        k = int(np.flatnonzero(off)[0]) + 1
        raise ValueError(f"{path}: column 'time', row {k + 1} (line {lines[k]}): non-uniform "
                         f"sampling (step {steps[k - 1]:.6g} s, median {step:.6g} s); resample first")
    if step > MAX_STEP:
        raise ValueError(f"{path}: column 'time': sample period {step:.6g} s is longer than {MAX_STEP} s; "
                         f"is time given in ms? (declare \"time\": \"ms\" in 'channels')")
    if t[-1] - t[0] < MIN_DURATION:
        raise ValueError(f"{path}: too few samples: the log lasts {t[-1] - t[0]:.3g} s, "
                         f"need at least {MIN_DURATION} s")


def _check_magnitudes(path: str, data: dict[str, np.ndarray], lines: list[int], vehicle: Vehicle) -> None:
    """Reject columns whose size is implausible in SI (typically mm or mm/s^2 given as m, m/s^2)."""
    static = float(np.max(vehicle.build().static_tire_loads))

    def fail(name: str, values: np.ndarray, why: str) -> None:
        k = int(np.argmax(np.abs(values)))
        raise ValueError(f"{path}: column {name!r}, row {k + 1} (line {lines[k]}): {why}; "
                         f"wrong units? (declare the unit in the manifest's 'channels')")

    t = data["time"] - data["time"][0]
    for name, x in data.items():
        kind = quantity(name)
        if name.startswith("road"):
            dev = x - np.polyval(np.polyfit(t, x, 1), t)
            if np.max(np.abs(dev)) > MAX_ROAD_DEVIATION:
                fail(name, dev, f"road elevation {np.max(np.abs(dev)):.4g} m off its trend exceeds "
                     f"{MAX_ROAD_DEVIATION} m")
        elif name.startswith("susp_defl") and np.max(np.abs(x)) > MAX_DEFLECTION:
            fail(name, x, f"suspension deflection {np.max(np.abs(x)):.4g} m exceeds {MAX_DEFLECTION} m")
        elif name.startswith(("body_disp", "wheel_disp")):
            road = data.get("road", data.get("road_rear" if name.endswith("_rear") else "road_front"))
            rel = x - road
            if np.max(np.abs(rel)) > MAX_REL_DISPLACEMENT:
                fail(name, rel, f"displacement {np.max(np.abs(rel)):.4g} m from the road exceeds "
                     f"{MAX_REL_DISPLACEMENT} m")
        elif kind == "acceleration" and np.max(np.abs(x)) > MAX_ACCELERATION:
            fail(name, x, f"acceleration {np.max(np.abs(x)):.4g} m/s^2 exceeds {MAX_ACCELERATION} m/s^2")
        elif kind == "force":
            if np.max(np.abs(x)) > MAX_FORCE_RATIO * static:
                fail(name, x, f"force {np.max(np.abs(x)):.4g} N exceeds {MAX_FORCE_RATIO}x the static "
                     f"tyre load ({static:.4g} N)")
            if name.startswith("tire_force") and abs(float(np.mean(x))) > 0.5 * static:
                raise ValueError(f"{path}: column {name!r}: mean {np.mean(x):.4g} N is near the static "
                                 f"load ({static:.4g} N); tire_force is the dynamic load, subtract "
                                 f"the static load")


def read_log(csv_path: str | os.PathLike) -> MeasuredLog:
    """Read and validate one log and its manifest.

    Raises
    ------
    FileNotFoundError
        The CSV or its manifest does not exist.
    ValueError
        Unknown/missing/duplicate columns, a manifest that does not match the CSV, an
        unparsable, empty, NaN or infinite value, non-increasing or non-uniform time, too few
        samples, or a column whose magnitude suggests wrong units. The message names the file,
        the column and the row.
    """
    path = Path(csv_path)
    if not path.exists():
        raise FileNotFoundError(f"log not found: {path}")
    man_path = manifest_path(path)
    man = read_manifest(man_path)
    vehicle = vehicle_from_manifest(man, str(man_path), man_path.parent)
    speed = man.get("speed")
    if speed is not None and not (isinstance(speed, int | float) and speed >= 0):
        raise ValueError(f"{man_path}: 'speed' must be a non-negative number [m/s], got {speed!r}")
    text = path.read_text(encoding="utf-8-sig")
    first = next(csv.reader(io.StringIO(text)), None)
    if not first:
        raise ValueError(f"{path}: file is empty (expected a header row)")
    header = [h.strip() for h in first]
    _check_header(str(path), header, vehicle.model)
    factors = column_factors(str(path), man_path, header, man.get("channels"))
    table, lines = _parse_rows(str(path), text, len(header))
    data = {name: table[:, i] * factors[name] for i, name in enumerate(header)}
    _check_time(str(path), data["time"], lines)
    _check_magnitudes(str(path), data, lines, vehicle)
    model = vehicle.model
    forces = FORCE_COLUMNS[model]
    has_force = all(f in data for f in forces)
    n = table.shape[0]
    force = np.stack([data[f] for f in forces], axis=1) if has_force else np.zeros((n, len(forces)))
    return MeasuredLog(
        path=str(path), vehicle=vehicle, time=data["time"],
        road=np.stack([data[r] for r in ROAD_COLUMNS[model]], axis=1), force=force,
        outputs={name: data[name] for name in header if name in OUTPUT_COLUMNS[model]},
        has_force=has_force, speed=None if speed is None else float(speed),
    )


def write_log(csv_path: str | os.PathLike, time: np.ndarray, columns: dict[str, np.ndarray],
              manifest: dict[str, Any], digits: int = 9) -> Path:
    """Write a log CSV (columns in the given order after ``time``) and its manifest, atomically.

    ``manifest`` gets a ``channels`` entry with the SI unit of every column.
    """
    from .channels import SI_UNITS

    path = Path(csv_path)
    names = ["time", *columns]
    table = np.column_stack([np.asarray(time, float), *(np.asarray(columns[c], float) for c in columns)])
    buf = io.StringIO()
    buf.write(",".join(names) + "\n")
    np.savetxt(buf, table, delimiter=",", fmt=f"%.{digits}g")
    man = {**manifest, "channels": {name: SI_UNITS[quantity(name)] for name in names}}
    write_json_atomic(manifest_path(path), man)
    write_text_atomic(path, buf.getvalue())
    return path


def check_compatible(logs: list[MeasuredLog]) -> None:
    """All logs of one diagnosis must describe the same vehicle and measure the same channels."""
    ref = logs[0]
    for log in logs[1:]:
        if log.vehicle.model != ref.vehicle.model or log.vehicle.params != ref.vehicle.params:
            raise ValueError(f"{log.path}: the manifest's vehicle differs from that of {ref.path}; "
                             f"one diagnosis covers one vehicle")
        if log.vehicle.effects != ref.vehicle.effects:
            raise ValueError(f"{log.path}: known effects differ from those of {ref.path}")
        missing = sorted(set(ref.channels) - set(log.channels))
        extra = sorted(set(log.channels) - set(ref.channels))
        if missing or extra:
            what = f"missing column {missing[0]!r}" if missing else f"column {extra[0]!r} is not"
            raise ValueError(f"{log.path}: {what} measured in {ref.path}; every log of one diagnosis "
                             f"must measure the same outputs")
