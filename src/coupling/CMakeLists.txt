# lbdem_coupling: the particles seen by the lattice (solid map, interpolated bounce-back, momentum
# exchange, refill). Serial; depends on the fluid and particle libraries, never the reverse.
add_library(lbdem_coupling SolidCoupling.cpp)
target_link_libraries(lbdem_coupling PUBLIC lbdem_lbm lbdem_dem)
lbdem_module(lbdem_coupling coupling)
