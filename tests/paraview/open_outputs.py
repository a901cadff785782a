#!/usr/bin/python3
"""ParaView opens every output of a coupled run without a message (issue 20): a short small-jet
run with bonds on the stored bed, then Debian's pvpython (python3-paraview) loads series.xmf (the
fluid), particles.xmf, bonds.xmf and one snapshot_STEP.xmf and reports, for each, its time values,
point and cell counts and the arrays with their components. Asserted: the times are the snapshots'
times; the fluid has rho, ux, uy (one component) on every cell; the grains have r and the
three-component vectors velocity, force and fluid_force, equal to their x and y columns; the bonds
are lines with their forces and state; and the reader printed no error, warning or HDF5 message.
Skipped (exit 77) when pvpython is not installed."""
import argparse
import json
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "mpi"))
from common import run  # noqa: E402
from lbdem import read_snapshot, snapshots  # noqa: E402

CHECK = r'''
import json, sys
from paraview.simple import XDMFReader, UpdatePipeline, servermanager
from vtk.util.numpy_support import vtk_to_numpy
out = {}
for f in sys.argv[1:]:
    r = XDMFReader(FileNames=[f])
    t = r.TimestepValues
    times = list(t) if hasattr(t, "__len__") else [t]
    UpdatePipeline(time=times[-1], proxy=r)
    d = servermanager.Fetch(r)
    ds = d.GetBlock(0) if d.IsA("vtkMultiBlockDataSet") else d
    arrays = {}
    for where, attr in (("point", ds.GetPointData()), ("cell", ds.GetCellData())):
        for k in range(attr.GetNumberOfArrays()):
            a = attr.GetArray(k)
            v = vtk_to_numpy(a).reshape(-1, a.GetNumberOfComponents())
            arrays[a.GetName()] = {"where": where, "components": a.GetNumberOfComponents(),
                                   "tuples": a.GetNumberOfTuples(), "values": v.tolist() if v.size < 20000 else None}
    out[f] = {"times": times, "points": ds.GetNumberOfPoints(), "cells": ds.GetNumberOfCells(),
              "cell_type": ds.GetCellType(0) if ds.GetNumberOfCells() else -1, "arrays": arrays}
print("RESULT " + json.dumps(out))
'''


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lbdem", required=True)
    ap.add_argument("--mpirun", required=True)
    ap.add_argument("--cases", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    pvpython = shutil.which("pvpython")
    if not pvpython:
        print("skip: pvpython not found (apt-get install python3-paraview; .ci/run installs it)")
        return 77
    probe = subprocess.run([pvpython, "-c", "import paraview.simple"], capture_output=True, text=True, timeout=300)
    if probe.returncode != 0:
        print("skip: pvpython does not start (its installation is incomplete): " + (probe.stdout + probe.stderr)[-300:])
        return 77
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    bed = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "reference", "jet_bed_small.h5"))
    out = os.path.join(a.work, "jet")
    code, so, se = run(a.mpirun, a.lbdem, 2, [os.path.join(a.cases, "jet_erosion_small.toml"), "--out", out, "--quiet",
                                             "--set", f'particles.file="{bed}"', "--set", "run.end_time=0.1",
                                             "--set", "output.snapshot_interval=0.05", "--set", "bonds.strength=1.0"])
    if code != 0:
        print("FAIL  the run failed:\n" + so + se)
        return 1
    snaps = snapshots(out)
    last = read_snapshot(snaps[-1])
    files = ["series.xmf", "particles.xmf", "bonds.xmf", os.path.basename(snaps[1]).replace(".h5", ".xmf")]
    script = os.path.join(a.work, "check.py")
    open(script, "w").write(CHECK)
    p = subprocess.run([pvpython, script] + files, cwd=out, capture_output=True, text=True, timeout=600)
    text = p.stdout + p.stderr
    fails = []

    def check(cond, msg):
        print(("ok    " if cond else "FAIL  ") + msg)
        if not cond:
            fails.append(msg)

    res = None
    for line in p.stdout.splitlines():
        if line.startswith("RESULT "):
            res = json.loads(line[len("RESULT "):])
    check(p.returncode == 0 and res is not None, f"pvpython loaded the four files (exit {p.returncode})")
    noise = [ln for ln in text.splitlines() if not ln.startswith("RESULT ") and ln.strip()]
    bad = [ln for ln in noise if any(w in ln for w in ("HDF5-DIAG", "Error", "ERROR", "Warning", "WARNING", "error"))]
    check(not bad, "the reader printed no error, warning or HDF5 message" + (": " + " | ".join(bad[:3]) if bad else ""))
    if res is None:
        print(text[-2000:])
        return 1
    times = [read_snapshot(s, fields=(), tables=False).time for s in snaps]
    ny, nx = last.fields["rho"].shape
    fluid = res["series.xmf"]
    check(len(fluid["times"]) == len(times) and all(abs(x - y) < 1e-9 for x, y in zip(fluid["times"], times)),
          f"series.xmf has the snapshots' times ({fluid['times']})")
    check(fluid["points"] == nx * ny, f"the fluid grid has {nx} x {ny} points")
    for f in ("rho", "ux", "uy"):
        arr = fluid["arrays"].get(f, {})
        check(arr.get("components") == 1 and arr.get("tuples") == nx * ny, f"the fluid has {f}, one value a cell")
    grains = res["particles.xmf"]
    n = len(last.particles["x"])
    check(grains["points"] == n and len(grains["times"]) == len(times), f"particles.xmf: {n} grains at every time")
    ids = [row[0] for row in grains["arrays"]["id"]["values"]]
    check(grains["cells"] == n and grains["cell_type"] in (1, 2) and ids == sorted(ids),
          "the grains are one vertex each, in the table's row order (their topology names no id)")
    check(grains["arrays"].get("r", {}).get("components") == 1, "the grains have r (for the Glyph filter)")
    for vec, cx, cy in (("velocity", "vx", "vy"), ("force", "fx", "fy"), ("fluid_force", "hfx", "hfy")):
        v = grains["arrays"].get(vec, {})
        ok = v.get("components") == 3 and v.get("values") is not None
        if ok:
            xs = [row[0] for row in grains["arrays"][cx]["values"]]
            ys = [row[0] for row in grains["arrays"][cy]["values"]]
            ok = all(row[0] == x and row[1] == y and row[2] == 0.0 for row, x, y in zip(v["values"], xs, ys))
        check(ok, f"the grains' {vec} is a three-component vector equal to ({cx}, {cy}, 0)")
    bonds = res["bonds.xmf"]
    nb = len(last.bonds["i"]) if last.bonds is not None else 0
    check(nb > 0 and bonds["cells"] == nb and bonds["cell_type"] in (3, 4), f"bonds.xmf: {nb} bonds as lines")
    for f in ("normal_force", "shear_force", "intact"):
        check(bonds["arrays"].get(f, {}).get("where") == "cell", f"the bonds carry {f}")
    one = res[files[3]]
    check(one["points"] == nx * ny and len(one["times"]) == 1, f"{files[3]} opens alone")
    print(f"paraview: {'all checks hold' if not fails else str(len(fails)) + ' failures'}")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
