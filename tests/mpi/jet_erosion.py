"""Jet erosion on a reduced bed: bonds with B >> 1 stop the erosion that the jet causes at C = 0.

A 6 cm x 1.5 cm bed of ~100 grains (D = 2.4-3.6 mm) is deposited and saved once; the 5 mm jet at
1.5 m/s then runs 0.45 s on it (0.15 s ramp) at C = 0 and at C = 50 N (Bond number B ~ 520 for the
mean grain). Checks: C = 0 erodes more than 5 % of the bed mass and breaks nothing (no bonds);
C = 50 N erodes less than a tenth of that and keeps more than 99 % of its bonds intact.

The link fills done during the kernel before (coupling.fill_ahead, the default): most of the C = 0
run's column fills are done so (run.json), and the same run with coupling.fill_ahead = false
gives every snapshot and series.csv byte for byte.
"""
import glob
import json
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import arguments, check, run  # noqa: E402
from lbdem import datasets, read_series  # noqa: E402

BED = """
[domain]
length = 0.06
height = 0.05
dx = 5.0e-4
[particles]
density = 2230.0
fluid_density = 847.0
gravity = [0.0, -9.81]
source = "generate"
walls = ["left", "right", "bottom", "top"]
[particles.generate]
seed = 11
count = 190
diameter_min = 2.4e-3
diameter_max = 3.6e-3
box_min = [0.0, 0.0]
box_max = [0.06, 0.05]
trim_height = 0.015
[contact]
kn = 1.1e5
restitution = 0.3
friction = 0.3
[run]
end_time = 1.0
stop_kinetic_energy = 1e-8
stop_after = 0.2
[output]
snapshot_interval = 0
series_interval = 0.01
bed = "bed.h5"
"""

JET = """
[domain]
length = 0.06
height = 0.045
dx = 5.0e-4
[fluid]
density = 847.0
viscosity = 5.0e-5
lattice_speed = 10.0
collision = "mrt"
[boundary]
left = "wall"
right = "wall"
bottom = "wall"
[[boundary.top]]
kind = "outlet"
pressure = 0.0
[[boundary.top]]
kind = "velocity"
from = 0.0275
to = 0.0325
velocity = [0.0, -1.5]
ramp_time = 0.15
[particles]
density = 2230.0
source = "bed"
file = "{bed}"
walls = ["left", "right", "bottom", "top"]
top_wall = 0.04
[contact]
kn = 1.1e5
restitution = 0.3
friction = 0.3
[bonds]
strength = 0.0
[coupling]
hydraulic_radius = 0.8
substeps = 2
[run]
end_time = 0.45
[output]
snapshot_interval = 0
series_interval = 0.01
"""


def reduced_jet(mpirun, lbdem, work, steps, nozzle=None):
    """Deposits the reduced bed in WORK/bed and writes WORK/jet.toml on it, run for `steps` lattice
    steps, with the nozzle spanning `nozzle` = (from, to) in m if given. Returns the scene's path,
    or None (with the log printed) if the bed failed."""
    bed_scene = os.path.join(work, "bed.toml")
    open(bed_scene, "w").write(BED)
    code, so, se = run(mpirun, lbdem, 2, [bed_scene, "--out", os.path.join(work, "bed"), "--quiet"])
    if code != 0:
        print(so[-2000:], se[-2000:])
        return None
    text = JET.replace("{bed}", os.path.join(work, "bed", "bed.h5")).replace("end_time = 0.45", f"steps = {steps}")
    if nozzle:
        text = text.replace("from = 0.0275", f"from = {nozzle[0]!r}").replace("to = 0.0325", f"to = {nozzle[1]!r}")
    scene = os.path.join(work, "jet.toml")
    open(scene, "w").write(text)
    return scene


def main():
    a = arguments()
    os.makedirs(a.work, exist_ok=True)
    failures = []
    bed_scene = os.path.join(a.work, "bed.toml")
    open(bed_scene, "w").write(BED)
    code, so, se = run(a.mpirun, a.lbdem, 2, [bed_scene, "--out", os.path.join(a.work, "bed"), "--overwrite", "--quiet"])
    check(code == 0, "the reduced bed is deposited and saved", failures)
    if code != 0:
        print(so[-2000:], se[-2000:])
        return 1
    jet_scene = os.path.join(a.work, "jet.toml")
    open(jet_scene, "w").write(JET.replace("{bed}", os.path.join(a.work, "bed", "bed.h5")))
    result = {}
    for c in (0.0, 50.0):
        out = os.path.join(a.work, f"c{c:g}")
        code, so, se = run(a.mpirun, a.lbdem, 2, [jet_scene, "--out", out, "--overwrite", "--quiet",
                                                  "--set", f"bonds.strength={c!r}"])
        check(code == 0, f"jet on the bed at C = {c:g} N runs", failures)
        if code != 0:
            print(so[-2000:], se[-2000:])
            return 1
        d = read_series(os.path.join(out, "series.csv"))
        bonds = d["intact_bonds"][0] + d["broken_bonds"][0]
        result[c] = (float(d["eroded_mass_fraction"][-1]), float(d["intact_bonds"][-1]), float(bonds))
        print(f"      C = {c:g} N: eroded mass fraction {result[c][0]:.4f}, intact bonds {result[c][1]:.0f} of "
              f"{result[c][2]:.0f}")
    # the plain order of the step gives the same bytes
    plain = os.path.join(a.work, "c0_plain")
    code, so, se = run(a.mpirun, a.lbdem, 2, [jet_scene, "--out", plain, "--overwrite", "--quiet",
                                              "--set", "bonds.strength=0.0", "--set", "coupling.fill_ahead=false"])
    check(code == 0, "C = 0 with coupling.fill_ahead = false runs", failures)
    ahead = os.path.join(a.work, "c0")
    snaps = sorted(os.path.basename(f) for f in glob.glob(os.path.join(ahead, "snapshot_*.h5")))
    same = code == 0 and snaps and open(os.path.join(ahead, "series.csv"), "rb").read() == \
        open(os.path.join(plain, "series.csv"), "rb").read()
    for name in snaps:
        if not same:
            break
        da, db = (datasets(os.path.join(d, name), skip=("particles/rank",)) for d in (ahead, plain))
        same = da.keys() == db.keys() and all(da[k].tobytes() == db[k].tobytes() for k in da)
    check(same, f"C = 0: series.csv and the {len(snaps)} snapshots byte for byte with coupling.fill_ahead = false",
          failures)
    facts = json.load(open(os.path.join(ahead, "run.json")))

    def find(o, key):
        if isinstance(o, dict):
            for k, v in o.items():
                found = v if k == key else find(v, key)
                if found is not None:
                    return found
        return None

    fills, early = find(facts, "rank0_column_fills"), find(facts, "rank0_column_fills_ahead")
    check(fills and early and early > 0.5 * fills,
          f"C = 0: most column fills done during the kernel before ({early} of {fills} on rank 0)", failures)
    e0, e50 = result[0.0][0], result[50.0][0]
    check(e0 > 0.05, f"C = 0: the jet erodes the bed ({100 * e0:.1f} % > 5 %)", failures)
    check(result[0.0][2] == 0, "C = 0: no bonds at all", failures)
    check(e50 < 0.1 * e0, f"C = 50 N (B ~ 520): erosion stopped ({100 * e50:.2f} % < a tenth of {100 * e0:.1f} %)",
          failures)
    check(result[50.0][1] > 0.99 * result[50.0][2], "C = 50 N: more than 99 % of the bonds intact", failures)
    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
