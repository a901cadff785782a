"""Fixtures of the lbdem package tests: the package on sys.path, and two small runs of the built
lbdem binary (a coupled jet on the stored bed, a Poiseuille channel), each made once per session.

  python3 -m pytest tests/python --lbdem build/lbdem --mpirun cluster/mpirun.sh --work DIR
Without --lbdem the tests that need a run are skipped (the reader tests on tests/reference run).
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "io" / "python"))
REFERENCE = REPO / "tests" / "reference"


def pytest_addoption(parser):
    parser.addoption("--lbdem", default=None, help="the lbdem binary (tests that run it are skipped without)")
    parser.addoption("--mpirun", default=str(REPO / "cluster" / "mpirun.sh"))
    parser.addoption("--work", default=None, help="folder for the runs (default: a pytest temporary folder)")


@pytest.fixture(scope="session")
def work(request, tmp_path_factory):
    w = request.config.getoption("--work")
    if w is None:
        return tmp_path_factory.mktemp("lbdem_runs")
    shutil.rmtree(w, ignore_errors=True)
    os.makedirs(w)
    return Path(w)


def lbdem_run(request, work, name, args):
    binary = request.config.getoption("--lbdem")
    if not binary:
        pytest.skip("no --lbdem binary given: the tests on a fresh run are left out")
    out = work / name
    cmd = [request.config.getoption("--mpirun"), "-np", "2", binary] + args + ["--out", str(out), "--quiet"]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    assert p.returncode == 0, f"{' '.join(cmd)} exited {p.returncode}:\n{p.stdout[-2000:]}"
    return out


# the jet erosion scene on the stored bed: 0.06 s, bonds that break, a tracked grain, snapshots
# every 0.02 s and a checkpoint at the end (about 3 s at -np 2)
JET_STEPS = 1500  # 0.06 s at dt = 4e-5 s


@pytest.fixture(scope="session")
def jet_run(request, work):
    bed = REFERENCE / "jet_bed_small.h5"
    return lbdem_run(request, work, "jet", [
        str(REPO / "cases" / "jet_erosion_small.toml"), "--set", f'particles.file="{bed}"',
        "--set", "run.end_time=0.06", "--set", "output.snapshot_interval=0.02", "--set", "bonds.strength=0.5",
        "--set", "output.track=[3, 40]", "--set", "output.track_interval=0.002", "--set", "checkpoint.at_end=true"])


# the body-force Poiseuille channel (64 x 32 cells), 0.05 s with a checkpoint at the end
@pytest.fixture(scope="session")
def channel_run(request, work):
    return lbdem_run(request, work, "channel", [
        str(REPO / "cases" / "poiseuille.toml"), "--set", "run.end_time=0.05",
        "--set", "output.snapshot_interval=0.025", "--set", "checkpoint.at_end=true"])
