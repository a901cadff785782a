# lbdem_io: collective HDF5 snapshots and checkpoints, XDMF, CSV series, the run folder's records.
# Knows no lattice and no grains: it writes the neutral descriptors the simulation hands it.
add_library(lbdem_io Snapshot.cpp Series.cpp Checkpoint.cpp OutputFolder.cpp)
target_include_directories(lbdem_io SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(lbdem_io PUBLIC lbdem_core MPI::MPI_CXX ${HDF5_C_LIBRARIES})
target_compile_definitions(lbdem_io PUBLIC ${HDF5_C_DEFINITIONS})
target_link_libraries(lbdem_io PRIVATE nlohmann_json::nlohmann_json)
lbdem_module(lbdem_io io)
