"""Gathers the validation tables (build/validation/*.csv, written by ctest's validation.* cases)
into docs/validation.md with a plot of error against run time (validation_error_vs_time.png).

Each table has the columns case, resolution, l2_error, wall_seconds, mlups, ranks, bound, order, and may
have a column value (the quantity compared, e.g. a Reynolds number), shown before the error.
Exit code 0, or 2 when there is no table or a table lacks a column or a number (file and line named).
"""
from __future__ import annotations

import argparse
import csv
import glob
import os
import platform
import subprocess
import sys
from typing import Dict, List, Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from . import _cli  # noqa: E402
from .errors import ReadError  # noqa: E402

__all__ = ["COLUMNS", "NOTES", "VALUE", "WHAT", "main", "read_tables", "write_report"]

COLUMNS = ("case", "resolution", "l2_error", "wall_seconds", "mlups", "ranks", "bound", "order")
WHAT = {
    "poiseuille_force": "plane Poiseuille, body force (Guo), periodic x, bounce-back walls; steady state",
    "poiseuille_pressure": "plane Poiseuille, pressure ends (non-equilibrium extrapolation), L = 2H; steady state",
    "couette": "impulsively started Couette (moving-wall bounce-back), series solution at t = 0.1 H^2/nu",
    "taylor_green": "Taylor-Green vortex, fully periodic, at half amplitude t = ln2/(2 nu k^2)",
    "disc_channel": "fluid-particle coupling: fixed disc in a channel (Schaefer & Turek 1996, 2D-1, Re = 20), "
                    "Bouzidi bounce-back and Wen et al. momentum exchange; error = relative error of the drag "
                    "coefficient against C_D = 5.5795 after 40 s; resolution = D/dx; tau = 0.6",
    "couette_disc": "coupling: circular Couette flow, a disc (R1 = 1 cm) turning at 1 rad/s inside a fixed ring "
                    "(R2 = 2 cm), both with Bouzidi bounce-back; error = L2 of u_theta against A r + B/r; "
                    "resolution = R1/dx; tau = 0.8",
    "couette_disc_torque": "the same: relative error of the torque on the disc against "
                           "-4 pi rho nu Omega R1^2 R2^2 / (R2^2 - R1^2)",
    "galilean_disc": "coupling: Galilean invariance in a periodic box, a fixed disc in fluid at 0.02 m/s against a "
                     "disc driven at -0.02 m/s through fluid at rest (Re = 20); error = relative difference of "
                     "the mean drag over t = 0.5-2 s; resolution = D/dx; tau = 0.56",
    "translating_disc": "coupling: a disc driven at 0.1 m/s along a closed channel 4 D wide (Re = 10); error = "
                        "relative difference of the mean drag (t = 0.6-1 s) from the Richardson value of the two "
                        "finest resolutions; resolution = D/dx",
    "sedimenting_disc": "coupling, a published moving-particle benchmark: a free disc sedimenting in a closed "
                        "channel (Glowinski et al. 2001, J. Comput. Phys. 169; Wan & Turek 2006, Int. J. Numer. "
                        "Meth. Fluids 51; cases/sedimenting_disc.toml: 2 cm x 6 cm, D = 2.5 mm released from "
                        "(1 cm, 4 cm), rho_s/rho_f = 1.25, nu = 1e-5 m^2/s); value = Re_max = rho_s U_max D / mu "
                        "(the reading of the literature's definition that a channel 8 D wide allows, see "
                        "docs/coupling.md); error = relative difference from Re_max = 17.3, the literature "
                        "giving 17.15-17.45; resolution = D/dx; tau = 0.6; order: of U_max between the three "
                        "resolutions (the error against the literature does not fall with them)",
    "duct_poiseuille_3d": "3D (D3Q19 MRT, lbdem-validate-3d): a square duct N x N, periodic along x (6 cells), "
                          "no-slip walls on its four faces and their edges by half-way bounce-back, driven by a "
                          "body force (Guo); steady state against the series solution; slabs across x; lattice "
                          "units, tau = 0.8, centre-line speed 0.03 (16 / N)",
    "taylor_green_3d": "3D (D3Q19 MRT, lbdem-validate-3d): the Taylor-Green vortex u = U (sin x cos y cos z, "
                       "-cos x sin y cos z, 0) in a periodic cube of N^3 cells at Re = 0.16, to half amplitude, "
                       "against the linear decay exp(-3 nu k^2 t); slabs across x; tau = 0.8",
    "settling_disc": "coupling: a free disc settling in a closed channel (cases/settling_disc.toml, rho_s/rho_f "
                     "= 1.01, no published number); error = relative difference of the mean velocity over "
                     "2.0-2.6 s from the Richardson value; resolution = D/dx (the extrapolation is uncertain)",
}
# the column `value` of a table (optional): what it holds
VALUE = {"sedimenting_disc": "Re_max"}
# a paragraph after a case's table: its reference, where the numbers come from, what is open
NOTES = {
    "sedimenting_disc":
        "Reference: Re_max ~ 17.3, the largest particle Reynolds number of the fall; 17.15-17.45 between the "
        "meshes and methods of Glowinski, Pan, Hesla, Joseph & Periaux (2001, J. Comput. Phys. 169, 363-426) and "
        "Wan & Turek (2006, Int. J. Numer. Meth. Fluids 51, 531-566), the case also being the low-Re case of "
        "Wang, Fan & Luo (2008, Int. J. Multiphase Flow 34, section 3.1). These numbers and the parameters are "
        "as two public codes that reproduce the benchmark quote them (a settling-disk check of a DG solver, "
        "an IB-LBM study's scenario file); the papers' tables were not readable here, so the values and the "
        "definition are to be checked against them. Definition: the quoting codes write Re = U D / nu, "
        "which here gives 13.82, 13.93, 13.95 (-20 %); but Re = 17.3 with rho_f means U_max = 69 mm/s and "
        "C_D = 2 (rho_s - rho_f) g (pi D^2/4) / (rho_f U^2 D) = 2.0, below the unbounded cylinder's 2.2 at that "
        "Re (White's fit to the cylinder data), which a channel 8 D wide cannot give: walls only add drag. With "
        "rho_s, U_max = 55.4 mm/s and C_D = 3.1, 1.3 times the unbounded value at Re_f = 13.8 (lbdem's "
        "rho_s = 1.01 disc: 1.13 times at Re = 34; its fixed-disc drag is within 0.2 % of Schaefer & Turek). "
        "The test compares rho_s U_max D / mu with 17.3 "
        "and bounds it at 2 % (the literature's spread is 1.7 %). U_max = 55.26, 55.73, 55.79 mm/s at "
        "t = 0.52, 0.59, 0.61 s; Richardson 17.445; the error against 17.3 grows with resolution (-0.18, +0.68, "
        "+0.78 %) while the value converges (order 2.6): the converged value lies at the top of the literature's "
        "range. The disc lands (gap below 0.05 D) at t = 0.79 s at every resolution.",
}


def read_tables(src: str) -> Dict[str, List[Dict[str, str]]]:
    """The rows of every *.csv in src by case, in file order; a missing column or a value that is
    not a number is a ReadError naming the file and the line."""
    if not os.path.isdir(src):
        raise ReadError(src, "no such folder (run ctest -R validation first, or name the folder of the tables)")
    rows: Dict[str, List[Dict[str, str]]] = {}
    for path in sorted(glob.glob(os.path.join(src, "*.csv"))):
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
            if missing:
                raise ReadError(path, f"has no column {', '.join(missing)}: not a validation table")
            for n, r in enumerate(reader, start=2):
                for c in COLUMNS[1:]:
                    try:
                        float(r[c])
                    except (TypeError, ValueError):
                        raise ReadError(path, f"line {n}, column {c}: {r[c]!r} is not a number") from None
                rows.setdefault(r["case"], []).append(r)
    if not rows:
        raise ReadError(src, "no validation tables (*.csv) here: run ctest -R validation first")
    return rows


def write_report(rows: Dict[str, List[Dict[str, str]]], docs: str) -> None:
    """Writes DOCS/validation.md and DOCS/validation_error_vs_time.png from the tables' rows."""
    os.makedirs(docs, exist_ok=True)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for case, rs in rows.items():
        n = [int(r["resolution"]) for r in rs]
        e = [float(r["l2_error"]) for r in rs]
        t = [max(float(r["wall_seconds"]), 1e-4) for r in rs]
        ax[0].loglog(t, e, "o-", label=case)
        ax[1].loglog(n, e, "o-", label=case)
    ax[0].set_xlabel("wall seconds (ranks as in the table)")
    ax[0].set_ylabel("relative error (L2 of velocity; C_D for disc_channel)")
    ax[0].set_title("error against run time")
    ax[1].set_xlabel("cells across H (across D for disc_channel)")
    ax[1].set_title("error against resolution")
    ref = [16, 64]
    ax[1].loglog(ref, [1e-2 * (16 / x) ** 2 for x in ref], "k--", label="slope -2")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(docs, "validation_error_vs_time.png")
    fig.savefig(png, dpi=110)
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    except OSError:
        commit = "?"
    out = ["# Fluid validation: error against run time", "",
           "Generated by `io/validation_report.py` from the tables that `ctest -R validation` writes",
           f"(commit {commit}, {platform.node()}, {os.cpu_count()} cores). Diffusive scaling: tau = 0.8 fixed,",
           "so u_lb ~ 1/N and dt ~ dx^2; H = 1 mm, nu = 1e-6 m^2/s, U = 1 mm/s (Re = 1), MRT collision",
           "(s_e = 1.64, s_eps = 1.54, s_q = 1.9). Error: relative L2 norm of the velocity over all cells.",
           "Each test asserts the finest error below its bound and a least-squares order >= 1.8.", "",
           f"![error against run time]({os.path.basename(png)})", ""]
    for case, rs in rows.items():
        out += [f"## {case}", "", WHAT.get(case, ""), "",
                f"ranks: {rs[0]['ranks']}, bound at the finest resolution: {float(rs[0]['bound']):.1e}, "
                f"observed order (least squares): {float(rs[0]['order']):.3f}", "",
                ]
        value = all((r.get("value") or "").strip() for r in rs)
        if value:
            out += [f"| resolution | {VALUE.get(case, 'value')} | error | wall seconds | MLUPS |",
                    "|---:|---:|---:|---:|---:|"]
        else:
            out += ["| resolution | L2 error | wall seconds | MLUPS |", "|---:|---:|---:|---:|"]
        for r in rs:
            v = f" {r['value']} |" if value else ""
            out.append(f"| {r['resolution']} |{v} {float(r['l2_error']):.4e} | {float(r['wall_seconds']):.3f} | "
                       f"{float(r['mlups']):.1f} |")
        out.append("")
        if case in NOTES:
            out += [NOTES[case], ""]
    out += ["MLUPS here include start-up and diagnostics of short runs; see `docs/performance.md` for",
            "the benchmark of the update itself.", ""]
    with open(os.path.join(docs, "validation.md"), "w") as f:
        f.write("\n".join(out))
    print(f"wrote {os.path.join(docs, 'validation.md')} and {png}")


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], epilog="\n".join(__doc__.split("\n")[2:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv_dir", nargs="?", default="build/validation", metavar="CSV_DIR",
                    help="folder of the validation tables (default build/validation)")
    ap.add_argument("docs_dir", nargs="?", default="docs", metavar="DOCS_DIR",
                    help="where validation.md and the figure go (default docs)")
    return ap


def main(argv: Optional[List[str]] = None) -> int:
    """The command line: validation_report.py [CSV_DIR] [DOCS_DIR]; returns the exit code."""
    ap = parser()

    def body(a: argparse.Namespace) -> int:
        write_report(read_tables(a.csv_dir), a.docs_dir)
        return 0
    return _cli.run(ap, body, argv)


if __name__ == "__main__":
    sys.exit(main())
