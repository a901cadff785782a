#!/usr/bin/python3
"""The command line refuses bad input with exit code 2, a message naming the key (or file or
option), and writes nothing; an existing output folder is never replaced without --overwrite;
--check prints the derived quantities and writes nothing; --help documents the options."""
import argparse
import hashlib
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import check, run  # noqa: E402


def digest(folder):
    h = hashlib.sha256()
    for root, _, files in sorted(os.walk(folder)):
        for f in sorted(files):
            p = os.path.join(root, f)
            h.update(p.encode())
            h.update(open(p, "rb").read())
    return h.hexdigest()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lbdem", required=True)
    ap.add_argument("--mpirun", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--cases", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    fails = []
    good = os.path.join(a.cases, "poiseuille.toml")
    text = open(good).read()

    def scene(name, body):
        p = os.path.join(a.work, name)
        with open(p, "w") as f:
            f.write(body)
        return p

    typo = scene("typo.toml", text.replace("snapshot_interval", "snapshot_intervall"))
    tau = scene("tau.toml", text.replace("tau = 0.8", "tau = 0.5"))
    kind = scene("kind.toml", text.replace('bottom = "wall"', 'bottom = "slip"'))
    neg = scene("neg.toml", text.replace("dx = 3.125e-5", "dx = -3.125e-5"))
    broken = scene("broken.toml", text.replace("[fluid]", "[fluid"))
    missing_key = scene("missing.toml", text.replace("viscosity = 1.0e-6", ""))
    grains = """[domain]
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
    dem_good = scene("grains.toml", grains)
    outside = scene("outside.toml", grains.replace("x = 0.012", "x = 0.0195"))
    csv_bad = scene("csvbad.toml", grains.split("[[particles.grain]]")[0].replace('"grains"', '"csv"')
                    + 'file = "' + scene("bad.csv", "x,y,r\n0.005,0.005,0.0015\n0.01,0.01,1.5mm\n") + '"\n[run]\nsteps = 10\n')
    bed_missing = scene("bedmissing.toml", grains.split("[[particles.grain]]")[0].replace('"grains"', '"bed"')
                        + 'file = "' + os.path.join(a.work, "nobed.h5") + '"\n[run]\nsteps = 10\n')
    truncated = scene("truncated.h5", "HDF\x89 not really")
    bed_truncated = scene("bedtrunc.toml", grains.split("[[particles.grain]]")[0].replace('"grains"', '"bed"')
                          + 'file = "' + truncated + '"\n[run]\nsteps = 10\n')
    with_fluid = scene("withfluid.toml", grains + "[fluid]\ndensity = 1000.0\nviscosity = 1e-6\ntau = 0.8\n"
                       "[boundary]\nleft = \"wall\"\nright = \"wall\"\nbottom = \"wall\"\ntop = \"wall\"\n")
    cases = [
        ("DEM step above the critical fraction", [dem_good, "--set", "dem.dt=1e-3"], ["dem.dt", "dt_crit", "contact.kn"]),
        ("grain outside the domain", [outside], ["particles.source", "not inside the domain"]),
        ("non-number in a grain CSV", [csv_bad], ["particles.file", "line 3", "1.5mm"]),
        ("missing bed file", [bed_missing], ["particles.file", "nobed.h5"]),
        ("truncated bed file", [bed_truncated], ["particles.file", "truncated.h5", "HDF5"]),
        ("unknown tangential law", [dem_good, "--set", "contact.tangential=\"sticky\""], ["contact.tangential", "viscous"]),
        ("viscous law without gamma_s", [dem_good, "--set", "contact.tangential=\"viscous\""], ["contact.gamma_s", "required"]),
        ("too few DEM sub-steps per lattice step", [with_fluid, "--set", "coupling.substeps=2"],
         ["coupling.substeps", "dt_crit", "at least"]),
        ("strips narrower than the ghost range", [dem_good], ["ghost range", "ranks"]),
        ("misspelled key", [typo], ["output.snapshot_intervall", "did you mean 'output.snapshot_interval'"]),
        ("tau <= 0.5", [tau], ["fluid.tau", "0.5"]),
        ("--set tau <= 0.5", [good, "--set", "fluid.tau=0.4"], ["fluid.tau"]),
        ("--set non-number", [good, "--set", "fluid.viscosity=abc"], ["fluid.viscosity", "abc", "--set"]),
        ("--set wrong type", [good, "--set", "fluid.viscosity=\"thick\""], ["fluid.viscosity", "expected a number"]),
        ("--set bad syntax", [good, "--set", "fluid.viscosity"], ["--set", "key.path=value"]),
        ("unknown boundary kind", [kind], ["boundary.bottom", "slip", "allowed"]),
        ("negative size", [neg], ["domain.dx", "(0, inf)"]),
        ("not TOML", [broken], ["broken.toml", "not valid TOML"]),
        ("missing required key", [missing_key], ["fluid.viscosity", "required"]),
        ("missing scene file", [os.path.join(a.work, "nope.toml")], ["nope.toml", "cannot open"]),
        ("unknown option", [good, "--frobnicate"], ["--frobnicate"]),
        ("too many ranks for the lattice", [good, "--set", "domain.length=6.25e-5"], ["strips", "ranks"]),
        ("Mach above the limit", [good, "--set", "fluid.initial_velocity=[0.5, 0.0]"], ["Mach", "mach_limit"]),
    ]
    for name, args, needles in cases:
        out = os.path.join(a.work, "out_" + name.replace(" ", "_").replace("/", ""))
        np_ = 3 if name in ("too many ranks for the lattice", "strips narrower than the ghost range") else 2
        if name == "strips narrower than the ghost range":
            args = args + ["--set", "domain.length=0.009", "--set", "particles.grain=[{x=0.004, y=0.005, r=0.0015}]"]
        code, so, se = run(a.mpirun, a.lbdem, np_, args + ["--out", out])
        msg = so + se
        check(code == 2, f"{name}: exit code 2 (got {code})", fails)
        for n in needles:
            check(n in msg, f"{name}: message names '{n}'", fails)
        check(not os.path.exists(out), f"{name}: nothing written", fails)
        if code != 2 or any(n not in msg for n in needles):
            print("      message was: " + msg.strip().replace("\n", "\n      ")[:600])

    # an existing output folder is kept without --overwrite, replaced with it
    out = os.path.join(a.work, "existing")
    code, _, _ = run(a.mpirun, a.lbdem, 2, [good, "--out", out, "--quiet", "--set", "run.end_time=0.01"])
    check(code == 0, "a short run succeeds", fails)
    before = digest(out)
    code, so, se = run(a.mpirun, a.lbdem, 2, [good, "--out", out, "--quiet"])
    check(code == 2 and "--overwrite" in so + se, "existing output folder refused without --overwrite", fails)
    check(digest(out) == before, "existing output folder unchanged", fails)
    code, _, _ = run(a.mpirun, a.lbdem, 2, [good, "--out", out, "--quiet", "--overwrite", "--set", "run.end_time=0.02"])
    check(code == 0 and digest(out) != before, "--overwrite replaces an lbdem output folder", fails)
    foreign = os.path.join(a.work, "foreign")
    os.makedirs(foreign)
    open(os.path.join(foreign, "thesis.tex"), "w").write("precious")
    code, so, se = run(a.mpirun, a.lbdem, 1, [good, "--out", foreign, "--overwrite"])
    check(code == 2 and open(os.path.join(foreign, "thesis.tex")).read() == "precious",
          "--overwrite refuses a folder that is not an lbdem output folder", fails)

    # a grain CSV and the DEM summary
    csv_good = scene("csvgood.toml", grains.split("[[particles.grain]]")[0].replace('"grains"', '"csv"')
                     + 'file = "' + scene("good.csv", "x,y,r,kind,vx,vy,omega\n0.005,0.005,0.0015,free,0.1,0,0\n"
                                          "0.012,0.005,0.0015,fixed\n") + '"\n[run]\nsteps = 10\n')
    code, so, se = run(a.mpirun, a.lbdem, 1, ["--check", csv_good])
    for n in ["2 from csv", "DEM step", "dt_crit", "ghost range"]:
        check(code == 0 and n in so, f"--check of a grain CSV prints '{n}'", fails)

    # --check and --help
    code, so, se = run(a.mpirun, a.lbdem, 1, ["--check", good])
    for n in ["lattice", "64 x 32", "dt =", "tau = 0.8", "Mach", "memory/rank"]:
        check(code == 0 and n in so, f"--check prints '{n}'", fails)
    code, so, se = run(a.mpirun, a.lbdem, 1, ["--help"])
    for n in ["--set", "--out", "--check", "--overwrite", "exit codes"]:
        check(code == 0 and n in so, f"--help documents '{n}'", fails)
    print(f"command line: {'all checks hold' if not fails else str(len(fails)) + ' failures'}")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
