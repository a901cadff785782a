// lbdem-validate-3d CASE [--csv FILE] [--resolutions A,B,C] [--collision mrt|bgk] [--metis B] [--hash]:
// one analytic 3D validation case of the D3Q19 fluid (LatticeBlocks<D3Q19> on slabs across x, the
// solver's own blocks, halo and boundary links, on every rank of MPI_COMM_WORLD) at several
// resolutions in diffusive scaling (tau = 0.8, u_lb ~ 1/N). Prints `resolution, L2 error, wall
// seconds, MLUPS` and the observed order; exits 1 if the finest error exceeds the case's bound or
// the order is below 1.8. --metis B: METIS blocks of B^3 cells cut in three axes instead of slabs.
// --hash prints a hash of the final fields (density and velocity, gathered in global order): the
// same on any rank count and decomposition (tests/mpi/fluid3d.py). --out DIR writes the finest
// resolution's final fields as an lbdem snapshot (HDF5 [nz][ny][nx] and XDMF; tests/paraview).
//
// Cases (lattice units; the cross-section or the cube has N cells a side):
//   duct_poiseuille  a square duct, periodic along x (6 cells), no-slip walls on the four other
//                    faces by half-way bounce-back (their edges included), driven by a body force;
//                    steady (16 e-folds of its slowest mode) against the series solution
//                    (e.g. White, Viscous Fluid Flow, eq. 3-48)
//   taylor_green     the 3D Taylor-Green vortex u = U (sin x cos y cos z, -cos x sin y cos z, 0)
//                    in a periodic cube at Re = U L / nu = 0.16, to half its amplitude, against the
//                    linear decay exp(-3 nu k^2 t) (its nonlinear part is below 1e-4 here)
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "lbdem/core/Timer.hpp"
#include "lbdem/decomposition/LatticeBlocks.hpp"
#include "lbdem/decomposition/Partitioner.hpp"
#include "lbdem/io/Snapshot.hpp"

using namespace lbdem;

namespace {

using L = D3Q19;
using Cell = std::array<int, 3>;
using Vec = std::array<double, 3>;

constexpr double kTau = 0.8;
constexpr double kNu = (kTau - 0.5) / 3.0;

struct Result {
    int n = 0;
    double error = 0, seconds = 0, mlups = 0;
    std::uint64_t hash = 0;
};

BoundarySegment whole(BoundaryKind kind, int a, int b) {
    BoundarySegment s;
    s.kind = kind;
    s.begin = 0;
    s.end = a;
    s.begin2 = 0;
    s.end2 = b;
    return s;
}

BoundarySpec box(int nx, int ny, int nz, bool walls) {
    BoundarySpec spec;
    spec.dimension = 3;
    spec.nx = nx;
    spec.ny = ny;
    spec.nz = nz;
    spec.sides[0] = spec.sides[1] = {whole(BoundaryKind::Periodic, ny, nz)};
    const BoundaryKind k = walls ? BoundaryKind::Wall : BoundaryKind::Periodic;
    spec.sides[2] = spec.sides[3] = {whole(k, nx, nz)};
    spec.sides[4] = spec.sides[5] = {whole(k, nx, ny)};
    if (const std::string problem = spec.validate(); !problem.empty()) throw std::logic_error(problem);
    return spec;
}

/// Fully developed flow in the square duct |y|, |z| < a under the force density G (viscosity mu):
/// u = 16 a^2 G / (mu pi^3) sum_{n odd} (-1)^((n-1)/2) n^-3 [1 - cosh(n pi z / 2a) / cosh(n pi a / 2a)]
/// cos(n pi y / 2a).
double ductVelocity(double y, double z, double a, double gOverNu) {
    double s = 0.0;
    for (int n = 1; n < 800; n += 2) {
        const double k = n * std::numbers::pi / (2.0 * a);
        // cosh(k z) / cosh(k a) without overflow
        const double ratio = std::exp(k * (std::abs(z) - a)) * (1.0 + std::exp(-2.0 * k * std::abs(z))) /
                             (1.0 + std::exp(-2.0 * k * a));
        s += ((n / 2) % 2 ? -1.0 : 1.0) / (static_cast<double>(n) * n * n) * (1.0 - ratio) * std::cos(k * y);
    }
    return 16.0 * a * a * gOverNu / std::pow(std::numbers::pi, 3) * s;
}

std::uint64_t fnv(const std::vector<double>& v, std::uint64_t h) {
    for (double d : v) {
        unsigned char b[sizeof d];
        std::memcpy(b, &d, sizeof d);
        for (unsigned char c : b) h = (h ^ c) * 1099511628211ULL;
    }
    return h;
}

/// rho and u of every cell gathered on rank 0 in global order (x fastest, then y, then z).
void gather(MPI_Comm comm, const LatticeBlocks<L>& lattice, const BlockLayout& layout,
            std::vector<double>& rho, std::array<std::vector<double>, 3>& u) {
    std::vector<double> mine; // per cell: global index, rho, ux, uy, uz
    for (std::size_t k = 0; k < lattice.size(); ++k) {
        const auto& b = lattice[k];
        std::vector<double> r;
        std::array<std::vector<double>, 3> v;
        b.macroscopic(r, v);
        const BlockFrame& f = b.frame();
        for (int z = 0; z < f.nz; ++z)
            for (int y = 0; y < f.ny; ++y)
                for (int x = 0; x < f.nx; ++x) {
                    const std::size_t o = (static_cast<std::size_t>(z) * f.ny + y) * f.nx + x;
                    const double g =
                        ((static_cast<double>(f.z0 + z) * layout.ny()) + f.y0 + y) * layout.nx() + f.x0 + x;
                    mine.insert(mine.end(), {g, r[o], v[0][o], v[1][o], v[2][o]});
                }
    }
    int rank = 0, ranks = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &ranks);
    int count = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(ranks)), offsets(static_cast<std::size_t>(ranks));
    MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
    int total = 0;
    for (int r = 0; r < ranks; ++r) {
        offsets[static_cast<std::size_t>(r)] = total;
        total += counts[static_cast<std::size_t>(r)];
    }
    std::vector<double> all(rank == 0 ? static_cast<std::size_t>(total) : 0);
    MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0,
                comm);
    if (rank != 0) return;
    const std::size_t cells = static_cast<std::size_t>(total) / 5;
    rho.assign(cells, 0.0);
    for (auto& c : u) c.assign(cells, 0.0);
    for (std::size_t k = 0; k < cells; ++k) {
        const auto g = static_cast<std::size_t>(all[5 * k]);
        rho[g] = all[5 * k + 1];
        for (int d = 0; d < 3; ++d) u[d][g] = all[5 * k + 2 + d];
    }
}

/// The lattice's density and velocity as one snapshot (lattice units) in `dir`: [nz][ny][nx] datasets
/// written collectively by every rank's blocks, with their XDMF (a 3DCoRectMesh, velocity a vector).
void writeSnapshot(MPI_Comm comm, LatticeBlocks<L>& lattice, const BlockLayout& layout, long step,
                   const std::filesystem::path& dir) {
    std::vector<double> rho;
    std::array<std::vector<double>, 3> u;
    lattice.macroscopic(rho, u);
    io::SnapshotMeta meta;
    meta.step = step;
    meta.time = static_cast<double>(step);
    meta.dx = meta.dt = 1.0;
    meta.nx = layout.nx();
    meta.ny = layout.ny();
    meta.nz = layout.nz();
    for (const BlockFrame& f : lattice.frames()) meta.boxes.push_back({f.x0, f.y0, f.nx, f.ny, f.z0, f.nz});
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    if (rank == 0) std::filesystem::create_directories(dir);
    MPI_Barrier(comm);
    io::SnapshotWriter(comm, dir).write(
        meta, {{"rho", &rho, "1"}, {"ux", &u[0], "1"}, {"uy", &u[1], "1"}, {"uz", &u[2], "1"}});
}

Result runOne(MPI_Comm comm, const std::string& which, int n, CollisionModel model, int metisBlock,
              const std::string& out) {
    int ranks = 1;
    MPI_Comm_size(comm, &ranks);
    const bool duct = which == "duct_poiseuille";
    const int nx = duct ? 6 : n, ny = n, nz = n;
    const BoundarySpec spec = box(nx, ny, nz, duct);
    CollisionParams p = defaultCollision<L>(1.0 / kTau);
    p.model = model;
    // duct: the centre-line speed ~ 0.03 (16 / N); Taylor-Green: U = 1e-3 (16 / N)
    const double a = 0.5 * n;
    const double uScale = 0.03 * 16.0 / n;
    if (duct) p.gx = uScale / ductVelocity(0.0, 0.0, a, 1.0 / kNu);
    const double U = 1e-3 * 16.0 / n, k = 2.0 * std::numbers::pi / n;
    // slabs across x, or METIS cubes of metisBlock cells (the same bits either way)
    const auto parts = metisBlock > 0
                           ? metisPartitioner(nx, ny, metisBlock, ranks, true, !duct, 0.0, nz, !duct)
                           : stripPartitioner(nx, ny, ranks, true, 2, 0, nz);
    const BlockLayout layout = parts->layout(parts->owners(parts->initialWeights({}), {}));
    LatticeBlocks<L> lattice(comm, layout, p, spec, false, 1, StoreMode::Cached);
    lattice.initialise(FluidLattice<L>::State([&](const Cell& x, double& rho, Vec& u) {
        u = {0.0, 0.0, 0.0};
        rho = 1.0;
        if (duct) return;
        const double X = k * x[0], Y = k * x[1], Z = k * x[2];
        u = {U * std::sin(X) * std::cos(Y) * std::cos(Z), -U * std::cos(X) * std::sin(Y) * std::cos(Z), 0.0};
        const double pressure = U * U / 16.0 * (std::cos(2 * X) + std::cos(2 * Y)) * (std::cos(2 * Z) + 2.0);
        rho = 1.0 + pressure / cs2;
    }));
    const long steps = duct ? std::lround(16.0 * n * n / (2.0 * std::numbers::pi * std::numbers::pi * kNu))
                            : std::lround(std::log(2.0) / (3.0 * kNu * k * k));
    StageTimers timers;
    MPI_Barrier(comm);
    const double t0 = wallSeconds();
    for (long s = 0; s < steps; ++s) lattice.step(s, timers);
    MPI_Barrier(comm);
    Result r;
    r.n = n;
    if (!out.empty()) writeSnapshot(comm, lattice, layout, steps, out);
    r.seconds = wallSeconds() - t0;
    r.mlups = static_cast<double>(nx) * ny * nz * static_cast<double>(steps) / r.seconds / 1e6;
    std::vector<double> rho;
    std::array<std::vector<double>, 3> u;
    gather(comm, lattice, layout, rho, u);
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    if (rank == 0) {
        double err = 0.0, ref = 0.0;
        const double decay = std::exp(-3.0 * kNu * k * k * static_cast<double>(steps));
        for (int z = 0; z < nz; ++z)
            for (int y = 0; y < ny; ++y)
                for (int x = 0; x < nx; ++x) {
                    const std::size_t o = (static_cast<std::size_t>(z) * ny + y) * nx + x;
                    Vec e{};
                    if (duct) {
                        // walls half way between the outermost cells and the ghosts: the duct is [-0.5, N -
                        // 0.5]
                        e[0] = ductVelocity(y - 0.5 * (n - 1), z - 0.5 * (n - 1), a, p.gx / kNu);
                    } else {
                        const double X = k * x, Y = k * y, Z = k * z;
                        e = {U * decay * std::sin(X) * std::cos(Y) * std::cos(Z),
                             -U * decay * std::cos(X) * std::sin(Y) * std::cos(Z), 0.0};
                    }
                    for (int d = 0; d < 3; ++d) {
                        err += (u[d][o] - e[d]) * (u[d][o] - e[d]);
                        ref += e[d] * e[d];
                    }
                }
        r.error = std::sqrt(err / ref);
        std::uint64_t h = 1469598103934665603ULL;
        h = fnv(rho, h);
        for (const auto& c : u) h = fnv(c, h);
        r.hash = h;
    }
    return r;
}

} // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    std::string which, csv;
    std::vector<int> resolutions; // default: duct 8, 16, 32; Taylor-Green 16, 32, 64
    CollisionModel model = CollisionModel::MRT;
    bool hash = false;
    int metisBlock = 0; // 0: slabs
    std::string out;    // a snapshot of the finest resolution's end
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--csv" && i + 1 < argc) {
            csv = argv[++i];
        } else if (a == "--resolutions" && i + 1 < argc) {
            resolutions.clear();
            std::stringstream list(argv[++i]);
            std::string item;
            while (std::getline(list, item, ',')) resolutions.push_back(std::stoi(item));
        } else if (a == "--collision" && i + 1 < argc) {
            model = std::string(argv[++i]) == "bgk" ? CollisionModel::BGK : CollisionModel::MRT;
        } else if (a == "--metis" && i + 1 < argc) {
            metisBlock = std::stoi(argv[++i]);
        } else if (a == "--out" && i + 1 < argc) {
            out = argv[++i];
        } else if (a == "--hash") {
            hash = true;
        } else if (which.empty() && a[0] != '-') {
            which = a;
        } else {
            which.clear();
            break;
        }
    }
    if (which != "duct_poiseuille" && which != "taylor_green") {
        if (rank == 0)
            std::fprintf(stderr,
                         "usage: lbdem-validate-3d duct_poiseuille|taylor_green [--csv FILE] "
                         "[--resolutions 8,16,32] [--collision mrt|bgk] [--metis B] [--hash] [--out DIR]\n");
        MPI_Finalize();
        return 2;
    }
    if (resolutions.empty())
        resolutions = which == "duct_poiseuille" ? std::vector<int>{8, 16, 32} : std::vector<int>{16, 32, 64};
    for (int n : resolutions)
        if (n < 4 || (which == "taylor_green" && n < 2 * ranks)) {
            if (rank == 0)
                std::fprintf(stderr, "lbdem-validate-3d: resolution %d too small for %d ranks\n", n, ranks);
            MPI_Finalize();
            return 2;
        }
    std::vector<Result> results;
    for (std::size_t k = 0; k < resolutions.size(); ++k)
        results.push_back(runOne(MPI_COMM_WORLD, which, resolutions[k], model, metisBlock,
                                 k + 1 == resolutions.size() ? out : std::string()));
    int code = 0;
    if (rank == 0) {
        const double bound = which == "duct_poiseuille" ? 1e-2 : 1e-2;
        std::printf("# %s (D3Q19 %s, tau %.2f, %s on %d rank%s)\n", which.c_str(),
                    model == CollisionModel::MRT ? "MRT" : "BGK", kTau,
                    metisBlock > 0 ? ("METIS blocks of " + std::to_string(metisBlock) + "^3").c_str()
                                   : "slabs across x",
                    ranks, ranks == 1 ? "" : "s");
        std::printf("%10s %14s %12s %10s\n", "resolution", "L2_error", "seconds", "MLUPS");
        for (const Result& r : results) {
            std::printf("%10d %14.6e %12.4f %10.2f\n", r.n, r.error, r.seconds, r.mlups);
            if (hash)
                std::printf("RESULT case=%s n=%d hash=%016llx\n", which.c_str(), r.n,
                            static_cast<unsigned long long>(r.hash));
        }
        // the least-squares slope of log error against log resolution (as lbdem-validate)
        double order = 0.0;
        if (results.size() >= 2) {
            double mx = 0, my = 0, sxx = 0, sxy = 0;
            for (const Result& r : results) {
                mx += std::log(r.n) / results.size();
                my += std::log(r.error) / results.size();
            }
            for (const Result& r : results) {
                sxx += (std::log(r.n) - mx) * (std::log(r.n) - mx);
                sxy += (std::log(r.n) - mx) * (std::log(r.error) - my);
            }
            order = -sxy / sxx;
            std::printf("observed order (least squares) %.3f\n", order);
            if (order < 1.8) code = 1;
        }
        if (results.size() >= 2) { // a convergence study (one resolution: the fields and their hash only)
            if (results.back().error > bound) code = 1;
            std::printf("finest error %.4e, bound %.1e -> %s\n", results.back().error, bound,
                        code ? "FAIL" : "PASS");
        }
        if (!csv.empty()) {
            std::filesystem::create_directories(std::filesystem::path(csv).parent_path());
            std::ofstream table(csv);
            table << "case,resolution,l2_error,wall_seconds,mlups,ranks,bound,order\n"
                  << std::setprecision(10);
            for (const Result& r : results)
                table << which << "_3d," << r.n << "," << r.error << "," << r.seconds << "," << r.mlups << ","
                      << ranks << "," << bound << "," << order << "\n";
        }
    }
    MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Finalize();
    return code;
}
