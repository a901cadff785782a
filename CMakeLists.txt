cmake_minimum_required(VERSION 3.25)
project(lbdem VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Coupled lattice-Boltzmann / discrete-element solver for jet erosion of bonded soils")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LBDEM_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
option(LBDEM_WERROR "Treat warnings as errors" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual)
if(LBDEM_WERROR)
  add_compile_options(-Werror)
endif()
if(LBDEM_NATIVE)
  add_compile_options($<$<CONFIG:Release,RelWithDebInfo>:-march=native>)
endif()
# Same binary, same numbers: no fast-math; FMA contraction is allowed and identical on every rank.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_package(MPI REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(toml11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "lbdem needs parallel HDF5 (Debian: libhdf5-openmpi-dev); found a serial one: ${HDF5_C_LIBRARIES}")
endif()
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_program(LBDEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT LBDEM_PYTHON)
  find_program(LBDEM_PYTHON python3 REQUIRED)
endif()

# Layers, each one library; a lower layer never links a higher one.
add_subdirectory(src/core)            # lbdem_core: config, units, logging, timers
add_subdirectory(src/lbm)             # lbdem_lbm: D2Q9, populations, collision, boundary links
add_subdirectory(src/dem)             # lbdem_dem: particles, contact and bond laws, neighbour build, integrator
add_subdirectory(src/coupling)        # lbdem_coupling: solid links, Bouzidi bounce-back, momentum exchange, refill
add_subdirectory(decomposition)       # lbdem_decomposition: strips, halo exchange, reductions (MPI)
add_subdirectory(io)                  # lbdem_io: HDF5 snapshots, XDMF, CSV, JSON (MPI, HDF5)
add_subdirectory(src/sim)             # lbdem_sim: scene -> simulation, the step in order
add_subdirectory(src/app)             # lbdem executable
add_subdirectory(src/bench)           # benchmark programs (print numbers, never pass/fail)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)  # only for the tests
  add_subdirectory(tests)
endif()
