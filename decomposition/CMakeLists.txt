# lbdem_decomposition: a rank's blocks (strips or METIS blocks), the lattice halo and the refill
# exchange, ghost particles and migration, the reductions in global order. All of the MPI but io's.
add_library(lbdem_decomposition Comm.cpp StripLayout.cpp BlockPartition.cpp Partitioner.cpp LatticeBlocks.cpp BlockHalo.cpp BlockRefill.cpp
                                Reduction.cpp ParticleDomain.cpp ParticleExchange.cpp)
target_include_directories(lbdem_decomposition SYSTEM PRIVATE ${METIS_INCLUDE_DIR})
target_link_libraries(lbdem_decomposition PUBLIC lbdem_lbm lbdem_dem lbdem_coupling MPI::MPI_CXX
                                          PRIVATE ${METIS_LIBRARY})
lbdem_module(lbdem_decomposition decomposition)
