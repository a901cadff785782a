// Must not compile against lbdem_coupling: coupling sits below decomposition. Its control, the same
// file with lbdem_decomposition linked, compiles (tests/layers/probe.cmake).
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/decomposition/BlockHalo.hpp"
