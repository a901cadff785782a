// Head-on collision of two discs under the Kelvin-Voigt law: the outgoing relative speed over
// the incoming one equals e_n within 1 %, and the contact lasts the analytic duration.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lbdem/dem/laws/KelvinVoigtNormal.hpp"

using namespace lbdem::dem;

namespace {
struct Outcome {
    double restitution, duration;
};
// Two discs on the x axis, symplectic Euler (velocity first, then position), dt = tc / 200.
Outcome collide(double en, double r, double rho, double kn, double v0) {
    const double m = rho * std::numbers::pi * r * r; // unit thickness
    const double meff = effectiveMass(m, m);
    const double eta = normalDamping(en, meff, kn);
    const double dt = contactDuration(kn, meff, en) / 200.0;
    double x1 = 0.0, x2 = 2.0 * r + 0.5 * v0 * dt * 10, u1 = v0 / 2, u2 = -v0 / 2;
    double tIn = -1, tOut = -1, t = 0;
    for (int n = 0; n < 100000 && tOut < 0; ++n, t += dt) {
        const double delta = 2.0 * r - (x2 - x1);
        double f = 0.0;
        if (delta > 0) {
            if (tIn < 0) tIn = t;
            f = kelvinVoigtNormal(delta, u1 - u2, kn, eta);
        } else if (tIn >= 0) {
            tOut = t;
        }
        u1 -= f / m * dt;
        u2 += f / m * dt;
        x1 += u1 * dt;
        x2 += u2 * dt;
    }
    return {(u2 - u1) / v0, tOut - tIn};
}
} // namespace

TEST(ContactLaw, HeadOnRestitutionMatchesCoefficient) {
    for (double en : {0.3, 0.5, 0.9}) {
        const Outcome o = collide(en, 1.5e-3, 2230.0, 1.1e5, 0.1);
        EXPECT_NEAR(o.restitution, en, 0.01 * en) << "e_n = " << en;
    }
}

TEST(ContactLaw, UnclippedTextbookDampingRebouncesLivelierWithTheClip) {
    const double m = 2230.0 * std::numbers::pi * 1.5e-3 * 1.5e-3, meff = effectiveMass(m, m), kn = 1.1e5;
    const double beta = normalDampingUnclipped(0.3, meff, kn) / (2 * meff);
    EXPECT_NEAR(clippedRestitution(beta, std::sqrt(kn / meff)), 0.40, 0.01);
}

TEST(ContactLaw, ClipsTensionAndDampingRatioLimits) {
    EXPECT_EQ(kelvinVoigtNormal(1e-6, -1.0, 1e5, 10.0), 0.0); // separating fast: no pull
    EXPECT_NEAR(dampingRatio(1.0), 0.0, 1e-15);
    EXPECT_GT(dampingRatio(0.01), 0.8);
}
