"""series.csv and track.csv: one row per output time, one column per quantity (SI units).

The columns (sim/SeriesColumns.hpp): ``time`` (s), ``step``; with a fluid ``mass`` (kg/m),
``mass_drift`` (relative), ``max_speed`` (m/s), ``max_mach``; fluid and particles
``covered_mass``, ``refilled_mass`` (kg/m), ``mass_balance_drift``; particles
``kinetic_energy`` (J/m), ``intact_bonds``, ``broken_bonds``, ``eroded_count``,
``eroded_mass_fraction``, ``max_overlap`` (of the smaller radius), ``neighbour_builds``; and per
tracked grain ``p<id>_x, _y`` (m), ``_vx, _vy`` (m/s), ``_omega`` (rad/s), ``_fx, _fy`` (N/m),
``_torque`` (N m/m), ``_fluid_fx, _fluid_fy`` (N/m), ``_fluid_torque`` (N m/m).
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, Iterable

import numpy as np

from .errors import PathLike, ReadError

UNITS: Dict[str, str] = {
    "time": "s", "step": "", "mass": "kg/m", "mass_drift": "", "max_speed": "m/s", "max_mach": "",
    "covered_mass": "kg/m", "refilled_mass": "kg/m", "mass_balance_drift": "", "kinetic_energy": "J/m",
    "intact_bonds": "", "broken_bonds": "", "eroded_count": "", "eroded_mass_fraction": "",
    "max_overlap": "of the smaller radius", "neighbour_builds": "",
}
_TRACKED: Dict[str, str] = {
    "x": "m", "y": "m", "vx": "m/s", "vy": "m/s", "omega": "rad/s", "fx": "N/m", "fy": "N/m",
    "torque": "N m/m", "fluid_fx": "N/m", "fluid_fy": "N/m", "fluid_torque": "N m/m",
}


def units(columns: Iterable[str]) -> Dict[str, str]:
    """The unit of each series column ("" for counts and ratios; "?" for a column lbdem does not write)."""
    out = {}
    for c in columns:
        if c in UNITS:
            out[c] = UNITS[c]
        elif c.startswith("p") and "_" in c and c[1:c.index("_")].isdigit():
            out[c] = _TRACKED.get(c[c.index("_") + 1:], "?")
        else:
            out[c] = "?"
    return out


def _resolve(path: PathLike, name: str) -> Path:
    p = Path(path)
    if p.is_dir():
        f = p / name
        part = p / (name + ".part")
        return part if not f.exists() and part.exists() else f
    return p


def read_series(path: PathLike) -> np.ndarray:
    """Reads series.csv (a file, or a run folder: its series.csv, or series.csv.part while the run
    is going) into a numpy structured array, one float64 field per column: ``s["time"]`` (s),
    ``s["eroded_mass_fraction"]``, ``s[-1]["broken_bonds"]``, ``s.dtype.names`` (the columns in
    file order); units in ``lbdem.series.units(s.dtype.names)``. Always one-dimensional, also for
    one row. The torn last line of a .part file is left out; any other bad line is a ReadError
    naming the line and the column."""
    p = _resolve(path, "series.csv")
    if not p.exists():
        raise ReadError(p, "no such file")
    if p.is_dir():
        raise ReadError(p, "is a folder, not a series")
    try:
        lines = p.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise ReadError(p, f"does not read as text: {e}") from None
    if not lines or not lines[0].strip():
        raise ReadError(p, "is empty: no header line")
    header = lines[0].split(",")
    if header[:2] != ["time", "step"]:
        raise ReadError(p, f"header starts '{','.join(header[:2])}', not 'time,step': not an lbdem series")
    if len(set(header)) != len(header):
        raise ReadError(p, "the header names a column twice")
    rows = []
    for n, line in enumerate(lines[1:], start=2):
        values = line.split(",")
        if len(values) != len(header):
            if n == len(lines) and p.name.endswith(".part"):
                break  # the row being written when the file was read
            raise ReadError(p, f"line {n} has {len(values)} values for {len(header)} columns")
        try:
            rows.append([float(v) for v in values])
        except ValueError:
            k = next(k for k, v in enumerate(values) if not _number(v))
            raise ReadError(p, f"line {n}, column '{header[k]}': '{values[k]}' is not a number") from None
    table = np.array(rows, dtype=np.float64).reshape(len(rows), len(header))
    out = np.empty(len(rows), dtype=[(c, np.float64) for c in header])
    for k, c in enumerate(header):
        out[c] = table[:, k]
    return out


def read_track(path: PathLike) -> np.ndarray:
    """Reads track.csv (a file, or a run folder: its track.csv) like read_series: ``time``, ``step``
    and the tracked grains' ``p<id>_...`` columns at the cadence of ``output.track_interval``."""
    return read_series(_resolve(path, "track.csv"))


def _number(v: str) -> bool:
    try:
        float(v)
        return True
    except ValueError:
        return False
