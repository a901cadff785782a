add_library(lbdem_sim FluidSetup.cpp DemSetup.cpp Simulation.cpp SimulationParticles.cpp Checkpoints.cpp Output.cpp SimulationWatchdog.cpp SimulationBalance.cpp
            SimulationLattice.cpp Plugins.cpp TimeSteps.cpp Config.cpp Watchdog.cpp Balance.cpp)
target_link_libraries(lbdem_sim PUBLIC lbdem_core lbdem_lbm lbdem_dem lbdem_coupling lbdem_decomposition lbdem_io)
lbdem_module(lbdem_sim sim)
