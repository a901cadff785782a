#!/usr/bin/env bash
# The jet erosion test in one command: runs the jet scene (lbdem itself prepares its bed when it is
# missing: particles.prepare) and makes the figures (io/plot.py) in the run folder. This script
# adds the figures, the beds of other seeds and --bed-only; `mpirun -np 2 build/lbdem
# cases/jet_erosion_small.toml` alone runs the same job.
#
# usage: cluster/jet.sh [small|full] [-np N] [--bed-seed S] [--bed-only] [lbdem options, e.g. --set bonds.strength=1 --out DIR]
#   --bed-seed S: another realisation of the bed (particles.generate.seed = S), kept in runs/<bed scene>_seedS/
#   small (default): cases/jet_bed_small.toml -> cases/jet_erosion_small.toml (a few minutes at -np 2)
#   full:            cases/jet_bed.toml -> cases/jet_erosion.toml (Table 1 of the seed; hours)
# environment: BUILD_DIR (default <repo>/build)
set -euo pipefail
script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$script_dir/.." && pwd)
build=${BUILD_DIR:-$repo/build}
size=small
np=2
bed_only=0
bed_seed=
args=()
while [[ $# -gt 0 ]]; do
  case $1 in
    small|full) size=$1 ;;
    -np) np=$2; shift ;;
    --bed-only) bed_only=1 ;;
    --bed-seed) bed_seed=$2; shift ;;
    -h|--help) sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$1") ;;
  esac
  shift
done
if [[ $size == small ]]; then bed_scene=jet_bed_small; scene=jet_erosion_small; else bed_scene=jet_bed; scene=jet_erosion; fi
cd "$repo"
[[ -x $build/lbdem ]] || { echo "jet.sh: $build/lbdem not found; run cluster/setup.sh first" >&2; exit 1; }
bed_dir=runs/$bed_scene
bed_args=()
if [[ -n $bed_seed ]]; then
  bed_dir=runs/${bed_scene}_seed$bed_seed
  bed_args=(--set "particles.generate.seed=$bed_seed" --out "$bed_dir")
fi
bed=$bed_dir/bed.h5
# the scene's own bed is prepared by lbdem (particles.prepare); another seed's or --bed-only here
if [[ ! -f $bed && ( -n $bed_seed || $bed_only == 1 ) ]]; then
  echo "=== preparing the bed: cases/$bed_scene.toml -> $bed"
  "$script_dir/mpirun.sh" -np "$np" "$build/lbdem" "cases/$bed_scene.toml" --overwrite --quiet "${bed_args[@]+"${bed_args[@]}"}"
fi
[[ -n $bed_seed ]] && args=(--set "particles.file=$bed" "${args[@]+"${args[@]}"}")
[[ $bed_only == 1 ]] && exit 0
out=runs/$scene
for ((k = 0; k < ${#args[@]}; ++k)); do [[ ${args[k]} == --out ]] && out=${args[k+1]}; done
echo "=== cases/$scene.toml on $np ranks -> $out"
"$script_dir/mpirun.sh" -np "$np" "$build/lbdem" "cases/$scene.toml" --overwrite "${args[@]+"${args[@]}"}"
echo "=== figures -> $out"
/usr/bin/python3 "$repo/io/plot.py" "$out" || echo "jet.sh: the figures failed (the run itself is complete in $out)" >&2
