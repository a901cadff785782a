"""Readers for the outputs of lbdem, the coupled lattice-Boltzmann / DEM solver.

Every reader returns numpy arrays in SI units (as lbdem writes them) and raises
``lbdem.ReadError`` ("<file>: <what is wrong>") for a missing, truncated or foreign file.

    import lbdem
    snap = lbdem.read_snapshot(lbdem.snapshots("runs/jet_erosion_small")[-1])
    snap.fields["ux"]          # m/s, [ny][nx]; snap.x, snap.y: cell centres (m)
    snap.particles["x"]        # m, one row per grain by id; snap.bonds["intact"]
    s = lbdem.read_series("runs/jet_erosion_small")   # s["time"] (s), s["eroded_mass_fraction"]
    rec = lbdem.read_run("runs/jet_erosion_small")    # run.json: rec["scene"]["domain.dx"] (m)

Command lines: ``python3 -m lbdem.plot``, ``python3 -m lbdem.sweep_table``,
``python3 -m lbdem.validation_report`` (also io/plot.py, io/sweep_table.py,
io/validation_report.py), each with --help.
"""
from .checkpoint import Checkpoint, checkpoints, read_checkpoint
from .errors import ReadError
from .hdf5 import datasets, readable, step_of
from .run import read_run
from .series import read_series, read_track
from .series import units as series_units
from .snapshot import Snapshot, Table, read_bonds, read_particles, read_snapshot, snapshots
from .xdmf import DataItem, Grid, read_xdmf

__all__ = [
    "Checkpoint", "DataItem", "Grid", "ReadError", "Snapshot", "Table", "checkpoints", "datasets",
    "read_bonds", "read_checkpoint", "read_particles", "read_run", "read_series", "read_snapshot",
    "read_track", "read_xdmf", "readable", "series_units", "snapshots", "step_of",
]
__version__ = "0.1.0"
