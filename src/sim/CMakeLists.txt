add_library(lbdem_sim FluidSetup.cpp Simulation.cpp)
target_link_libraries(lbdem_sim PUBLIC lbdem_core lbdem_lbm lbdem_decomposition lbdem_io)
