# lbdem_io: collective HDF5 snapshots and checkpoints, XDMF, CSV series, the run folder's records.
# Knows no lattice and no grains: it writes the neutral descriptors the simulation hands it.
add_library(lbdem_io Snapshot.cpp Series.cpp Checkpoint.cpp OutputFolder.cpp)
# No installed header includes hdf5.h or nlohmann/json.hpp: HDF5 is a private dependency, exported
# (lbdem_io is static) as the link-only paths found here, so a consumer needs no find_package(HDF5)
# and no C language; nlohmann_json is header-only and stays out of the exported interface.
target_include_directories(lbdem_io SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(lbdem_io PRIVATE ${HDF5_C_DEFINITIONS})
target_link_libraries(lbdem_io PUBLIC lbdem_core MPI::MPI_CXX
                               PRIVATE ${HDF5_C_LIBRARIES} $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
lbdem_module(lbdem_io io)
