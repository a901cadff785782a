// The linear-elastic bond of SPEC section 2 with its parabolic yield surface: springs k_nb on the
// normal stretch since bonding and k_sb on the accumulated shear, optional dashpots, the normal
// contact law where the discs overlap and rolling resistance as for a contact; it breaks for good
// when (S / C_s)^2 + T / C_n >= 1 (C_n = C, C_s = C / 2). Keys: bonds.strength, bonds.normal_stiffness,
// bonds.shear_stiffness, bonds.damping_ratio, bonds.gap, bonds.yield_force.
#pragma once

#include <cmath>

#include "lbdem/dem/laws/KelvinVoigtNormal.hpp"
#include "lbdem/dem/laws/LawTypes.hpp"
#include "lbdem/dem/laws/RollingResistance.hpp"

namespace lbdem::dem {

/// Elastic bond forces (no dashpot part) of the yield test: tension T (> 0 pulls) and shear S.
struct BondElastic {
    double tension, shear;
};

/// Parabolic yield function: f = (S / C_s)^2 + T / C_n - 1, C_n = C, C_s = C/2.
inline double bondYield(double tension, double shear, double strength) {
    const double cs = 0.5 * strength;
    return (shear / cs) * (shear / cs) + tension / strength - 1.0;
}

/// An intact bond's force for the stretch d - d0. Returns false (and leaves `out` untouched) if the
/// bond yields this step: the caller then treats the pair as a plain contact with fresh history.
/// With yieldOnPairForce the tension of the yield test also counts the contact's elastic
/// compression k_n delta, so a bond under overburden needs more shear to break.
inline bool bondForce(const LawParams& p, const ContactKinematics& k, double stretch, PairHistory& h,
                      FrameForce& out, BondElastic& elastic) {
    const double xi = h.xi + k.vtHalf * p.dt;
    elastic.tension = p.knb * stretch;
    if (p.yieldOnPairForce && k.delta > 0.0) elastic.tension -= p.kn * k.delta;
    elastic.shear = p.ksb * xi;
    if (bondYield(elastic.tension, elastic.shear, p.bondStrength) >= 0.0) return false;
    h.xi = xi;
    const double zeta2 = 2.0 * p.bondDampingRatio;
    double fn = -p.knb * stretch + zeta2 * std::sqrt(k.mEff * p.knb) * k.deltaDot;
    double fs = elastic.shear + zeta2 * std::sqrt(k.mTan * p.ksb) * k.vt;
    if (k.delta > 0.0)
        fn += kelvinVoigtNormal(k.delta, k.deltaDot, p.kn, p.etaUnit * std::sqrt(k.mEff * p.kn));
    out.fn = fn;
    out.fs = fs;
    out.mr = rollingMoment(p, k, fn, h.theta);
    return true;
}

} // namespace lbdem::dem
