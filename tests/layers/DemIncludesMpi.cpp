// Must not compile against lbdem_dem: the DEM is serial (lbdem_dem does not link MPI). Its control,
// the same file with MPI::MPI_CXX linked, compiles (tests/layers/probe.cmake).
#include <mpi.h>

#include "lbdem/dem/ParticleSystem.hpp"
