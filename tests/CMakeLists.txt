# unit/: serial kernels and readers (no MPI ranks beyond one); mpi/: rank-count invariance and the
# command line, driven by Python through cluster/mpirun.sh; validation/: analytic references with
# error against run time.
set(LBDEM_MPIRUN ${PROJECT_SOURCE_DIR}/cluster/mpirun.sh)

add_executable(lbdem_unit unit/TestScene.cpp unit/TestCollision.cpp unit/TestStripLayout.cpp unit/TestBoundary.cpp
                          unit/TestContactLaw.cpp unit/TestDem.cpp unit/TestSolidCoupling.cpp unit/TestBlockPartition.cpp
                          unit/TestParticleDomain.cpp unit/TestPieces.cpp unit/TestLaws.cpp
                          unit/TestKernelAndRefill.cpp unit/TestSceneKeys.cpp unit/TestStencils.cpp)
target_link_libraries(lbdem_unit PRIVATE lbdem_sim lbdem_dem GTest::gtest GTest::gtest_main)
target_compile_definitions(lbdem_unit PRIVATE LBDEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/unit/data")
include(GoogleTest)
gtest_discover_tests(lbdem_unit DISCOVERY_TIMEOUT 30)

add_test(NAME mpi.rank_invariance
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/rank_invariance.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/rank_invariance)
add_test(NAME mpi.metis
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/metis.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/metis
                 --cases ${PROJECT_SOURCE_DIR}/cases)
add_test(NAME mpi.command_line
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/command_line.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/command_line
                 --cases ${PROJECT_SOURCE_DIR}/cases)
# the scene key table (src/core/SceneKeys.cpp) against the cases and the reader (every key a case
# uses is listed, every listed key is read), and lbdem --check --json (its fields at -np 1 and 2, a
# missing bed, a warning, refusals as JSON)
add_test(NAME mpi.keys
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/keys.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/keys
                 --cases ${PROJECT_SOURCE_DIR}/cases)
# README.md's key tables are `lbdem --list-keys --format markdown` (a diff when they are not;
# tests/docs/readme_keys.py --update rewrites them)
add_test(NAME docs.readme_keys
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_keys.py --lbdem $<TARGET_FILE:lbdem>
                 --readme ${PROJECT_SOURCE_DIR}/README.md)

add_executable(lbdem-validate validation/Validate.cpp)
target_link_libraries(lbdem-validate PRIVATE lbdem_sim)
set_target_properties(lbdem-validate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
foreach(case poiseuille_force poiseuille_pressure couette taylor_green)
  add_test(NAME validation.${case}
           COMMAND ${LBDEM_MPIRUN} -np 2 $<TARGET_FILE:lbdem-validate> ${case} --csv ${PROJECT_BINARY_DIR}/validation/${case}.csv)
endforeach()
# the D3Q19 fluid (issue 31): analytic cases with error against run time, and bitwise rank-count
# invariance on slabs
add_executable(lbdem-validate-3d validation/Validate3d.cpp)
target_link_libraries(lbdem-validate-3d PRIVATE lbdem_decomposition lbdem_io)
set_target_properties(lbdem-validate-3d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
foreach(case duct_poiseuille taylor_green)
  add_test(NAME validation.${case}_3d
           COMMAND ${LBDEM_MPIRUN} -np 2 $<TARGET_FILE:lbdem-validate-3d> ${case} --csv ${PROJECT_BINARY_DIR}/validation/${case}_3d.csv)
endforeach()
add_test(NAME mpi.fluid3d
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/fluid3d.py
                 --lbdem $<TARGET_FILE:lbdem-validate-3d> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/fluid3d)
add_test(NAME validation.poiseuille_scene
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/validation/poiseuille_scene.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/poiseuille_scene
                 --scene ${PROJECT_SOURCE_DIR}/cases/poiseuille.toml)
add_test(NAME mpi.particles
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/particles.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/particles)
add_test(NAME validation.disc_channel
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/validation/disc_channel.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/disc_channel
                 --scene ${PROJECT_SOURCE_DIR}/cases/disc_channel.toml --csv ${PROJECT_BINARY_DIR}/validation/disc_channel.csv)
add_test(NAME mpi.coupling
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/coupling.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/coupling)
add_test(NAME mpi.jet_erosion
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/jet_erosion.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/jet_erosion)
add_test(NAME validation.moving_disc
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/validation/moving_disc.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/moving_disc
                 --settling ${PROJECT_SOURCE_DIR}/cases/settling_disc.toml --csv-dir ${PROJECT_BINARY_DIR}/validation)
add_test(NAME validation.sedimenting_disc
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/validation/sedimenting_disc.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/sedimenting_disc
                 --scene ${PROJECT_SOURCE_DIR}/cases/sedimenting_disc.toml --csv ${PROJECT_BINARY_DIR}/validation/sedimenting_disc.csv)
set_tests_properties(validation.sedimenting_disc PROPERTIES TIMEOUT 900)
add_test(NAME validation.couette_disc
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/validation/couette_disc.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/couette_disc
                 --csv ${PROJECT_BINARY_DIR}/validation/couette_disc.csv)
add_test(NAME validation.galilean
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/validation/galilean.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/galilean
                 --csv ${PROJECT_BINARY_DIR}/validation/galilean_disc.csv)
add_test(NAME mpi.restart
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/restart.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/restart)
add_test(NAME mpi.watchdog
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/watchdog.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/watchdog)
add_test(NAME mpi.track
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/track.py --lbdem $<TARGET_FILE:lbdem>
                 --mpirun ${LBDEM_MPIRUN} --cases ${PROJECT_SOURCE_DIR}/cases --work ${CMAKE_CURRENT_BINARY_DIR}/track)
add_test(NAME mpi.balance
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/balance.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/balance)
# stability/: stiff and extreme cases (issue 6 item 2), each run, refused or stopped by the watchdog;
# writes the table of docs/stability.md to build/stability/stability.md (about 80 s at -np 2)
add_test(NAME stability.suite
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/stability/stability.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/stability
                 --report ${PROJECT_BINARY_DIR}/stability/stability.md)
set_tests_properties(stability.suite PROPERTIES TIMEOUT 900)
# hostile/: hostile input and faults (issue 16): over 100 refused inputs, each checked for its exit
# code, its message and that no file lbdem did not write changed; a full disk on a tmpfs, stop
# signals through the launcher, a killed rank, an error on one rank (about 4 minutes at -np 2)
add_test(NAME hostile.suite
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hostile/hostile.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/hostile
                 --cases ${PROJECT_SOURCE_DIR}/cases)
set_tests_properties(hostile.suite PROPERTIES TIMEOUT 900)
# reference/: every dataset of every snapshot and series.csv of six scenes at -np 2 bitwise the
# stored reference of commit 10ac4e5 (issue 17: a restructuring changes no bit; about 20 s)
add_test(NAME reference.bitwise
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/reference.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --cases ${PROJECT_SOURCE_DIR}/cases
                 --work ${CMAKE_CURRENT_BINARY_DIR}/reference)
set_tests_properties(reference.bitwise PROPERTIES TIMEOUT 900)
# python/: the lbdem Python package (io/python): its readers against what lbdem writes (a short
# coupled jet and a Poiseuille channel at -np 2, the stored files of reference/), clear errors on
# missing and corrupt files, and the plot.py / sweep_table.py / validation_report.py command lines
# (Debian's python3-pytest; about 15 s)
add_test(NAME python.package
         COMMAND ${LBDEM_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/python)
# The README's Python install command, run as written (twice) in a fresh folder with a copy of
# io/python; then lbdem and its readers import from that venv with matplotlib unimportable, and the
# console scripts answer --help (about 40 s)
add_test(NAME python.install
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/install/python_venv.py
                 --readme ${PROJECT_SOURCE_DIR}/README.md --package ${PROJECT_SOURCE_DIR}/io/python
                 --work ${CMAKE_CURRENT_BINARY_DIR}/python_install)
# ParaView (Debian's python3-paraview, pvpython) opens the fluid, particle, bond and snapshot XDMF
# files of a short coupled run without a message, with the arrays, vectors and times asserted, no
# XDMF names a checkpoint, and io/render_jet.py renders a PNG of it on Xvfb; skipped when pvpython
# is absent, the rendering alone without an X display or Xvfb (.ci/run installs both; about 30-60 s)
add_test(NAME paraview.open_outputs
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/paraview/open_outputs.py
                 --lbdem $<TARGET_FILE:lbdem> --mpirun ${LBDEM_MPIRUN} --cases ${PROJECT_SOURCE_DIR}/cases
                 --work ${CMAKE_CURRENT_BINARY_DIR}/paraview)
set_tests_properties(paraview.open_outputs PROPERTIES SKIP_RETURN_CODE 77)
# ParaView opens a 3D run (lbdem-validate-3d's duct on METIS blocks): the [nz][ny][nx] image, its
# arrays and vector, a slice and stream lines, and a PNG on Xvfb; skipped as paraview.open_outputs
add_test(NAME paraview.open_3d
         COMMAND ${LBDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/paraview/open_3d.py
                 --lbdem $<TARGET_FILE:lbdem-validate-3d> --mpirun ${LBDEM_MPIRUN} --work ${CMAKE_CURRENT_BINARY_DIR}/paraview_3d)
set_tests_properties(paraview.open_3d PROPERTIES SKIP_RETURN_CODE 77)
# style: every C++ file formatted as .clang-format says (Debian 12's clang-format 14)
find_program(LBDEM_CLANG_FORMAT NAMES clang-format clang-format-14)
if(LBDEM_CLANG_FORMAT)
  file(GLOB_RECURSE LBDEM_CXX_FILES CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/*.hpp ${PROJECT_SOURCE_DIR}/include/*.hpp
       ${PROJECT_SOURCE_DIR}/decomposition/*.cpp ${PROJECT_SOURCE_DIR}/decomposition/*.hpp
       ${PROJECT_SOURCE_DIR}/io/*.cpp ${PROJECT_SOURCE_DIR}/io/*.hpp ${PROJECT_SOURCE_DIR}/tests/*.cpp)
  add_test(NAME style.clang_format COMMAND ${LBDEM_CLANG_FORMAT} --dry-run --Werror ${LBDEM_CXX_FILES})
else()
  message(STATUS "clang-format not found: the style.clang_format test is left out (apt-get install clang-format)")
endif()

# The layers: a wrong-way include does not compile, whatever the compiler's wording: each probe,
# built against the lower layer alone, must fail naming the header, and the same file built with
# the header's include root given (its control) must compile (tests/layers/probe.cmake; each is
# built on its own, on demand).
# name|the lower layer|the target that gives the header's root|the header
foreach(probe "LbmIncludesIo|lbdem_lbm|lbdem_io|lbdem/io/Snapshot.hpp" "DemIncludesMpi|lbdem_dem|MPI::MPI_CXX|mpi.h"
              "CouplingIncludesDecomposition|lbdem_coupling|lbdem_decomposition|lbdem/decomposition/BlockHalo.hpp")
  string(REPLACE "|" ";" parts ${probe})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  list(GET parts 2 root)
  list(GET parts 3 header)
  add_library(layer_probe_${name} OBJECT EXCLUDE_FROM_ALL layers/${name}.cpp)
  target_link_libraries(layer_probe_${name} PRIVATE ${lib})
  add_library(layer_control_${name} OBJECT EXCLUDE_FROM_ALL layers/${name}.cpp)
  target_link_libraries(layer_control_${name} PRIVATE ${lib} ${root})
  add_test(NAME layers.${name}
           COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DPROBE=layer_probe_${name}
                   -DCONTROL=layer_control_${name} -DHEADER=${header} -P ${CMAKE_CURRENT_SOURCE_DIR}/layers/probe.cmake)
endforeach()

# The installed package: find_package(lbdem) and lbdem::lbdem from a C++-only CMake project,
# installed portable (LBDEM_NATIVE=OFF): this build tree when it is, else a portable build of the
# source in build/tests/install/lbdem (without tests: the first time about as long as this build
# without its tests, then only what changed).
add_test(NAME install.find_package
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/install ${LBDEM_MPIRUN} ${CMAKE_CXX_COMPILER})
set_tests_properties(install.find_package PROPERTIES TIMEOUT 3600)
