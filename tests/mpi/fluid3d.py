#!/usr/bin/env python3
"""The D3Q19 fluid gives the same bits at -np 1, 2 and 3, on slabs and on METIS blocks cut in three
axes: lbdem-validate-3d's field hash (density and velocity gathered in global order) of the square
duct (walls on four faces, their edges, a body force, periodic x) and of the periodic Taylor-Green
cube, with MRT and BGK."""
import re
import sys

from common import arguments, check, run


def main():
    a = arguments()
    failures = []
    for case, n in (("duct_poiseuille", "8"), ("taylor_green", "12")):
        for collision in ("mrt", "bgk"):
            hashes = {}
            for np_, parts in ((1, []), (2, []), (3, []), (2, ["--metis", "4"]), (3, ["--metis", "4"])):
                key = f"-np {np_}" + (" metis" if parts else "")
                code, out, err = run(a.mpirun, a.lbdem, np_, [case, "--resolutions", n, "--collision", collision,
                                                             "--hash"] + parts)
                m = re.search(r"RESULT case=\S+ n=\d+ hash=([0-9a-f]+)", out)
                if m:
                    hashes[key] = m.group(1)
                else:
                    check(False, f"{case} {collision} {key}: no hash (exit {code}): {err.strip()[-300:]}", failures)
            same = len(set(hashes.values())) == 1 and len(hashes) == 5
            check(same, f"{case} {collision}: the same fields on slabs at -np 1, 2, 3 and METIS 4^3 blocks at "
                        f"-np 2, 3 ({hashes})", failures)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
