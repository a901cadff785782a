// Must not compile: coupling sits below decomposition.
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/decomposition/BlockHalo.hpp"
