// The load balance's view of this rank's work (the measurement and the decision: Balance).
#include <algorithm>

#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace lbdem {

bool Simulation::checkBalance(RunStats& stats) {
    requireSettled("the balance check");
    const Balance::Decision d =
        balance_.check(counters_.step, timers_, layout_, *blockLayout_, [&] { return balanceWork(); });
    if (!d.rebalance) return false;
    stats.columnWeights = d.columnWeights;
    stats.blockWeights = d.blockWeights;
    stats.rankShares = d.rankShares;
    stats.imbalance = d.imbalance;
    stats.predictedImbalance = d.predicted;
    return true;
}

Balance::Work Simulation::balanceWork() {
    Balance::Work w;
    const double substeps = static_cast<double>(config_.time.substeps);
    if (!config_.decomposition.metis) { // by global column; one block per rank: its strip
        const std::size_t nx = static_cast<std::size_t>(setup_.nx);
        w.cells.assign(nx, 0.0);
        w.links.assign(nx, 0.0);
        w.moved.assign(nx, 0.0);
        w.grains.assign(nx, 0.0);
        const int x0 = layout_.begin(rank_), nxl = layout_.width(rank_);
        if (!blockCouplings_.empty()) {
            std::vector<double> fc, lk, mv;
            blockCouplings_[0]->columnWork(fc, lk, mv);
            for (int lx = 0; lx < nxl; ++lx) {
                w.cells[static_cast<std::size_t>(x0 + lx)] = setup_.ny;
                w.links[static_cast<std::size_t>(x0 + lx)] = lk[static_cast<std::size_t>(lx)];
                w.moved[static_cast<std::size_t>(x0 + lx)] = mv[static_cast<std::size_t>(lx)];
            }
        } else if (lattice_) {
            for (int lx = 0; lx < nxl; ++lx) w.cells[static_cast<std::size_t>(x0 + lx)] = setup_.ny;
        }
        if (particles_) {
            const dem::ParticleStore& s = particles_->store();
            for (int i = 0; i < s.owned(); ++i)
                w.grains[static_cast<std::size_t>(
                    std::clamp(setup_.units().cellOf(s.x[i]), 0, setup_.nx - 1))] += substeps;
        }
        return w;
    }
    // by block id
    const std::size_t nb = static_cast<std::size_t>(blockLayout_->blocks());
    w.cells.assign(nb, 0.0);
    w.links.assign(nb, 0.0);
    w.moved.assign(nb, 0.0);
    w.grains.assign(nb, 0.0);
    const std::vector<int>& mine = blockLayout_->owned(rank_);
    for (std::size_t k = 0; k < mine.size(); ++k) {
        const std::size_t id = static_cast<std::size_t>(mine[k]);
        const StripFrame f = blockLayout_->frame(mine[k]);
        if (setup_.fluid) w.cells[id] = static_cast<double>(f.nx) * f.ny;
        if (!blockCouplings_.empty()) {
            w.links[id] = static_cast<double>(blockCouplings_[k]->stats().links);
            w.moved[id] = blockCouplings_[k]->takeMovedInFrame();
        }
    }
    if (particles_) {
        const dem::ParticleStore& s = particles_->store();
        for (int i = 0; i < s.owned(); ++i) {
            const int x = std::clamp(setup_.units().cellOf(s.x[i]), 0, setup_.nx - 1),
                      y = std::clamp(setup_.units().cellOf(s.y[i]), 0, setup_.ny - 1);
            w.grains[static_cast<std::size_t>(blockLayout_->blockAt(x, y))] += substeps;
        }
    }
    return w;
}

} // namespace lbdem
