#!/usr/bin/env bash
# Installs what lbdem needs on Debian 12 (when missing) and builds it (Release) in build/.
# Idempotent and quiet when everything is in place. Usage: cluster/setup.sh [extra cmake args]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
packages=(build-essential cmake openmpi-bin libopenmpi-dev libeigen3-dev libhdf5-openmpi-dev libmetis-dev
          libgtest-dev libtoml11-dev nlohmann-json3-dev python3-numpy python3-h5py python3-matplotlib
          python3-pytest)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq >/dev/null
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
elif [ $# -gt 0 ]; then
  cmake -S "$root" -B "$build" "$@" >/dev/null
fi
log="$build/build.log"
if ! cmake --build "$build" -j"$(nproc)" >"$log" 2>&1; then
  grep -E "error|Error" "$log" | head -40 >&2
  echo "setup: build failed, full log in $log" >&2
  exit 1
fi
grep -E "warning:" "$log" | head -20 || true
