// Must not compile: the DEM is serial (lbdem_dem does not link MPI).
#include <mpi.h>

#include "lbdem/dem/ParticleSystem.hpp"
