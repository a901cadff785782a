// lbdem-bench-scaling: strong scaling of a scene continued from a checkpoint (e.g. the small jet
// test while it erodes: coupled, bonded, grains moving), so every rank count times the same state.
// Runs `repeat` blocks of `steps` steps (the median block is reported) and prints, per stage, the
// largest time over the ranks and the mean: their difference is time spent waiting for the
// slowest rank (load imbalance), which the halo stage also absorbs. Never passes or fails.
//
// usage: mpirun -np N lbdem-bench-scaling SCENE.toml CHECKPOINT.h5 [--steps 400] [--repeat 3] [--set k=v]...
// output (rank 0): '#' lines and one 'RESULT key=value ...' line.
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "TimedBlocks.hpp"
#include "lbdem/core/Log.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/sim/Simulation.hpp"

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    lbdem::log::setRank(rank);
    lbdem::log::setQuiet(true);
    std::vector<std::string> positional, sets;
    long steps = 400;
    int repeat = 3;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) MPI_Abort(MPI_COMM_WORLD, 2);
            return argv[++i];
        };
        if (a == "--steps")
            steps = std::atol(next().c_str());
        else if (a == "--repeat")
            repeat = std::max(1, std::atoi(next().c_str()));
        else if (a == "--set")
            sets.push_back(next());
        else
            positional.push_back(a);
    }
    if (positional.size() != 2) {
        if (rank == 0)
            std::fprintf(stderr,
                         "usage: lbdem-bench-scaling SCENE.toml CHECKPOINT.h5 [--steps N] [--repeat R]\n");
        MPI_Finalize();
        return 2;
    }
    int code = 0;
    try {
        sets.push_back("output.enabled=false");
        sets.push_back("run.end_time=1000.0");
        sets.push_back("watchdog.every_steps=0");
        const lbdem::Scene scene = lbdem::Scene::fromFile(positional[0], sets);
        lbdem::RunOptions opt;
        opt.restart = positional[1];
        lbdem::Simulation sim(MPI_COMM_WORLD, scene, opt);
        sim.restore(opt.restart);
        for (int k = 0; k < 10; ++k) sim.advance(); // warm-up
        const auto* cs = sim.couplingStats();
        const double moved0 = cs ? static_cast<double>(cs->discsMoved) : 0.0;
        const lbdem::bench::TimedBlocks blocks = lbdem::bench::timeBlocks(sim, steps, repeat);
        // work done (all ranks, per lattice step): fluid cells, links, circles moved, grains
        // (the kernel updates every cell, solid or not: the cells are those of the strip)
        double work[4] = {
            sim.localCells(), cs ? static_cast<double>(cs->links) : 0.0,
            cs ? (static_cast<double>(cs->discsMoved) - moved0) / static_cast<double>(steps * repeat) : 0.0,
            static_cast<double>(sim.demSetup().particles.size()) / ranks};
        MPI_Allreduce(MPI_IN_PLACE, work, 4, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
        // point-to-point latency and bandwidth between ranks 0 and 1 (ping-pong, 8 B and 4 MB)
        double latency = 0.0, bandwidth = 0.0;
        if (ranks > 1) {
            std::vector<char> buf(4 << 20);
            for (const std::size_t bytes : {std::size_t{8}, buf.size()}) {
                const int reps = bytes == 8 ? 2000 : 20;
                MPI_Barrier(MPI_COMM_WORLD);
                const double t0 = MPI_Wtime();
                for (int k = 0; k < reps && rank < 2; ++k) {
                    if (rank == 0) {
                        MPI_Send(buf.data(), static_cast<int>(bytes), MPI_CHAR, 1, 0, MPI_COMM_WORLD);
                        MPI_Recv(buf.data(), static_cast<int>(bytes), MPI_CHAR, 1, 0, MPI_COMM_WORLD,
                                 MPI_STATUS_IGNORE);
                    } else {
                        MPI_Recv(buf.data(), static_cast<int>(bytes), MPI_CHAR, 0, 0, MPI_COMM_WORLD,
                                 MPI_STATUS_IGNORE);
                        MPI_Send(buf.data(), static_cast<int>(bytes), MPI_CHAR, 0, 0, MPI_COMM_WORLD);
                    }
                }
                const double oneWay = (MPI_Wtime() - t0) / (2.0 * reps);
                if (bytes == 8)
                    latency = oneWay;
                else
                    bandwidth = static_cast<double>(bytes) / (oneWay - latency);
            }
        }
        using lbdem::Stage;
        // stage groups: collide-stream, solid links and forces, DEM, halo and ghost traffic, output
        const std::vector<std::pair<const char*, std::vector<Stage>>> groups{
            {"collide_stream", {Stage::Interior, Stage::Edges, Stage::Boundaries}},
            {"solid_links_forces", {Stage::SolidMap, Stage::Links, Stage::ForceReduce}},
            {"dem", {Stage::DemPairs, Stage::DemIntegrate}},
            {"halo_ghosts", {Stage::HaloWait, Stage::DemComm}},
            {"output", {Stage::Diagnostics, Stage::Output}},
            // the parts the performance model needs apart (cluster/perf_model.py)
            {"map", {Stage::SolidMap}},
            {"links", {Stage::Links}},
            {"reduce", {Stage::ForceReduce}}};
        std::vector<double> local, maxv(groups.size()), sum(groups.size());
        for (const auto& g : groups) {
            double t = 0.0;
            for (Stage s : g.second) t += blocks.median.split(s);
            local.push_back(t);
        }
        // compute = everything but the exchanges; its spread over the ranks is the waiting
        double compute = 0.0;
        for (std::size_t k = 0; k < groups.size(); ++k)
            if (k < 5 && std::string(groups[k].first) != "halo_ghosts") compute += local[k];
        double computeMax = 0.0, computeSum = 0.0;
        MPI_Reduce(local.data(), maxv.data(), static_cast<int>(local.size()), MPI_DOUBLE, MPI_MAX, 0,
                   MPI_COMM_WORLD);
        MPI_Reduce(local.data(), sum.data(), static_cast<int>(local.size()), MPI_DOUBLE, MPI_SUM, 0,
                   MPI_COMM_WORLD);
        MPI_Reduce(&compute, &computeMax, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
        MPI_Reduce(&compute, &computeSum, 1, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
        if (rank == 0) {
            const double seconds = blocks.median.seconds;
            const double cells = static_cast<double>(sim.setup().nx) * sim.setup().ny;
            std::printf("# %s from step %ld: %d x %d cells, %zu grains, %ld steps per block, median of %d "
                        "(fastest %.3f s, slowest %.3f s)\n",
                        positional[0].c_str(), sim.step() - 10 - steps * repeat, sim.setup().nx,
                        sim.setup().ny, sim.demSetup().particles.size(), steps, repeat,
                        blocks.fastest.seconds, blocks.slowest.seconds);
            std::printf("RESULT ranks=%d steps=%ld seconds=%.4f steps_per_s=%.2f mlups=%.2f", ranks, steps,
                        seconds, steps / seconds, cells * steps / seconds / 1e6);
            for (std::size_t k = 0; k < groups.size(); ++k)
                std::printf(" %s_max=%.4f %s_mean=%.4f", groups[k].first, maxv[k], groups[k].first,
                            sum[k] / ranks);
            std::printf(" waiting=%.4f cells=%.0f links=%.0f moved_per_step=%.2f grains=%.0f substeps=%ld"
                        " latency=%.3g bandwidth=%.3g\n",
                        computeMax - computeSum / ranks, work[0], work[1], work[2], work[3], sim.substeps(),
                        latency, bandwidth);
            std::fflush(stdout);
        }
    } catch (const std::exception& e) {
        if (rank == 0) std::fprintf(stderr, "lbdem-bench-scaling: %s\n", e.what());
        code = 1;
    }
    MPI_Finalize();
    return code;
}
