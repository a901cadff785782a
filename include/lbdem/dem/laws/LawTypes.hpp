// What every pair law sees and returns: the scene's law parameters, the pair's history, its
// kinematics in the contact frame (normal n from the lower-id body to the higher-id one, tangent
// t = (-n_y, n_x)), and the force in that frame. SI units, forces per metre of thickness.
#pragma once

#include <cstdint>

#include "lbdem/dem/laws/KelvinVoigtNormal.hpp"

namespace lbdem::dem {

/// Law parameters of one scene (the same for every pair; the pair's masses enter per call).
struct LawParams {
    double kn = 1.1e5;             // N/m, normal contact stiffness
    double ks = 1.1e5;             // N/m, tangential spring (elastic law)
    double restitution = 0.3;      // e_n
    bool calibratedDamping = true; // eta_n calibrated for the clipped law (default) or SPEC's textbook form
    double mu = 0.3;               // sliding friction
    std::uint8_t tangential = 0;   // the tangential law: its index in TangentialLaws (laws/Registry.hpp)
    double gammaS = 0.0;           // N s/m, viscous law's regularisation
    double kRollRatio = 0.1;       // k_omega / k_n; k_r = k_omega r_eff^2
    double muRoll = 0.1;           // mu_omega (SPEC: mu / 3)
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

} // namespace lbdem::dem
