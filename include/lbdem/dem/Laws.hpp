// The pair laws of SPEC section 2 as small serial units: tangential friction (elastic
// Cundall-Strack spring or viscous-regularised Coulomb), elastic-plastic rolling resistance, and
// the linear-elastic bond with the parabolic yield surface. Everything is scalar in the contact
// frame (normal n from the lower-id body to the higher-id one, tangent t = (-n_y, n_x)), SI units,
// forces per metre of thickness. Adding a tangential law means one struct here and one name in
// DemSetup.cpp (kTangentialLaws).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "lbdem/dem/ContactLaw.hpp"

namespace lbdem::dem {

enum class TangentialLaw : std::uint8_t { Elastic, Viscous };

/// Law parameters of one scene (the same for every pair; the pair's masses enter per call).
struct LawParams {
    double kn = 1.1e5;             // N/m, normal contact stiffness
    double ks = 1.1e5;             // N/m, tangential spring (elastic law)
    double restitution = 0.3;      // e_n
    bool calibratedDamping = true; // eta_n calibrated for the clipped law (default) or SPEC's textbook form
    double mu = 0.3;               // sliding friction
    TangentialLaw tangential = TangentialLaw::Elastic;
    double gammaS = 0.0;     // N s/m, viscous law's regularisation
    double kRollRatio = 0.1; // k_omega / k_n; k_r = k_omega r_eff^2
    double muRoll = 0.1;     // mu_omega (SPEC: mu / 3)
    // bonds (strength 0: no bonds at all)
    double bondStrength = 0.0;         // C = C_n = 2 C_s, N
    double knb = 0.55e5, ksb = 0.22e5; // N/m
    double bondDampingRatio = 0.0;     // zeta of the bond dashpots (0: undamped springs)
    double bondGap = 0.0;              // m, pairs closer than this gap are bonded at bonding time
    // false (SPEC, default): the yield test sees the bond spring's force only; true (the seed's
    // "contact force reaches the yield surface"): the normal force of the yield test is the pair's,
    // bond spring plus the contact's elastic compression where the discs overlap
    bool yieldOnPairForce = false;
    double dt = 0.0; // s, DEM step (for the viscous cap and the incremental springs)

    double etaUnit = 0.0; // eta_n = etaUnit sqrt(m_eff k_n), set by finalise()

    bool bonds() const { return bondStrength > 0.0; }
    /// Derives etaUnit (eta_n is linear in sqrt(m_eff k_n) at fixed e_n, so one calibration serves
    /// every pair). Call after setting the parameters.
    void finalise() {
        etaUnit = calibratedDamping ? normalDamping(restitution, 1.0, 1.0)
                                    : normalDampingUnclipped(restitution, 1.0, 1.0);
    }
};

/// Per-pair history that follows the pair across ranks (and, for walls, the particle).
struct PairHistory {
    double xi = 0.0;    // m: tangential spring elongation (contact) or bond shear displacement (bond)
    double theta = 0.0; // rad: rolling spring rotation
};

/// Kinematics of one contact in its frame: overlap and rates.
struct ContactKinematics {
    double delta;    // m, geometric overlap r_lo + r_hi - d (> 0 in contact)
    double deltaDot; // m/s, d(delta)/dt
    double vt;       // m/s, tangential velocity of the higher body's contact point relative to the lower's
    double vtHalf;   // m/s, the same with the geometry of the half step (for the spring increments)
    double wRel;     // rad/s, omega_lo - omega_hi (rolling)
    double rEff;     // m
    double mEff;     // kg/m, normal effective mass
    double mTan;     // kg/m, tangential effective mass (rotation included): 1/m_t = sum 1/m + r^2/I
};

/// Result in the contact frame, as felt by the lower body: normal force along -n is repulsion
/// (fn > 0 pushes the bodies apart), shear fs along +t, rolling moment mr on the lower body
/// (the higher body gets -mr). Torques of fs: l_lo fs on lo and l_hi fs on hi, with the lever
/// arms l measured to the contact point in the middle of the gap or overlap (l_lo + l_hi = d).
struct FrameForce {
    double fn = 0.0, fs = 0.0, mr = 0.0;
};

/// Elastic Cundall-Strack: incremental spring, capped at mu fn with the spring rescaled on slip.
struct ElasticTangentialLaw {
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

/// Viscous-regularised Coulomb (the seed's text): fs = min(gamma |vt|, mu fn) sign(vt), with the
/// effective gamma capped at m_t / (2 dt), so that one step at most halves the sliding velocity
/// of an isolated pair and can never reverse it, however large gamma_s is.
struct ViscousTangentialLaw {
    static double force(const LawParams& p, const ContactKinematics& k, double fn, double vt, double&) {
        const double gamma = std::min(p.gammaS, 0.5 * k.mTan / p.dt);
        return std::copysign(std::min(gamma * std::abs(vt), p.mu * fn), vt);
    }
};

/// Rolling resistance, type C of Ai et al. (2011) without dashpot: spring k_r = k_omega r_eff^2 on
/// the relative rotation, moment capped at mu_omega r_eff |fn|.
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

/// A frictional (unbonded) contact. Resets the history when the bodies are apart.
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

/// Elastic bond forces (no dashpot part) of the yield test: tension T (> 0 pulls) and shear S.
struct BondElastic {
    double tension, shear;
};

/// Parabolic yield function of SPEC section 2: f = (S / C_s)^2 + T / C_n - 1, C_n = C, C_s = C/2.
inline double bondYield(double tension, double shear, double strength) {
    const double cs = 0.5 * strength;
    return (shear / cs) * (shear / cs) + tension / strength - 1.0;
}

/// An intact bond: linear springs on the normal and shear displacement of the contact point since
/// bonding (k_nb on d - d0, k_sb on the accumulated shear), optional dashpots, plus the normal
/// contact law where the discs overlap and rolling resistance as for a contact (capped by the bond's
/// normal force, which may be tensile). Returns false (and leaves `out` untouched) if the bond
/// yields this step: the caller then treats the pair as a plain contact with fresh history.
/// With yieldOnPairForce the tension of the yield test also counts the contact's elastic
/// compression k_n delta, so a bond under overburden needs more shear to break.
inline bool bondForce(const LawParams& p, const ContactKinematics& k, double stretch /* d - d0 */,
                      PairHistory& h, FrameForce& out, BondElastic& elastic) {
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
