// Collision models and the fused pull-stream + collide update, for any stencil L (Stencil.hpp).
// Lattice units. MRT: D2Q9 in the Lallemand-Luo (2000) moment basis (rho, e, eps, jx, qx, jy, qy,
// pxx, pxy), D3Q19 in that of d'Humieres et al. (2002) (lbm/Moments.hpp); BGK is the single-rate
// special case. Guo forcing with a uniform body acceleration g (force density rho g).
// Post-collision populations are what the field stores, so u = (j - F/2) / rho when read back.
#pragma once

#include <string>

#include "lbdem/lbm/PopulationField.hpp"

namespace lbdem {

enum class CollisionModel { BGK, MRT };

/// The rates' defaults are D2Q9's (Lallemand & Luo 2000); defaultCollision<D3Q19>() gives those of
/// d'Humieres et al. (2002). sPi and sM exist in 3D only; gz is zero in 2D.
struct CollisionParams {
    CollisionModel model = CollisionModel::MRT;
    double sNu = 1.0;   // shear rate: nu = (1/sNu - 1/2) / 3
    double sE = 1.64;   // energy (3D: sets the bulk viscosity (2/9)(1/sE - 1/2))
    double sEps = 1.54; // energy square
    double sQ = 1.9;    // energy flux
    double sPi = 1.4;   // 3D: the fourth-order pi moments
    double sM = 1.98;   // 3D: the third-order m moments
    double gx = 0.0, gy = 0.0,
           gz = 0.0; // body acceleration (lattice units); zero: the kernel without forcing
    bool forcing() const { return gx != 0.0 || gy != 0.0 || gz != 0.0; }
};

/// The documented stable defaults of stencil L's rates at shear rate sNu.
template <class L> CollisionParams defaultCollision(double sNu = 1.0) {
    CollisionParams p;
    p.sNu = sNu;
    if constexpr (L::D == 3) {
        p.sE = 1.19;
        p.sEps = 1.4;
        p.sQ = 1.2;
        p.sPi = 1.4;
        p.sM = 1.98;
    }
    return p;
}

/// How the update writes the populations. Cached: ordinary stores (each written line is first read
/// into the cache). Streaming: non-temporal stores that go to memory without that read, a third
/// less traffic when the fields are much larger than the last-level cache, slower when they fit
/// in it (the next step then reads them from memory). Auto: chosen by the lattice's size
/// (LatticeBlocks). The arithmetic is the same: every mode gives the same bits.
enum class StoreMode { Auto, Cached, Streaming };
const char* name(StoreMode m);

/// Updates columns (2D) or planes (3D) x in [x0, x1) of dst from src: f_i(x) <- collide(src_i(x - c_i)).
/// src must hold valid ghost values for every link they pull from. The variant (model, forcing,
/// stores) is chosen once; Auto selects Cached. Instantiated for D2Q9 and D3Q19.
template <class L>
using StreamCollideFn = void (*)(const PopulationField<L>& src, PopulationField<L>& dst, int x0, int x1,
                                 const CollisionParams& p);
template <class L>
StreamCollideFn<L> selectStreamCollide(const CollisionParams& p, StoreMode stores = StoreMode::Cached);

/// Collision of one cell's L::Q populations in place (tests and initialisation), the kernel's arithmetic.
template <class L> void collideCell(double* f, const CollisionParams& p);

std::string describe(const CollisionParams& p, int dimension = 2);

} // namespace lbdem
