// lbdem-bench-dem: DEM particle-steps per second on a prepared bed (no fluid), with and without
// bonds, on the strips of however many ranks it runs on. Prints numbers; never passes or fails.
//
// usage: mpirun -np N lbdem-bench-dem --bed BED.h5 [--steps 4000] [--repeat 3] [--cases nobonds,bonds]
//        [--strength 2.0] [--length 0.263] [--height 0.2]
// output (rank 0): '#' lines, then one 'RESULT key=value ...' line per case: particles, bonds,
// steps, seconds (stepping loop only), psps (particle-steps/s), psps_per_rank, builds, and the
// rank-0 split: pairs (pair kernel), comm (ghost forward, reactions, neighbour builds with
// migration, the rebuild vote), sums (kicks, drift, per-particle sums, walls).
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "TimedBlocks.hpp"
#include "lbdem/core/Log.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace {
std::string sceneText(const std::string& bed, double strength, double length, double height) {
    std::ostringstream s;
    s << "[domain]\nlength = " << length << "\nheight = " << height << "\ndx = 5.0e-4\n"
      << "[particles]\ndensity = 2230.0\nfluid_density = 847.0\nsource = \"bed\"\nfile = \"" << bed << "\"\n"
      << "[contact]\nkn = 1.1e5\nrestitution = 0.3\nfriction = 0.3\n"
      << "[bonds]\nstrength = " << strength << "\n"
      << "[dem]\ndt_fraction = 0.1\n[run]\nsteps = 1\n[output]\nenabled = false\n";
    return s.str();
}
} // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    lbdem::log::setRank(rank);
    std::string bed, cases = "nobonds,bonds";
    long steps = 4000;
    int repeat = 3;
    double strength = 2.0, length = 0.263, height = 0.2;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                if (rank == 0) std::fprintf(stderr, "lbdem-bench-dem: %s needs a value\n", a.c_str());
                MPI_Abort(MPI_COMM_WORLD, 2);
            }
            return argv[++i];
        };
        if (a == "--bed")
            bed = next();
        else if (a == "--steps")
            steps = std::atol(next().c_str());
        else if (a == "--cases")
            cases = next();
        else if (a == "--repeat")
            repeat = std::max(1, std::atoi(next().c_str()));
        else if (a == "--strength")
            strength = std::atof(next().c_str());
        else if (a == "--length")
            length = std::atof(next().c_str());
        else if (a == "--height")
            height = std::atof(next().c_str());
        else {
            if (rank == 0)
                std::fprintf(stderr, "lbdem-bench-dem: unknown option %s (see the source header)\n",
                             a.c_str());
            MPI_Abort(MPI_COMM_WORLD, 2);
        }
    }
    if (bed.empty()) {
        if (rank == 0)
            std::fprintf(stderr,
                         "lbdem-bench-dem: --bed BED.h5 is required (cases/settle_bed.toml makes one)\n");
        MPI_Finalize();
        return 2;
    }
    int code = 0;
    try {
        std::stringstream list(cases);
        for (std::string c; std::getline(list, c, ',');) {
            const bool bonds = c == "bonds";
            const lbdem::Scene scene =
                lbdem::Scene::fromString(sceneText(bed, bonds ? strength : 0.0, length, height), "bench-dem");
            lbdem::Simulation sim(MPI_COMM_WORLD, scene, lbdem::RunOptions{});
            sim.initialise();
            for (int k = 0; k < 100; ++k) sim.advance(); // warm-up
            const auto before = sim.particleDiagnostics();
            const lbdem::bench::TimedBlocks blocks = lbdem::bench::timeBlocks(sim, steps, repeat);
            const double seconds = blocks.median.seconds;
            const auto d = sim.particleDiagnostics();
            const double n = static_cast<double>(sim.demSetup().particles.size());
            auto split = [&](lbdem::Stage s) { return blocks.median.split(s); };
            if (rank == 0) {
                std::printf(
                    "# case %s: %.0f grains, %ld bonds (%ld intact at the end, %ld before), dt = %.4g s, "
                    "kinetic energy %.3g J/m\n",
                    c.c_str(), n, sim.totalBonds(), d.intactBonds, before.intactBonds, sim.demSetup().dt,
                    d.kinetic);
                std::printf("# blocks of %ld steps: fastest %.4f s, median %.4f s, slowest %.4f s\n", steps,
                            blocks.fastest.seconds, seconds, blocks.slowest.seconds);
                std::printf(
                    "RESULT case=%s ranks=%d particles=%.0f bonds=%ld steps=%ld seconds=%.4f psps=%.4g "
                    "psps_per_rank=%.4g builds=%ld pairs=%.4f comm=%.4f sums=%.4f\n",
                    c.c_str(), ranks, n, sim.totalBonds(), steps, seconds, n * steps / seconds,
                    n * steps / seconds / ranks, sim.neighbourBuilds(), split(lbdem::Stage::DemPairs),
                    split(lbdem::Stage::DemComm), split(lbdem::Stage::DemIntegrate));
                std::fflush(stdout);
            }
        }
    } catch (const std::exception& e) {
        if (rank == 0) std::fprintf(stderr, "lbdem-bench-dem: %s\n", e.what());
        code = 1;
    }
    MPI_Finalize();
    return code;
}
