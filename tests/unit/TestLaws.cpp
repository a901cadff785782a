// Every pair law against its stored reference: the same scripted kinematics (overlap growing,
// tangential sliding past the friction cap, rolling past its cap, a bond sheared until it yields)
// for a few steps, forces and histories compared with tests/unit/data/law_reference.csv to 1e-12.
// A change to a law shows here as a failed comparison naming the law, the step and the quantity.
// After an intended change: LBDEM_RECORD_LAWS=1 build/tests/lbdem_unit --gtest_filter='Laws.*' rewrites
// the file (say in the commit which law changed and why).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "lbdem/dem/Laws.hpp"

using namespace lbdem::dem;

namespace {

const std::string kFile = std::string(LBDEM_TEST_DATA) + "/law_reference.csv";
constexpr int kSteps = 14;

LawParams params() {
    LawParams p;
    p.kn = 1e5;
    p.ks = 8e4;
    p.mu = 0.4;
    p.gammaS = 5.0;
    p.kRollRatio = 0.1;
    p.muRoll = 0.1;
    p.restitution = 0.3;
    p.dt = 1e-5;
    p.bondStrength = 2.0;
    p.knb = 0.5e5;
    p.ksb = 0.2e5;
    p.bondDampingRatio = 0.1;
    p.finalise();
    return p;
}

ContactKinematics kinematics(int k) {
    ContactKinematics c;
    c.delta = 1e-5 * (1.0 + 0.3 * k);
    c.deltaDot = 0.02 * std::cos(k);
    c.vt = std::sin(0.7 * k) + 1.0;
    c.vtHalf = 0.99 * c.vt;
    c.wRel = 3000.0 * std::cos(0.4 * k);
    c.rEff = 1e-3;
    c.mEff = 2e-3;
    c.mTan = c.mEff / 3.0;
    return c;
}

using Rows = std::map<std::string, std::vector<double>>; // "law step" -> values

Rows compute() {
    Rows rows;
    const LawParams p = params();
    for (std::size_t law = 0; law < TangentialLaws::kSize; ++law)
        TangentialLaws::with(law, [&]<class Law>() {
            PairHistory h;
            for (int k = 0; k < kSteps; ++k) {
                const FrameForce f = contactForce<Law>(p, kinematics(k), h);
                rows[std::string("contact_") + Law::kName + " " + std::to_string(k)] = {f.fn, f.fs, f.mr,
                                                                                        h.xi, h.theta};
            }
        });
    PairHistory h;
    for (int k = 0; k < kSteps; ++k) {
        FrameForce f;
        BondElastic el{};
        const bool intact = bondForce(p, kinematics(k), 1e-6 * std::sin(k), h, f, el);
        rows["bond_parabolic " + std::to_string(k)] = {f.fn,    f.fs,       f.mr,     h.xi,
                                                       h.theta, el.tension, el.shear, intact ? 1.0 : 0.0};
    }
    return rows;
}

} // namespace

TEST(Laws, ForcesAfterScriptedStepsMatchTheStoredReference) {
    const Rows now = compute();
    if (std::getenv("LBDEM_RECORD_LAWS")) {
        std::ofstream out(kFile);
        out << "# law step, then fn fs mr xi theta [tension shear intact] (SI), tests/unit/TestLaws.cpp\n";
        out << std::setprecision(17);
        for (const auto& [key, v] : now) {
            out << key;
            for (double x : v) out << " " << x;
            out << "\n";
        }
        GTEST_SKIP() << "recorded " << kFile;
    }
    std::ifstream in(kFile);
    ASSERT_TRUE(in) << "cannot read " << kFile;
    Rows stored;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream s(line);
        std::string law, step;
        s >> law >> step;
        std::vector<double> v;
        for (double x; s >> x;) v.push_back(x);
        stored[law + " " + step] = v;
    }
    // every law is in the reference, and every reference row is still computed
    for (const auto& [key, v] : now) EXPECT_TRUE(stored.count(key)) << key << " has no stored reference";
    for (const auto& [key, v] : stored) EXPECT_TRUE(now.count(key)) << key << " is no longer computed";
    const char* names[] = {"fn", "fs", "mr", "xi", "theta", "tension", "shear", "intact"};
    for (const auto& [key, want] : stored) {
        if (!now.count(key)) continue;
        const std::vector<double>& got = now.at(key);
        ASSERT_EQ(got.size(), want.size()) << key;
        for (std::size_t q = 0; q < want.size(); ++q)
            EXPECT_NEAR(got[q], want[q], 1e-12 * std::abs(want[q]) + 1e-300)
                << key << " " << names[q] << ": the law changed";
    }
}

TEST(Laws, ScriptReachesEveryCap) {
    // the reference is only as good as the regimes it visits: friction cap, rolling cap, a break
    const LawParams p = params();
    PairHistory h;
    bool slid = false, rolledAtCap = false;
    for (int k = 0; k < kSteps; ++k) {
        const ContactKinematics c = kinematics(k);
        const FrameForce f = contactForce<ElasticTangentialLaw>(p, c, h);
        slid = slid || std::abs(std::abs(f.fs) - p.mu * f.fn) < 1e-12 * f.fn;
        rolledAtCap = rolledAtCap || std::abs(std::abs(f.mr) - p.muRoll * c.rEff * f.fn) < 1e-12 * f.fn;
    }
    EXPECT_TRUE(slid);
    EXPECT_TRUE(rolledAtCap);
    PairHistory b;
    bool broke = false, wasIntact = false;
    for (int k = 0; k < kSteps; ++k) {
        FrameForce f;
        BondElastic el{};
        const bool intact = bondForce(p, kinematics(k), 1e-6 * std::sin(k), b, f, el);
        wasIntact = wasIntact || intact;
        broke = broke || (wasIntact && !intact);
    }
    EXPECT_TRUE(wasIntact);
    EXPECT_TRUE(broke);
}
