// The normal contact law of SPEC section 2 (SI units, unit-thickness discs): Kelvin-Voigt spring
// and dashpot, no tension for an unbonded contact, damping calibrated so that the clipped law
// rebounds with the given restitution coefficient (contact.kn, contact.restitution,
// contact.damping). Serial, header-only value functions: the pair loops call them per pair.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace lbdem::dem {

/// Damping ratio zeta for restitution e_n in (0, 1]: zeta = -ln e / sqrt(pi^2 + ln^2 e).
inline double dampingRatio(double restitution) {
    const double l = std::log(restitution);
    return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

/// Restitution of the clipped linear spring-dashpot (no tension: the contact ends when the force
/// reaches zero, before the overlap does), Schwager & Poeschel, Phys. Rev. E 75 (2007) 051304:
/// beta = eta / (2 m_eff), w0^2 = k / m_eff, w^2 = w0^2 - beta^2.
inline double clippedRestitution(double beta, double w0) {
    if (beta <= 0.0) return 1.0;
    if (beta >= w0) return 0.0; // overdamped: treat as fully inelastic (never used in practice)
    const double w = std::sqrt(w0 * w0 - beta * beta);
    const double a = beta < w0 / std::sqrt(2.0)
                         ? std::numbers::pi - std::atan(2.0 * beta * w / (w * w - beta * beta))
                         : std::atan(2.0 * beta * w / (beta * beta - w * w));
    return std::exp(-beta / w * a);
}

/// eta_n such that a head-on collision of the clipped law rebounds with e_n (bisection on the
/// closed form above). The textbook eta_n = 2 zeta sqrt(m_eff k_n) gives e_n only when the
/// dashpot may pull; with the clip it would give 0.40 instead of 0.3.
inline double normalDamping(double restitution, double effectiveMass, double kn) {
    const double w0 = std::sqrt(kn / effectiveMass);
    double lo = 0.0, hi = w0; // e is decreasing in beta on [0, w0)
    for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (clippedRestitution(mid, w0) > restitution ? lo : hi) = mid;
    }
    return 2.0 * effectiveMass * 0.5 * (lo + hi);
}

/// SPEC section 2's textbook form, eta_n = 2 zeta sqrt(m_eff k_n): exact for the unclipped dashpot;
/// with the clip the rebound is livelier (e = 0.40 for e_n = 0.3). Kept for comparison.
inline double normalDampingUnclipped(double restitution, double effectiveMass, double kn) {
    return 2.0 * dampingRatio(restitution) * std::sqrt(effectiveMass * kn);
}

inline double effectiveMass(double mi, double mj) {
    return mi * mj / (mi + mj);
}

/// Normal force magnitude (positive = repulsive) for overlap delta > 0 and overlap rate
/// deltaDot = d(delta)/dt; clipped at zero (an unbonded contact never pulls).
inline double kelvinVoigtNormal(double delta, double deltaDot, double kn, double etaN) {
    return std::max(0.0, kn * delta + etaN * deltaDot);
}

/// Upper bound of the contact duration (that of the unclipped law): pi / sqrt(k/m - beta^2).
inline double contactDuration(double kn, double effMass, double restitution) {
    const double beta = normalDamping(restitution, effMass, kn) / (2.0 * effMass);
    return std::numbers::pi / std::sqrt(kn / effMass - beta * beta);
}

} // namespace lbdem::dem
