// Timed blocks for the benchmark programs: `repeat` blocks of `steps` Simulation steps, each
// between barriers; the block with the median wall time is the one reported (this shared VM's
// speed wanders by tens of percent between seconds). Collective.
#pragma once

#include <mpi.h>

#include <algorithm>
#include <vector>

#include "lbdem/sim/Simulation.hpp"

namespace lbdem::bench {

struct TimedBlock {
    double seconds = 0.0;      // rank 0's wall time, the same on every rank
    StageTimers before, after; // this rank's stage timers around the block
    double split(Stage s) const { return after.get(s) - before.get(s); }
};

struct TimedBlocks {
    TimedBlock median, fastest, slowest;
};

inline TimedBlocks timeBlocks(Simulation& sim, long steps, int repeat) {
    std::vector<TimedBlock> blocks;
    for (int rep = 0; rep < std::max(1, repeat); ++rep) {
        TimedBlock b;
        MPI_Barrier(MPI_COMM_WORLD);
        b.before = sim.timers();
        const double start = MPI_Wtime();
        for (long k = 0; k < steps; ++k) sim.advance(k + 1 == steps); // as a run between outputs
        MPI_Barrier(MPI_COMM_WORLD);
        b.seconds = MPI_Wtime() - start;
        MPI_Bcast(&b.seconds, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
        b.after = sim.timers();
        blocks.push_back(b);
    }
    std::sort(blocks.begin(), blocks.end(),
              [](const TimedBlock& u, const TimedBlock& v) { return u.seconds < v.seconds; });
    return {blocks[blocks.size() / 2], blocks.front(), blocks.back()};
}

} // namespace lbdem::bench
