#!/bin/sh
# The installed package works for another CMake project: install the build tree into a fresh
# prefix, configure and build tests/install/consumer against it with find_package(lbdem), run it.
# usage: install.sh BUILD_DIR WORK_DIR MPIRUN
set -eu
build=$1
work=$2
mpirun=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
test -f "$work/prefix/lib/cmake/lbdem/lbdemConfig.cmake"
test -f "$work/prefix/include/lbdem/sim/Simulation.hpp"
test -x "$work/prefix/bin/lbdem"
"$work/prefix/bin/lbdem" --version
cmake -S "$here/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >"$work/configure.log"
cmake --build "$work/build" -j2 >"$work/build.log"
"$mpirun" -np 2 "$work/build/consumer"
