#!/usr/bin/env bash
# Strong scaling of the small jet erosion test while it erodes (coupled, bonded with C = 1 N, grains
# leaving): lbdem-bench-scaling at -np 1 and -np 2 from the same checkpoint (made once: the bed if
# missing, then 0.6 s of jet, about 30 s here). Prints a markdown table: steps/s, MLUPS, parallel
# efficiency E = t1 / (N tN), and per stage the largest time over the ranks (collide-stream, solid
# links and forces, DEM, halo and ghost traffic, output) and the waiting (load imbalance).
# Prints numbers; never fails on a time.
#
# usage: cluster/bench_scaling.sh [--short] [--ranks "1 2"] [--steps N]
#   --short   the CI version (200 steps per block)
# environment: BUILD_DIR (default: <repo>/build)
set -euo pipefail
script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$script_dir/.." && pwd)
build=${BUILD_DIR:-$repo/build}
steps=600; ranks="1 2"
while [[ $# -gt 0 ]]; do
  case $1 in
    --short) steps=200 ;;
    --steps) steps=$2; shift ;;
    --ranks) ranks=$2; shift ;;
    -h|--help) sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_scaling.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
bench=$build/lbdem-bench-scaling
[[ -x $bench ]] || { echo "bench_scaling.sh: $bench not found; build with cluster/setup.sh" >&2; exit 1; }
cd "$repo"
work=$build/scaling
scene=cases/jet_erosion_small.toml
sets=(--set bonds.strength=1.0)
state=$work/state_$(md5sum < "$scene" | cut -c1-8)   # a state per version of the scene
ckpt=$state/checkpoint_00015000.h5
if [[ ! -f $ckpt ]]; then
  "$script_dir/jet.sh" small -np 2 --bed-only > /dev/null
  echo "=== preparing the state: $scene, C = 1 N, 0.6 s of jet -> $ckpt"
  "$script_dir/mpirun.sh" -np 2 "$build/lbdem" "$scene" "${sets[@]}" --set run.end_time=0.6 \
    --set output.snapshot_interval=0 --set checkpoint.at_end=true --out "$state" --overwrite --quiet > /dev/null
fi
results=()
for np in $ranks; do
  out=$("$script_dir/mpirun.sh" -np "$np" "$bench" "$scene" "$ckpt" "${sets[@]}" --steps "$steps" 2> /dev/null)
  grep '^#' <<< "$out" || true
  results+=("$(grep '^RESULT' <<< "$out")")
done
printf '%s\n' "${results[@]}" | /usr/bin/python3 "$script_dir/scaling_table.py"
