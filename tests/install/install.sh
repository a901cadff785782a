#!/bin/sh
# The installed package works for another CMake project that enables C++ only, installed as for
# several machines: portable (-DLBDEM_NATIVE=OFF). The build tree BUILD is installed when it is
# portable; else SOURCE is built so in WORK/lbdem (no tests; kept between runs, so a rerun builds
# only what changed). Installed into a fresh prefix, it is checked (no -march=native in any
# compile command, Eigen only in lbdem::core's interface, no HDF5, toml11 or nlohmann_json to find),
# then tests/install/consumer (project(consumer CXX)) is configured, built and run against it.
# usage: install.sh BUILD SOURCE WORK MPIRUN CXX_COMPILER
set -eu
build=$1
source=$2
work=$3
mpirun=$4
cxx=$5
here=$(cd "$(dirname "$0")" && pwd)
fail() { echo "install: $1" >&2; exit 1; }
rm -rf "$work/prefix" "$work/build" "$work"/*.log
mkdir -p "$work"
if grep -q '^LBDEM_NATIVE:BOOL=OFF$' "$build/CMakeCache.txt"; then
  echo "install: $build (portable)"
else
  echo "install: $build is -march=native: a portable build in $work/lbdem"
  build="$work/lbdem"
  cmake -S "$source" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" -DLBDEM_NATIVE=OFF \
        -DBUILD_TESTING=OFF >"$work/lbdem_configure.log"
  cmake --build "$build" >"$work/lbdem_build.log" 2>&1 || { tail -40 "$work/lbdem_build.log"; exit 1; }
fi
if grep -q 'march=native' "$build/compile_commands.json"; then
  fail "$build compiles with -march=native"
fi
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
config="$work/prefix/lib/cmake/lbdem"
test -f "$config/lbdemConfig.cmake"
test -f "$work/prefix/include/lbdem/sim/Simulation.hpp"
test -x "$work/prefix/bin/lbdem"
"$work/prefix/bin/lbdem" --version
if grep -v '^#' "$config/lbdemConfig.cmake" | grep -E 'HDF5|toml11|nlohmann|enable_language'; then
  fail "lbdemConfig.cmake finds what a consumer should not need (above)"
fi
if grep -E 'toml11::|nlohmann_json::|hdf5::|HDF5::|march' "$config"/lbdemTargets*.cmake; then
  fail "the exported targets name a dependency or a flag they should not (above)"
fi
eigen=$(grep -c 'Eigen3::Eigen' "$config/lbdemTargets.cmake" || true)
grep -A6 'set_target_properties(lbdem::core ' "$config/lbdemTargets.cmake" | grep -q 'Eigen3::Eigen' && [ "$eigen" -eq 1 ] ||
  fail "Eigen3::Eigen is named $eigen times in lbdemTargets.cmake, expected once: in lbdem::core's interface"
cmake -S "$here/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_CXX_COMPILER="$cxx" >"$work/configure.log"
if grep -q 'The C compiler' "$work/configure.log"; then
  fail "the consumer enabled C"
fi
cmake --build "$work/build" >"$work/build.log"
"$mpirun" -np 2 "$work/build/consumer"
