#!/usr/bin/python3
"""A markdown strong-scaling table from lbdem-bench-scaling 'RESULT key=value ...' lines on stdin
(cluster/bench_scaling.sh). E = t1 / (N tN) against the first line's rank count."""
import sys

rows = [dict(kv.split("=", 1) for kv in line.split()[1:]) for line in sys.stdin if line.startswith("RESULT")]
if not rows:
    sys.exit("scaling_table.py: no RESULT lines")
t1 = float(rows[0]["seconds"]) * int(rows[0]["ranks"])
stages = ("collide_stream", "solid_links_forces", "dem", "halo_ghosts", "output")
print("| ranks | steps/s | MLUPS | E | collide-stream | solid links+forces | DEM | halo+ghosts | output | waiting |")
print("|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    n = int(r["ranks"])
    e = t1 / (n * float(r["seconds"]))
    cols = " | ".join(f"{float(r[k + '_max']):.3f}" for k in stages)
    print(f"| {n} | {float(r['steps_per_s']):.1f} | {float(r['mlups']):.1f} | {e:.2f} | {cols} | {float(r['waiting']):.4f} |")
print(f"\nseconds per block of {rows[0]['steps']} lattice steps, the largest over the ranks; "
      "waiting = largest minus mean compute time (load imbalance)")
