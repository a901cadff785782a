// The load balance's view of this rank's work (the measurement and the decision: Balance).
#include <algorithm>

#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace lbdem {

bool Simulation::checkBalance(RunStats& stats) {
    requireSettled("the balance check");
    const Balance::Decision d =
        balance_.check(counters_.step, timers_, *partitioner_, *blockLayout_, [&] { return balanceWork(); });
    if (!d.rebalance) return false;
    stats.unitWeights = d.unitWeights;
    stats.rankShares = d.rankShares;
    stats.imbalance = d.imbalance;
    stats.predictedImbalance = d.predicted;
    return true;
}

Balance::Work Simulation::balanceWork() {
    Balance::Work w;
    const std::size_t n = static_cast<std::size_t>(partitioner_->units());
    w.cells.assign(n, 0.0);
    w.links.assign(n, 0.0);
    w.moved.assign(n, 0.0);
    w.grains.assign(n, 0.0);
    // each column of each block to the unit holding it (a strip's columns are units; a METIS block
    // is one); the coupling counts its links and the circles mapped again by column
    const std::vector<int>& mine = blockLayout_->owned(rank_);
    std::vector<double> fluid, links, moved;
    for (std::size_t k = 0; k < mine.size(); ++k) {
        const BlockFrame f = blockLayout_->frame(mine[k]);
        if (!blockCouplings_.empty()) blockCouplings_[k]->columnWork(fluid, links, moved);
        for (int lx = 0; lx < f.nx; ++lx) {
            const std::size_t u = static_cast<std::size_t>(partitioner_->unitAt(f.x0 + lx, f.y0));
            if (lattice_) w.cells[u] += f.ny;
            if (blockCouplings_.empty()) continue;
            w.links[u] += links[static_cast<std::size_t>(lx)];
            w.moved[u] += moved[static_cast<std::size_t>(lx)];
        }
    }
    if (particles_) {
        const dem::ParticleStore& s = particles_->store();
        const double substeps = static_cast<double>(config_.time.substeps);
        for (int i = 0; i < s.owned(); ++i) {
            const int x = std::clamp(setup_.units().cellOf(s.x[i]), 0, setup_.nx - 1),
                      y = std::clamp(setup_.units().cellOf(s.y[i]), 0, setup_.ny - 1);
            w.grains[static_cast<std::size_t>(partitioner_->unitAt(x, y))] += substeps;
        }
    }
    return w;
}

} // namespace lbdem
