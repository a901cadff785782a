#!/usr/bin/env bash
# Installs what lbdem needs on Debian 12 (when missing) and builds it (Release) in build/.
# Idempotent and quiet when everything is in place.
# Usage: cluster/setup.sh [--tests] [extra cmake args]
#   --tests  also what the whole test suite uses: Debian's ParaView (pvpython, for
#            paraview.open_outputs: about 180 packages, 1.5 min to install) and Xvfb (its rendered
#            PNG; Debian's ParaView renders through X only)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
packages=(build-essential cmake openmpi-bin libopenmpi-dev libeigen3-dev libhdf5-openmpi-dev libmetis-dev
          libgtest-dev libtoml11-dev nlohmann-json3-dev python3-numpy python3-h5py python3-matplotlib
          python3-pytest python3-venv python3-pip python3-setuptools python3-wheel)
tools=()  # installed with their recommended packages (xauth with xvfb, ParaView's own)
if [ "${1:-}" = "--tests" ]; then
  tools=(python3-paraview xvfb)
  shift
fi
absent() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed" && return 1 || return 0; }
missing=() missing_tools=()
for p in "${packages[@]}"; do absent "$p" && missing+=("$p"); done
for p in "${tools[@]+"${tools[@]}"}"; do absent "$p" && missing_tools+=("$p"); done
if [ $(( ${#missing[@]} + ${#missing_tools[@]} )) -gt 0 ]; then
  echo "setup: installing ${missing[*]} ${missing_tools[*]}"
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq >/dev/null
  [ ${#missing[@]} -eq 0 ] || $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  [ ${#missing_tools[@]} -eq 0 ] || $sudo apt-get install -y -qq "${missing_tools[@]}" >/dev/null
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
