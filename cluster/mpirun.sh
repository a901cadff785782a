#!/usr/bin/env bash
# mpirun with the flags this machine needs: --allow-run-as-root as root, --oversubscribe when
# more ranks are asked than there are cores. Usage: cluster/mpirun.sh -np N PROGRAM [ARGS...]
set -euo pipefail
args=()
np=1
while [ $# -gt 0 ]; do
  case "$1" in
    -np|-n) np="$2"; args+=("$1" "$2"); shift 2 ;;
    *) break ;;
  esac
done
flags=()
[ "$(id -u)" -eq 0 ] && flags+=(--allow-run-as-root)
[ "$np" -gt "$(nproc)" ] && flags+=(--oversubscribe)
exec mpirun "${flags[@]}" "${args[@]}" "$@"
