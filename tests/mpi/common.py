"""Shared helpers for the Python-driven tests: run lbdem under mpirun, read snapshots."""
import glob
import hashlib
import os
import subprocess

import h5py
import numpy as np


def run(mpirun, lbdem, np_, args, timeout=600):
    cmd = [mpirun, "-np", str(np_), lbdem] + list(args)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


# Two grains of 1.5 mm radius resting apart in a 2 cm box: the smallest particle scene.
TWO_GRAINS = """[domain]
length = 0.02
height = 0.02
dx = 5.0e-4
[particles]
density = 2230.0
source = "grains"
[[particles.grain]]
x = 0.005
y = 0.005
r = 0.0015
[[particles.grain]]
x = 0.012
y = 0.005
r = 0.0015
[run]
steps = 10
"""


def readable(path):
    """Does every dataset of an HDF5 file read?"""
    try:
        with h5py.File(path, "r") as f:
            f.visititems(lambda n, o: o[()] if isinstance(o, h5py.Dataset) else None)
        return True
    except Exception:  # noqa: BLE001
        return False


def snapshots(folder):
    return sorted(glob.glob(os.path.join(folder, "snapshot_*.h5")))


def fields(path):
    with h5py.File(path, "r") as f:
        return {k: np.array(f["fields"][k]) for k in f["fields"].keys()}


def check(cond, msg, failures):
    print(("ok    " if cond else "FAIL  ") + msg)
    if not cond:
        failures.append(msg)


def datasets(path, groups=("fields", "particles", "bonds")):
    """Every dataset of the given groups of an lbdem HDF5 file, as {"group/name": array}."""
    out = {}
    with h5py.File(path, "r") as f:
        for g in groups:
            if g in f:
                for k in f[g].keys():
                    out[g + "/" + k] = np.array(f[g][k])
    return out


def write_validation_csv(path, case, rows, bound, order, ranks=2):
    """One table of docs/validation.md: rows of (resolution, error, wall seconds, MLUPS)."""
    import csv
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case", "resolution", "l2_error", "wall_seconds", "mlups", "ranks", "bound", "order"])
        for n, e, t, m in rows:
            w.writerow([case, n, e, t, m, ranks, bound, order])


def tree(folder, skip=()):
    """{relative path: sha256} of every file under folder, {relative path/: "folder"} of every
    folder and {relative path: "link -> target"} of every symbolic link (not followed), leaving out
    the paths in skip (and what is under them)."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in list(dirs) + list(files):
            p = os.path.join(root, name)
            if p not in skip and os.path.islink(p):
                out[os.path.relpath(p, folder)] = "link -> " + os.readlink(p)
        dirs[:] = sorted(d for d in dirs if os.path.join(root, d) not in skip and not os.path.islink(os.path.join(root, d)))
        for d in dirs:
            out[os.path.relpath(os.path.join(root, d), folder) + "/"] = "folder"
        for f in sorted(files):
            p = os.path.join(root, f)
            if p not in skip and not os.path.islink(p):
                out[os.path.relpath(p, folder)] = hashlib.sha256(open(p, "rb").read()).hexdigest()
    return out


def changes(before, after):
    """The paths created, removed or changed between two tree() results."""
    return sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
