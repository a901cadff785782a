"""Checkpoints (checkpoint_STEP.h5): the full state a run continues from (io/Checkpoint.cpp,
sim/Checkpoints.cpp).

Layout: ``/state`` attributes (step, time s, ranks, scene as JSON, nx, ny, dx m, dt s, substeps,
mass_initial kg/m, particles, bonds, bond_strength N, neighbour_builds, particle_mass kg/m, ...;
``format`` = "lbdem checkpoint 1" is written last, so a file without it is incomplete);
``/lattice/f0..f8`` the post-collision populations [ny][nx] in lattice units (D2Q9, rho0 = 1),
``/lattice/covered_mass``, ``refilled_mass`` (coupled scenes); ``/particles`` (SI, but
``map_*`` in lattice units), ``/pairs`` and ``/broken_bonds`` tables.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np

from .errors import PathLike, ReadError
from .hdf5 import open_h5, read_dataset, text
from .snapshot import Table, _table

FORMAT = "lbdem checkpoint 1"
# D2Q9 lattice velocities in the order of f0..f8 (lbm/Stencil.hpp)
CX = np.array([0, 1, 0, -1, 0, 1, -1, -1, 1])
CY = np.array([0, 0, 1, 0, -1, 1, 1, -1, -1])
_CHECKPOINT = re.compile(r"checkpoint_(\d+)\.h5$")


@dataclass
class Checkpoint:
    """A checkpoint. state: the /state attributes (str, int, float); scene: the resolved scene
    (flat keys, SI); populations: [9][ny][nx] in lattice units, or None (no fluid, or not read);
    lattice: the other /lattice planes (lattice units); particles, pairs, broken_bonds: tables."""

    path: Path
    state: Dict[str, Any]
    scene: Dict[str, Any]
    populations: Optional[np.ndarray] = None
    lattice: Dict[str, np.ndarray] = field(default_factory=dict)
    particles: Optional[Table] = None
    pairs: Optional[Table] = None
    broken_bonds: Optional[Table] = None

    @property
    def step(self) -> int:
        """The lattice step the run continues from."""
        return int(self.state["step"])

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return float(self.state["time"])

    @property
    def dx(self) -> float:
        """Lattice spacing (m)."""
        return float(self.state["dx"])

    @property
    def dt(self) -> float:
        """Lattice time step (s)."""
        return float(self.state["dt"])

    def fluid(self) -> Dict[str, np.ndarray]:
        """The fluid fields from the populations in SI units, as a snapshot has them:
        rho (kg/m^3), ux and uy (m/s; with the half body-force correction), pressure (Pa gauge),
        each [ny][nx]. Inside particles (coupled scenes) these are the populations' moments,
        not the particle velocity a snapshot paints there."""
        if self.populations is None:
            raise ReadError(self.path, "holds no populations (a scene without fluid, or read with lattice=False)")
        f = self.populations
        rho_ref = float(self.scene.get("fluid.density", 1000.0))
        c = self.dx / self.dt
        rho = f.sum(axis=0)
        force = self.scene.get("fluid.body_force", [0.0, 0.0]) or [0.0, 0.0]
        g = [float(a) * self.dt * self.dt / self.dx for a in force]  # acceleration in lattice units
        ux = np.tensordot(CX, f, axes=1) / rho - 0.5 * g[0]
        uy = np.tensordot(CY, f, axes=1) / rho - 0.5 * g[1]
        return {"rho": rho * rho_ref, "ux": ux * c, "uy": uy * c, "pressure": (rho - 1.0) / 3.0 * rho_ref * c * c}


def read_checkpoint(path: PathLike, lattice: bool = True) -> Checkpoint:
    """Reads a checkpoint_STEP.h5. A file without the format tag (unfinished, or not a
    checkpoint), with a missing population or of the wrong shape is a ReadError. lattice=False
    skips the populations (quick for the particles and the state)."""
    p = Path(path)
    with open_h5(p) as f:
        if "state" not in f or f["state"].attrs.get("format") is None:
            raise ReadError(p, f"not a complete lbdem checkpoint (no /state format tag '{FORMAT}')")
        state = {k: text(v) for k, v in f["state"].attrs.items()}
        if state["format"] != FORMAT:
            raise ReadError(p, f"format '{state['format']}', this reader knows '{FORMAT}'")
        for k in ("step", "time", "dx", "dt", "nx", "ny", "scene"):
            if k not in state:
                raise ReadError(p, f"/state attribute {k} is missing (not a complete lbdem checkpoint)")
        try:
            scene = json.loads(state["scene"])
        except json.JSONDecodeError as e:
            raise ReadError(p, f"/state attribute scene is not JSON: {e}") from None
        ck = Checkpoint(p, state, scene)
        if lattice and state.get("has_fluid", 1):
            shape = (int(state["ny"]), int(state["nx"]))
            planes = []
            for i in range(9):
                a = read_dataset(f, f"lattice/f{i}")
                if a.shape != shape:
                    raise ReadError(p, f"/lattice/f{i} has shape {a.shape}, /state says {shape}")
                planes.append(a)
            ck.populations = np.stack(planes)
            for name in f["lattice"]:
                if not re.fullmatch(r"f\d", name):
                    ck.lattice[name] = read_dataset(f, "lattice/" + name)
        ck.particles = _table(f, "particles", p)
        ck.pairs = _table(f, "pairs", p)
        ck.broken_bonds = _table(f, "broken_bonds", p)
    return ck


def checkpoints(run: PathLike) -> List[Path]:
    """The checkpoint_STEP.h5 files of a run folder in step order (the newest last; no .tmp files)."""
    folder = Path(run)
    if not folder.is_dir():
        raise ReadError(folder, "no such run folder" if not folder.exists() else "is not a folder")
    found = [(int(m.group(1)), f) for f in folder.iterdir() if (m := _CHECKPOINT.match(f.name))]
    return [f for _, f in sorted(found)]
