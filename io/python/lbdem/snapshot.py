"""Snapshots (snapshot_STEP.h5), beds (bed.h5) and the particle and bond tables they hold.

A snapshot holds, as lbdem's io/Snapshot.cpp writes it: root attributes ``time`` (s), ``step``,
``dx`` (m), ``dt`` (s), ``lbdem_version``; ``/fields/{rho, ux, uy, pressure}`` of shape [ny][nx]
(kg/m^3, m/s, m/s, Pa gauge; cell centres at ((i + 1/2) dx, (j + 1/2) dx)); with particles
``/particles/{id, x, y, r, vx, vy, omega, fx, fy, torque, eroded, rank, kind[, hfx, hfy]}`` sorted
by id (m, m/s, rad/s, N/m, N m/m) and ``/bonds/{i, j, nodes, intact, normal_force, shear_force}``
(N/m). Everything is SI already: the readers convert nothing, they check and name what is wrong.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterable, List, Optional

import h5py
import numpy as np

from .errors import PathLike, ReadError
from .hdf5 import open_h5, read_dataset, text

_SNAPSHOT = re.compile(r"snapshot_(\d+)(_unstable)?\.h5$")


class Table(dict):  # type: ignore[type-arg]
    """One table of an lbdem file (``/particles``, ``/bonds``, a checkpoint's ``/pairs``...):
    column name -> numpy array with one row per grain (or bond, pair), in the file's row order
    (by id for particles). ``units`` maps a column to the unit string the file records ("" for
    counts, ids and flags); ``rows`` is the number of rows; ``group`` and ``path`` say where the
    table came from."""

    def __init__(self, group: str, columns: Dict[str, np.ndarray], units: Dict[str, str], path: Path) -> None:
        super().__init__(columns)
        self.group = group
        self.units = units
        self.path = path

    @property
    def rows(self) -> int:
        """Number of rows (grains, bonds, pairs)."""
        return len(next(iter(self.values()))) if self else 0

    def __repr__(self) -> str:
        return f"Table(/{self.group}: {self.rows} rows, columns {list(self)})"


def _table(f: h5py.File, group: str, path: Path) -> Optional[Table]:
    """The table ``/group`` of an open file, None if the file has none; every column must have the
    row count of the group's ``count`` attribute (or of the first column)."""
    if group not in f:
        return None
    g = f[group]
    if not isinstance(g, h5py.Group):
        raise ReadError(path, f"/{group} is not a group")
    columns: Dict[str, np.ndarray] = {}
    units: Dict[str, str] = {}
    count = g.attrs.get("count")
    for name in g:
        a = read_dataset(f, f"{group}/{name}")
        rows = int(count) if count is not None else (len(a) if a.ndim else 0)
        if a.ndim == 0 or len(a) != rows:
            raise ReadError(path, f"/{group}/{name} has {a.shape[0] if a.ndim else 0} rows, "
                                  f"/{group} says {rows} (truncated or not an lbdem table)")
        columns[name] = a
        units[name] = str(text(g[name].attrs.get("units", "")))
    return Table(group, columns, units, path)


@dataclass
class Snapshot:
    """One snapshot (or bed) of an lbdem run, in SI units.

    time: s; step: lattice step; dx: lattice spacing (m); dt: lattice time step (s) (None in a bed);
    fields: name -> array [ny][nx] (rho kg/m^3, ux and uy m/s, pressure Pa gauge; only the fields
    asked for); units: the unit each field records; particles, bonds: their tables or None.
    """

    path: Path
    time: float
    step: int
    dx: Optional[float]
    dt: Optional[float]
    fields: Dict[str, np.ndarray] = field(default_factory=dict)
    units: Dict[str, str] = field(default_factory=dict)
    particles: Optional[Table] = None
    bonds: Optional[Table] = None
    version: Optional[str] = None

    @property
    def shape(self) -> tuple:
        """(ny, nx) of the fields read, () without fields."""
        return next(iter(self.fields.values())).shape if self.fields else ()

    @property
    def x(self) -> np.ndarray:
        """Cell-centre x coordinates (m), one per column of the fields: (i + 1/2) dx."""
        return (np.arange(self.shape[1]) + 0.5) * self._dx()

    @property
    def y(self) -> np.ndarray:
        """Cell-centre y coordinates (m), one per row of the fields: (j + 1/2) dx."""
        return (np.arange(self.shape[0]) + 0.5) * self._dx()

    def speed(self) -> np.ndarray:
        """|u| = hypot(ux, uy) (m/s), [ny][nx]."""
        return np.hypot(self.fields["ux"], self.fields["uy"])

    def _dx(self) -> float:
        if self.dx is None or not self.shape:
            raise ReadError(self.path, "has no fields with a lattice spacing")
        return self.dx


def read_snapshot(path: PathLike, fields: Optional[Iterable[str]] = None, tables: bool = True) -> Snapshot:
    """Reads a snapshot_STEP.h5 (or a bed.h5) of lbdem.

    fields: the names of the fields to read (None: every field in the file; () none, which is
    quick for the time, the step or the tables alone); a name the file lacks is a ReadError that
    lists those it has. tables: also read /particles and /bonds.
    """
    p = Path(path)
    with open_h5(p) as f:
        missing = [k for k in ("time", "step") if k not in f.attrs]
        if missing:
            raise ReadError(p, f"has no {' and no '.join(missing)} attribute: not an lbdem snapshot or bed")
        g = f["fields"] if "fields" in f else None
        dx = f.attrs.get("dx", g.attrs.get("dx") if g is not None else None)
        dt = f.attrs.get("dt", g.attrs.get("dt") if g is not None else None)
        snap = Snapshot(p, float(f.attrs["time"]), int(f.attrs["step"]), None if dx is None else float(dx),
                        None if dt is None else float(dt),
                        version=str(text(f.attrs["lbdem_version"])) if "lbdem_version" in f.attrs else None)
        have = list(g.keys()) if g is not None else []
        for name in have if fields is None else fields:
            if name not in have:
                raise ReadError(p, f"has no field '{name}' (it has: {', '.join(have) or 'no fields'})")
            a = read_dataset(f, "fields/" + name)
            if a.ndim != 2:
                raise ReadError(p, f"/fields/{name} has shape {a.shape}, not [ny][nx]")
            snap.fields[name] = a
            snap.units[name] = str(text(g[name].attrs.get("units", "")))  # type: ignore[union-attr]
        if tables:
            snap.particles = _table(f, "particles", p)
            snap.bonds = _table(f, "bonds", p)
    return snap


def read_particles(path: PathLike) -> Table:
    """The /particles table of a snapshot, bed or checkpoint (SI: m, m/s, rad/s, N/m, N m/m; a
    checkpoint's map_* columns are in lattice units); a file without one is a ReadError."""
    p = Path(path)
    with open_h5(p) as f:
        t = _table(f, "particles", p)
    if t is None:
        raise ReadError(p, "has no /particles group (not an lbdem bed, snapshot or checkpoint with grains)")
    return t


def read_bonds(path: PathLike) -> Optional[Table]:
    """The /bonds table of a snapshot (i, j: particle ids; nodes: [i, j] rows; intact: 1 or 0;
    normal_force, shear_force: N/m, at rupture for broken bonds), None if it has no bonds."""
    p = Path(path)
    with open_h5(p) as f:
        return _table(f, "bonds", p)


def snapshots(run: PathLike, unstable: bool = False) -> List[Path]:
    """The snapshot_STEP.h5 files of a run folder in step order (no .tmp files; the watchdog's
    snapshot_STEP_unstable.h5 only with unstable=True, after the others)."""
    folder = Path(run)
    if not folder.is_dir():
        raise ReadError(folder, "no such run folder" if not folder.exists() else "is not a folder")
    found = []
    for f in folder.iterdir():
        m = _SNAPSHOT.match(f.name)
        if m and (unstable or not m.group(2)):
            found.append((bool(m.group(2)), int(m.group(1)), f))
    return [f for _, _, f in sorted(found)]
