// Rolling resistance, type C of Ai et al. (2011) without dashpot: a spring k_r = k_omega r_eff^2 on
// the relative rotation, the moment capped at mu_omega r_eff |f_n| (the spring rescaled at the cap).
// Keys: contact.rolling_stiffness (k_omega / k_n), contact.rolling_friction (mu_omega, SPEC: mu / 3).
#pragma once

#include <cmath>

#include "lbdem/dem/laws/LawTypes.hpp"

namespace lbdem::dem {

/// The rolling moment on the lower body for the normal force `fnCap` (contact or bond).
inline double rollingMoment(const LawParams& p, const ContactKinematics& k, double fnCap, double& theta) {
    theta += k.wRel * p.dt;
    const double kr = p.kRollRatio * p.kn * k.rEff * k.rEff;
    const double cap = p.muRoll * k.rEff * std::abs(fnCap);
    double m = -kr * theta;
    if (std::abs(m) > cap) {
        m = std::copysign(cap, m);
        theta = kr > 0.0 ? -m / kr : 0.0;
    }
    return m;
}

} // namespace lbdem::dem
