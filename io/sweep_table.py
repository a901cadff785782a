#!/usr/bin/python3
"""A markdown table of the runs of a sweep (after io/plot.py has run on them), for docs/results.md.

Usage: python3 io/sweep_table.py RUN_DIR [RUN_DIR...] [--times 0.5,1.6,3] [--mean [--pool]]

--mean: the runs are realisations (.../<key>=<value>/seedS/): one row per value with the mean, its
standard error, and the lowest and the highest eroded fraction over its realisations.
--pool: realisations of one value from several sweep folders (the same <key>=<value> name) are
pooled into one row.
With --mean, a last line says whether the mean eroded fraction falls with the value at every row
time of the series (after the first erosion), and if not, where it rises most.

Columns: the run, the eroded mass fraction at the given times (series.csv), the wall-jet maxima of
|u_x| along A-A' in r/H (summary.json), the detached clusters (the most at any snapshot, and the
largest size; clusters.csv), the intact bonds at the end, and the run's wall time (run.json).
"""
import csv
import json
import os
import sys

import numpy as np


def at(t, v, time):
    if time > t[-1] + 1e-9:
        return float("nan")
    return float(np.interp(time, t, v))


def mean_table(runs, times, pool):
    groups = {}
    for run in runs:
        g = os.path.dirname(os.path.normpath(run))
        groups.setdefault(os.path.basename(g) if pool else g, []).append(run)
    head = ["value", "realisations"] + [f"eroded at {t:g} s: mean ± s.e. (min-max)" for t in times]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    def value(g):
        try:
            return float(os.path.basename(g).split("=")[-1])
        except ValueError:
            return float("inf")

    for g, members in sorted(groups.items(), key=lambda kv: (value(kv[0]), kv[0])):
        vals = []
        for run in members:
            d = np.genfromtxt(os.path.join(run, "series.csv"), delimiter=",", names=True)
            vals.append([at(d["time"], d["eroded_mass_fraction"], t) for t in times])
        v = np.array(vals)
        cells = [os.path.basename(g), str(len(members))]
        se = np.std(v, axis=0, ddof=1) / np.sqrt(len(members)) if len(members) > 1 else np.zeros(len(times))
        cells += [f"{np.mean(v[:, i]):.3f} ± {se[i]:.3f} ({np.min(v[:, i]):.3f}-{np.max(v[:, i]):.3f})"
                  for i in range(len(times))]
        print("| " + " | ".join(cells) + " |")
    monotone_check(groups, value)
    return 0


def monotone_check(groups, value):
    """Means over the realisations on the common time axis of the series; reports the largest rise
    of the mean from one value to the next."""
    order = sorted(groups, key=lambda g: (value(g), g))
    curves, grid = [], None
    for g in order:
        series = [np.genfromtxt(os.path.join(r, "series.csv"), delimiter=",", names=True) for r in groups[g]]
        t_end = min(d["time"][-1] for d in series)
        if grid is None:
            grid = series[0]["time"][series[0]["time"] <= t_end + 1e-9]
        grid = grid[grid <= t_end + 1e-9]
        curves.append([np.interp(grid, d["time"], d["eroded_mass_fraction"]) for d in series])
    means = np.array([np.mean([c[: len(grid)] for c in cs], axis=0) for cs in curves])
    active = means[0] > 0.01
    rise = np.diff(means, axis=0)  # value k+1 minus value k
    worst = np.unravel_index(np.argmax(np.where(active, rise, -np.inf)), rise.shape)
    bad = (rise > 0) & active
    if not bad.any():
        print(f"\nmonotone: the mean falls with the value at all {int(active.sum())} row times after the first 1 % "
              f"(t = {grid[active][0]:g}-{grid[-1]:g} s)")
    else:
        k, i = worst
        print(f"\nnot monotone at {int(bad.any(axis=0).sum())} of {int(active.sum())} row times after the first 1 %; "
              f"largest rise {rise[k, i]:.3f} from {os.path.basename(order[k])} to {os.path.basename(order[k + 1])} "
              f"at t = {grid[i]:g} s")


def main(argv):
    times = [0.5, 1.6, 3.0]
    runs = []
    mean = pool = False
    k = 0
    while k < len(argv):
        if argv[k] == "--mean":
            mean = True
            k += 1
        elif argv[k] == "--pool":
            pool = True
            k += 1
        elif argv[k] == "--times":
            times = [float(x) for x in argv[k + 1].split(",")]
            k += 2
        else:
            runs.append(argv[k])
            k += 1
    if mean:
        return mean_table(runs, times, pool)
    head = ["run"] + [f"eroded at {t:g} s" for t in times] + ["wall jets r/H", "clusters (most, largest)",
                                                              "intact bonds end", "wall s"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for run in runs:
        d = np.genfromtxt(os.path.join(run, "series.csv"), delimiter=",", names=True)
        cells = [os.path.basename(os.path.normpath(run))]
        cells += [f"{at(d['time'], d['eroded_mass_fraction'], t):.3f}" for t in times]
        try:
            s = json.load(open(os.path.join(run, "summary.json")))
            m = s["velocity_maxima_r_over_H"]
            cells.append(f"{m[0]:+.2f} / {m[1]:+.2f}")
        except OSError:
            cells.append("-")
        try:
            rows = list(csv.DictReader(open(os.path.join(run, "clusters.csv"))))
            most = max(int(r["clusters"]) for r in rows)
            largest = max(int(r["largest_cluster"]) for r in rows)
            cells.append(f"{most}, {largest}")
        except (OSError, ValueError):
            cells.append("-")
        cells.append(f"{int(d['intact_bonds'][-1])} of {int(d['intact_bonds'][0] + d['broken_bonds'][0])}")
        j = json.load(open(os.path.join(run, "run.json")))
        cells.append(f"{float(j.get('wall_seconds', float('nan'))):.0f}")
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
