#!/usr/bin/env bash
# The jet erosion test in one command: prepares the bed if it is missing (deposit, settle, trim),
# runs the jet scene on it and makes the figures (io/plot.py) in the run folder.
#
# usage: cluster/jet.sh [small|full] [-np N] [--bed-only] [lbdem options, e.g. --set bonds.strength=1 --out DIR]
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
args=()
while [[ $# -gt 0 ]]; do
  case $1 in
    small|full) size=$1 ;;
    -np) np=$2; shift ;;
    --bed-only) bed_only=1 ;;
    -h|--help) sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$1") ;;
  esac
  shift
done
if [[ $size == small ]]; then bed_scene=jet_bed_small; scene=jet_erosion_small; else bed_scene=jet_bed; scene=jet_erosion; fi
cd "$repo"
[[ -x $build/lbdem ]] || { echo "jet.sh: $build/lbdem not found; run cluster/setup.sh first" >&2; exit 1; }
bed=runs/$bed_scene/bed.h5
if [[ ! -f $bed ]]; then
  echo "=== preparing the bed: cases/$bed_scene.toml -> $bed"
  "$script_dir/mpirun.sh" -np "$np" "$build/lbdem" "cases/$bed_scene.toml" --overwrite --quiet
fi
[[ $bed_only == 1 ]] && exit 0
out=runs/$scene
for ((k = 0; k < ${#args[@]}; ++k)); do [[ ${args[k]} == --out ]] && out=${args[k+1]}; done
echo "=== cases/$scene.toml on $np ranks -> $out"
"$script_dir/mpirun.sh" -np "$np" "$build/lbdem" "cases/$scene.toml" --overwrite "${args[@]+"${args[@]}"}"
echo "=== figures -> $out"
/usr/bin/python3 "$repo/io/plot.py" "$out" || echo "jet.sh: the figures failed (the run itself is complete in $out)" >&2
