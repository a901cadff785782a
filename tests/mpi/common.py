"""Shared helpers for the Python-driven tests: run lbdem under mpirun, read snapshots."""
import glob
import os
import subprocess

import h5py
import numpy as np


def run(mpirun, lbdem, np_, args, timeout=600):
    cmd = [mpirun, "-np", str(np_), lbdem] + list(args)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def snapshots(folder):
    return sorted(glob.glob(os.path.join(folder, "snapshot_*.h5")))


def fields(path):
    with h5py.File(path, "r") as f:
        return {k: np.array(f["fields"][k]) for k in f["fields"].keys()}


def check(cond, msg, failures):
    print(("ok    " if cond else "FAIL  ") + msg)
    if not cond:
        failures.append(msg)
