#!/usr/bin/env bash
# Strong-scaling benchmark of the fluid step: runs lbdem-bench-lbm at -np 1 and -np 2 and prints
# MLUPS, the parallel efficiency E = MLUPS(np2) / (2 MLUPS(np1)) and the fraction of the STREAM
# copy roofline reached at each rank count. Prints numbers; never fails on a time.
#
# usage: cluster/bench_lbm.sh [--short] [lbdem-bench-lbm options...]
#   --short   a few-second CI version (sizes 500,1000, 0.5 s per size); later options still win
#   other arguments are passed to lbdem-bench-lbm (e.g. --sizes 1000,2000,4000 --collision bgk)
# environment: BUILD_DIR (default: <repo>/build), MPIRUN (default: mpirun)
set -euo pipefail

script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo_root=$(cd "$script_dir/.." && pwd)
build_dir=${BUILD_DIR:-$repo_root/build}
bench=$build_dir/lbdem-bench-lbm
mpirun_cmd=${MPIRUN:-mpirun}

usage() { sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }

short=0
pass=()
for a in "$@"; do
  case $a in
    --short) short=1 ;;
    -h|--help) usage; exit 0 ;;
    *) pass+=("$a") ;;
  esac
done
args=()
if (( short )); then args+=(--sizes "500,1000" --seconds 0.5); fi
args+=("${pass[@]+"${pass[@]}"}")

if [[ ! -x $bench ]]; then
  echo "bench_lbm.sh: $bench not found; build it with: cmake --build $build_dir --target lbdem-bench-lbm" >&2
  exit 1
fi
command -v "$mpirun_cmd" >/dev/null || { echo "bench_lbm.sh: $mpirun_cmd not found" >&2; exit 1; }

# Cores available to us: online CPUs in our affinity mask, capped by the physical cores (Open MPI
# gives one slot per core, not per hardware thread).
cores=$(nproc)
if command -v lscpu >/dev/null; then
  physical=$(lscpu -p=Core,Socket 2>/dev/null | grep -v '^#' | sort -u | wc -l || true)
  if [[ ${physical:-0} -gt 0 && $physical -lt $cores ]]; then cores=$physical; fi
fi

run_np() {  # run_np NP OUTFILE
  local np=$1 out=$2
  local flags=()
  if [[ $(id -u) -eq 0 ]]; then flags+=(--allow-run-as-root); fi
  if (( np > cores )); then flags+=(--oversubscribe); fi
  echo "=== $mpirun_cmd ${flags[*]-} -np $np $bench ${args[*]-}"
  "$mpirun_cmd" "${flags[@]+"${flags[@]}"}" -np "$np" "$bench" "${args[@]+"${args[@]}"}" | tee "$out"
  echo
}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run_np 1 "$tmp/np1.out"
run_np 2 "$tmp/np2.out"

# key=value of a RESULT line
results() { grep '^RESULT ' "$1" || true; }
if [[ -z $(results "$tmp/np1.out") || -z $(results "$tmp/np2.out") ]]; then
  echo "bench_lbm.sh: no RESULT lines from the benchmark" >&2
  exit 1
fi

echo "=== strong scaling (E = MLUPS_np2 / (2 MLUPS_np1); fraction = MLUPS / copy roofline at that rank count)"
awk '
  function kv(line, key,   n, i, f, p) {
    n = split(line, f, " ")
    for (i = 2; i <= n; ++i) { p = index(f[i], "="); if (substr(f[i], 1, p - 1) == key) return substr(f[i], p + 1) }
    return ""
  }
  FNR == 1 { file++ }
  /^RESULT / {
    s = kv($0, "size")
    if (!(s in seen)) { seen[s] = 1; order[++count] = s }
    mlups[file, s] = kv($0, "mlups"); frac[file, s] = kv($0, "fraction")
  }
  END {
    printf "%6s %10s %10s %11s %15s %15s\n", "size", "MLUPS_np1", "MLUPS_np2", "efficiency", "roofline_np1", "roofline_np2"
    for (k = 1; k <= count; ++k) {
      s = order[k]
      m1 = mlups[1, s]; m2 = mlups[2, s]
      e = (m1 != "" && m2 != "" && m1 > 0) ? sprintf("%.3f", m2 / (2 * m1)) : "n/a"
      printf "%6s %10s %10s %11s %15s %15s\n", s, (m1 != "" ? sprintf("%.2f", m1) : "n/a"), \
             (m2 != "" ? sprintf("%.2f", m2) : "n/a"), e, \
             (frac[1, s] != "" ? sprintf("%.3f", frac[1, s]) : "n/a"), (frac[2, s] != "" ? sprintf("%.3f", frac[2, s]) : "n/a")
    }
  }
' "$tmp/np1.out" "$tmp/np2.out"
