// Collision models and the fused pull-stream + collide update.
// Lattice units. MRT uses the d'Humieres / Lallemand-Luo (2000) moment basis
// (rho, e, eps, jx, qx, jy, qy, pxx, pxy); BGK is the single-rate special case. Guo forcing with a
// uniform body acceleration g (force density rho g). Post-collision populations are what the
// field stores, so u = (j - F/2) / rho when read back from them.
#pragma once

#include <string>

#include "lbdem/lbm/PopulationField.hpp"

namespace lbdem {

enum class CollisionModel { BGK, MRT };

struct CollisionParams {
    CollisionModel model = CollisionModel::MRT;
    double sNu = 1.0;          // shear rate: nu = (1/sNu - 1/2) / 3
    double sE = 1.64;          // energy
    double sEps = 1.54;        // energy square
    double sQ = 1.9;           // energy flux
    double gx = 0.0, gy = 0.0; // body acceleration (lattice units); zero selects the kernel without forcing
    bool forcing() const { return gx != 0.0 || gy != 0.0; }
};

/// How the update writes the populations. Cached: ordinary stores (each written line is first read
/// into the cache). Streaming: non-temporal stores that go to memory without that read, a third
/// less traffic when the fields are much larger than the last-level cache, slower when they fit
/// in it (the next step then reads them from memory). Auto: chosen by the lattice's size
/// (LatticeBlocks). The arithmetic is the same: every mode gives the same bits.
enum class StoreMode { Auto, Cached, Streaming };
const char* name(StoreMode m);

/// Updates columns [x0, x1) of dst from src: f_i(x) <- collide(src_i(x - c_i)). src must hold valid
/// ghost values for every link the columns pull from. The variant (model, forcing, stores) is
/// chosen once; Auto selects Cached.
using StreamCollideFn = void (*)(const PopulationField& src, PopulationField& dst, int x0, int x1,
                                 const CollisionParams& p);
StreamCollideFn selectStreamCollide(const CollisionParams& p, StoreMode stores = StoreMode::Cached);

/// Collision of one cell in place (tests and initialisation), same arithmetic as the kernel.
void collideCell(double f[9], const CollisionParams& p);

std::string describe(const CollisionParams& p);

} // namespace lbdem
