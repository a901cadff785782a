// Boundary links on a serial strip: a closed box conserves mass to round-off; a moving lid
// drives the fluid in its direction; fully periodic in y with walls in x conserves momentum in y.
#include <gtest/gtest.h>

#include <cstdio>
#include <numeric>

#include "lbdem/lbm/FluidLattice.hpp"

using namespace lbdem;

namespace {
BoundarySpec box(int nx, int ny, BoundaryKind lr, BoundaryKind bt) {
    BoundarySpec b;
    b.nx = nx;
    b.ny = ny;
    for (int s = 0; s < 4; ++s) {
        BoundarySegment seg;
        seg.kind = s < 2 ? lr : bt;
        seg.begin = 0;
        seg.end = s < 2 ? ny : nx;
        b.sides[static_cast<std::size_t>(s)] = {seg};
    }
    return b;
}
double mass(const FluidLattice<D2Q9>& f) {
    std::vector<double> m;
    f.columnMass(m);
    return std::accumulate(m.begin(), m.end(), 0.0);
}
void step(FluidLattice<D2Q9>& f, long n) {
    f.fillLocalGhosts(n);
    f.updateInterior();
    f.fillAfterHalo();
    f.updateEdges();
    f.swap();
}
} // namespace

TEST(Boundary, ClosedBoxConservesMass) {
    const int nx = 24, ny = 16;
    BoundarySpec b = box(nx, ny, BoundaryKind::Wall, BoundaryKind::Wall);
    b.sides[3][0].ux = 0.05; // lid-driven cavity: a moving wall injects no mass either
    BlockFrame fr{0, nx, ny, true, true};
    CollisionParams p;
    p.sNu = 1.0 / 0.6;
    FluidLattice<D2Q9> f(fr, p, b);
    f.initialise([](int x, int y, double& rho, double& ux, double& uy) {
        rho = 1.0 + 0.01 * ((x * 7 + y * 3) % 5) / 5.0;
        ux = uy = 0.0;
    });
    const double m0 = mass(f);
    for (long n = 0; n < 2000; ++n) step(f, n);
    EXPECT_NEAR(mass(f) / m0, 1.0, 1e-13);
    std::vector<double> rho, ux, uy;
    f.macroscopic(rho, ux, uy);
    EXPECT_GT(ux[static_cast<std::size_t>(ny - 1) * nx + nx / 2], 0.01); // the lid drags the top row
}

TEST(Boundary, PeriodicYKeepsMassWhileWallsDecayTheFlow) {
    const int nx = 12, ny = 20;
    const BoundarySpec b = box(nx, ny, BoundaryKind::Wall, BoundaryKind::Periodic);
    BlockFrame fr{0, nx, ny, true, true};
    CollisionParams p;
    p.sNu = 1.0 / 0.7;
    FluidLattice<D2Q9> f(fr, p, b);
    f.initialise([](int x, int, double& rho, double& ux, double& uy) {
        rho = 1.0;
        ux = 0.0;
        uy = 0.01 * (x % 3);
    });
    auto momentumY = [&] {
        std::vector<double> rho, ux, uy;
        f.macroscopic(rho, ux, uy);
        double s = 0;
        for (std::size_t k = 0; k < rho.size(); ++k) s += rho[k] * uy[k];
        return s;
    };
    const double m0 = mass(f), j0 = momentumY();
    step(f, 0);
    // walls in x take y-momentum out through shear, but mass stays and the flow stays finite
    for (long n = 1; n < 500; ++n) step(f, n);
    EXPECT_NEAR(mass(f) / m0, 1.0, 1e-13);
    EXPECT_LT(momentumY(), j0);
    EXPECT_GT(momentumY(), 0.0);
    EXPECT_TRUE(f.allFinite());
}

// An outlet with backflow = "blocked": where the fluid leaves, the same bits as a free outlet;
// where it would enter, the ghosts bring no inflow momentum, so the inflow at the face drops.
TEST(Boundary, BlockedBackflowStopsInflowOnlyAtTheOutlet) {
    const int nx = 16, ny = 12;
    auto topRowUy = [&](bool block, double uy0) {
        BoundarySpec b = box(nx, ny, BoundaryKind::Wall, BoundaryKind::Wall);
        b.sides[3][0].kind = BoundaryKind::Pressure;
        b.sides[3][0].rho = 1.0;
        b.sides[3][0].blockBackflow = block;
        BlockFrame fr{0, nx, ny, true, true};
        CollisionParams p;
        p.sNu = 1.0 / 0.6;
        FluidLattice<D2Q9> f(fr, p, b);
        f.initialise([&](int, int, double& rho, double& ux, double& uy) {
            rho = 1.0;
            ux = 0.0;
            uy = uy0;
        });
        for (long n = 0; n < 3; ++n) step(f, n);
        std::vector<double> rho, ux, uy;
        f.macroscopic(rho, ux, uy);
        return std::vector<double>(uy.begin() + static_cast<long>(ny - 1) * nx, uy.end());
    };
    EXPECT_EQ(topRowUy(true, 0.04), topRowUy(false, 0.04)); // outflow: unchanged
    const auto free = topRowUy(false, -0.04), blocked = topRowUy(true, -0.04);
    for (int x = 2; x < nx - 2; ++x) {
        EXPECT_LT(free[static_cast<std::size_t>(x)], -0.03); // a free outlet lets it in
        EXPECT_GT(blocked[static_cast<std::size_t>(x)], 0.7 * free[static_cast<std::size_t>(x)]);
    }
}

// --- 3D (D3Q19): the six faces on one serial block, every face a domain edge ---

namespace {

using Cell3 = std::array<int, 3>;
using Vec3 = std::array<double, 3>;

BoundarySegment face(BoundaryKind kind, int a, int b) {
    BoundarySegment s;
    s.kind = kind;
    s.end = a;
    s.end2 = b;
    return s;
}

/// A channel along x: walls on the y and z faces, `inlet` on the left face over a wall, a pressure
/// outlet (rho 1) on the right face.
BoundarySpec channel3(int nx, int ny, int nz, const BoundarySegment& inlet) {
    BoundarySpec b;
    b.dimension = 3;
    b.nx = nx;
    b.ny = ny;
    b.nz = nz;
    b.sides[0] = {face(BoundaryKind::Wall, ny, nz), inlet};
    b.sides[1] = {face(BoundaryKind::Pressure, ny, nz)};
    b.sides[2] = b.sides[3] = {face(BoundaryKind::Wall, nx, nz)};
    b.sides[4] = b.sides[5] = {face(BoundaryKind::Wall, nx, ny)};
    return b;
}

void step3(FluidLattice<D3Q19>& f, long n) {
    f.fillLocalGhosts(n);
    f.updateInterior();
    f.fillAfterHalo();
    f.updateEdges();
    f.swap();
}

/// rho u_x summed over the cross-section at local x.
double flux(const FluidLattice<D3Q19>& f, int x) {
    std::vector<double> rho;
    std::array<std::vector<double>, 3> u;
    f.macroscopic(rho, u);
    const BlockFrame& fr = f.frame();
    double s = 0.0;
    for (int z = 0; z < fr.nz; ++z)
        for (int y = 0; y < fr.ny; ++y) {
            const std::size_t o = (static_cast<std::size_t>(z) * fr.ny + y) * fr.nx + x;
            s += rho[o] * u[0][o];
        }
    return s;
}

} // namespace

// A velocity inlet patch on a face drives through the channel the flux it prescribes (its mean
// speed times its area, in cells), steady against a pressure outlet: a rectangle and a circle,
// uniform and parabolic (the profiles' mean is 1 over the patch), the circle ramped in. The
// walls' edges and corners and the patch's rim are where the rules meet.
TEST(Boundary3D, VelocityPatchesDriveTheirFluxToAPressureOutlet) {
    const int nx = 16, ny = 12, nz = 12;
    const double U = 0.02;
    struct Patch {
        const char* what;
        BoundarySegment seg;
        double area; // cells whose centres lie in it
    };
    std::vector<Patch> patches;
    {
        BoundarySegment r = face(BoundaryKind::Velocity, 0, 0);
        r.begin = 2, r.end = 10, r.begin2 = 3, r.end2 = 9; // 8 x 6 cells
        r.ux = U;
        patches.push_back({"rectangle, uniform", r, 48.0});
        r.profile = Profile::Parabolic;
        r.profileBegin = r.begin, r.profileEnd = r.end, r.profileBegin2 = r.begin2, r.profileEnd2 = r.end2;
        patches.push_back({"rectangle, parabolic", r, 48.0});
        BoundarySegment c = face(BoundaryKind::Velocity, 0, 0);
        c.circle = true;
        c.centre = {6.0, 6.0};
        c.radius = 4.5;
        c.ux = U;
        c.profile = Profile::Parabolic;
        c.rampSteps = 300;
        double area = 0;
        for (int a = 0; a < ny; ++a)
            for (int b = 0; b < nz; ++b) area += c.holds(a, b, 3);
        patches.push_back({"circle, parabolic, ramped", c, area});
    }
    for (const Patch& patch : patches) {
        const BoundarySpec spec = channel3(nx, ny, nz, patch.seg);
        ASSERT_EQ(spec.validate(), "") << patch.what;
        BlockFrame fr;
        fr.nx = nx;
        fr.ny = ny;
        fr.nz = nz;
        CollisionParams p = defaultCollision<D3Q19>(1.0 / 0.8);
        FluidLattice<D3Q19> f(fr, p, spec);
        f.initialise(FluidLattice<D3Q19>::State([](const Cell3&, double& rho, Vec3& u) {
            rho = 1.0;
            u = {0.0, 0.0, 0.0};
        }));
        for (long n = 0; n < 3000; ++n) step3(f, n);
        ASSERT_TRUE(f.allFinite()) << patch.what;
        // the prescribed flux: the mean speed times the patch's cells. A rectangle delivers it to
        // 0.1 % (the profile is taken at each link's midpoint on the face); a circle about 4.5 % more:
        // the cells whose centres lie within R are fewer than the disc's area at this size (60 cells
        // for 63.6: the flux is 0.986 of U pi R^2), the profile 2 (1 - r^2 / R^2) being over the disc
        const double prescribed = U * patch.area;
        const double tolerance = patch.seg.circle ? 0.06 : 0.01;
        std::printf("[ 3D inlet ] %s: flux / prescribed %.4f\n", patch.what, flux(f, nx / 2) / prescribed);
        for (const int x : {nx / 4, nx / 2, 3 * nx / 4})
            EXPECT_NEAR(flux(f, x) / prescribed, 1.0, tolerance) << patch.what << " at x = " << x;
        // mass conservation between two sections: steady
        EXPECT_NEAR(flux(f, nx / 4) / flux(f, 3 * nx / 4), 1.0, 1e-3) << patch.what;
    }
}

// A closed 3D box conserves mass to round-off, with a moving wall (a lid) and every edge and
// corner of the box where three walls meet.
TEST(Boundary3D, ClosedBoxConservesMassUnderAMovingLid) {
    const int n = 10;
    BoundarySpec b;
    b.dimension = 3;
    b.nx = b.ny = b.nz = n;
    for (int s = 0; s < 6; ++s) b.sides[static_cast<std::size_t>(s)] = {face(BoundaryKind::Wall, n, n)};
    b.sides[3][0].ux = 0.05;
    b.sides[3][0].uz = 0.02;
    ASSERT_EQ(b.validate(), "");
    BlockFrame fr;
    fr.nx = fr.ny = fr.nz = n;
    FluidLattice<D3Q19> f(fr, defaultCollision<D3Q19>(1.0 / 0.6), b);
    f.initialise(FluidLattice<D3Q19>::State([](const Cell3& x, double& rho, Vec3& u) {
        rho = 1.0 + 0.01 * ((x[0] * 7 + x[1] * 3 + x[2]) % 5) / 5.0;
        u = {0.0, 0.0, 0.0};
    }));
    auto mass = [&] {
        std::vector<double> m;
        f.columnMass(m);
        return std::accumulate(m.begin(), m.end(), 0.0);
    };
    const double m0 = mass();
    for (long s = 0; s < 1000; ++s) step3(f, s);
    EXPECT_NEAR(mass() / m0, 1.0, 1e-13);
    std::vector<double> rho;
    std::array<std::vector<double>, 3> u;
    f.macroscopic(rho, u);
    const std::size_t top = (static_cast<std::size_t>(n / 2) * n + (n - 1)) * n + n / 2;
    EXPECT_GT(u[0][top], 0.01);  // the lid drags the top layer along x
    EXPECT_GT(u[2][top], 0.003); // and along z
}
