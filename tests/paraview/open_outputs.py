#!/usr/bin/python3
"""ParaView opens every output of a coupled run without a message (issue 20): a short small-jet
run with bonds on the stored bed (checkpoints every 1250 steps), then Debian's pvpython
(python3-paraview) loads series.xmf (the fluid), particles.xmf, bonds.xmf and one
snapshot_STEP.xmf and reports, for each, its time values, point and cell counts, the grid's
placement and the arrays with their components. Asserted: the times are the snapshots' times; the
fluid is an image of nx x ny points in the x-y plane at the cell centres with rho, ux, uy (one
component, the HDF5 values) and velocity, a three-component vector equal to (ux, uy, 0) that a
StreamTracer seeded at the nozzle follows down the box; the
grains have r and the three-component vectors velocity, force and fluid_force, equal to their x
and y columns; the bonds are lines with their forces and state; no XDMF file names a checkpoint
(series.xmf lists the snapshots only) and a checkpoint says what it is (its "content" attribute);
and the reader printed no error, warning or HDF5 message. Then io/render_jet.py renders the last
snapshot (|u| and the grains coloured by eroded) on a virtual X screen (Xvfb): the PNG has the requested size,
many colours, the fluid's map and the grains' colour. Skipped (exit 77) when pvpython is not
installed; the rendering alone is skipped (exit 77 after the other checks) without an X display or Xvfb
(apt-get install xvfb)."""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "mpi"))
from common import arguments, run  # noqa: E402
from xdisplay import virtual_display  # noqa: E402
from lbdem import read_snapshot, read_xdmf, snapshots  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
RENDER = os.path.join(HERE, "..", "..", "io", "render_jet.py")
SIZE = (800, 506)  # the rendered PNG (pixels)

CHECK = r'''
import json, sys
import numpy as np
from paraview.simple import XDMFReader, UpdatePipeline, servermanager
from vtk.util.numpy_support import vtk_to_numpy
truth = dict(np.load(sys.argv[1]))  # the last snapshot's fields as stored, [ny][nx]
out = {}
for f in sys.argv[2:]:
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
            if f == "series.xmf" and a.GetName() in truth:  # read at the last time: the stored values
                arrays[a.GetName()]["stored"] = bool(np.array_equal(v[:, 0], truth[a.GetName()].ravel()))
            if f == "series.xmf" and a.GetName() == "velocity" and v.shape[1] == 3:
                arrays["velocity"]["stored"] = bool(np.array_equal(v[:, 0], truth["ux"].ravel()) and
                                                    np.array_equal(v[:, 1], truth["uy"].ravel()) and
                                                    not v[:, 2].any())
    image = {}
    if ds.IsA("vtkImageData"):
        image = {"dims": list(ds.GetDimensions()), "origin": list(ds.GetOrigin()), "spacing": list(ds.GetSpacing())}
    out[f] = {"times": times, "points": ds.GetNumberOfPoints(), "cells": ds.GetNumberOfCells(),
              "cell_type": ds.GetCellType(0) if ds.GetNumberOfCells() else -1, "arrays": arrays,
              "class": ds.GetClassName(), "image": image}
# a StreamTracer takes the fluid's velocity as it is: seeds across the nozzle, at the last time
from paraview.simple import StreamTracer
r = XDMFReader(FileNames=["series.xmf"])
t = r.TimestepValues[-1]
UpdatePipeline(time=t, proxy=r)
x0, x1, y0, y1, _, _ = r.GetDataInformation().GetBounds()
st = StreamTracer(Input=r, SeedType="Line")
st.Vectors = ["POINTS", "velocity"]
st.SeedType.Point1 = [0.5 * (x0 + x1) - 0.002, y1 - 0.001, 0.0]
st.SeedType.Point2 = [0.5 * (x0 + x1) + 0.002, y1 - 0.001, 0.0]
st.SeedType.Resolution = 10
st.MaximumStreamlineLength = 2 * (y1 - y0)
UpdatePipeline(time=t, proxy=st)
d = servermanager.Fetch(st)
out["stream"] = {"lines": d.GetNumberOfCells(), "bounds": list(d.GetBounds()), "top": y1}
print("RESULT " + json.dumps(out))
'''


def main():
    a = arguments("cases")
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
                                             "--set", "output.snapshot_interval=0.05", "--set", "bonds.strength=1.0",
                                             "--set", "checkpoint.every_steps=1250"])
    if code != 0:
        print("FAIL  the run failed:\n" + so + se)
        return 1
    snaps = snapshots(out)
    last = read_snapshot(snaps[-1])
    files = ["series.xmf", "particles.xmf", "bonds.xmf", os.path.basename(snaps[1]).replace(".h5", ".xmf")]
    script = os.path.join(a.work, "check.py")
    open(script, "w").write(CHECK)
    truth = os.path.join(a.work, "truth.npz")
    np.savez(truth, **{k: last.fields[k] for k in ("rho", "ux", "uy")})
    p = subprocess.run([pvpython, script, truth] + files, cwd=out, capture_output=True, text=True, timeout=600)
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
    dx = last.dx
    fluid = res["series.xmf"]
    check(len(fluid["times"]) == len(times) and all(abs(x - y) < 1e-9 for x, y in zip(fluid["times"], times)),
          f"series.xmf has the snapshots' times ({fluid['times']})")
    check(fluid["points"] == nx * ny, f"the fluid grid has {nx} x {ny} points")
    img = fluid["image"]
    check(img.get("dims") == [nx, ny, 1] and np.allclose(img.get("origin", []), [dx / 2, dx / 2, 0], rtol=1e-12)
          and np.allclose(img.get("spacing", [0, 0])[:2], [dx, dx], rtol=1e-12),
          f"the fluid is an image in the x-y plane with the grains, at the cell centres ({img})")
    for f in ("rho", "ux", "uy"):
        arr = fluid["arrays"].get(f, {})
        check(arr.get("components") == 1 and arr.get("tuples") == nx * ny and arr.get("stored") is True,
              f"the fluid has {f}, one value a cell, the stored values")
    v = fluid["arrays"].get("velocity", {})
    check(v.get("components") == 3 and v.get("tuples") == nx * ny and v.get("stored") is True,
          "the fluid's velocity is a three-component vector equal to (ux, uy, 0) (Glyph, StreamTracer)")
    st = res.get("stream", {})
    check(st.get("lines", 0) > 0 and st["bounds"][2] < st["top"] - 0.02,
          f"a StreamTracer on velocity from the nozzle draws {st.get('lines', 0)} lines down to y = "
          f"{st.get('bounds', [0, 0, 0])[2] * 1000:.1f} mm (no Calculator)")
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
    check(one["points"] == nx * ny and len(one["times"]) == 1 and one["arrays"].get("velocity", {}).get("components") == 3,
          f"{files[3]} opens alone, with the velocity vector")

    # checkpoints: on disk, named by no XDMF file, and saying what they are
    cps = sorted(f for f in os.listdir(out) if f.startswith("checkpoint_") and f.endswith(".h5"))
    xmfs = sorted(f for f in os.listdir(out) if f.endswith(".xmf"))
    claimed = [f for f in xmfs if "checkpoint" in open(os.path.join(out, f)).read()]
    check(len(cps) == 2 and not claimed, f"{len(cps)} checkpoints, named in none of the {len(xmfs)} XDMF files"
          + (": " + ", ".join(claimed) if claimed else ""))
    listed = sorted({os.path.basename(i.file) for g in read_xdmf(os.path.join(out, "series.xmf")) for i in g.items})
    check(listed == sorted(os.path.basename(s) for s in snaps), f"series.xmf lists the {len(snaps)} snapshots only")
    with h5py.File(os.path.join(out, cps[-1]), "r") as h:
        content = h.attrs.get("content", b"")
    content = content.decode() if isinstance(content, bytes) else str(content)
    check(content.startswith("lbdem checkpoint:") and "--restart" in content and "series.xmf" in content,
          f"a checkpoint says what it is: '{content[:60]}...'")

    # one PNG of the jet, rendered by io/render_jet.py as the figure in docs/figures is
    rendered = render(pvpython, out, os.path.join(a.work, "jet.png"), check)
    print(f"paraview: {'all checks hold' if not fails else str(len(fails)) + ' failures'}"
          + ("" if rendered else " (rendering skipped)"))
    if fails:
        return 1
    return 0 if rendered else 77


def render(pvpython, run_dir, png, check):
    """Renders run_dir's last snapshot to png with io/render_jet.py and checks the picture; False
    when there is no X display to render on (no DISPLAY, no Xvfb)."""
    env, server = virtual_display(os.path.dirname(png), check)
    if env is None:
        return server is not None  # False: nothing to render on; True: Xvfb failed (checked)
    try:
        p = subprocess.run([pvpython, RENDER, run_dir, png, "--size", str(SIZE[0]), str(SIZE[1])], env=env,
                           capture_output=True, text=True, timeout=600)
    finally:
        if server:
            server.terminate()
            server.wait()
    text = [ln for ln in (p.stdout + p.stderr).splitlines() if ln.strip() and not ln.startswith("render_jet:")]
    check(p.returncode == 0 and os.path.exists(png) and not text,
          f"io/render_jet.py rendered {os.path.basename(png)} without a message (exit {p.returncode})"
          + (": " + " | ".join(text[:3]) if text else ""))
    if p.returncode != 0:
        print("      " + "\n      ".join(text[-25:]))
    if not os.path.exists(png):
        return True
    import matplotlib.image
    img = matplotlib.image.imread(png)
    rgb = (np.asarray(img)[..., :3] * 255).round().astype(np.uint8).reshape(-1, 3)
    colours = len(np.unique(rgb, axis=0))
    grain = np.all(np.abs(rgb.astype(int) - (204, 199, 184)) <= 3, axis=1).mean()  # io/render_jet.py's intact
    dark = (rgb.max(axis=1) < 110).mean()  # the still fluid: the dark end of the viridis map
    check(img.shape[:2] == (SIZE[1], SIZE[0]), f"the PNG is {SIZE[0]} x {SIZE[1]} pixels ({img.shape[1]} x {img.shape[0]})")
    check(colours > 200 and grain > 0.05 and dark > 0.2,
          f"the PNG is a picture: {colours} colours, {grain:.0%} intact grains, {dark:.0%} still fluid")
    return True


if __name__ == "__main__":
    sys.exit(main())
