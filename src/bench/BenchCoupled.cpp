// lbdem-bench-coupled: the JET geometry of SPEC section 5 (dx = 2.3e-4 m, 1144 x 652 cells, a 5 mm
// jet at 1.5 m/s) over a prepared bed (~2400 grains, bonded with C = 2 N), fully coupled, against
// the same lattice without particles. Prints lattice steps/s, MLUPS, the time split per stage and
// the cost of coupling plus DEM relative to the fluid update. Never passes or fails.
//
// usage: mpirun -np N lbdem-bench-coupled --bed BED.h5 [--steps 200] [--repeat 3] [--dx 2.3e-4]
//        [--set key=value]...   (overrides of the coupled case's scene, e.g. coupling.fill_ahead=false)
// output (rank 0): '#' lines and 'RESULT key=value ...' lines (case=fluid and case=coupled).
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "TimedBlocks.hpp"
#include "lbdem/core/Log.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace {
std::string sceneText(const std::string& bed, double dx, bool particles) {
    std::ostringstream s;
    s << "[domain]\nlength = " << 1144 * 2.3e-4 << "\nheight = 0.15\ndx = " << dx << "\n"
      << "[fluid]\ndensity = 847.0\nviscosity = 5.0e-5\nlattice_speed = 10.0\ncollision = \"mrt\"\n"
      << "[boundary]\nleft = \"wall\"\nright = \"wall\"\nbottom = \"wall\"\n"
      << "[[boundary.top]]\nkind = \"outlet\"\npressure = 0.0\n"
      << "[[boundary.top]]\nkind = \"velocity\"\nfrom = 0.129\nto = 0.134\nvelocity = [0.0, -1.5]\n";
    if (particles)
        s << "[particles]\ndensity = 2230.0\nsource = \"bed\"\nfile = \"" << bed << "\"\n"
          << "walls = [\"left\", \"right\", \"bottom\"]\n"
          << "[contact]\nkn = 1.1e5\nrestitution = 0.3\nfriction = 0.3\n[bonds]\nstrength = 2.0\n"
          << "[coupling]\nhydraulic_radius = 0.8\nsubsteps = 2\n";
    s << "[run]\nsteps = 1\n[output]\nenabled = false\n";
    return s.str();
}
} // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    lbdem::log::setRank(rank);
    lbdem::log::setQuiet(true);
    std::string bed;
    long steps = 200;
    int repeat = 3;
    double dx = 2.3e-4;
    std::vector<std::string> sets; // --set key=value: scene overrides of the coupled case
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) MPI_Abort(MPI_COMM_WORLD, 2);
            return argv[++i];
        };
        if (a == "--bed")
            bed = next();
        else if (a == "--steps")
            steps = std::atol(next().c_str());
        else if (a == "--repeat")
            repeat = std::max(1, std::atoi(next().c_str()));
        else if (a == "--dx")
            dx = std::atof(next().c_str());
        else if (a == "--set")
            sets.push_back(next());
        else {
            if (rank == 0) std::fprintf(stderr, "lbdem-bench-coupled: unknown option %s\n", a.c_str());
            MPI_Abort(MPI_COMM_WORLD, 2);
        }
    }
    if (bed.empty()) {
        if (rank == 0) std::fprintf(stderr, "lbdem-bench-coupled: --bed BED.h5 is required\n");
        MPI_Finalize();
        return 2;
    }
    int code = 0;
    try {
        double fluidSeconds = 0.0;
        for (const bool particles : {false, true}) {
            const lbdem::Scene scene =
                lbdem::Scene::fromString(sceneText(bed, dx, particles), "bench-coupled",
                                         particles ? sets : std::vector<std::string>{});
            lbdem::Simulation sim(MPI_COMM_WORLD, scene, lbdem::RunOptions{});
            sim.initialise();
            for (int k = 0; k < 20; ++k) sim.advance(); // warm-up
            const lbdem::coupling::CouplingStats before =
                sim.couplingStats() ? *sim.couplingStats() : lbdem::coupling::CouplingStats{};
            const long stepsBefore = sim.step();
            const lbdem::bench::TimedBlocks blocks = lbdem::bench::timeBlocks(sim, steps, repeat);
            const double seconds = blocks.median.seconds;
            if (!particles) fluidSeconds = seconds;
            auto split = [&](lbdem::Stage s) { return blocks.median.split(s); };
            const double cells = static_cast<double>(sim.setup().nx) * sim.setup().ny;
            if (rank == 0) {
                const double collide = split(lbdem::Stage::Interior) + split(lbdem::Stage::Edges);
                const double boundaries = split(lbdem::Stage::Boundaries);
                const double links = split(lbdem::Stage::Links), map = split(lbdem::Stage::SolidMap);
                const double reduce = split(lbdem::Stage::ForceReduce);
                const double dem = split(lbdem::Stage::DemPairs) + split(lbdem::Stage::DemIntegrate);
                const double comm = split(lbdem::Stage::HaloWait) + split(lbdem::Stage::DemComm);
                std::printf("# case %s: %d x %d cells, %zu grains, %ld steps per block, median of %d\n",
                            particles ? "coupled" : "fluid", sim.setup().nx, sim.setup().ny,
                            particles ? sim.demSetup().particles.size() : std::size_t{0}, steps, repeat);
                const std::string summary = sim.summary(); // its stores line: the mode and why
                const std::size_t at = summary.find("  stores");
                if (at != std::string::npos)
                    std::printf("# case %s:%s\n", particles ? "coupled" : "fluid",
                                summary.substr(at + 1, summary.find('\n', at) - at - 1).c_str());
                std::printf(
                    "RESULT case=%s ranks=%d cells=%.0f grains=%zu steps=%ld seconds=%.4f steps_per_s=%.2f "
                    "mlups=%.2f collide_stream=%.4f boundaries=%.4f solid_links=%.4f solid_map=%.4f "
                    "force_reduce=%.4f dem=%.4f communication=%.4f relative_cost=%.3f\n",
                    particles ? "coupled" : "fluid", ranks, cells,
                    particles ? sim.demSetup().particles.size() : std::size_t{0}, steps, seconds,
                    steps / seconds, cells * steps / seconds / 1e6, collide, boundaries, links, map, reduce,
                    dem, comm, particles ? seconds / fluidSeconds - 1.0 : 0.0);
                if (const lbdem::coupling::CouplingStats* c = sim.couplingStats()) {
                    const double n = static_cast<double>(sim.step() - stepsBefore);
                    std::printf("# rank 0 map: %ld links, %ld solid cells; per step %.1f circles mapped "
                                "again (%.1f of "
                                "them over the same cells: wall distances only), %.1f columns re-marked, "
                                "%.3f full maps, "
                                "%.1f cells refilled; %.1f columns' links filled, %.1f of them during the "
                                "kernel before\n",
                                c->links, c->solidCells, (c->discsMoved - before.discsMoved) / n,
                                (c->distancesOnly - before.distancesOnly) / n,
                                (c->columnsRemapped - before.columnsRemapped) / n,
                                (c->fullRemaps - before.fullRemaps) / n, (c->refilled - before.refilled) / n,
                                (c->columnFills - before.columnFills) / n,
                                (c->columnFillsAhead - before.columnFillsAhead) / n);
                }
                std::fflush(stdout);
            }
        }
    } catch (const std::exception& e) {
        if (rank == 0) std::fprintf(stderr, "lbdem-bench-coupled: %s\n", e.what());
        code = 1;
    }
    MPI_Finalize();
    return code;
}
