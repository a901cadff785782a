// contact.tangential = "elastic" (the default): the Cundall-Strack incremental spring k_s on the
// tangential displacement, capped at mu f_n with the spring rescaled on slip (static friction).
// Keys: contact.ks (read with the common contact keys), contact.friction.
#pragma once

#include <cmath>

#include "lbdem/dem/laws/LawTypes.hpp"

namespace lbdem::dem {

struct ElasticTangentialLaw {
    static constexpr const char* kName = "elastic";
    /// Its own scene keys (none beyond the common contact keys).
    template <class Table> static void read(const Table&, LawParams&) {}
    /// The stiffness the critical DEM step must respect, and the key that sets it (k <= 0: none).
    static double stiffness(const LawParams& p) { return p.ks; }
    static constexpr const char* kStiffnessKey = "contact.ks";
    /// Elastic energy held in the spring (J/m).
    static double energy(const LawParams& p, double xi) { return 0.5 * p.ks * xi * xi; }

    static double force(const LawParams& p, const ContactKinematics& k, double fn, double, double& xi) {
        xi += k.vtHalf * p.dt;
        const double cap = p.mu * fn;
        double f = p.ks * xi;
        if (std::abs(f) > cap) {
            f = std::copysign(cap, f);
            xi = f / p.ks;
        }
        return f;
    }
};

} // namespace lbdem::dem
