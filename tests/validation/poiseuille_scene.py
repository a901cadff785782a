#!/usr/bin/python3
"""cases/poiseuille.toml run as a user runs it: at -np 2 the last snapshot's /fields/ux matches
the analytic parabola u(y) = g y (H - y) / (2 nu) to a relative L2 error below 2e-3 (the scene has
32 cells across; the bounce-back wall error is 1.3e-3 there), and at -np 1 and -np 3 the /fields
datasets are bitwise identical to those at -np 2."""
import argparse
import os
import shutil
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "mpi"))
from common import check, run  # noqa: E402
from lbdem import read_snapshot, snapshots  # noqa: E402

BOUND = 2e-3


def main():
    ap = argparse.ArgumentParser()
    for k in ("lbdem", "mpirun", "work", "scene"):
        ap.add_argument("--" + k, required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    fails = []
    data = {}
    for n in (2, 1, 3):
        out = os.path.join(a.work, f"np{n}")
        code, so, se = run(a.mpirun, a.lbdem, n, [a.scene, "--out", out, "--quiet"])
        check(code == 0, f"poiseuille scene runs at -np {n}", fails)
        if code:
            print(se)
            return 1
        data[n] = [read_snapshot(s).fields for s in snapshots(out)]
    last = data[2][-1]
    ux = last["ux"]
    ny = ux.shape[0]
    H, nu, g = 1.0e-3, 1.0e-6, 0.08
    y = (np.arange(ny) + 0.5) * H / ny
    ua = g * y * (H - y) / (2 * nu)
    err = np.sqrt(np.sum((ux - ua[:, None]) ** 2) / np.sum(np.broadcast_to(ua[:, None], ux.shape) ** 2))
    print(f"      relative L2 error of /fields/ux against the parabola: {err:.3e} (bound {BOUND})")
    check(err < BOUND, "ux matches the analytic parabola", fails)
    for n in (1, 3):
        same = len(data[n]) == len(data[2]) and all(
            all(d[k].tobytes() == r[k].tobytes() for k in r) for d, r in zip(data[n], data[2]))
        check(same, f"/fields bitwise identical at -np {n} and -np 2", fails)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
