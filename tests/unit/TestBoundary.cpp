// Boundary links on a serial strip: a closed box conserves mass to round-off; a moving lid
// drives the fluid in its direction; fully periodic in y with walls in x conserves momentum in y.
#include <gtest/gtest.h>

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
