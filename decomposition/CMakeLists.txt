add_library(lbdem_decomposition StripLayout.cpp LatticeHalo.cpp Reduction.cpp ParticleDomain.cpp ParticleExchange.cpp BlockPartition.cpp
                                BlockHalo.cpp BlockRefill.cpp)
target_include_directories(lbdem_decomposition PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(lbdem_decomposition SYSTEM PRIVATE ${METIS_INCLUDE_DIR})
target_link_libraries(lbdem_decomposition PUBLIC lbdem_lbm lbdem_dem MPI::MPI_CXX PRIVATE ${METIS_LIBRARY})
