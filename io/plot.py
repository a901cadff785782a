#!/usr/bin/python3
"""Figures of the jet erosion test, in the manner of the seed paper (Debian's matplotlib and h5py).

Usage:
  python3 io/plot.py RUN_DIR [RUN_DIR...]          figures of each run, written into its folder
  python3 io/plot.py --sweep OUT_DIR RUN_DIR...    also the sweep figure (Fig. 5b) into OUT_DIR

Per run (from snapshot_*.h5, series.csv and run.json):
  fig3a_profiles.png   ux, uy, |u| and p along the control section A-A' (one row above the initial
                       bed surface) against (x - x_jet)/H, averaged over the snapshots of the window
                       from the end of the jet's ramp until 1 % of the bed is eroded (at least 0.1 s):
                       the jet at full speed over a still flat bed
  fig3b_surface_force.png  hydraulic force |F| on the surface grains (the top grain of every D-wide
                       column of the initial bed) against (x - x_jet)/H, same window
  fig4_bed.png         bed images at four times: grains intact (brown) or eroded (red), intact bonds
  fig5a_final.png      the last snapshot: eroded against intact grains
  clusters.csv         per snapshot: eroded grains, detached clusters (connected components of intact
                       bonds among eroded grains, size >= 2), single grains, largest cluster size
  scour.csv            per snapshot and D-wide column: surface height of the intact bed
fig5b_eroded_fraction.png, eroded mass fraction against time for every run given: into OUT_DIR with
--sweep, otherwise into the first run's folder.
"""
import csv
import glob
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def snapshots(run):
    return sorted(glob.glob(os.path.join(run, "snapshot_*.h5")))


def scene_values(run):
    """Jet axis x_jet, nozzle height and initial bed surface from run.json (the resolved scene)."""
    with open(os.path.join(run, "run.json")) as f:
        j = json.load(f)
    sc = j.get("scene", {})
    length = float(sc.get("domain.length", 0.0))
    height = float(sc.get("domain.height", 0.0))
    x_jet = 0.5 * length
    lo, hi = sc.get("boundary.top.1.from"), sc.get("boundary.top.1.to")
    if lo is not None and hi is not None:
        x_jet = 0.5 * (float(lo) + float(hi))
    ramp = float(sc.get("boundary.top.1.ramp_time", 0.0))
    return j, length, height, x_jet, ramp


def read_particles(h):
    p = h["particles"]
    out = {k: p[k][:] for k in ("id", "x", "y", "r", "vx", "vy", "eroded") if k in p}
    for k in ("hfx", "hfy"):
        if k in p:
            out[k] = p[k][:]
    return out


def read_bonds(h):
    if "bonds" not in h:
        return None
    b = h["bonds"]
    return {k: b[k][:] for k in ("i", "j", "intact")}


def surface_grains(p, width):
    """Index of the top grain of each column of the given width (the bed surface)."""
    cols = np.floor(p["x"] / width).astype(int)
    top = {}
    for k, c in enumerate(cols):
        if c not in top or p["y"][k] + p["r"][k] > p["y"][top[c]] + p["r"][top[c]]:
            top[c] = k
    return np.array([top[c] for c in sorted(top)])


def clusters(p, bonds):
    """Connected components of intact bonds among eroded grains: (eroded, clusters>=2, singles, largest)."""
    ids = p["id"]
    eroded = set(ids[p["eroded"] > 0].tolist())
    parent = {i: i for i in eroded}

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    if bonds is not None:
        for a, b, ok in zip(bonds["i"], bonds["j"], bonds["intact"]):
            a, b = int(a), int(b)
            if ok and a in parent and b in parent:
                ra, rb = find(a), find(b)
                if ra != rb:
                    parent[ra] = rb
    sizes = {}
    for i in eroded:
        r = find(i)
        sizes[r] = sizes.get(r, 0) + 1
    s = list(sizes.values())
    return len(eroded), sum(1 for v in s if v >= 2), sum(1 for v in s if v == 1), max(s) if s else 0, s


def draw_bed(ax, h, p, bonds, title):
    ux, uy = h["fields/ux"][:], h["fields/uy"][:]
    dx = float(h["fields"].attrs["dx"])
    ny, nx = ux.shape
    ax.imshow(np.hypot(ux, uy), origin="lower", extent=[0, nx * dx, 0, ny * dx], cmap="Blues", vmin=0.0)
    colours = np.where(p["eroded"] > 0, "tab:red", "tab:brown")
    ax.add_collection(PatchCollection([Circle((x, y), r) for x, y, r in zip(p["x"], p["y"], p["r"])],
                                      facecolors=colours, edgecolors="k", linewidths=0.15))
    if bonds is not None and len(bonds["i"]):
        index = {int(i): k for k, i in enumerate(p["id"])}
        segs = [[(p["x"][index[int(a)]], p["y"][index[int(a)]]), (p["x"][index[int(b)]], p["y"][index[int(b)]])]
                for a, b, ok in zip(bonds["i"], bonds["j"], bonds["intact"]) if ok]
        ax.add_collection(LineCollection(segs, colors="k", linewidths=0.3))
    ax.set_xlim(0, nx * dx)
    ax.set_ylim(0, ny * dx)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)


def run_figures(run):
    snaps = snapshots(run)
    if not snaps:
        print(f"plot.py: no snapshots in {run}", file=sys.stderr)
        return
    _, length, height, x_jet, ramp = scene_values(run)
    with h5py.File(snaps[0]) as h0:
        p0 = read_particles(h0)
        dx = float(h0["fields"].attrs["dx"])
    d_mean = 2.0 * float(np.mean(p0["r"]))
    surface = float(np.max(p0["y"] + p0["r"]))  # initial bed surface
    H = height - surface  # jet-to-surface distance
    row = min(int(surface / dx) + 1, int(height / dx) - 1)  # A-A': the first row above the bed
    times = []
    for s in snaps:
        with h5py.File(s) as h:
            times.append(float(h["fields"].attrs["time"]))
    times = np.array(times)
    t_end = times[-1]
    # the window: from the jet at full speed until 1 % of the bed is eroded (the bed still flat),
    # at least 0.1 s
    d = np.genfromtxt(os.path.join(run, "series.csv"), delimiter=",", names=True)
    late = d["time"][(d["time"] >= ramp) & (d["eroded_mass_fraction"] > 0.01)]
    until = float(late[0]) if len(late) else t_end
    window = (min(ramp, t_end), min(max(until, ramp + 0.1), t_end))
    sel = [s for s, t in zip(snaps, times) if window[0] <= t <= window[1]]

    # Fig. 3a: profiles along A-A', time-averaged
    acc = None
    for s in sel:
        with h5py.File(s) as h:
            v = np.stack([h["fields/ux"][row, :], h["fields/uy"][row, :], h["fields/pressure"][row, :]])
        acc = v if acc is None else acc + v
    acc /= max(1, len(sel))
    xs = (np.arange(acc.shape[1]) + 0.5) * dx
    r_h = (xs - x_jet) / H
    fig, ax = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
    ax[0].plot(r_h, acc[0], label="u_x")
    ax[0].plot(r_h, acc[1], label="u_y")
    ax[0].plot(r_h, np.hypot(acc[0], acc[1]), "k", label="|u|")
    ax[0].set_ylabel("m/s")
    ax[0].legend(fontsize=8)
    ax[1].plot(r_h, acc[2], "tab:purple")
    ax[1].set_ylabel("p (Pa, gauge)")
    ax[1].set_xlabel("(x - x_jet) / H")
    fig.suptitle(f"A-A' at y = {(row + 0.5) * dx * 1000:.1f} mm, mean over t = {window[0]:.2f}-{window[1]:.2f} s "
                 f"({len(sel)} snapshots)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(run, "fig3a_profiles.png"), dpi=120)
    plt.close(fig)
    # the wall jets: the maxima of |u_x| on each side of the axis (|u| also peaks on the axis while
    # the jet still reaches A-A')
    ux_abs = np.abs(acc[0])
    left, right = r_h < 0, r_h > 0
    maxima = (float(r_h[left][np.argmax(ux_abs[left])]) if left.any() else float("nan"),
              float(r_h[right][np.argmax(ux_abs[right])]) if right.any() else float("nan"))

    # Fig. 3b: hydraulic force on the surface grains of the initial bed
    top = surface_grains(p0, d_mean)
    top_ids = p0["id"][top]
    force = np.zeros(len(top))
    n = 0
    for s in sel:
        with h5py.File(s) as h:
            p = read_particles(h)
        if "hfx" not in p:
            break
        index = {int(i): k for k, i in enumerate(p["id"])}
        force += np.array([np.hypot(p["hfx"][index[int(i)]], p["hfy"][index[int(i)]]) for i in top_ids])
        n += 1
    if n:
        force /= n
        fig, ax = plt.subplots(figsize=(6, 3))
        ax.plot((p0["x"][top] - x_jet) / H, force, "o-", ms=3)
        ax.set_xlabel("(x - x_jet) / H")
        ax.set_ylabel("|F_hydraulic| (N/m)")
        ax.set_title(f"surface grains of the initial bed, mean over t = {window[0]:.2f}-{window[1]:.2f} s", fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(run, "fig3b_surface_force.png"), dpi=120)
        plt.close(fig)

    # Fig. 4: bed images at four times; clusters and scour per snapshot
    picks = sorted(set(np.linspace(0, len(snaps) - 1, 4).round().astype(int)))
    fig, axs = plt.subplots(len(picks), 1, figsize=(7, 2.4 * len(picks)))
    for ax, k in zip(np.atleast_1d(axs), picks):
        with h5py.File(snaps[k]) as h:
            draw_bed(ax, h, read_particles(h), read_bonds(h), f"t = {times[k]:.2f} s")
    fig.tight_layout()
    fig.savefig(os.path.join(run, "fig4_bed.png"), dpi=130)
    plt.close(fig)

    rows, scour = [], []
    edges = np.arange(0.0, length + d_mean, d_mean)
    for s, t in zip(snaps, times):
        with h5py.File(s) as h:
            p, b = read_particles(h), read_bonds(h)
        total, ncl, singles, largest, _ = clusters(p, b)
        rows.append((t, total, ncl, singles, largest))
        intact = p["eroded"] == 0
        col = np.digitize(p["x"][intact], edges) - 1
        hgt = np.zeros(len(edges) - 1)
        np.maximum.at(hgt, np.clip(col, 0, len(hgt) - 1), (p["y"] + p["r"])[intact])
        scour.append((t, hgt))
    with open(os.path.join(run, "clusters.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "eroded_grains", "clusters", "single_grains", "largest_cluster"])
        w.writerows(rows)
    with open(os.path.join(run, "scour.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + [f"x={0.5 * (a + b):.4f}" for a, b in zip(edges[:-1], edges[1:])])
        for t, hgt in scour:
            w.writerow([t] + [f"{surface - v:.5f}" for v in hgt])

    # Fig. 5a: the end state, eroded against intact, and the cluster size histogram
    with h5py.File(snaps[-1]) as h:
        p, b = read_particles(h), read_bonds(h)
        fig, ax = plt.subplots(1, 2, figsize=(10, 3.2), gridspec_kw={"width_ratios": [3, 1]})
        draw_bed(ax[0], h, p, b, f"t = {times[-1]:.2f} s: red eroded, brown intact")
    _, _, _, _, sizes = clusters(p, b)
    if sizes:
        ax[1].hist(sizes, bins=np.arange(0.5, max(sizes) + 1.5), color="tab:red")
    ax[1].set_xlabel("grains per detached group")
    ax[1].set_ylabel("count")
    fig.tight_layout()
    fig.savefig(os.path.join(run, "fig5a_final.png"), dpi=130)
    plt.close(fig)
    summary = {"velocity_maxima_r_over_H": maxima, "H": H, "x_jet": x_jet, "window": window,
               "final": dict(zip(["time", "eroded_grains", "clusters", "single_grains", "largest_cluster"], rows[-1]))}
    with open(os.path.join(run, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(f"plot.py: {run}: wall-jet maxima of |u_x| at r/H = {maxima[0]:+.3f}, {maxima[1]:+.3f}; "
          f"end: {rows[-1][1]} eroded grains, {rows[-1][2]} clusters, largest {rows[-1][4]}")


def sweep_figure(out, runs):
    """Eroded fraction against time, one line per run; runs that are realisations of one value
    (folders .../<key>=<value>/seedS/) are drawn as their mean with the band of lowest to highest."""
    fig, ax = plt.subplots(figsize=(6, 4))
    groups = {}
    for run in runs:
        path = os.path.join(run, "series.csv")
        if not os.path.exists(path):
            continue
        name = os.path.basename(os.path.normpath(run))
        key = os.path.basename(os.path.dirname(os.path.normpath(run))) if name.startswith("seed") else name
        groups.setdefault(key, []).append(np.genfromtxt(path, delimiter=",", names=True))
    def order(key):  # numeric values in their order (key=value names), others after
        try:
            return (0, float(key.split("=")[-1]))
        except ValueError:
            return (1, key)
    for key in sorted(groups, key=order):
        series = groups[key]
        if len(series) == 1:
            ax.plot(series[0]["time"], series[0]["eroded_mass_fraction"], label=key)
            continue
        t = series[0]["time"]
        v = np.array([np.interp(t, d["time"], d["eroded_mass_fraction"], right=np.nan) for d in series])
        line, = ax.plot(t, np.nanmean(v, axis=0), label=f"{key} (mean of {len(series)})")
        ax.fill_between(t, np.nanmin(v, axis=0), np.nanmax(v, axis=0), color=line.get_color(), alpha=0.15, lw=0)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("eroded mass fraction")
    ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(out, exist_ok=True)
    fig.savefig(os.path.join(out, "fig5b_eroded_fraction.png"), dpi=120)
    plt.close(fig)


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    sweep_out = None
    if argv[0] == "--sweep":
        sweep_out, argv = argv[1], argv[2:]
    for run in argv:
        run_figures(run)
    if sweep_out:
        sweep_figure(sweep_out, argv)
    else:
        sweep_figure(argv[0], argv)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
