"""The README's Python install command, run as written (twice: it must be idempotent) in a fresh
folder holding a copy of io/python, then the package from the venv it makes: lbdem and every reader
module import with matplotlib unimportable, the plotting modules import with Debian's matplotlib,
matplotlib is the "plot" extra and not a requirement, and each console script answers --help.

usage: python_venv.py --readme README.md --package io/python --work DIR
"""
import argparse
import os
import shutil
import subprocess
import sys
import textwrap

PREFIX = "/usr/bin/python3 -m venv "  # the README's command is the one line that starts so
PLOTTING = {"plot", "validation_report"}  # the modules that import matplotlib at their top
SCRIPTS = ["lbdem-plot", "lbdem-sweep-table", "lbdem-validation-report"]


def readme_command(readme):
    with open(readme, encoding="utf-8") as f:
        lines = [line.strip() for line in f if line.startswith(PREFIX)]
    if len(lines) != 1:
        sys.exit(f"{readme}: {len(lines)} lines start with '{PREFIX}', expected the one install command")
    return lines[0]


def run(cmd, cwd, env, shell=False):
    r = subprocess.run(cmd, cwd=cwd, env=env, shell=shell, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {cmd}\n{r.stdout}{r.stderr}")
    return r.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--readme", required=True)
    ap.add_argument("--package", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    command = readme_command(a.readme)
    print("README:", command)

    work = os.path.abspath(a.work)
    shutil.rmtree(work, ignore_errors=True)
    shutil.copytree(a.package, os.path.join(work, "io", "python"),
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info", "build"))
    # a newcomer's shell: no venv active, no PYTHONPATH, no user site
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PYTHONNOUSERSITE"] = "1"
    for attempt in ("first", "again"):
        run(command, work, env, shell=True)
        print(f"install ({attempt}): ok")

    python = os.path.join(work, "build", "python", "bin", "python")
    source = os.path.join(work, "io", "python", "lbdem")
    check = textwrap.dedent(f"""
        import importlib, importlib.metadata, pkgutil, sys
        assert sys.prefix != sys.base_prefix, "not a venv"
        sys.modules["matplotlib"] = None  # unimportable: the readers must not need it
        import lbdem
        assert lbdem.__file__.startswith({source!r}), "not the editable source: " + lbdem.__file__
        readers = sorted(m.name for m in pkgutil.iter_modules(lbdem.__path__) if m.name not in {PLOTTING!r})
        for name in readers:
            importlib.import_module("lbdem." + name)
        for name in {sorted(PLOTTING)!r}:
            try:
                importlib.import_module("lbdem." + name)
            except ImportError:
                pass
            else:
                raise AssertionError("lbdem." + name + " imported without matplotlib")
        print("without matplotlib:", ", ".join(readers))
        del sys.modules["matplotlib"]
        for name in {sorted(PLOTTING)!r}:
            importlib.import_module("lbdem." + name)
        print("with matplotlib:", ", ".join({sorted(PLOTTING)!r}))
        requires = importlib.metadata.requires("lbdem")
        needed = sorted(r for r in requires if "extra" not in r)
        assert needed == ["h5py", "numpy"], requires
        plot = [r.split(";")[0].strip() for r in requires if "extra" in r and "plot" in r.split(";")[1]]
        assert plot == ["matplotlib"], requires
        print("requires:", ", ".join(requires))
    """)
    sys.stdout.write(run([python, "-c", check], work, env))
    for script in SCRIPTS:
        out = run([os.path.join(work, "build", "python", "bin", script), "--help"], work, env)
        print(f"{script} --help:", out.splitlines()[0])
    print("python.install: ok")


if __name__ == "__main__":
    main()
