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

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Layers, each one library; a lower layer never links a higher one, and CMake enforces it: a
# module's public headers (include/lbdem/<module>/) are visible only to the targets that link the
# module. Its include root in the build tree holds a link to that one folder, so a wrong-way include
# (lbm or dem including decomposition/, coupling/, io/ or <mpi.h>) fails to compile. Installed, the
# headers sit together under include/lbdem/.
function(lbdem_module target module)
  set(root ${PROJECT_BINARY_DIR}/module_include/${module})
  file(MAKE_DIRECTORY ${root}/lbdem)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/lbdem/${module} ${root}/lbdem/${module} SYMBOLIC)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${root}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${module})
  install(TARGETS ${target} EXPORT lbdemTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

add_subdirectory(src/core)            # lbdem_core: config, units, logging, timers
add_subdirectory(src/lbm)             # lbdem_lbm: D2Q9, populations, collision, boundary links
add_subdirectory(src/dem)             # lbdem_dem: particles, contact and bond laws, neighbour build, integrator
add_subdirectory(src/coupling)        # lbdem_coupling: solid links, Bouzidi bounce-back, momentum exchange, refill
add_subdirectory(decomposition)       # lbdem_decomposition: blocks (strips or METIS), halo, ghosts, reductions (MPI)
add_subdirectory(io)                  # lbdem_io: HDF5 snapshots, XDMF, CSV, JSON (MPI, HDF5)
add_subdirectory(src/sim)             # lbdem_sim: scene -> simulation, the step in order
add_subdirectory(src/app)             # lbdem executable
add_subdirectory(src/bench)           # benchmark programs (print numbers, never pass/fail)

# The package: another CMake project does find_package(lbdem) and links lbdem::lbdem (every layer);
# the modules are lbdem::core, lbdem::lbm, lbdem::dem, lbdem::coupling, lbdem::decomposition,
# lbdem::io and lbdem::sim.
add_library(lbdem_package INTERFACE)
target_link_libraries(lbdem_package INTERFACE lbdem_sim)
set_target_properties(lbdem_package PROPERTIES EXPORT_NAME lbdem)
add_library(lbdem::lbdem ALIAS lbdem_package)
install(TARGETS lbdem_package EXPORT lbdemTargets)
install(TARGETS lbdem lbdem-bench-lbm lbdem-bench-dem lbdem-bench-coupled lbdem-bench-scaling lbdem-partition
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/lbdem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(LBDEM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lbdem)
install(EXPORT lbdemTargets NAMESPACE lbdem:: DESTINATION ${LBDEM_CMAKE_DIR})
configure_package_config_file(cmake/lbdemConfig.cmake.in ${PROJECT_BINARY_DIR}/lbdemConfig.cmake
                              INSTALL_DESTINATION ${LBDEM_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/lbdemConfigVersion.cmake VERSION ${PROJECT_VERSION}
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/lbdemConfig.cmake ${PROJECT_BINARY_DIR}/lbdemConfigVersion.cmake
        DESTINATION ${LBDEM_CMAKE_DIR})

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)  # only for the tests
  add_subdirectory(tests)
endif()
