add_library(lbdem_lbm StreamCollide.cpp Boundary.cpp FluidLattice.cpp)
target_link_libraries(lbdem_lbm PUBLIC lbdem_core)
lbdem_module(lbdem_lbm lbm)
