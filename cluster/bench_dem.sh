#!/usr/bin/env bash
# Strong-scaling benchmark of the DEM step on the settled JET bed of SPEC section 5 (~2400 grains,
# no fluid), with and without bonds (C = 2 N): runs lbdem-bench-dem at -np 1 and -np 2 and prints
# particle-steps/s and the parallel efficiency E = psps(np2) / (2 psps(np1)). Prints numbers;
# never fails on a time. The bed is made once with cases/settle_bed.toml (about 5 s) if missing.
#
# usage: cluster/bench_dem.sh [--short] [lbdem-bench-dem options...]
#   --short   the CI version (1000 steps per case)
# environment: BUILD_DIR (default: <repo>/build), BED (default: <build>/bench_bed/bed.h5)
set -euo pipefail

script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo_root=$(cd "$script_dir/.." && pwd)
build_dir=${BUILD_DIR:-$repo_root/build}
bench=$build_dir/lbdem-bench-dem
bed=${BED:-$build_dir/bench_bed/bed.h5}

args=()
for a in "$@"; do
  case $a in
    --short) args+=(--steps 1000) ;;
    -h|--help) sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$a") ;;
  esac
done
[[ -x $bench ]] || { echo "bench_dem.sh: $bench not found; build with cluster/setup.sh" >&2; exit 1; }

if [[ ! -f $bed ]]; then
  echo "=== preparing the bed: cases/settle_bed.toml -> $bed"
  "$script_dir/mpirun.sh" -np 2 "$build_dir/lbdem" "$repo_root/cases/settle_bed.toml" --quiet --overwrite \
    --out "$(dirname "$bed")" >/dev/null
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for np in 1 2; do
  echo "=== -np $np lbdem-bench-dem --bed $bed ${args[*]-}"
  "$script_dir/mpirun.sh" -np "$np" "$bench" --bed "$bed" "${args[@]+"${args[@]}"}" | tee "$tmp/np$np.out"
done

echo "=== strong scaling (psps = particle-steps per second; E = psps_np2 / (2 psps_np1))"
awk '
  function kv(line, key,   n, i, f, p) {
    n = split(line, f, " ")
    for (i = 2; i <= n; ++i) { p = index(f[i], "="); if (substr(f[i], 1, p - 1) == key) return substr(f[i], p + 1) }
    return ""
  }
  FNR == 1 { file++ }
  /^RESULT / { c = kv($0, "case"); if (!(c in seen)) { seen[c] = 1; order[++n] = c }
               psps[file, c] = kv($0, "psps"); grains[c] = kv($0, "particles"); bonds[c] = kv($0, "bonds") }
  END {
    printf "%-8s %8s %8s %12s %12s %11s\n", "case", "grains", "bonds", "psps_np1", "psps_np2", "efficiency"
    for (k = 1; k <= n; ++k) { c = order[k]; a = psps[1, c]; b = psps[2, c]
      printf "%-8s %8s %8s %12.4g %12.4g %11s\n", c, grains[c], bonds[c], a, b, (a > 0 ? sprintf("%.3f", b / (2 * a)) : "n/a") }
  }
' "$tmp/np1.out" "$tmp/np2.out"
