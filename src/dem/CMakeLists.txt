# lbdem_dem: particles, pair laws, bonds, neighbour build, integrator. Serial (no MPI).
add_library(lbdem_dem ParticleStore.cpp ParticleSystem.cpp BedGenerator.cpp)
target_link_libraries(lbdem_dem PUBLIC lbdem_core)
lbdem_module(lbdem_dem dem)
