// lbdem-bench-lbm: throughput of the fluid step (MLUPS) on square (cubic), fully periodic lattices,
// next to a STREAM-like memory bandwidth measured in the same job on every rank at once, and the
// bandwidth roofline that follows from it. Prints numbers; never passes or fails on a time.
//
//   mpirun -np N lbdem-bench-lbm [--dimension 2|3] [--sizes 1000,2000] [--seconds 3] [--steps N]
//                                [--collision mrt|bgk] [--stores auto|cache|stream]
//
// Byte counts follow the STREAM convention (what the kernel names, no write-allocate):
//   copy  a[i] = b[i]          16 B per element
//   triad a[i] = b[i] + s c[i] 24 B per element
//   LBM   Q doubles read + Q doubles written per cell update (two-array pull scheme):
//         D2Q9 144 B, D3Q19 304 B
// Ordinary (write-allocating) stores are used in the copy kernel as in the LBM kernel with ordinary
// stores, so both move 1.5x the counted bytes and the copy roofline (copy GB/s / 144 B) compares like
// with like (copy GB/s / 144 B, or / 304 B in 3D). A second copy with non-temporal stores (no write-allocate:
// it moves what it counts) gives the memory's own bandwidth and the roofline of the kernel with streaming
// stores (fluid.stores).
//
// Exit codes: 0 done (whatever the numbers), 1 something broken (non-finite or wrong physics,
// MPI or allocation failure), 2 bad command line.
#include <mpi.h>
#include <unistd.h>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lbdem/core/Timer.hpp"
#include "lbdem/decomposition/LatticeBlocks.hpp"
#include "lbdem/decomposition/Partitioner.hpp"
#include "lbdem/decomposition/Reduction.hpp"
#include "lbdem/lbm/Boundary.hpp"
#include "lbdem/lbm/Collision.hpp"
#include "lbdem/lbm/FluidLattice.hpp"

namespace {

using namespace lbdem;

/// Bytes per cell update of stencil Q: Q loads + Q stores (144 B for D2Q9, 304 B for D3Q19).
constexpr double bytesPerCell(int q) {
    return 2.0 * q * sizeof(double);
}
constexpr double kCopyBytesPerElement = 2.0 * sizeof(double);  // 16 B
constexpr double kTriadBytesPerElement = 3.0 * sizeof(double); // 24 B
constexpr double kWaveAmplitude = 0.01;                        // lattice units

constexpr const char* kHelp =
    R"(lbdem-bench-lbm - fluid-step throughput (MLUPS) against a STREAM bandwidth roofline

usage:
  mpirun -np N lbdem-bench-lbm [options]

options:
  --dimension 2|3      D2Q9 on square lattices or D3Q19 on cubes, slabs across x (default 2)
  --sizes A,B,...      periodic lattices A x A (x A), B x B (x B), ... (default 1000,2000 in 2D,
                       200,300 in 3D)
  --seconds S          minimum timed wall time per size when --steps is not given (default 3)
  --steps N            fixed number of timed steps per size (after a short warm-up)
  --collision mrt|bgk  collision model (default mrt, s_nu = 1, the other rates the stencil's defaults)
  --stores auto|cache|stream
                       how the update writes: ordinary or non-temporal stores, or chosen by timing
                       both on the lattice (default auto, as lbdem's fluid.stores); the same bits
  --stream-mib M       size of each STREAM array in MiB, per rank (default 64; at least 64
                       keeps it out of cache)
  --stream-reps R      STREAM repetitions, best one kept (default 5, after one untimed pass)
  --stream-only        measure the bandwidth only, no lattice
  --help               this text

environment:
  LBDEM_BENCH_BASELINE_MLUPS_<size>  a reference MLUPS at one rank for that size (3D:
                       LBDEM_BENCH_BASELINE_MLUPS_3D_<size>); when set the
                       strong-scaling efficiency MLUPS / (ranks * baseline) is printed too.

output (rank 0): '#' lines describing the run, one table, then one 'RESULT key=value ...' line per
size. Exit code 0 whatever the timings; 1 if something is broken; 2 bad command line.
)";

class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct Options {
    int dimension = 2;
    std::vector<int> sizes; // empty: the dimension's default
    double seconds = 3.0;
    long steps = 0; // 0: calibrate to `seconds`
    CollisionModel model = CollisionModel::MRT;
    StoreMode stores = StoreMode::Auto;
    double streamMiB = 64.0;
    int streamReps = 5;
    bool streamOnly = false;
    bool help = false;
};

long parseLong(const std::string& opt, const std::string& v) {
    std::size_t used = 0;
    long n = 0;
    try {
        n = std::stol(v, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != v.size() || v.empty()) throw UsageError(opt + ": '" + v + "' is not an integer");
    return n;
}

double parseDouble(const std::string& opt, const std::string& v) {
    std::size_t used = 0;
    double d = 0;
    try {
        d = std::stod(v, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != v.size() || v.empty() || !std::isfinite(d))
        throw UsageError(opt + ": '" + v + "' is not a number");
    return d;
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        std::string s = argv[i];
        std::string value;
        bool inlineValue = false;
        if (const auto eq = s.find('='); s.rfind("--", 0) == 0 && eq != std::string::npos) {
            value = s.substr(eq + 1);
            s = s.substr(0, eq);
            inlineValue = true;
        }
        auto next = [&]() -> std::string {
            if (inlineValue) return value;
            if (i + 1 >= argc) throw UsageError(s + " needs a value");
            return argv[++i];
        };
        if (s == "--help" || s == "-h") {
            o.help = true;
        } else if (s == "--sizes") {
            o.sizes.clear();
            std::stringstream list(next());
            std::string item;
            while (std::getline(list, item, ',')) {
                if (item.empty()) continue;
                const long n = parseLong("--sizes", item);
                if (n < 4 || n > 46000) throw UsageError("--sizes: " + item + " is outside [4, 46000]");
                o.sizes.push_back(static_cast<int>(n));
            }
            if (o.sizes.empty()) throw UsageError("--sizes: no size given");
        } else if (s == "--dimension") {
            const long d = parseLong("--dimension", next());
            if (d != 2 && d != 3)
                throw UsageError("--dimension: " + std::to_string(d) + " is neither 2 nor 3");
            o.dimension = static_cast<int>(d);
        } else if (s == "--seconds") {
            o.seconds = parseDouble("--seconds", next());
            if (o.seconds <= 0) throw UsageError("--seconds must be positive");
        } else if (s == "--steps") {
            o.steps = parseLong("--steps", next());
            if (o.steps < 1) throw UsageError("--steps must be at least 1");
        } else if (s == "--collision") {
            const std::string m = next();
            if (m == "mrt")
                o.model = CollisionModel::MRT;
            else if (m == "bgk")
                o.model = CollisionModel::BGK;
            else
                throw UsageError("--collision: '" + m + "' is neither mrt nor bgk");
        } else if (s == "--stream-mib") {
            o.streamMiB = parseDouble("--stream-mib", next());
            if (o.streamMiB < 1) throw UsageError("--stream-mib must be at least 1");
        } else if (s == "--stream-reps") {
            const long r = parseLong("--stream-reps", next());
            if (r < 1 || r > 1000) throw UsageError("--stream-reps must be in [1, 1000]");
            o.streamReps = static_cast<int>(r);
        } else if (s == "--stores") {
            const std::string v = next();
            if (v == "auto")
                o.stores = StoreMode::Auto;
            else if (v == "cache")
                o.stores = StoreMode::Cached;
            else if (v == "stream")
                o.stores = StoreMode::Streaming;
            else
                throw UsageError("--stores: '" + v + "' is not one of auto, cache, stream");
        } else if (s == "--stream-only") {
            o.streamOnly = true;
        } else {
            throw UsageError("unknown argument '" + std::string(argv[i]) + "' (see --help)");
        }
        if (inlineValue && (s == "--help" || s == "-h" || s == "--stream-only"))
            throw UsageError(s + " takes no value");
    }
    if (o.sizes.empty())
        o.sizes = o.dimension == 3 ? std::vector<int>{200, 300} : std::vector<int>{1000, 2000};
    if (o.dimension == 3)
        for (int n : o.sizes)
            if (n > 1200) throw UsageError("--sizes: " + std::to_string(n) + "^3 is beyond [4, 1200] in 3D");
    return o;
}

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

// ---------------------------------------------------------------------------------------------
// STREAM-like bandwidth. The kernels are out of line so every repetition really runs; the GCC
// option -fno-tree-loop-distribute-patterns (CMakeLists.txt) keeps the copy a plain vector loop
// instead of a memcpy call, which for large sizes would use non-temporal stores that the LBM
// kernel does not get.

struct FreeDeleter {
    void operator()(double* p) const { std::free(p); }
};
using Buffer = std::unique_ptr<double[], FreeDeleter>;

Buffer allocate(std::size_t n) {
    const std::size_t bytes = (n * sizeof(double) + 63) / 64 * 64;
    Buffer b(static_cast<double*>(std::aligned_alloc(64, bytes)));
    if (!b) throw std::bad_alloc();
    return b;
}

[[gnu::noinline]] void streamCopy(double* __restrict a, const double* __restrict b, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i];
}

[[gnu::noinline]] void streamCopyNonTemporal(double* __restrict a, const double* __restrict b,
                                             std::size_t n) {
#if defined(__AVX512F__)
    for (std::size_t i = 0; i + 8 <= n; i += 8) _mm512_stream_pd(a + i, _mm512_load_pd(b + i));
    for (std::size_t i = n / 8 * 8; i < n; ++i) a[i] = b[i];
#elif defined(__SSE2__)
    for (std::size_t i = 0; i + 2 <= n; i += 2) _mm_stream_pd(a + i, _mm_load_pd(b + i));
    for (std::size_t i = n / 2 * 2; i < n; ++i) a[i] = b[i];
#else
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i];
#endif
#if defined(__SSE2__)
    _mm_sfence();
#endif
}

[[gnu::noinline]] void streamTriad(double* __restrict a, const double* __restrict b,
                                   const double* __restrict c, double s, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
}

struct Bandwidth {
    double copyRank = 0, triadRank = 0;            // this rank, best repetition, GB/s
    double copyAggregate = 0, triadAggregate = 0;  // sum over ranks of one repetition, best repetition
    double copyNtAggregate = 0;                    // the copy with non-temporal stores, likewise
    std::vector<double> copyPerRank, triadPerRank; // rank 0 only
    std::size_t elements = 0;
};

Bandwidth measureBandwidth(MPI_Comm comm, const Options& o) {
    int rank = 0, ranks = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &ranks);
    Bandwidth bw;
    const std::size_t n = static_cast<std::size_t>(o.streamMiB * 1024.0 * 1024.0 / sizeof(double));
    bw.elements = n;
    Buffer a = allocate(n), b = allocate(n), c = allocate(n);
    for (std::size_t i = 0; i < n; ++i) { // first touch on this rank
        a[i] = 1.0;
        b[i] = 2.0;
        c[i] = 0.5;
    }
    const double scalar = 3.0;
    const int reps = o.streamReps;
    std::vector<double> copy(static_cast<std::size_t>(reps)), triad(static_cast<std::size_t>(reps)),
        copyNt(static_cast<std::size_t>(reps));
    for (int r = -1; r < reps; ++r) { // r = -1: untimed pass (page tables, frequency ramp)
        MPI_Barrier(comm);
        double t0 = wallSeconds();
        streamCopy(a.get(), b.get(), n);
        double t1 = wallSeconds();
        if (r >= 0)
            copy[static_cast<std::size_t>(r)] =
                kCopyBytesPerElement * static_cast<double>(n) / (t1 - t0) / 1e9;
        MPI_Barrier(comm);
        t0 = wallSeconds();
        streamTriad(a.get(), b.get(), c.get(), scalar, n);
        t1 = wallSeconds();
        if (r >= 0)
            triad[static_cast<std::size_t>(r)] =
                kTriadBytesPerElement * static_cast<double>(n) / (t1 - t0) / 1e9;
        MPI_Barrier(comm);
        t0 = wallSeconds();
        streamCopyNonTemporal(c.get(), b.get(), n); // c = 2, then back to 0.5 (untimed)
        t1 = wallSeconds();
        if (r >= 0)
            copyNt[static_cast<std::size_t>(r)] =
                kCopyBytesPerElement * static_cast<double>(n) / (t1 - t0) / 1e9;
        if (c[n / 2] != 2.0) throw std::runtime_error("STREAM non-temporal copy wrote wrong values");
        for (std::size_t i = 0; i < n; ++i) c[i] = 0.5;
    }
    // The arrays must hold what the kernels wrote: a = b + 3 c = 3.5 everywhere.
    double sum = 0;
    for (std::size_t i = 0; i < n; i += 4096) sum += a[i];
    const std::size_t probes = (n + 4095) / 4096;
    if (std::abs(sum - 3.5 * static_cast<double>(probes)) > 1e-9 * static_cast<double>(probes))
        throw std::runtime_error("STREAM arrays hold wrong values after the kernels");

    bw.copyRank = *std::max_element(copy.begin(), copy.end());
    bw.triadRank = *std::max_element(triad.begin(), triad.end());
    std::vector<double> copySum(copy.size()), triadSum(triad.size()), copyNtSum(copyNt.size());
    MPI_Allreduce(copyNt.data(), copyNtSum.data(), reps, MPI_DOUBLE, MPI_SUM, comm);
    bw.copyNtAggregate = *std::max_element(copyNtSum.begin(), copyNtSum.end());
    MPI_Allreduce(copy.data(), copySum.data(), reps, MPI_DOUBLE, MPI_SUM, comm);
    MPI_Allreduce(triad.data(), triadSum.data(), reps, MPI_DOUBLE, MPI_SUM, comm);
    bw.copyAggregate = *std::max_element(copySum.begin(), copySum.end());
    bw.triadAggregate = *std::max_element(triadSum.begin(), triadSum.end());
    if (rank == 0) {
        bw.copyPerRank.resize(static_cast<std::size_t>(ranks));
        bw.triadPerRank.resize(static_cast<std::size_t>(ranks));
    }
    MPI_Gather(&bw.copyRank, 1, MPI_DOUBLE, bw.copyPerRank.data(), 1, MPI_DOUBLE, 0, comm);
    MPI_Gather(&bw.triadRank, 1, MPI_DOUBLE, bw.triadPerRank.data(), 1, MPI_DOUBLE, 0, comm);
    return bw;
}

// ---------------------------------------------------------------------------------------------
// The fluid step on a fully periodic N^D lattice: Simulation's (LatticeBlocks::step) on strips
// (slabs in 3D).

BoundarySpec periodicBox(int n, int dimension) {
    BoundarySpec spec;
    spec.dimension = dimension;
    spec.nx = n;
    spec.ny = n;
    spec.nz = dimension == 3 ? n : 1;
    for (int f = 0; f < 2 * dimension; ++f) {
        BoundarySegment seg;
        seg.kind = BoundaryKind::Periodic;
        seg.begin = 0;
        seg.end = n;
        seg.end2 = dimension == 3 ? n : 0;
        spec.sides[static_cast<std::size_t>(f)] = {seg};
    }
    if (const std::string problem = spec.validate(); !problem.empty())
        throw std::logic_error("periodic box " + std::to_string(n) + ": " + problem);
    return spec;
}

struct LbmResult {
    int size = 0;
    long steps = 0, warmupSteps = 0;
    double seconds = 0;
    double mlups = 0;
    std::string strips;
    std::size_t bytesPerRank = 0; // both population fields of rank 0
    StoreMode stores = StoreMode::Cached;
    std::string storesReason;
    double waveMeasured = 0, waveExpected = 0;
};

template <class L> class PeriodicLattice {
public:
    PeriodicLattice(MPI_Comm comm, int n, const CollisionParams& collision, StoreMode stores)
        : comm_(comm), n_(n), spec_(periodicBox(n, L::D)),
          strips_(stripPartitioner(n, n, commSize(comm), spec_.periodicX(), 2, 0, L::D == 3 ? n : 1)),
          blocks_(strips_->layout(strips_->owners({}, {}))),
          fluid_(std::make_unique<LatticeBlocks<L>>(comm, blocks_, collision, spec_, false, 1, stores)) {
        // A shear wave ux(y) so the arithmetic is that of a real flow (no constant-state shortcuts).
        const double k = 2.0 * std::numbers::pi / n;
        fluid_->initialise(typename FluidLattice<L>::State(
            [k](const std::array<int, L::D>& x, double& rho, std::array<double, L::D>& u) {
                rho = 1.0;
                u.fill(0.0);
                u[0] = kWaveAmplitude * std::sin(k * x[1]);
            }));
    }

    /// One step, Simulation::advance()'s for a fluid-only scene.
    void advance() {
        fluid_->step(step_, timers_);
        ++step_;
    }

    long step() const { return step_; }
    std::string describe() const { return strips_->describe(blocks_); }
    std::size_t bytes() const { return fluid_->bytes(); }
    StoreMode stores() const { return fluid_->stores(); }
    const std::string& storesReason() const { return fluid_->storesReason(); }
    double maxSpeed() const {
        std::array<int, L::D> at;
        return globalMax(comm_, fluid_->maxSpeed(at));
    }

    /// The largest |ux| the decaying shear wave should show now: u0 max|sin(k y)| exp(-nu k^2 t).
    double expectedMaxSpeed() const {
        const double k = 2.0 * std::numbers::pi / n_;
        double s = 0;
        for (int y = 0; y < n_; ++y) s = std::max(s, std::abs(std::sin(k * y)));
        const double nu = (1.0 / (*fluid_)[0].collision().sNu - 0.5) / 3.0;
        return kWaveAmplitude * s * std::exp(-nu * k * k * static_cast<double>(step_));
    }

private:
    static int commSize(MPI_Comm c) {
        int n = 1;
        MPI_Comm_size(c, &n);
        return n;
    }
    MPI_Comm comm_;
    int n_;
    BoundarySpec spec_;
    std::unique_ptr<Partitioner> strips_;
    BlockLayout blocks_;
    std::unique_ptr<LatticeBlocks<L>> fluid_;
    StageTimers timers_;
    long step_ = 0;
};

/// Runs `count` steps between two barriers; rank 0's elapsed time after the closing barrier (so the
/// slowest rank is included), broadcast so that every rank takes the same decisions from it.
template <class L> double timedSteps(MPI_Comm comm, PeriodicLattice<L>& lattice, long count) {
    MPI_Barrier(comm);
    const double t0 = wallSeconds();
    for (long s = 0; s < count; ++s) lattice.advance();
    MPI_Barrier(comm);
    double elapsed = wallSeconds() - t0;
    MPI_Bcast(&elapsed, 1, MPI_DOUBLE, 0, comm); // rank 0's clock is the one reported
    return elapsed;
}

template <class L> LbmResult benchmarkSize(MPI_Comm comm, int n, const Options& o) {
    CollisionParams collision = defaultCollision<L>();
    collision.model = o.model;
    PeriodicLattice<L> lattice(comm, n, collision, o.stores);
    LbmResult r;
    r.size = n;
    r.stores = lattice.stores();
    r.storesReason = lattice.storesReason();
    r.strips = lattice.describe();
    r.bytesPerRank = lattice.bytes();

    // Warm-up: doubling chunks until one lasts a tenth of the target (at least 50 ms), which also
    // gives the time per step for the calibration; with --steps, a tenth of them (1 to 20).
    long chunk = 1;
    double chunkSeconds = 0;
    if (o.steps > 0) {
        chunk = std::clamp(o.steps / 10, 1L, 20L);
        chunkSeconds = timedSteps(comm, lattice, chunk);
        r.warmupSteps = chunk;
    } else {
        const double target = std::max(0.05, 0.1 * o.seconds);
        for (;;) {
            chunkSeconds = timedSteps(comm, lattice, chunk);
            r.warmupSteps += chunk;
            if (chunkSeconds >= target || chunk >= (1L << 30)) break;
            chunk *= 2;
        }
    }
    if (o.steps > 0) {
        r.steps = o.steps;
        r.seconds = timedSteps(comm, lattice, r.steps);
    } else {
        // One clock from the opening barrier: the calibrated count, then (only if that fell short of
        // the target because the warm-up was unrepresentative) more steps until the target is reached.
        double perStep = std::max(chunkSeconds / static_cast<double>(chunk), 1e-9);
        long next = std::max(1L, static_cast<long>(std::ceil(o.seconds / perStep)));
        MPI_Barrier(comm);
        const double t0 = wallSeconds();
        for (;;) {
            for (long s = 0; s < next; ++s) lattice.advance();
            r.steps += next;
            MPI_Barrier(comm);
            double elapsed = wallSeconds() - t0;
            MPI_Bcast(&elapsed, 1, MPI_DOUBLE, 0, comm); // rank 0's clock decides and is reported
            r.seconds = elapsed;
            if (elapsed >= o.seconds) break;
            perStep = elapsed / static_cast<double>(r.steps);
            next = std::max(1L, static_cast<long>(std::ceil(1.05 * (o.seconds - elapsed) / perStep)));
        }
    }

    r.mlups = std::pow(static_cast<double>(n), L::D) * static_cast<double>(r.steps) / r.seconds / 1e6;

    // Self-check (not a timing): the wave must still be there, decayed at the lattice viscosity.
    r.waveMeasured = lattice.maxSpeed();
    r.waveExpected = lattice.expectedMaxSpeed();
    return r;
}

// ---------------------------------------------------------------------------------------------

double baselineFor(int size, int dimension) {
    const std::string name =
        std::string("LBDEM_BENCH_BASELINE_MLUPS_") + (dimension == 3 ? "3D_" : "") + std::to_string(size);
    const char* v = std::getenv(name.c_str());
    if (!v || !*v) return 0.0;
    char* end = nullptr;
    const double d = std::strtod(v, &end);
    if (end == v || *end != '\0' || !(d > 0) || !std::isfinite(d)) {
        std::fprintf(stderr, "lbdem-bench-lbm: ignoring %s='%s' (not a positive number)\n", name.c_str(), v);
        return 0.0;
    }
    return d;
}

int run(int argc, char** argv) {
    MPI_Comm comm = MPI_COMM_WORLD;
    int rank = 0, ranks = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &ranks);

    Options o;
    try {
        o = parse(argc, argv);
    } catch (const UsageError& e) {
        if (rank == 0) std::fprintf(stderr, "lbdem-bench-lbm: %s\n", e.what());
        return 2;
    }
    if (o.help) {
        if (rank == 0) std::fputs(kHelp, stdout);
        return 0;
    }
    for (int n : o.sizes)
        if (n < 2 * ranks) {
            if (rank == 0)
                std::fprintf(stderr, "lbdem-bench-lbm: size %d cannot make %d strips of at least 2 columns\n",
                             n, ranks);
            return 2;
        }

    CollisionParams collision = o.dimension == 3 ? defaultCollision<D3Q19>() : defaultCollision<D2Q9>();
    collision.model = o.model;
    const int q = o.dimension == 3 ? D3Q19::Q : D2Q9::Q;
    const double cellBytes = bytesPerCell(q);
    auto label = [&](int n) {
        return o.dimension == 3 ? fmt("%.0f^3", n) : fmt("%.0f", n) + "x" + fmt("%.0f", n);
    };
    if (rank == 0) {
        std::printf("# lbdem-bench-lbm: %d rank%s, %s, collision %s, fully periodic %s lattices\n", ranks,
                    ranks == 1 ? "" : "s", o.dimension == 3 ? "D3Q19" : "D2Q9",
                    describe(collision, o.dimension).c_str(), o.dimension == 3 ? "cubic" : "square");
        const long l3 = sysconf(_SC_LEVEL3_CACHE_SIZE);
        std::printf(
            "# STREAM: 3 arrays of %.0f MiB per rank (all ranks at once), best of %d; L3 reported by the "
            "OS: %s\n",
            o.streamMiB, o.streamReps, l3 > 0 ? (fmt("%.0f", l3 / 1048576.0) + " MiB").c_str() : "unknown");
        if (o.streamMiB < 64) std::printf("# warning: STREAM arrays below 64 MiB may sit in cache\n");
        std::printf("# bytes per cell update: %d doubles read + %d written = %.0f B (two-array pull, STREAM "
                    "convention, no write-allocate); memory per cell %.0f B (two population fields)\n",
                    q, q, cellBytes, cellBytes);
        std::printf(
            "# roofline_MLUPS = aggregate copy GB/s / %.0f B; roofline_triad_MLUPS = aggregate triad GB/s "
            "/ %.0f B;\n# roofline_nt_MLUPS = aggregate non-temporal copy GB/s / %.0f B (what the memory "
            "moves; the bound of stores=stream)\n",
            cellBytes, cellBytes, cellBytes);
        std::fflush(stdout);
    }

    const Bandwidth bw = measureBandwidth(comm, o);
    if (rank == 0) {
        for (int r = 0; r < ranks; ++r)
            std::printf("# stream rank %d: copy %.2f GB/s  triad %.2f GB/s\n", r,
                        bw.copyPerRank[static_cast<std::size_t>(r)],
                        bw.triadPerRank[static_cast<std::size_t>(r)]);
        std::printf("# stream aggregate (%d rank%s at once): copy %.2f GB/s  triad %.2f GB/s  "
                    "non-temporal copy %.2f GB/s\n",
                    ranks, ranks == 1 ? "" : "s", bw.copyAggregate, bw.triadAggregate, bw.copyNtAggregate);
        std::fflush(stdout);
    }
    if (o.streamOnly) return 0;

    const double rooflineCopy = bw.copyAggregate * 1e9 / cellBytes / 1e6;
    const double rooflineTriad = bw.triadAggregate * 1e9 / cellBytes / 1e6;
    const double rooflineNt = bw.copyNtAggregate * 1e9 / cellBytes / 1e6;

    std::vector<LbmResult> results;
    bool broken = false;
    for (int n : o.sizes) {
        LbmResult r = o.dimension == 3 ? benchmarkSize<D3Q19>(comm, n, o) : benchmarkSize<D2Q9>(comm, n, o);
        if (rank == 0) {
            std::printf("# %s: %s, %.1f MiB of populations on rank 0, stores %s; %ld steps (+%ld "
                        "warm-up) in %.3f s, %.1f MLUPS\n",
                        label(n).c_str(), r.strips.c_str(), static_cast<double>(r.bytesPerRank) / 1048576.0,
                        name(r.stores), r.steps, r.warmupSteps, r.seconds, r.mlups);
            std::printf("# %s stores: %s\n", label(n).c_str(), r.storesReason.c_str());
        }
        // Compare while the wave is well above round-off; once it has decayed (small lattices, many
        // steps) it must simply have gone too.
        const double rel = std::abs(r.waveMeasured - r.waveExpected) / r.waveExpected;
        const bool resolvable = r.waveExpected > 1e-3 * kWaveAmplitude;
        const bool ok = std::isfinite(r.waveMeasured) &&
                        (resolvable ? rel < 1e-2 : r.waveMeasured < 2e-3 * kWaveAmplitude);
        if (!ok) {
            if (rank == 0)
                std::fprintf(stderr,
                             "lbdem-bench-lbm: %s is broken: shear-wave peak |u| = %.6g after %ld steps, "
                             "expected %.6g\n",
                             label(n).c_str(), r.waveMeasured, r.warmupSteps + r.steps, r.waveExpected);
            broken = true;
        } else if (rank == 0 && resolvable) {
            std::printf("# %s self-check: shear-wave peak |u| %.6e, expected %.6e (rel. diff %.1e)\n",
                        label(n).c_str(), r.waveMeasured, r.waveExpected, rel);
        } else if (rank == 0) {
            std::printf("# %s self-check: shear wave decayed to |u| %.1e as expected (%.1e; below round-off "
                        "to compare)\n",
                        label(n).c_str(), r.waveMeasured, r.waveExpected);
        }
        if (rank == 0) std::fflush(stdout);
        results.push_back(r);
    }

    if (rank == 0) {
        std::printf("%6s %6s %7s %8s %9s %9s %11s %16s %17s %15s %18s %21s %18s %12s\n", "size", "ranks",
                    "stores", "steps", "seconds", "MLUPS", "MLUPS/rank", "stream_copy_GBs",
                    "stream_triad_GBs", "roofline_MLUPS", "roofline_fraction", "roofline_triad_MLUPS",
                    "roofline_nt_MLUPS", "fraction_nt");
        for (const auto& r : results)
            std::printf(
                "%6d %6d %7s %8ld %9.3f %9.2f %11.2f %16.2f %17.2f %15.2f %18.3f %21.2f %18.2f %12.3f\n",
                r.size, ranks, name(r.stores), r.steps, r.seconds, r.mlups, r.mlups / ranks, bw.copyAggregate,
                bw.triadAggregate, rooflineCopy, r.mlups / rooflineCopy, rooflineTriad, rooflineNt,
                r.mlups / rooflineNt);
        for (const auto& r : results) {
            const double base = baselineFor(r.size, o.dimension);
            if (base > 0)
                std::printf("# %s: strong-scaling efficiency vs LBDEM_BENCH_BASELINE_MLUPS_%s%d = %.2f: "
                            "E = %.2f / (%d x %.2f) = %.3f\n",
                            label(r.size).c_str(), o.dimension == 3 ? "3D_" : "", r.size, base, r.mlups,
                            ranks, base, r.mlups / (ranks * base));
        }
        for (const auto& r : results) {
            std::printf(
                "RESULT dimension=%d size=%d ranks=%d collision=%s steps=%ld seconds=%.4f mlups=%.3f "
                "mlups_per_rank=%.3f "
                "copy_gbs=%.3f triad_gbs=%.3f copy_gbs_rank0=%.3f triad_gbs_rank0=%.3f roofline_mlups=%.3f "
                "roofline_triad_mlups=%.3f fraction=%.4f fraction_triad=%.4f stores=%s copy_nt_gbs=%.3f "
                "roofline_nt_mlups=%.3f fraction_nt=%.4f",
                o.dimension, r.size, ranks, o.model == CollisionModel::MRT ? "mrt" : "bgk", r.steps,
                r.seconds, r.mlups, r.mlups / ranks, bw.copyAggregate, bw.triadAggregate, bw.copyPerRank[0],
                bw.triadPerRank[0], rooflineCopy, rooflineTriad, r.mlups / rooflineCopy,
                r.mlups / rooflineTriad, name(r.stores), bw.copyNtAggregate, rooflineNt,
                r.mlups / rooflineNt);
            const double base = baselineFor(r.size, o.dimension);
            if (base > 0) std::printf(" baseline_mlups=%.3f efficiency=%.4f", base, r.mlups / (ranks * base));
            std::printf("\n");
        }
        std::fflush(stdout);
    }
    return broken ? 1 : 0;
}

} // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int code = 1;
    try {
        code = run(argc, argv);
    } catch (const std::exception& e) {
        int rank = 0;
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        std::fprintf(stderr, "lbdem-bench-lbm (rank %d): %s\n", rank, e.what());
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
    MPI_Finalize();
    return code;
}
