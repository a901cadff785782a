#!/usr/bin/env bash
# The coupled JET benchmark: lbdem-bench-coupled at -np 1 and -np 2 on the prepared bed (made once
# with cases/settle_bed.toml if missing): lattice steps/s, MLUPS, the time split and the cost of
# the coupling and the DEM relative to the fluid alone. Prints numbers; never fails on a time.
#
# usage: cluster/bench_coupled.sh [--short] [lbdem-bench-coupled options...]
#   --short   the CI version (40 steps per block)
# environment: BUILD_DIR (default: <repo>/build), BED (default: <build>/bench_bed/bed.h5)
set -euo pipefail
script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo_root=$(cd "$script_dir/.." && pwd)
build_dir=${BUILD_DIR:-$repo_root/build}
bench=$build_dir/lbdem-bench-coupled
bed=${BED:-$build_dir/bench_bed/bed.h5}
args=()
for a in "$@"; do
  case $a in
    --short) args+=(--steps 40) ;;
    -h|--help) sed -n '2,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$a") ;;
  esac
done
[[ -x $bench ]] || { echo "bench_coupled.sh: $bench not found; build with cluster/setup.sh" >&2; exit 1; }
if [[ ! -f $bed ]]; then
  echo "=== preparing the bed: cases/settle_bed.toml -> $bed"
  "$script_dir/mpirun.sh" -np 2 "$build_dir/lbdem" "$repo_root/cases/settle_bed.toml" --quiet --overwrite \
    --out "$(dirname "$bed")" >/dev/null
fi
for np in 1 2; do
  echo "=== -np $np lbdem-bench-coupled --bed $bed ${args[*]-}"
  "$script_dir/mpirun.sh" -np "$np" "$bench" --bed "$bed" "${args[@]+"${args[@]}"}" 2>/dev/null | grep -E '^(#|RESULT)'
done
