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
    cases = [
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
        np_ = 2 if name != "too many ranks for the lattice" else 3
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
