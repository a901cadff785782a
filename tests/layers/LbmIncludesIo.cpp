// Must not compile against lbdem_lbm: lbm sits below io (CMake gives lbdem_lbm no path to io's
// headers). Its control, the same file with lbdem_io linked, compiles (tests/layers/probe.cmake).
#include "lbdem/io/Snapshot.hpp"
#include "lbdem/lbm/FluidLattice.hpp"
