// The pair laws of SPEC section 2, each in its own file under laws/: the normal Kelvin-Voigt
// contact, the tangential laws (chosen by contact.tangential, laws/Registry.hpp), rolling
// resistance and the parabolic bond. Everything is scalar in the contact frame (laws/LawTypes.hpp),
// SI units, forces per metre of thickness. Adding a law: its file in laws/ and one line in
// laws/Registry.hpp.
#pragma once

#include <cmath>

#include "lbdem/dem/laws/KelvinVoigtNormal.hpp"
#include "lbdem/dem/laws/LawTypes.hpp"
#include "lbdem/dem/laws/ParabolicBond.hpp"
#include "lbdem/dem/laws/Registry.hpp"
#include "lbdem/dem/laws/RollingResistance.hpp"

namespace lbdem::dem {

/// A frictional (unbonded) contact with the tangential law `Tangential`. Resets the history when
/// the bodies are apart.
template <class Tangential>
inline FrameForce contactForce(const LawParams& p, const ContactKinematics& k, PairHistory& h) {
    FrameForce out;
    if (k.delta <= 0.0) {
        h = PairHistory{};
        return out;
    }
    const double eta = p.etaUnit * std::sqrt(k.mEff * p.kn);
    out.fn = kelvinVoigtNormal(k.delta, k.deltaDot, p.kn, eta);
    out.fs = Tangential::force(p, k, out.fn, k.vt, h.xi);
    out.mr = rollingMoment(p, k, out.fn, h.theta);
    return out;
}

} // namespace lbdem::dem
