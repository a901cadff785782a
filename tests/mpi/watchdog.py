"""The watchdog and output faults (issue 6, items 3 and 5).

Each unstable case must stop with exit code 3 and a message naming the step, the rank, the
quantity, its value and the limit's key; write snapshot_STEP_unstable.h5 beside the last good
snapshot; keep every earlier snapshot readable and in the XDMF series; close series.csv and mark
run.json "unstable". A failing disk (a file-size limit: HDF5 writes fail) must give exit code 4
and a message saying the output failed, not a crash.
"""
import glob
import os
import shutil
import subprocess
import sys


sys.path.insert(0, os.path.dirname(__file__))
from common import arguments, check, run  # noqa: E402
from lbdem import read_run, readable, snapshots  # noqa: E402

CAVITY = """
[domain]
length = 0.01
height = 0.01
dx = 1.0e-4
[fluid]
density = 1000.0
viscosity = 1.0e-9      # tau = 0.500003 with BGK: unstable at a lid Mach number of 0.28
lattice_speed = 10.0
collision = "bgk"
[boundary]
left = "wall"
right = "wall"
bottom = "wall"
[[boundary.top]]
kind = "wall"
velocity = [1.6, 0.0]
[run]
steps = 4000
[output]
snapshot_interval = 0.0002
series_interval = 0.00001
"""

GRAINS = """
[domain]
length = 0.02
height = 0.02
dx = 5.0e-4
[particles]
density = 2230.0
source = "grains"
walls = ["left", "right", "bottom", "top"]
[[particles.grain]]
x = 0.01
y = 0.004
r = 0.0015
kind = "fixed"
[[particles.grain]]
x = 0.01
y = 0.0075
r = 0.0015
velocity = [0.0, -3.0]
[contact]
kn = 1.0e3
[run]
steps = 4000
[output]
snapshot_interval = 0.002
series_interval = 0.0005
"""


def main():
    a = arguments()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    fails = []

    def scene(name, text):
        p = os.path.join(a.work, name)
        open(p, "w").write(text)
        return p

    cavity = scene("cavity.toml", CAVITY)
    grains = scene("grains.toml", GRAINS)
    cases = [
        ("fluid blow-up (BGK, tau = 0.5 + 3e-6)", cavity, [], ["watchdog", "step", "rank", "Mach", "watchdog.max_mach", "cell"]),
        ("closed-box mass drift above the limit", cavity, ["--set", "watchdog.max_mass_drift=1e-28",
                                                           "--set", "boundary.top.0.velocity=[0.1, 0.0]"],
         ["mass drift", "step", "watchdog.max_mass_drift"]),
        ("overlap above the limit (soft contact, fast grain)", grains, [],
         ["watchdog", "step", "rank", "particles 0", "overlap", "watchdog.max_overlap"]),
        ("grain leaving the domain", grains, ["--set", "particles.walls=[\"left\", \"right\", \"bottom\"]",
                                              "--set", "particles.grain.1.velocity=[0.0, 20.0]"],
         ["particle 1", "step", "outside the domain"]),
    ]
    for name, path, extra, needles in cases:
        out = os.path.join(a.work, "out_" + str(len(os.listdir(a.work))))
        code, so, se = run(a.mpirun, a.lbdem, 2, [path, "--out", out, "--quiet"] + extra)
        msg = so + se
        check(code == 3, f"{name}: exit code 3 (got {code})", fails)
        missing = [n for n in needles if n not in msg]
        check(not missing, f"{name}: the message names {needles} (missing {missing})", fails)
        if code != 3 or missing:
            print("      message was: " + msg.strip()[:800])
        listed = snapshots(out, unstable=True) if os.path.isdir(out) else []
        unstable = [f for f in listed if f.name.endswith("_unstable.h5")]
        good = [f for f in listed if f not in unstable]
        check(len(unstable) == 1 and readable(unstable[0]), f"{name}: snapshot_STEP_unstable.h5 written", fails)
        check(good and all(readable(g) for g in good), f"{name}: the {len(good)} good snapshot(s) read", fails)
        series_xmf = os.path.join(out, "series.xmf") if os.path.exists(os.path.join(out, "series.xmf")) \
            else os.path.join(out, "particles.xmf")
        text = open(series_xmf).read() if os.path.exists(series_xmf) else ""
        check("unstable" not in text and all(os.path.basename(g) in text for g in good),
              f"{name}: the XDMF series lists the good snapshots only", fails)
        info = read_run(out) if os.path.exists(os.path.join(out, "run.json")) else {}
        check(info.get("status") == "unstable" and os.path.exists(os.path.join(out, "series.csv")),
              f"{name}: run.json 'unstable', series.csv closed", fails)

    # a full disk: every file lbdem writes is limited to about 200 kB, so the first snapshot (4 fields
    # of 100 x 100 doubles, 320 kB) cannot be written. The limit is set for the lbdem processes only,
    # by a wrapper each rank runs under mpirun: POSIX sh counts `ulimit -f` in 512-byte blocks (dash,
    # Debian's /bin/sh, and bash in POSIX mode; plain bash counts 1024), and SIGXFSZ, ignored by the
    # trap, stays ignored across the exec, so a write past the limit fails with EFBIG as on a full disk
    out = os.path.join(a.work, "full_disk")
    limit = ["/bin/sh", "-c", 'trap "" XFSZ; ulimit -f %d; exec "$0" "$@"' % (200000 // 512)]
    p = subprocess.run([a.mpirun, "-np", "2"] + limit + [a.lbdem, cavity, "--out", out, "--quiet",
                        "--set", "boundary.top.0.velocity=[0.1, 0.0]",
                        "--set", "output.fields=[\"rho\", \"ux\", \"uy\", \"pressure\"]"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
    msg = p.stdout + p.stderr
    check(p.returncode == 4, f"full disk: exit code 4 (got {p.returncode})", fails)
    check("output failed" in msg and "disk full" in msg and "Segmentation" not in msg and "signal" not in msg,
          "full disk: reported as an output failure, not a crash", fails)
    check(not glob.glob(os.path.join(out, "snapshot_*.h5")), "full disk: no snapshot under a final name", fails)
    if p.returncode != 4:
        print("      message was: " + msg.strip()[:800])
    print(f"{len(fails)} failure(s)")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
