// Scene reading: every refusal names the file, the key, the value and what is allowed.
#include <gtest/gtest.h>

#include "lbdem/core/Scene.hpp"
#include "lbdem/sim/FluidSetup.hpp"

using namespace lbdem;

namespace {
const char* kChannel = R"(
[domain]
length = 1.0e-3
height = 5.0e-4
dx = 5.0e-5
[fluid]
density = 1000.0
viscosity = 1.0e-6
tau = 0.8
[boundary]
left = "periodic"
right = "periodic"
bottom = "wall"
top = "wall"
[run]
steps = 10
)";

std::string errorOf(const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
        const Scene s = Scene::fromString(text, "test.toml", sets);
        (void)readFluidSetup(s);
        s.checkAllKeysUsed();
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}
} // namespace

TEST(Scene, ValidChannelReads) {
    const Scene s = Scene::fromString(kChannel, "test.toml");
    const FluidSetup f = readFluidSetup(s);
    s.checkAllKeysUsed();
    EXPECT_EQ(f.nx, 20);
    EXPECT_EQ(f.ny, 10);
    EXPECT_NEAR(f.tau, 0.8, 1e-12);
    EXPECT_TRUE(f.boundaries.periodicX());
    EXPECT_EQ(f.steps, 10);
}

TEST(Scene, MisspelledKeyIsNamedWithSuggestion) {
    std::string t = kChannel;
    t.replace(t.find("viscosity"), 9, "viscosty");
    const std::string e = errorOf(t);
    EXPECT_NE(e.find("fluid.viscosity"), std::string::npos) << e; // required key missing
    std::string t2 = std::string(kChannel) + "[output]\nsnapshot_intervall = 1.0\n";
    const std::string e2 = errorOf(t2);
    EXPECT_NE(e2.find("output.snapshot_intervall"), std::string::npos) << e2;
    EXPECT_NE(e2.find("did you mean 'output.snapshot_interval'"), std::string::npos) << e2;
}

TEST(Scene, WrongTypeAndRange) {
    const std::string e = errorOf(kChannel, {"fluid.viscosity=abc"});
    EXPECT_NE(e.find("fluid.viscosity"), std::string::npos) << e;
    EXPECT_NE(e.find("abc"), std::string::npos) << e;
    EXPECT_NE(e.find("--set"), std::string::npos) << e;
    const std::string r = errorOf(kChannel, {"fluid.density=-3"});
    EXPECT_NE(r.find("fluid.density"), std::string::npos) << r;
    EXPECT_NE(r.find("[0.001, 100000]"), std::string::npos) << r;
    const std::string s = errorOf(kChannel, {"run.steps=1.5"});
    EXPECT_NE(s.find("expected an integer"), std::string::npos) << s;
}

TEST(Scene, TauAtOrBelowHalfIsRefused) {
    const std::string e = errorOf(kChannel, {"fluid.tau=0.5"});
    EXPECT_NE(e.find("fluid.tau"), std::string::npos) << e;
    std::string t = kChannel;
    t.replace(t.find("tau = 0.8"), 9, "dt = 1e-20");
    const std::string e2 = errorOf(t);
    EXPECT_NE(e2.find("tau must exceed 0.5"), std::string::npos) << e2;
}

TEST(Scene, UnknownBoundaryNameAndBadSetSyntax) {
    const std::string e = errorOf(kChannel, {"boundary.top=\"slip\""});
    EXPECT_NE(e.find("boundary.top"), std::string::npos) << e;
    EXPECT_NE(e.find("allowed: wall"), std::string::npos) << e;
    EXPECT_NE(errorOf(kChannel, {"novalue"}).find("expected key.path=value"), std::string::npos);
    EXPECT_NE(errorOf(kChannel, {"=3"}).find("expected key.path=value"), std::string::npos);
}

TEST(Scene, EachSetGivesOneValueToOneKey) {
    // a line break that carries a table header or another key
    EXPECT_NE(errorOf(kChannel, {"fluid.tau=0.6\n[run]\nsteps=5"}).find("more than one TOML value"),
              std::string::npos);
    EXPECT_NE(errorOf(kChannel, {"fluid.tau=0.6\nrun.steps=5"}).find("more than one TOML value"),
              std::string::npos);
    EXPECT_NE(errorOf(kChannel, {"fluid.collision=bgk\n"}).find("line break"), std::string::npos);
    // an array index beyond any integer type is past the end, not an exception of the parser
    EXPECT_NE(errorOf(std::string(kChannel) + "[[extra.t]]\nx = 1\n", {"extra.t.99999999999999999999.x=2"})
                  .find("index 99999999999999999999 is past the end"),
              std::string::npos);
    // a multi-line array is one value
    EXPECT_NO_THROW(Scene::fromString(kChannel, "test.toml", {"fluid.body_force=[0.0,\n0.0]"}));
}

TEST(Scene, OverrideChangesValueWithTomlTypes) {
    const Scene s = Scene::fromString(kChannel, "test.toml", {"fluid.tau=0.6", "fluid.collision=\"bgk\""});
    const FluidSetup f = readFluidSetup(s);
    EXPECT_NEAR(f.tau, 0.6, 1e-12);
    EXPECT_EQ(f.collision.model, CollisionModel::BGK);
}

TEST(Scene, MachLimitIsEnforced) {
    const std::string text = std::string(kChannel) + "";
    const std::string e = errorOf(text, {"boundary.top=\"wall\"", "fluid.initial_velocity=[1.0, 0.0]"});
    EXPECT_NE(e.find("Mach"), std::string::npos) << e;
}

TEST(Scene, SegmentsMustCoverTheSide) {
    std::string t = kChannel;
    t.replace(t.find("top = \"wall\""), 12, "");
    t += "[[boundary.top]]\nkind = \"velocity\"\nfrom = 1.0e-4\nto = 3.0e-4\nvelocity = [0.0, -0.001]\n";
    const std::string e = errorOf(t);
    EXPECT_NE(e.find("uncovered"), std::string::npos) << e;
}
