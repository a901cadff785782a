#!/usr/bin/python3
"""Hostile input and faults (issue 16): lbdem refuses what it cannot run with a message naming the
cause, never deletes or changes a file it did not write, never hangs, and stops cleanly on a signal.

Every case asserts the exit code, that the message names the key, file or limit, and that nothing
in the work folder changed but what lbdem may write (sha256 of every file, every folder and every
symbolic link before and after). Refusals must leave everything as it was; runs that succeed may
create only their output folder, and --overwrite may remove only the files of the earlier run.
Faults: a full disk (a small tmpfs: snapshots, and checkpoints while they rotate), signals to the
launcher (cluster/mpirun.sh) early and late, twice, and as a terminal's Ctrl-C, a rank killed, an
error on one rank only. Each fault is skipped with its reason where the machine does not allow it.
Cost: about 4 minutes on 2 cores (printed at the end)."""
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "mpi"))
from common import TWO_GRAINS, arguments, changes, check, tree  # noqa: E402
from lbdem import checkpoints, read_run, readable, snapshots  # noqa: E402

GRAINS = TWO_GRAINS.replace("steps = 10", "steps = 20")
HEAD = TWO_GRAINS.split("[[particles.grain]]")[0]  # [domain] and [particles] up to the grains
CSV_SCENE = HEAD.replace('"grains"', '"csv"') + 'file = "{file}"\n[run]\nsteps = 10\n'
BED_SCENE = CSV_SCENE.replace('source = "csv"', 'source = "bed"')

CAVITY = """[domain]
length = 0.01
height = 0.01
dx = 1.0e-4
[fluid]
density = 1000.0
viscosity = 1.0e-6
lattice_speed = 10.0
[boundary]
left = "wall"
right = "wall"
bottom = "wall"
[[boundary.top]]
kind = "wall"
velocity = [0.1, 0.0]
[run]
steps = {steps}
[output]
snapshot_interval = {snap}
series_interval = 0.0001
[checkpoint]
every_steps = {ckpt}
"""


class Suite:
    def __init__(self, a):
        self.lbdem, self.mpirun, self.work = a.lbdem, a.mpirun, a.work
        self.fails = []
        self.count = 0
        self.skipped = []
        self.n = 0

    def cmd(self, args, np_):
        return ([self.lbdem] if np_ == 0 else [self.mpirun, "-np", str(np_), self.lbdem]) + list(args)

    def run(self, args, np_=0, timeout=120, env=None, cwd=None):
        """Runs lbdem in a session of its own; a run past `timeout` (a hang) is killed with every
        process it started (the launcher, mpirun and the ranks), so none is left behind."""
        t = time.time()
        p = subprocess.Popen(self.cmd(args, np_), cwd=cwd or self.work, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=dict(os.environ, **(env or {})), start_new_session=True)
        try:
            out, err = p.communicate(timeout=timeout)
            return p.returncode, out + err, time.time() - t
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            # mpirun and the ranks run in process groups of their own (cluster/mpirun.sh, Open MPI)
            kill_all(pids_matching(" ".join(args[:1]), start="mpirun") + pids_matching(" ".join(args[:1]), start=self.lbdem))
            out, err = p.communicate()
            return "timeout", out + err, time.time() - t

    def ok(self, cond, msg):
        check(cond, msg, self.fails)

    def case(self, name, args, code=2, needles=(), np_=0, out="auto", may_change=(), max_seconds=60, cwd=None,
             env=None, after=None):
        """One case. out="auto" adds --out WORK/out_N (which must then not exist after a refusal);
        may_change: paths lbdem may create or change (skipped in the comparison); after(msg): more
        checks once the run has ended."""
        self.n += 1
        self.count += 1
        args = list(args)
        if out == "auto":
            out = os.path.join(self.work, f"out_{self.n}")
            args += ["--out", out]
        skip = set(may_change) | {os.path.join(self.work, "full")}
        if code != 2 and out:
            skip.add(out)
        before = tree(self.work, skip=skip)
        got, msg, seconds = self.run(args, np_=np_, timeout=max(max_seconds * 3, 60), env=env, cwd=cwd)
        self.ok(got == code, f"{name}: exit code {code} (got {got}, {seconds:.1f} s)")
        missing = [s for s in needles if s not in msg]
        self.ok(not missing, f"{name}: the message names {list(needles)}" + (f" (missing {missing})" if missing else ""))
        self.ok(seconds < max_seconds, f"{name}: ended within {max_seconds} s ({seconds:.1f} s)")
        self.ok("Segmentation" not in msg and "bad_alloc" not in msg and "terminate called" not in msg,
                f"{name}: no crash")
        changed = changes(before, tree(self.work, skip=skip))
        self.ok(not changed, f"{name}: no file outside what lbdem may write was created, changed or deleted" +
                (f" (changed: {', '.join(changed[:6])})" if changed else ""))
        if code == 2 and out and out not in may_change:
            self.ok(not os.path.lexists(out) or out in before or os.path.relpath(out, self.work) + "/" in before,
                    f"{name}: no output folder")
        if got != code or missing:
            print("      message was: " + msg.strip().replace("\n", "\n      ")[:900])
        if after:
            after(msg)
        return got, msg

    def skip(self, name, why):
        self.count += 1
        self.skipped.append(name)
        print(f"skip  {name}: {why}")


def pids_matching(text, start=""):
    """The processes whose command line starts with `start` and holds `text` (from /proc: no procps
    needed): with start = the lbdem binary, the ranks and not mpirun or the launcher."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit() and int(d) != os.getpid():
            try:
                cmd = open(f"/proc/{d}/cmdline", "rb").read().replace(b"\0", b" ").decode(errors="replace")
            except OSError:
                continue
            if cmd.startswith(start) and text in cmd:
                out.append(int(d))
    return sorted(out)


def kill_all(pids):
    for q in pids:
        try:
            os.kill(q, signal.SIGKILL)
        except ProcessLookupError:
            pass


def write(path, text, mode="w"):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, mode) as f:
        f.write(text)
    return path


def main():
    a = arguments("cases")
    a.work = os.path.abspath(a.work)
    if os.path.ismount(os.path.join(a.work, "full")):
        subprocess.run(["umount", os.path.join(a.work, "full")])
    if os.path.isdir(os.path.join(a.work, "readonly")):
        os.chmod(os.path.join(a.work, "readonly"), 0o755)
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    t0 = time.time()
    S = Suite(a)
    W = a.work
    inp = os.path.join(W, "in")
    pois = write(os.path.join(inp, "poiseuille.toml"),
                 open(os.path.join(a.cases, "poiseuille.toml")).read().replace("end_time = 1.5", "end_time = 0.01")
                 .replace("snapshot_interval = 0.5", "snapshot_interval = 0.005")
                 .replace("series_interval = 0.05", "series_interval = 0.001"))
    grains = write(os.path.join(inp, "grains.toml"), GRAINS)
    gen = write(os.path.join(inp, "generate.toml"), HEAD.replace('"grains"', '"generate"') +
                "[run]\nsteps = 10\n")
    write(os.path.join(W, "sentinel.txt"), "a file of the user's\n")

    # ---- reference runs: an lbdem run folder of each kind, with a checkpoint at the end
    runs = os.path.join(W, "runs")
    good = os.path.join(runs, "good")
    code, msg, _ = S.run([pois, "--out", good, "--quiet", "--set", "checkpoint.at_end=true"], np_=2)
    S.ok(code == 0, f"reference fluid run completes (exit {code})")
    gr = os.path.join(runs, "grains")
    code, msg, _ = S.run([grains, "--out", gr, "--quiet", "--set", "checkpoint.at_end=true",
                          "--set", "output.snapshot_interval=0.0"], np_=2)
    S.ok(code == 0, f"reference particle run completes (exit {code})")
    if code != 0:
        print(msg[:800])
    ck_good = str(checkpoints(good)[-1])
    ck_gr = str(checkpoints(gr)[-1])
    S.ok(os.path.exists(os.path.join(good, "lbdem_files.txt")), "a run folder holds lbdem_files.txt")

    def copy_run(name, src=good):
        dst = os.path.join(W, "folders", name)
        shutil.copytree(src, dst, symlinks=True)
        return dst

    # ================================================================ 1. --overwrite and the output folder
    f = copy_run("notjson")
    write(os.path.join(f, "run.json"), "this is not JSON {")
    S.case("--overwrite, run.json not JSON", [pois, "--overwrite", "--out", f], needles=["run.json", "not JSON", "--overwrite"], out=None)
    f = copy_run("emptyjson")
    write(os.path.join(f, "run.json"), "")
    S.case("--overwrite, run.json empty", [pois, "--overwrite", "--out", f], needles=["run.json", "not an lbdem run record"], out=None)
    f = copy_run("dirjson")
    os.remove(os.path.join(f, "run.json"))
    os.makedirs(os.path.join(f, "run.json"))
    S.case("--overwrite, run.json a folder", [pois, "--overwrite", "--out", f], needles=["run.json", "not a file"], out=None)
    f = copy_run("otherjson")
    write(os.path.join(f, "run.json"), '{"program": "paraview", "manifest": "lbdem_files.txt"}\n')
    S.case("--overwrite, run.json of another program", [pois, "--overwrite", "--out", f], needles=["not an lbdem run record"], out=None)
    f = copy_run("legacy")
    rec = read_run(f)
    rec.pop("manifest", None)
    write(os.path.join(f, "run.json"), json.dumps(rec))
    S.case("--overwrite, a record without a file list", [pois, "--overwrite", "--out", f], needles=["kept no list of its files"], out=None)
    f = copy_run("nomanifest")
    if os.path.exists(os.path.join(f, "lbdem_files.txt")):
        os.remove(os.path.join(f, "lbdem_files.txt"))
    S.case("--overwrite, file list missing", [pois, "--overwrite", "--out", f], needles=["lbdem_files.txt", "missing"], out=None)
    f = copy_run("badmanifest")
    write(os.path.join(f, "lbdem_files.txt"), "../sentinel.txt\n", "a")
    S.case("--overwrite, file list naming a path outside", [pois, "--overwrite", "--out", f], needles=["../sentinel.txt", "not a file of this folder"], out=None)
    f = copy_run("holdsscene")
    scene_inside = write(os.path.join(f, "my_scene.toml"), open(pois).read())
    S.case("--overwrite, the folder holds the scene", [scene_inside, "--overwrite", "--out", f], needles=["holds the scene file", "my_scene.toml"], out=None)
    f = copy_run("holdscsv", gr)
    csv_inside = write(os.path.join(f, "grains.csv"), "x,y,r\n0.005,0.005,0.0015\n")
    csv_scene = write(os.path.join(inp, "csv_inside.toml"), CSV_SCENE.format(file=csv_inside))
    S.case("--overwrite, the folder holds the grain file", [csv_scene, "--overwrite", "--out", f], needles=["holds the particle file", "grains.csv"], out=None)
    f = copy_run("holdsckpt")
    os.makedirs(os.path.join(f, "keep"))
    ck_inside = os.path.join(f, "keep", os.path.basename(ck_good))
    shutil.copy(ck_good, ck_inside)
    S.case("--overwrite, the folder holds the restart source", [pois, "--restart", ck_inside, "--overwrite", "--out", f],
           needles=["holds the restart checkpoint"], out=None)
    f = copy_run("cwd")
    S.case("--out . --overwrite in a run folder", [pois, "--overwrite", "--out", "."], needles=["current folder"], out=None, cwd=f)
    sub = os.path.join(copy_run("cwdparent"), "sub")
    os.makedirs(sub)
    S.case("--out .. --overwrite from inside a run folder", [pois, "--overwrite", "--out", ".."], needles=["current folder"], out=None, cwd=sub)
    S.case("--out . without --overwrite", [pois, "--out", "."], needles=["current folder"], out=None, cwd=os.path.join(W, "folders", "cwd"))
    link = os.path.join(W, "folders", "link")
    os.symlink(good, link)
    S.case("--overwrite through a symbolic link to a run folder", [pois, "--overwrite", "--out", link], needles=["symbolic link", good], out=None)
    S.case("a symbolic link as output folder, no --overwrite", [pois, "--out", link], needles=["symbolic link"], out=None)
    dangling = os.path.join(W, "folders", "dangling")
    os.symlink(os.path.join(W, "nowhere"), dangling)
    S.case("a dangling symbolic link as output folder", [pois, "--out", dangling], needles=["symbolic link"], out=None)
    f = copy_run("foreignsnap")
    write(os.path.join(f, "snapshot_99999999.h5"), "a user's file with lbdem's naming\n")
    S.case("--overwrite, an unlisted file with an lbdem name", [pois, "--overwrite", "--out", f],
           needles=["snapshot_99999999.h5", "not in lbdem_files.txt"], out=None)
    f = copy_run("linkedfile")
    snap = str(snapshots(f)[0])
    os.remove(snap)
    os.symlink(os.path.join(W, "sentinel.txt"), snap)
    S.case("--overwrite, a listed file replaced by a link", [pois, "--overwrite", "--out", f], needles=[os.path.basename(snap)], out=None)
    S.case("--out '' refused", [pois, "--out", ""], needles=["--out ''", "empty"], out=None)
    S.case("--restart '' refused", [pois, "--restart", ""], needles=["--restart ''"], out=None)
    S.case("--out=  (empty, = form)", [pois, "--out="], needles=["--out ''"], out=None)
    S.case("output folder is a file", [pois, "--out", os.path.join(W, "sentinel.txt")], needles=["sentinel.txt", "not a folder"], out=None)
    S.case("existing run folder without --overwrite", [pois, "--out", good], needles=["--overwrite"], out=None)
    S.case("a folder of someone else's files with --overwrite", [pois, "--overwrite", "--out", os.path.join(W, "in")],
           needles=["holds the scene file"], out=None)
    foreign = os.path.join(W, "folders", "thesis")
    write(os.path.join(foreign, "thesis.tex"), "precious\n")
    S.case("a foreign folder with --overwrite", [pois, "--overwrite", "--out", foreign], needles=["no run.json"], out=None)
    ro = os.path.join(W, "readonly")
    os.makedirs(ro)
    os.chmod(ro, 0o555)
    if os.geteuid() == 0:
        S.skip("output folder in a read-only folder", "runs as root: permissions are not enforced")
    else:
        S.case("output folder in a read-only folder", [pois, "--out", os.path.join(ro, "x")], needles=["not writable"], out=None)

    # replacing works, and keeps what lbdem did not write
    f = copy_run("replace")
    notes = write(os.path.join(f, "notes.txt"), "my notes on this run\n")
    os.makedirs(os.path.join(f, "figures"))
    fig = write(os.path.join(f, "figures", "u.png"), "png\n")
    old_snaps = set(os.path.basename(p) for p in glob.glob(os.path.join(f, "snapshot_*")))

    def replaced(msg):
        S.ok(os.path.exists(notes) and os.path.exists(fig) and open(notes).read() == "my notes on this run\n" and
             open(fig).read() == "png\n",
             "--overwrite: the user's notes and figures folder kept unchanged")
        now = set(os.path.basename(p) for p in glob.glob(os.path.join(f, "snapshot_*")))
        S.ok(len(now) < len(old_snaps), f"--overwrite: the earlier run's snapshots removed ({len(old_snaps)} -> {len(now)})")
        S.ok(not glob.glob(os.path.join(f, "checkpoint_*.h5")), "--overwrite: the old checkpoint removed (none asked now)")
        S.ok("kept 2 entries lbdem did not write" in msg, "--overwrite: says what it kept")
    S.case("--overwrite replaces an lbdem run and keeps the rest", [pois, "--overwrite", "--out", f, "--set", "run.end_time=0.005"],
           code=0, np_=2, out=f, after=replaced)

    # ================================================================ 2. restart sources
    bad_series = copy_run("badseries")
    write(os.path.join(bad_series, "series.csv"), "not,a,series\n1,2,3\n")
    S.case("restart: a series.csv of other columns (rank 0 only reads it)", [pois, "--restart", bad_series, "--set", "run.end_time=0.02"],
           np_=2, needles=["--restart", "series.csv", "other columns"], max_seconds=20)
    f = copy_run("dirseries")
    os.remove(os.path.join(f, "series.csv"))
    os.makedirs(os.path.join(f, "series.csv"))
    S.case("restart: series.csv a folder", [pois, "--restart", f, "--set", "run.end_time=0.02"], np_=2,
           needles=["series.csv", "not a file"], max_seconds=20)
    f = copy_run("garbageseries")
    lines = open(os.path.join(f, "series.csv")).read().splitlines()
    write(os.path.join(f, "series.csv"), lines[0] + "\n0,zero,1,2,3,4\n")
    S.case("restart: a series row with a step that is not a number", [pois, "--restart", f, "--set", "run.end_time=0.02"], np_=2,
           needles=["series.csv line 2", "not a number"], max_seconds=20)
    for key, value in (("fluid.density", "1010.0"), ("fluid.collision", '"bgk"'), ("fluid.body_force", "[0.09, 0.0]"),
                       ("boundary.top", '"periodic"'), ("fluid.mrt.s_e", "1.5")):
        extra = ["--set", "boundary.bottom=\"periodic\""] if key == "boundary.top" else []
        S.case(f"restart: the scene differs in {key}", [pois, "--restart", ck_good, "--set", f"{key}={value}",
                                                        "--set", "run.end_time=0.02"] + extra,
               np_=0, needles=["--restart", "these keys differ", key])
    S.case("restart: the grains differ (radius)", [grains, "--restart", ck_gr, "--set", "particles.grain.0.r=0.0014",
                                                  "--set", "run.steps=40"], needles=["particles.grain.0.r"])
    S.case("restart: the grains differ (contact.kn)", [grains, "--restart", ck_gr, "--set", "contact.kn=2e5",
                                                      "--set", "run.steps=40"], needles=["contact.kn"])
    ckdir = os.path.join(W, "checkpoints")
    os.makedirs(ckdir)

    def doctored(name, src, edit):
        p = os.path.join(ckdir, name, os.path.basename(src))
        os.makedirs(os.path.dirname(p))
        shutil.copy(src, p)
        with h5py.File(p, "r+") as h:
            edit(h)
        return p
    p = doctored("step_huge", ck_good, lambda h: h["state"].attrs.modify("step", np.int64(10**15)))
    S.case("restart: a step attribute of 1e15", [pois, "--restart", p, "--set", "run.end_time=0.02"], needles=["step 1000000000000000", "outside"])
    p = doctored("step_negative", ck_good, lambda h: h["state"].attrs.modify("step", np.int64(-100)))
    S.case("restart: a step attribute of -100", [pois, "--restart", p, "--set", "run.end_time=0.02"], needles=["step -100", "outside"])

    def nan_population(h):
        d = h["lattice/f3"]
        v = d[()]
        v[5, 7] = np.nan
        d[...] = v
    p = doctored("nan_population", ck_good, nan_population)
    S.case("restart: a NaN population", [pois, "--restart", p, "--set", "run.end_time=0.02"], np_=2,
           needles=["/lattice/f3", "not finite"], max_seconds=20)

    def nan_particle(h):
        d = h["particles/x"]
        v = d[()]
        v[1] = np.inf
        d[...] = v
    p = doctored("nan_particle", ck_gr, nan_particle)
    S.case("restart: an infinite particle position", [grains, "--restart", p, "--set", "run.steps=40"], np_=2,
           needles=["/particles/x", "inf"], max_seconds=20)

    # the records of a checkpoint read back: each value in its range and the scene's (issue 30)
    def set_item(path, k, value):
        def edit(h):
            d = h[path]
            v = d[()]
            v[k] = value
            d[...] = v
        return edit
    grains_restart = [grains, "--set", "run.steps=40"]
    for name, path, k, value, needles in (
            ("a grain kind 7", "particles/kind", 1, 7, ["/particles/kind of particle", "is 7", "allowed 0 free, 1 fixed, 2 driven"]),
            ("a grain kind that is not the scene's", "particles/kind", 0, 1, ["/particles/kind of particle", "(fixed)", "the scene's is 0 (free)"]),
            ("a grain radius that is not the scene's", "particles/r", 0, 0.0014, ["/particles/r of particle", "0.0014 m", "the scene's is 0.0015 m"]),
            ("a particle id twice", "particles/id", 1, 0, ["/particles/id holds particle 0 twice"]),
            ("a particle id out of range", "particles/id", 1, 9, ["/particles/id of row 1 is 9", "[0, 1]"]),
            ("an eroded flag of 3", "particles/eroded", 0, 3, ["/particles/eroded of particle", "is 3", "0 or 1"])):
        p = doctored("records_" + name.replace(" ", "_").replace("'", ""), ck_gr, set_item(path, k, value))
        S.case(f"restart: {name}", grains_restart + ["--restart", p], np_=2,
               needles=["--restart", os.path.basename(p)] + needles, max_seconds=20)
    p = doctored("builds_negative", ck_gr, lambda h: h["state"].attrs.modify("neighbour_builds", np.int64(-3)))
    S.case("restart: neighbour_builds of -3", grains_restart + ["--restart", p], needles=["neighbour_builds is -3", ">= 0"])

    def short_column(h):
        v = h["particles/vx"][()]
        del h["particles/vx"]
        h["particles"].create_dataset("vx", data=v[:1])
    p = doctored("short_column", ck_gr, short_column)
    S.case("restart: a particle column one row short", grains_restart + ["--restart", p],
           needles=["/particles/vx holds 1 values, not the 2 of 2 particles"])

    def small_plane(h):
        v = h["lattice/f3"][()]
        del h["lattice/f3"]
        h["lattice"].create_dataset("f3", data=v[:-1, :])
    p = doctored("small_plane", ck_good, small_plane)
    S.case("restart: a population plane one row short", [pois, "--restart", p, "--set", "run.end_time=0.02"], np_=2,
           needles=["/lattice/f3 is", "not the"], max_seconds=20)
    p = doctored("no_mass", ck_good, lambda h: h["state"].attrs.__delitem__("mass_initial"))
    S.case("restart: the initial mass missing", [pois, "--restart", p, "--set", "run.end_time=0.02"],
           needles=["mass_initial", "missing"])

    # step numbers in file names read back, beyond their integer type (issue 30)
    huge = "99999999999999999999"
    f = copy_run("hugestep")
    shutil.copy(ck_good, os.path.join(f, f"checkpoint_{huge}.h5"))
    S.case("restart: a folder holding checkpoint_<20 digits>.h5", [pois, "--restart", f, "--set", "run.end_time=0.02"],
           needles=[f"checkpoint_{huge}.h5", "beyond the 1e12 steps", "not a file lbdem wrote"], out=None)
    hugefile = os.path.join(ckdir, "hugename", f"checkpoint_{huge}.h5")
    os.makedirs(os.path.dirname(hugefile))
    shutil.copy(ck_good, hugefile)
    S.case("restart: a checkpoint named with 20 digits", [pois, "--restart", hugefile, "--set", "run.end_time=0.02"],
           needles=[f"checkpoint_{huge}.h5", "beyond the 1e12 steps"])
    f = copy_run("hugesnap")
    shutil.copy(str(snapshots(f)[0]), os.path.join(f, "snapshot_5000000000000.h5"))
    S.case("restart: a run folder holding snapshot_5000000000000.h5", [pois, "--restart", f, "--set", "run.end_time=0.02"],
           needles=["snapshot_5000000000000.h5", "beyond the 1e12 steps"], out=None)
    trunc = os.path.join(ckdir, "truncated", "checkpoint_00000010.h5")
    os.makedirs(os.path.dirname(trunc))
    write(trunc, open(ck_good, "rb").read()[:4000], "wb")
    S.case("restart: a truncated checkpoint", [pois, "--restart", trunc], needles=["checkpoint_00000010.h5"])
    S.case("restart: a folder without checkpoints", [pois, "--restart", os.path.join(W, "in")], needles=["no checkpoint_STEP.h5"])
    S.case("restart: no such file", [pois, "--restart", os.path.join(W, "nope.h5")], needles=["nope.h5", "no such"])
    S.case("restart: a scene file as checkpoint", [pois, "--restart", pois], needles=["poiseuille.toml"])

    # ================================================================ 5. pathological scene files
    text = open(pois).read()
    S.case("3000 nested arrays", [write(os.path.join(inp, "deep.toml"), text + "x = " + "[" * 3000 + "]" * 3000 + "\n"), "--check"],
           needles=["deep.toml", "nested more than 64"], out=None, max_seconds=5)
    S.case("3000 nested inline tables", [write(os.path.join(inp, "deep2.toml"), text + "x = " + "{a=" * 3000 + "1" + "}" * 3000 + "\n"), "--check"],
           needles=["deep2.toml", "nested more than 64"], out=None, max_seconds=5)
    S.case("a 2-million-element array in an unused key",
           [write(os.path.join(inp, "big.toml"), text + "[extra]\nbig = [" + ",".join(["0"] * 2_000_000) + "]\n"), "--check"],
           needles=["big.toml", "more than 50000 values"], out=None, max_seconds=5)
    S.case("30,000 tables", [write(os.path.join(inp, "tables.toml"), text + "".join("[[extra.t]]\nx = 1\n" for _ in range(30000))), "--check"],
           needles=["tables.toml", "more than 20000 tables"], out=None, max_seconds=5)
    S.case("a 9 MiB scene", [write(os.path.join(inp, "huge.toml"), text + ("# padding " * 100 + "\n") * 9500), "--check"],
           needles=["huge.toml", "MiB"], out=None, max_seconds=5)
    S.case("a folder as the scene", [inp, "--check"], needles=["is a folder"], out=None)
    S.case("an empty scene file", [write(os.path.join(inp, "empty.toml"), ""), "--check"], needles=["empty.toml", "domain"], out=None)
    S.case("binary garbage as scene", [write(os.path.join(inp, "garbage.toml"), bytes(range(256)) * 8, "wb"), "--check"],
           needles=["garbage.toml", "not valid TOML"], out=None)
    S.case("an unclosed multi-line string", [write(os.path.join(inp, "unclosed.toml"), text + 'x = """never closed\n'), "--check"],
           needles=["unclosed.toml", "not valid TOML"], out=None)
    S.case("a key given twice", [write(os.path.join(inp, "twice.toml"), text.replace("dx = 3.125e-5", "dx = 3.125e-5\ndx = 1e-5")), "--check"],
           needles=["twice.toml", "not valid TOML"], out=None)
    S.case("--set with 3000 nested arrays", [pois, "--check", "--set", "fluid.x=" + "[" * 3000 + "]" * 3000],
           needles=["--set 'fluid.x=...'", "nested more than 64"], out=None, max_seconds=5)
    S.case("--set with a 60,000-element array", [pois, "--check", "--set", "fluid.x=[" + ",".join(["1"] * 60000) + "]"],
           needles=["more than 50000 values"], out=None, max_seconds=5)
    S.case("a generator asked for 1e8 grains", [gen, "--check", "--set", "particles.generate={count=100000000, diameter_min=0.001, diameter_max=0.002}"],
           needles=["particles.generate.count", "[1, 10000000]"], out=None, max_seconds=5)
    S.case("a generator asked for 1e6 grains that cannot fit", [gen, "--check", "--set", "particles.generate={count=1000000, diameter_min=0.001, diameter_max=0.002}"],
           needles=["particles.generate.count", "at most", "fit"], out=None, max_seconds=5)
    # a count the densest packing takes but random placement cannot (75 % cover): refused after work
    # in proportion to what it placed, saying how far it got (issue 30)
    S.case("a generator asked for 1e6 grains at 75 % cover", [gen, "--check", "--set", "particles.generate={count=1000000, diameter_min=1.954e-5, diameter_max=1.954e-5}"],
           needles=["particles.generate.count", "placed only", "of 1000000 discs", "% of the box", "per disc placed"],
           out=None, max_seconds=90)
    S.case("a generator with a tiny diameter in the box (no giant grid)", [gen, "--check", "--set", "particles.generate={count=10, diameter_min=1e-9, diameter_max=1e-9}"],
           code=0, needles=["valid", "10 from generate"], out=None, max_seconds=10)

    # ================================================================ 4. memory
    S.case("dx = 1e-7: more memory than the machine has", [pois, "--check", "--set", "domain.dx=1e-7"],
           needles=["domain.dx = 1e-07", "GB per rank", "memory available"], out=None, max_seconds=5)
    S.case("dx = 1e-7 in a run on 2 ranks", [pois, "--set", "domain.dx=1e-7"], np_=2,
           needles=["domain.dx = 1e-07", "GB per rank"], max_seconds=15)
    S.case("dx = 1e-9: more cells than lbdem takes", [pois, "--check", "--set", "domain.dx=1e-9"],
           needles=["domain.dx", "cells", "GB"], out=None, max_seconds=5)
    S.case("grains past the memory (LBDEM_FAULT_MEMORY = 1 kB)", [grains, "--check"], env={"LBDEM_FAULT_MEMORY": "1e3"},
           needles=["grains", "GB per rank"], out=None)

    # ================================================================ 6. overflows and absurd magnitudes
    absurd = [
        (pois, "fluid.viscosity=1e300", "fluid.viscosity"), (pois, "fluid.viscosity=1e-300", "fluid.viscosity"),
        (pois, "run.end_time=1e300", "run.end_time"), (pois, "output.snapshot_interval=1e300", "output.snapshot_interval"),
        (pois, "output.series_interval=1e300", "output.series_interval"), (pois, "fluid.density=1e300", "fluid.density"),
        (pois, "fluid.density=1e-300", "fluid.density"), (pois, "fluid.tau=1e300", "fluid.tau"),
        (pois, "fluid.mrt.s_e=1e-300", "fluid.mrt.s_e"), (pois, "fluid.body_force=[1e300, 0.0]", "fluid.body_force"),
        (pois, "fluid.body_force=[1e5, 0.0]", "fluid.body_force"), (pois, "domain.dx=1e-300", "domain.dx"),
        (pois, "domain.length=1e300", "domain.length"), (pois, "fluid.viscosity=nan", "fluid.viscosity"),
        (pois, "fluid.viscosity=inf", "fluid.viscosity"), (pois, "domain.dx=-inf", "domain.dx"),
        (pois, "run.end_time=1e9", "run.end_time"), (pois, "run.steps=1000000000000000", "run.steps"),
        (pois, "checkpoint.every_minutes=1e300", "checkpoint.every_minutes"),
        (pois, "checkpoint.every_steps=-5", "checkpoint.every_steps"),
        (pois, "watchdog.max_mach=1e-300", "watchdog.max_mach"),
        (grains, "contact.kn=1e300", "contact.kn"), (grains, "contact.kn=1e-300", "contact.kn"),
        (grains, "contact.kn=1e20", "contact.kn"), (grains, "contact.ks=1e300", "contact.ks"),
        (grains, "particles.grain.0.omega=1e300", "particles.grain.0.omega"),
        (grains, "particles.grain.0.omega=1e9", "particles.grain.0.omega"),
        (grains, "particles.grain.0.velocity=[1e300, 0.0]", "particles.grain.0.velocity"),
        (grains, "particles.grain.0.velocity=[0.0, -1e5]", "particles.grain.0.velocity"),
        (grains, "particles.density=1e300", "particles.density"), (grains, "particles.density=1e-300", "particles.density"),
        (grains, "particles.gravity=[0.0, -1e300]", "particles.gravity"), (grains, "contact.friction=1e300", "contact.friction"),
        (grains, "bonds.strength=1e300", "bonds.strength"), (grains, "dem.dt=1e-300", "dem.dt"),
        (grains, "particles.erosion_threshold=1e-300", "particles.erosion_threshold"),
        (grains, "particles.grain.0.r=1e-300", "particles.grain.0.r"),
    ]
    for scene, setting, key in absurd:
        S.case(f"--set {setting}", [scene, "--check", "--set", setting], needles=[key], out=None)
    S.case("fluid.dt = 1e-20: too many steps",
           [write(os.path.join(inp, "tinydt.toml"), text.replace("tau = 0.8", "dt = 1e-20")), "--check"],
           needles=["fluid.dt", "tau"], out=None)
    S.case("a huge run on 2 ranks is refused before it starts", [pois, "--set", "run.end_time=1e300"], np_=2,
           needles=["run.end_time"], max_seconds=15)

    # ================================================================ 7. messages: misspelt keys
    for wrong, right, body in (("viscosty", "fluid.viscosity", text.replace("viscosity = 1.0e-6", "viscosty = 1.0e-6")),
                               ("densty", "fluid.density", text.replace("density = 1000.0", "densty = 1000.0")),
                               ("lenght", "domain.length", text.replace("length = 2.0e-3", "lenght = 2.0e-3")),
                               ("end_tim", "run.end_time", text.replace("end_time = 0.01", "end_tim = 0.01"))):
        p = write(os.path.join(inp, f"typo_{wrong}.toml"), body)
        S.case(f"misspelt key {wrong}", [p, "--check"], needles=[f"unknown key", wrong, f"did you mean '{right}'"], out=None)

    # ================================================================ 7. grain CSV files
    def csv_case(name, body, needles, code=2, mode="w"):
        p = write(os.path.join(inp, "csv", name + ".csv"), body, mode)
        sc = write(os.path.join(inp, "csv", name + ".toml"), CSV_SCENE.format(file=p))
        S.case(f"grain CSV: {name}", [sc, "--check"], code=code, needles=needles, out=None)
    csv_case("empty", "", ["empty.csv", "is empty"])
    csv_case("header_only", "x,y,r\n", ["header_only.csv", "no grain rows"])
    csv_case("comments_only", "# nothing\n# here\n", ["comments_only.csv", "no grain rows"])
    csv_case("reordered_header", "r,x,y\n0.0015,0.005,0.005\n0.0015,0.012,0.005\n", ["valid", "2 from csv"], code=0)
    csv_case("reordered_header_wrong", "r,x,y\n0.005,0.0015,0.005\n", ["not inside the domain"])
    csv_case("extra_columns", "0.005,0.005,0.0015,free,0,0,0,7\n", ["extra_columns.csv line 1", "8 values"])
    csv_case("header_extra_column", "x,y,r,z\n0.005,0.005,0.0015,1\n", ["line 1", "unknown column 'z'"])
    csv_case("header_missing_r", "x,y\n0.005,0.005\n", ["line 1", "no column 'r'"])
    csv_case("header_twice", "x,y,r,x\n0.005,0.005,0.0015,0.1\n", ["line 1", "'x' appears twice"])
    csv_case("bom", "\ufeffx,y,r\n0.005,0.005,0.0015\n", ["valid", "1 from csv"], code=0)
    csv_case("crlf", "x,y,r\r\n0.005,0.005,0.0015\r\n", ["valid", "1 from csv"], code=0)
    csv_case("nan", "x,y,r\nnan,0.005,0.0015\n", ["nan.csv line 2", "x = nan", "finite"])
    csv_case("inf_radius", "x,y,r\n0.005,0.005,inf\n", ["inf_radius.csv line 2", "r = inf"])
    csv_case("huge_speed", "x,y,r,kind,vx\n0.005,0.005,0.0015,free,1e300\n", ["huge_speed.csv line 2", "vx"])
    csv_case("huge_spin", "x,y,r,kind,vx,vy,omega\n0.005,0.005,0.0015,free,0,0,1e9\n", ["huge_spin.csv line 2", "omega"])
    csv_case("kind_out_of_range", "x,y,r,kind\n0.005,0.005,0.0015,floating\n", ["line 2", "kind 'floating'"])
    csv_case("too_few_values", "x,y,r\n0.005,0.005\n", ["line 2", "2 values"])
    csv_case("text_value", "x,y,r\n0.005,0.005,1.5mm\n", ["line 2", "'1.5mm' is not a number"])
    csv_case("binary", bytes(range(1, 256)), ["binary.csv line 1"], mode="wb")
    os.makedirs(os.path.join(inp, "csv", "adir.csv"))
    S.case("grain CSV: a folder", [write(os.path.join(inp, "csv", "adir.toml"), CSV_SCENE.format(file=os.path.join(inp, "csv", "adir.csv"))), "--check"],
           needles=["adir.csv", "is a folder"], out=None)
    S.case("grain CSV: file key missing", [write(os.path.join(inp, "csv", "nofile.toml"), CSV_SCENE.replace('file = "{file}"\n', "")), "--check"],
           needles=["particles.file", "required"], out=None)

    # ================================================================ 7. bed files
    def bed(name, n=2, edit=None, groups=True):
        p = os.path.join(inp, "beds", name + ".h5")
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with h5py.File(p, "w") as h:
            if groups:
                g = h.create_group("particles")
                cols = {"id": np.arange(n, dtype=np.int64), "x": np.array([0.005, 0.012][:n]),
                        "y": np.array([0.005, 0.005][:n]), "r": np.full(n, 0.0015), "kind": np.zeros(n, dtype=np.int64),
                        "vx": np.zeros(n), "vy": np.zeros(n), "omega": np.zeros(n)}
                if edit:
                    edit(cols)
                for k, v in cols.items():
                    g.create_dataset(k, data=v)
                g.attrs["count"] = n
        return write(os.path.join(inp, "beds", name + ".toml"), BED_SCENE.format(file=p))
    S.case("bed: kind 7", [bed("kind7", edit=lambda c: c["kind"].__setitem__(1, 7)), "--check"], needles=["kind7.h5", "particle 1", "kind 7"], out=None)
    S.case("bed: kind -1", [bed("kindneg", edit=lambda c: c["kind"].__setitem__(0, -1)), "--check"], needles=["particle 0", "kind -1"], out=None)
    S.case("bed: NaN x", [bed("nanx", edit=lambda c: c["x"].__setitem__(0, np.nan)), "--check"], needles=["nanx.h5", "x = nan"], out=None)
    S.case("bed: infinite omega", [bed("infomega", edit=lambda c: c["omega"].__setitem__(0, np.inf)), "--check",
                                   "--set", "particles.at_rest=false"], needles=["infomega.h5", "omega"], out=None)
    S.case("bed: no /particles", [bed("nogroup", groups=False), "--check"], needles=["nogroup.h5"], out=None)
    S.case("bed: ids not dense", [bed("sparse", edit=lambda c: c["id"].__setitem__(1, 5)), "--check"], needles=["sparse.h5", "ids"], out=None)
    S.case("bed: an id twice", [bed("twice", edit=lambda c: c["id"].__setitem__(1, 0)), "--check"], needles=["twice.h5", "id 0 appears twice"], out=None)
    S.case("bed: no particles", [bed("nobody", n=0), "--check"], needles=["nobody.h5", "holds no particles"], out=None)
    S.case("bed: negative radius", [bed("negr", edit=lambda c: c["r"].__setitem__(0, -0.001)), "--check"], needles=["negr.h5", "radius"], out=None)
    os.makedirs(os.path.join(inp, "beds", "adir.h5"))
    S.case("bed: a folder", [write(os.path.join(inp, "beds", "adir.toml"), BED_SCENE.format(file=os.path.join(inp, "beds", "adir.h5"))), "--check"],
           needles=["adir.h5"], out=None)
    S.case("output.bed naming a path outside the folder", [grains, "--set", 'output.bed="../../sentinel.txt"'],
           needles=["output.bed", "plain file name"])
    S.case("output.bed naming lbdem's run.json", [grains, "--set", 'output.bed="run.json"'], needles=["output.bed"])

    # ================================================================ options
    S.case("unknown option", [pois, "--frobnicate"], needles=["--frobnicate"], out=None)
    S.case("two scene files", [pois, grains], needles=["more than one scene"], out=None)
    S.case("no scene file", [], needles=["no scene file"], out=None)
    S.case("--out without a value", [pois, "--out"], needles=["--out needs a value"], out=None)
    S.case("--set through a number", [pois, "--check", "--set", "fluid.density.x=1"], needles=["fluid.density", "not a table"], out=None)
    S.case("--set index past the end", [grains, "--check", "--set", "particles.grain.5.r=0.001"], needles=["index 5"], out=None)

    # one command-line value, one value (issue 30): no line break that carries more keys or a table
    # header into the scene, no index beyond its integer type
    S.case("--set with a table header after a line break", [pois, "--check", "--set", "fluid.tau=0.6\n[run]\nsteps=5"],
           needles=["--set 'fluid.tau=0.6|[run]|steps=5'", "more than one TOML value"], out=None)
    S.case("--set with a second key after a line break", [pois, "--check", "--set", "fluid.tau=0.6\nrun.steps=5"],
           needles=["--set 'fluid.tau=", "more than one TOML value"], out=None)
    S.case("--set with a bare word and a line break", [grains, "--check", "--set", "output.bed=bed.h5\n"],
           needles=["--set 'output.bed=bed.h5|'", "line break"], out=None)
    S.case("--set index beyond a 64-bit integer", [grains, "--check", "--set", "particles.grain.99999999999999999999.r=0.001"],
           needles=["index 99999999999999999999", "past the end"], out=None)
    S.case("output.track listing a grain twice", [grains, "--check", "--set", "output.track=[1, 0, 1]"],
           needles=["output.track", "1 is listed twice"], out=None)

    # ================================================================ 2. no hang: an error on one rank only
    out1 = os.path.join(W, "out_rank1")
    S.case("an error on rank 1 only (rank 0 waits in a collective call)", [pois, "--out", out1], np_=2, code=2,
           env={"LBDEM_FAULT_RANK_ERROR": "1"}, needles=["fault injection", "on rank 1 only"], max_seconds=20, out=None,
           may_change=[out1])
    out0 = os.path.join(W, "out_rank0")
    S.case("an error on rank 0 only (rank 1 waits in a collective call)", [pois, "--out", out0], np_=2, code=2,
           env={"LBDEM_FAULT_RANK_ERROR": "0"}, needles=["fault injection", "on rank 0 only"], max_seconds=20, out=None,
           may_change=[out0])

    # ================================================================ faults: a full disk, signals, a killed rank
    full = os.path.join(W, "full")
    os.makedirs(full)
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=3m", "tmpfs", full], stderr=subprocess.PIPE).returncode == 0
    cav_snap = write(os.path.join(inp, "cavity_snapshots.toml"), CAVITY.format(steps=4000, snap=0.0001, ckpt=20))
    cav_ckpt = write(os.path.join(inp, "cavity_checkpoints.toml"), CAVITY.format(steps=4000, snap=0.0, ckpt=10))
    if not mounted:
        S.skip("full disk (snapshots)", "cannot mount a tmpfs here (needs root or CAP_SYS_ADMIN)")
        S.skip("full disk (checkpoints rotating)", "cannot mount a tmpfs here")
    else:
        try:
            for name, scene, size in (("snapshots", cav_snap, "3m"), ("checkpoints rotating", cav_ckpt, "2m")):
                for e in os.listdir(full):
                    shutil.rmtree(os.path.join(full, e), ignore_errors=True)
                subprocess.run(["mount", "-o", f"remount,size={size}", full])
                out = os.path.join(full, "run")

                def disk_checks(msg, out=out, name=name):
                    names = os.listdir(out) if os.path.isdir(out) else []
                    snaps = sorted(n for n in names if n.startswith("snapshot_") and n.endswith(".h5"))
                    ckpts = sorted(n for n in names if n.startswith("checkpoint_") and n.endswith(".h5"))
                    S.ok("output failed" in msg and "No space left" in msg or "disk full" in msg,
                         f"full disk ({name}): reported as an output failure")
                    S.ok(not [n for n in names if n.endswith(".tmp")], f"full disk ({name}): no partial .tmp file left")
                    S.ok(snaps and readable(os.path.join(out, snaps[-1])), f"full disk ({name}): the last snapshot {snaps[-1:]} reads")
                    S.ok(ckpts and all(readable(os.path.join(out, c)) for c in ckpts),
                         f"full disk ({name}): the checkpoints {ckpts} read")
                S.case(f"full disk on a {size} tmpfs ({name})", [scene, "--out", out, "--quiet"], np_=2, code=4,
                       max_seconds=30, out=None, after=disk_checks)
        finally:
            subprocess.run(["umount", full])

    long_cav = write(os.path.join(inp, "cavity_long.toml"), CAVITY.format(steps=400000, snap=0.0, ckpt=0))

    def stop_case(name, delay, sig, twice=False, group=False):
        S.count += 1
        out = os.path.join(W, "stop_" + name.replace(" ", "_"))
        before = tree(W, skip={out, full})
        p = subprocess.Popen(S.cmd([long_cav, "--out", out, "--quiet"], 2), cwd=W, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, start_new_session=True)
        time.sleep(delay)
        t = time.time()
        (os.killpg if group else os.kill)(p.pid, sig)
        if twice:
            time.sleep(0.005)
            (os.killpg if group else os.kill)(p.pid, sig)
        try:
            msg, _ = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            msg, _ = p.communicate()
        seconds = time.time() - t
        time.sleep(0.5)
        left = pids_matching(out, start=S.lbdem)
        S.ok(not left, f"stop ({name}): no rank left running")
        kill_all(left + pids_matching(out, start="mpirun"))
        names = os.listdir(out) if os.path.isdir(out) else []
        ckpts = sorted(n for n in names if n.startswith("checkpoint_") and n.endswith(".h5"))
        S.ok(p.returncode == 5, f"stop ({name}): exit status 5 from the launcher (got {p.returncode}, {seconds:.1f} s after the signal)")
        S.ok(len(ckpts) == 1 and readable(os.path.join(out, ckpts[0])), f"stop ({name}): one checkpoint, readable ({ckpts})")
        S.ok(not [n for n in names if n.endswith(".tmp")], f"stop ({name}): no .tmp file left")
        rec = read_run(out) if os.path.exists(os.path.join(out, "run.json")) else {}
        S.ok(rec.get("status") == "interrupted", f"stop ({name}): run.json says interrupted")
        changed = changes(before, tree(W, skip={out, full}))
        S.ok(not changed, f"stop ({name}): nothing else changed ({changed[:4]})")
        if p.returncode != 5:
            print("      output was: " + msg.strip()[:600])
    stop_case("SIGTERM early", 0.1, signal.SIGTERM)
    stop_case("SIGTERM late", 3.0, signal.SIGTERM)
    stop_case("two SIGTERMs 5 ms apart", 2.0, signal.SIGTERM, twice=True)
    stop_case("SIGINT", 2.0, signal.SIGINT)
    stop_case("Ctrl-C to the process group", 2.0, signal.SIGINT, group=True, twice=True)
    stop_case("SIGHUP", 2.0, signal.SIGHUP)

    # a rank killed: the job ends within seconds, the checkpoint written before is complete
    S.count += 1
    out = os.path.join(W, "killed")
    kill_cav = write(os.path.join(inp, "cavity_kill.toml"), CAVITY.format(steps=400000, snap=0.0, ckpt=2000))
    p = subprocess.Popen(S.cmd([kill_cav, "--out", out, "--quiet"], 2), cwd=W, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, start_new_session=True)
    ranks = []
    for _ in range(100):
        time.sleep(0.1)
        ranks = pids_matching(kill_cav, start=S.lbdem)
        if len(ranks) >= 2 and glob.glob(os.path.join(out, "checkpoint_*.h5")):
            break
    time.sleep(0.3)
    t = time.time()
    if ranks:
        os.kill(ranks[-1], signal.SIGKILL)
    try:
        msg, _ = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        msg, _ = p.communicate()
    seconds = time.time() - t
    kill_all(pids_matching(kill_cav, start=S.lbdem) + pids_matching(kill_cav, start="mpirun"))
    ckpts = sorted(glob.glob(os.path.join(out, "checkpoint_*.h5")))
    S.ok(p.returncode not in (0, 5) and seconds < 20, f"a rank killed: the job ends at once, failed (status {p.returncode}, {seconds:.1f} s)")
    S.ok(ckpts and readable(ckpts[-1]), f"a rank killed: the last complete checkpoint reads ({[os.path.basename(c) for c in ckpts[-1:]]})")

    print(f"{S.count} hostile cases ({len(S.skipped)} skipped), {time.time() - t0:.0f} s")
    print(f"hostile input: {'all checks hold' if not S.fails else str(len(S.fails)) + ' failures'}")
    os.chmod(ro, 0o755)
    return 1 if S.fails else 0


if __name__ == "__main__":
    sys.exit(main())
