// Must not compile: lbm sits below io (CMake gives lbdem_lbm no path to io's headers).
#include "lbdem/io/Snapshot.hpp"
#include "lbdem/lbm/FluidLattice.hpp"
