#!/usr/bin/python3
"""ParaView opens a 3D run (issue 31): lbdem-validate-3d's square duct (16^2 cross-section, 6 cells
along x, on METIS blocks of 8^3 at 2 ranks, so a rank writes several boxes of the [nz][ny][nx]
datasets) writes one snapshot; Debian's pvpython loads its series.xmf and reports the image's
points, bounds and arrays, draws a slice across the duct and stream lines seeded across its inlet
plane, and renders both to a PNG on a virtual X screen. Asserted: 6 x 16 x 16 points at the cell
centres, rho, ux, uy, uz and velocity (three components) equal to the HDF5 values, a slice of
16 x 16 points, stream lines that run down the duct along x (the flow's direction) and stay in the
plane they start in (uy = uz = 0), a PNG of the requested size with many colours; no message from
the reader. Skipped (exit 77) without pvpython; the rendering alone without a display or Xvfb."""
import glob
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "mpi"))
from common import arguments, check, run  # noqa: E402
from xdisplay import virtual_display  # noqa: E402

SIZE = (640, 480)
SCRIPT = r"""
import json, sys
from paraview.simple import *
r = XDMFReader(FileNames=[sys.argv[1]])
r.UpdatePipeline()
info = r.GetDataInformation()
out = {"points": info.GetNumberOfPoints(), "bounds": list(info.GetBounds()), "arrays": list(r.PointData.keys())}
out["velocity_components"] = r.PointData["velocity"].GetNumberOfComponents()
out["ranges"] = {k: list(r.PointData[k].GetRange()) for k in ("rho", "ux", "uy", "uz")}
out["velocity_ranges"] = [list(r.PointData["velocity"].GetRange(c)) for c in range(3)]
sl = Slice(Input=r)
sl.SliceType.Normal = [1, 0, 0]
sl.SliceType.Origin = [3.0, 8.0, 8.0]
sl.UpdatePipeline()
out["slice_points"] = sl.GetDataInformation().GetNumberOfPoints()
st = StreamTracer(Input=r, SeedType="Line")
st.Vectors = ["POINTS", "velocity"]
st.SeedType.Point1 = [0.6, 4.0, 8.0]
st.SeedType.Point2 = [0.6, 12.0, 8.0]
st.SeedType.Resolution = 8
st.MaximumStreamlineLength = 100.0
st.UpdatePipeline()
si = st.GetDataInformation()
out["stream_points"] = si.GetNumberOfPoints()
out["stream_bounds"] = list(si.GetBounds())
if len(sys.argv) > 2:
    view = CreateView("RenderView")
    view.ViewSize = [int(sys.argv[3]), int(sys.argv[4])]
    d = Show(sl, view)
    ColorBy(d, ("POINTS", "ux"))
    d.RescaleTransferFunctionToDataRange(True)
    t = Show(Tube(Input=st, Radius=0.15), view)
    ColorBy(t, ("POINTS", "ux"))
    Show(Outline(Input=r), view)
    view.CameraPosition = [-14.0, -10.0, 30.0]
    view.CameraFocalPoint = [3.0, 8.0, 8.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.ResetCamera()
    SaveScreenshot(sys.argv[2], view, ImageResolution=view.ViewSize)
print("RESULT " + json.dumps(out))
"""


def main():
    a = arguments()
    pvpython = shutil.which("pvpython")
    if not pvpython:
        print("skip: pvpython not found (apt-get install python3-paraview; .ci/run installs it)")
        return 77
    fails = []
    out = os.path.join(a.work, "duct")
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    code, stdout, stderr = run(a.mpirun, a.lbdem, 2, ["duct_poiseuille", "--resolutions", "16", "--metis", "8",
                                                      "--out", out])
    check(code == 0, f"lbdem-validate-3d wrote the duct's snapshot (exit {code}) {stderr[-300:]}", fails)
    h5 = sorted(glob.glob(os.path.join(out, "snapshot_*.h5")))
    check(len(h5) == 1, f"one snapshot written ({len(h5)})", fails)
    if fails:
        return 1
    with h5py.File(h5[0]) as f:
        truth = {k: f["fields/" + k][:] for k in ("rho", "ux", "uy", "uz")}
    check(truth["ux"].shape == (16, 16, 6), f"the datasets are [nz][ny][nx] = 16 x 16 x 6 ({truth['ux'].shape})", fails)
    script = os.path.join(a.work, "open_3d_pv.py")
    with open(script, "w") as f:
        f.write(SCRIPT)
    png = os.path.join(a.work, "duct.png")
    env, server = virtual_display(a.work, lambda c, m: check(c, m, fails))
    render = env is not None
    args = [pvpython, script, os.path.join(out, "series.xmf")] + ([png, str(SIZE[0]), str(SIZE[1])] if render else [])
    try:
        p = subprocess.run(args, env=env, capture_output=True, text=True, timeout=600)
    finally:
        if server not in (None, True):
            server.terminate()
            server.wait()
    lines = [ln for ln in (p.stdout + p.stderr).splitlines() if ln.strip()]
    res = next((json.loads(ln[7:]) for ln in lines if ln.startswith("RESULT ")), None)
    noise = [ln for ln in lines if not ln.startswith("RESULT ")]
    check(p.returncode == 0 and res is not None and not noise,
          f"pvpython loaded, sliced and traced the 3D snapshot without a message (exit {p.returncode})"
          + (": " + " | ".join(noise[:3]) if noise else ""), fails)
    if res is None:
        return 1
    check(res["points"] == 6 * 16 * 16, f"the image has 6 x 16 x 16 points ({res['points']})", fails)
    check(np.allclose(res["bounds"], [0.5, 5.5, 0.5, 15.5, 0.5, 15.5]),
          f"at the cell centres, dx = 1 ({res['bounds']})", fails)
    check(set(res["arrays"]) == {"rho", "ux", "uy", "uz", "velocity"} and res["velocity_components"] == 3,
          f"rho, ux, uy, uz and a three-component velocity ({res['arrays']}, {res['velocity_components']})", fails)
    for k, (lo, hi) in res["ranges"].items():
        check(np.isclose(lo, truth[k].min()) and np.isclose(hi, truth[k].max()),
              f"{k} is the HDF5 values ([{lo:.4g}, {hi:.4g}])", fails)
    check(all(np.isclose(res["velocity_ranges"][c][0], truth[k].min()) and
              np.isclose(res["velocity_ranges"][c][1], truth[k].max()) for c, k in enumerate(("ux", "uy", "uz"))),
          "velocity = (ux, uy, uz)", fails)
    check(res["slice_points"] == 16 * 16, f"a slice across the duct has 16 x 16 points ({res['slice_points']})", fails)
    b = res["stream_bounds"]
    check(res["stream_points"] > 16 and b[1] - b[0] > 4.0 and abs(b[5] - b[4]) < 1e-6,
          f"stream lines run down the duct along x ({b[0]:.2f} to {b[1]:.2f}) in their seed plane z = {b[4]:.2f}",
          fails)
    if render:
        import matplotlib.image
        ok = os.path.exists(png)
        check(ok, "the PNG was rendered", fails)
        if ok:
            img = matplotlib.image.imread(png)
            rgb = (np.asarray(img)[..., :3] * 255).round().astype(np.uint8).reshape(-1, 3)
            colours = len(np.unique(rgb, axis=0))
            check(img.shape[:2] == (SIZE[1], SIZE[0]) and colours > 100,
                  f"the PNG is {img.shape[1]} x {img.shape[0]} pixels with {colours} colours", fails)
    print(f"paraview 3D: {'all checks hold' if not fails else str(len(fails)) + ' failures'}"
          + ("" if render else " (rendering skipped)"))
    if fails:
        return 1
    return 0 if render else 77


if __name__ == "__main__":
    sys.exit(main())
