// Balance: the load balance, on whatever the Partitioner cuts (strips, METIS blocks). Every
// balance.every_steps steps the ranks compare their compute time since the last check (the stages that
// are not exchanges, waits or output). If the largest exceeds the mean by more than balance.threshold,
// the cost of each of the partitioner's units (a strip's column, a METIS block) is measured from the work
// actually done: cells x t_cell + solid links x t_link + circles mapped again x t_map + grains x t_grain
// (+ t_frame where a unit is a frame of its own), the unit costs being the ranks' stage times over the
// work they did. If the partition the partitioner makes of these weights (strips take each rank's share
// in proportion to its measured speed; METIS equal shares, the speeds entering the prediction only) is
// predicted better by 2 %, Simulation writes a checkpoint and stops with RunStats::rebalance; the caller
// (src/app/main.cpp) continues it from that checkpoint on the new partition. Lattice cells and grains
// thus move between ranks through the restart path, which is bitwise exact on any layout: the results
// are those of the unbalanced run (tests/mpi/balance.py).
#pragma once

#include <functional>
#include <vector>

#include "lbdem/core/Timer.hpp"
#include "lbdem/decomposition/Comm.hpp"
#include "lbdem/decomposition/Partitioner.hpp"
#include "lbdem/sim/Config.hpp"

namespace lbdem {

class Balance {
public:
    Balance(const Config& config, const Comm& comm);

    /// The work this rank did since the last check, by the partitioner's unit (strips: a column;
    /// METIS: a block), zero where it is another rank's: cells (the kernel updates solid ones
    /// too), solid links, circles mapped again, grains (owned, by centre) x sub-steps.
    struct Work {
        std::vector<double> cells, links, moved, grains;
    };
    struct Decision {
        bool rebalance = false;
        std::vector<double> unitWeights, rankShares; // as RunOptions takes them
        double imbalance = 1.0, predicted = 1.0;
    };
    /// Every balance.every_steps steps (collective): the measured imbalance of the ranks' compute
    /// time since the last check (`now`: this rank's stage timers) and, above balance.threshold,
    /// the weights of a partition predicted better by 2 %. `work` is asked for only then (it
    /// resets the coupling's counters).
    Decision check(long step, const StageTimers& now, const Partitioner& partitioner,
                   const BlockLayout& layout, const std::function<Work()>& work);

private:
    const Config& config_;
    const Comm& comm_;
    StageTimers last_; // at the last check
};

} // namespace lbdem
