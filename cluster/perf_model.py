#!/usr/bin/python3
"""Performance model of lbdem: time per lattice step, and run time, for a bed size, a rank count
and a network, from costs measured on this code (cluster/bench_scaling.sh prints them).

  t_step = max over ranks of [ cells_r t_cell + links_r t_link + moved_r t_map + grains_r n_sub t_grain ]
           + halo and ghost traffic: per step 2 lattice halo messages (9 populations x ny rows x 8 B),
             n_sub x (forward + reverse) ghost messages, one hydrodynamic-load exchange, and
             n_sub + 1 global reductions (log2 N latencies each)

The per-unit costs come from a calibration (a RESULT line of lbdem-bench-scaling at -np 1: the
stage times divided by the work counted in the same run). The strips are uniform in the model;
the jet concentrates the work on the middle strips, which `--imbalance` (largest / mean compute
of a rank, measured: docs/scaling.md) accounts for.

3D extrapolation (D3Q19 slab of thickness T): cells x nz, the per-cell cost x 19/9 (memory-bound:
bytes per cell scale with Q), links per grain x (R_lattice x 4/2) (a sphere's surface against a
disc's perimeter, both per lattice cell; in 2D, links per grain scale with the circle radius R in
cells and the map's work per moved circle with R^2), grains from a 3D packing, halo faces ny x nz with all
19 populations (as the coupled 2D halo sends all 9). Strips need a width of at least the ghost
range (2 r_max + skin), which caps the rank count: past it the table says so.

usage: perf_model.py --calibration RADIUS:RESULT_FILE [--validate NAME:NX:NY:RADIUS:FILE...] [--table]
                     [--predict NAME:NX:NY:GRAINS:RANKS:STEPS:RADIUS...]
"""
import argparse
import math
import sys


def parse(path):
    rows = []
    for line in open(path):
        if line.startswith("RESULT"):
            rows.append({k: float(v) if v.replace(".", "", 1).replace("e-", "", 1).replace("e+", "", 1).lstrip("-").isdigit()
                         else v for k, v in (kv.split("=", 1) for kv in line.split()[1:])})
    return rows


class Costs:
    """Unit costs of one calibration run whose grains have hydraulic circles of `radius` cells.
    Links per grain scale with the circle's perimeter (R), the map's work per moved circle with its
    box (R^2): both are carried per unit radius so that another resolution can be predicted."""
    def __init__(self, r, radius):
        steps = r["steps"]
        self.radius = radius
        self.t_cell = r["collide_stream_max"] / (r["cells"] * steps)
        # links (fills and force sums) per link and step; the map (marking and relinking) per moved circle
        self.t_link = (r["links_max"] + r["reduce_max"]) / (r["links"] * steps)
        self.t_map = r["map_max"] / max(1.0, r["moved_per_step"] * steps)
        self.t_grain = r["dem_max"] / (r["grains"] * r["substeps"] * steps)
        self.latency = r.get("latency", 0.0) or 1.5e-6
        self.bandwidth = r.get("bandwidth", 0.0) or 5e9
        self.links_per_grain = r["links"] / r["grains"]
        self.moved_fraction = r["moved_per_step"] / r["grains"]

    def at(self, radius):
        """(links per grain, map cost per moved circle) for circles of `radius` cells."""
        f = radius / self.radius
        return self.links_per_grain * f, self.t_map * f * f


def step_time(c, nx, ny, grains, ranks, substeps=2, imbalance=1.0, nz=1, latency=None, bandwidth=None,
              q=9, link_scale=1.0, radius=None, links=None, moved=None):
    """Seconds per lattice step (total, compute, communication). The work is that of the
    calibration scaled to `radius`, unless given: `links` (total) and `moved` (circles per step)."""
    lat = c.latency if latency is None else latency
    bw = c.bandwidth if bandwidth is None else bandwidth
    cells = nx * ny * nz / ranks
    t_cell = c.t_cell * q / 9.0
    g = grains / ranks
    per_grain, t_map = c.at(c.radius if radius is None else radius)
    link_work = (links / ranks if links is not None else g * per_grain * link_scale)
    moved_work = (moved / ranks if moved is not None else g * c.moved_fraction * link_scale)
    compute = cells * t_cell + link_work * c.t_link + moved_work * t_map + g * substeps * c.t_grain
    if ranks == 1:
        return compute, compute, 0.0
    halo_bytes = ny * nz * q * 8.0
    ghosts = grains / nx * 17 * 8 * 8.0  # grains within a ghost range (~17 columns) of an edge, 8 doubles
    msgs = 2 + 2 * 2 * substeps + 2
    comm = msgs * lat + (2 * halo_bytes + 2 * (2 * substeps + 1) * ghosts) / bw
    comm += (substeps + 1) * math.ceil(math.log2(ranks)) * lat * 2
    return compute * imbalance + comm, compute, comm


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--calibration", required=True,
                    help="RADIUS:FILE, FILE holding the -np 1 RESULT line of lbdem-bench-scaling on a scene whose "
                         "hydraulic circles have RADIUS cells (R_h r_mean / dx)")
    ap.add_argument("--validate", nargs="*", default=[],
                    help="runs to compare against, as NAME:NX:NY:RADIUS:FILE (RESULT lines of lbdem-bench-scaling)")
    ap.add_argument("--predict", nargs="*", default=[],
                    help="scenes to predict before they run, as NAME:NX:NY:GRAINS:RANKS:STEPS:RADIUS (the work "
                         "scaled from the calibration; latency and bandwidth of the calibration's machine)")
    ap.add_argument("--imbalance", type=float, default=1.0)
    ap.add_argument("--table", action="store_true", help="print the 1 m bed extrapolation tables")
    ap.add_argument("--latency", type=float, default=1.5e-6, help="network latency for the tables (s)")
    ap.add_argument("--bandwidth", type=float, default=10e9, help="network bandwidth for the tables (B/s)")
    a = ap.parse_args()
    cal_radius, cal_file = a.calibration.split(":", 1)
    c = Costs(parse(cal_file)[0], float(cal_radius))
    print(f"# per-unit costs from {cal_file} (circles of {c.radius:g} cells): t_cell {c.t_cell * 1e9:.2f} ns, t_link {c.t_link * 1e9:.1f} ns, "
          f"t_map {c.t_map * 1e6:.2f} us per moved circle, t_grain {c.t_grain * 1e9:.0f} ns per DEM step; "
          f"{c.links_per_grain:.0f} links per grain, {100 * c.moved_fraction:.1f} % of the circles moved per step; "
          f"latency {c.latency * 1e6:.2f} us, bandwidth {c.bandwidth / 1e9:.1f} GB/s")
    if a.validate:
        print("\n| run | ranks | measured steps/s | model, work scaled from the calibration | error | model, the run's own work counts | error |")
        print("|---|---|---|---|---|---|---|")
        for spec in a.validate:
            name, nx, ny, radius, path = spec.split(":", 4)
            for r in parse(path):
                n = int(r["ranks"])
                lat = r.get("latency") or None
                bw = r.get("bandwidth") or None
                t, _, _ = step_time(c, int(nx), int(ny), r["grains"], n, int(r["substeps"]), a.imbalance,
                                    latency=lat, bandwidth=bw, radius=float(radius))
                t2, _, _ = step_time(c, int(nx), int(ny), r["grains"], n, int(r["substeps"]), a.imbalance,
                                     latency=lat, bandwidth=bw, radius=float(radius), links=r["links"],
                                     moved=r["moved_per_step"])
                meas = r["steps_per_s"]
                print(f"| {name} | {n} | {meas:.1f} | {1 / t:.1f} | {100 * (1 / t - meas) / meas:+.0f} % | "
                      f"{1 / t2:.1f} | {100 * (1 / t2 - meas) / meas:+.0f} % |")
    if a.predict:
        print("\n| scene | cells | grains | ranks | lattice steps | predicted time per step | predicted steps/s | predicted run time |")
        print("|---|---|---|---|---|---|---|---|")
        for spec in a.predict:
            try:
                name, nx, ny, grains, ranks, steps, radius = spec.split(":")
                nx, ny, ranks, steps = int(nx), int(ny), int(ranks), int(steps)
                grains, radius = float(grains), float(radius)
            except ValueError:
                ap.error(f"--predict {spec!r}: expected NAME:NX:NY:GRAINS:RANKS:STEPS:RADIUS")
            t, _, _ = step_time(c, nx, ny, grains, ranks, 2, a.imbalance, radius=radius)
            print(f"| {name} | {nx} x {ny} | {grains:.0f} | {ranks} | {steps} | {t * 1e3:.2f} ms | {1 / t:.1f} | "
                  f"{t * steps:.0f} s ({t * steps / 60:.1f} min) |")
    if a.table:
        dx = 2.3e-4
        D = 3e-3
        ghost = 2 * 1.8e-3 + 0.24e-3
        for label, nz, q, link_scale, slab in [("2D", 1, 9, 1.0, None), ("3D slab 5 cm, D3Q19", int(0.05 / dx), 19, 4.0 / 2 * 0.8 * 1.5e-3 / dx, 0.05)]:
            nx, ny = int(1.0 / dx), int(0.5 / dx)
            bed_area = 1.0 * 0.3
            if slab is None:
                grains = 0.82 * bed_area / (math.pi * D * D / 4)
            else:
                grains = 0.6 * bed_area * slab / (math.pi * D ** 3 / 6)
            print(f"\n### 1 m bed, {label}: {nx} x {ny}{f' x {nz}' if nz > 1 else ''} cells, {grains:.3g} grains; "
                  f"5 s of jet = {int(5 / 2.3e-5)} steps; network {a.latency * 1e6:.1f} us, {a.bandwidth / 1e9:.0f} GB/s; "
                  f"imbalance {a.imbalance}\n")
            print("| ranks | columns per strip | time per step | of which communication | run time (5 s) | note |")
            print("|---|---|---|---|---|---|")
            for n in (16, 32, 64, 128, 256, 512, 1024):
                t, comp, comm = step_time(c, nx, ny, grains, n, 2, a.imbalance, nz=nz, latency=a.latency,
                                          bandwidth=a.bandwidth, q=q, link_scale=link_scale, radius=0.8 * 1.5e-3 / dx)
                width = nx / n
                note = "" if width * dx >= ghost else f"strips narrower than the ghost range ({ghost * 1e3:.1f} mm): needs blocks (METIS)"
                hours = t * 5 / 2.3e-5 / 3600
                print(f"| {n} | {width:.1f} | {t * 1e3:.2f} ms | {100 * comm / t:.0f} % | {hours:.2f} h | {note} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
