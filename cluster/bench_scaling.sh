#!/usr/bin/env bash
# Strong scaling of the small jet erosion test while it erodes (coupled, bonded with C = 1 N, grains
# leaving): lbdem-bench-scaling at -np 1 and -np 2 from the same checkpoint (made once: the bed if
# missing, then 0.6 s of jet, about 30 s here). Prints a markdown table: steps/s, MLUPS, parallel
# efficiency E = t1 / (N tN), and per stage the largest time over the ranks (collide-stream, solid
# links and forces, DEM, halo and ghost traffic, output) and the waiting (load imbalance).
# Prints numbers; never fails on a time.
#
# usage: cluster/bench_scaling.sh [--short] [--full] [--ranks "1 2"] [--steps N]
#   --short   the CI version (200 steps per block)
#   --full    the full JET scene instead (cases/jet_erosion.toml on the benchmark bed of
#             bench_coupled.sh, C = 0, from t = 1 s: grains flying, neighbour builds every few
#             steps; the state costs about 5 min at -np 2 once)
# environment: BUILD_DIR (default: <repo>/build), BED (--full; default: <build>/bench_bed/bed.h5)
set -euo pipefail
script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$script_dir/.." && pwd)
build=${BUILD_DIR:-$repo/build}
steps=600; ranks="1 2"; full=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --short) steps=200 ;;
    --full) full=1 ;;
    --steps) steps=$2; shift ;;
    --ranks) ranks=$2; shift ;;
    -h|--help) sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_scaling.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
bench=$build/lbdem-bench-scaling
[[ -x $bench ]] || { echo "bench_scaling.sh: $bench not found; build with cluster/setup.sh" >&2; exit 1; }
cd "$repo"
work=$build/scaling
if (( full )); then
  scene=cases/jet_erosion.toml
  bed=${BED:-$build/bench_bed/bed.h5}
  if [[ ! -f $bed ]]; then
    echo "=== preparing the bed: cases/settle_bed.toml -> $bed"
    "$script_dir/mpirun.sh" -np 2 "$build/lbdem" cases/settle_bed.toml --quiet --overwrite \
      --out "$(dirname "$bed")" > /dev/null
  fi
  sets=(--set bonds.strength=0.0 --set "particles.file=\"$bed\"")
  until=1.0
else
  scene=cases/jet_erosion_small.toml
  sets=(--set bonds.strength=1.0)
  until=0.6
fi
state=$work/state_$( (cat "$scene"; echo "${sets[*]}") | md5sum | cut -c1-8)   # a state per version of the scene
ckpt=$(ls "$state"/checkpoint_*.h5 2> /dev/null | tail -1 || true)
if [[ -z $ckpt ]]; then
  (( full )) || "$script_dir/jet.sh" small -np 2 --bed-only > /dev/null
  echo "=== preparing the state: $scene ${sets[*]}, $until s of jet -> $state"
  "$script_dir/mpirun.sh" -np 2 "$build/lbdem" "$scene" "${sets[@]}" --set run.end_time=$until \
    --set output.snapshot_interval=0 --set checkpoint.at_end=true --out "$state" --overwrite --quiet > /dev/null
  ckpt=$(ls "$state"/checkpoint_*.h5 | tail -1)
fi
results=()
for np in $ranks; do
  out=$("$script_dir/mpirun.sh" -np "$np" "$bench" "$scene" "$ckpt" "${sets[@]}" --steps "$steps" 2> /dev/null)
  grep '^#' <<< "$out" || true
  results+=("$(grep '^RESULT' <<< "$out")")
done
printf '%s\n' "${results[@]}" | /usr/bin/python3 "$script_dir/scaling_table.py"
