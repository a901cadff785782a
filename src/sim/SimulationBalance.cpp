// Load balance of the strips. Every balance.every_steps steps the ranks compare their compute time
// since the last check (the stages that are not exchanges, waits or output). If the largest
// exceeds the mean by more than balance.threshold, the column costs are measured from the work
// actually done: per column, cells x t_cell + solid links x t_link + circles mapped again x t_map +
// grains x t_grain, the unit costs being the ranks' stage times over the work they did. If the strips these
// weights give (each rank's share in proportion to its measured speed: work per compute second) are predicted
// better by 2 %, the run writes a checkpoint and stops with RunStats::rebalance; the caller
// (src/app/main.cpp) continues it from that checkpoint on the new strips. Lattice columns and grains thus
// move between ranks through the restart path, which is bitwise exact at any layout: the results are those of
// the unbalanced run (tests/mpi/balance.py). On METIS blocks the same measurement gives each block its cost,
// METIS partitions the blocks on those costs (equal shares: the ranks' speeds enter the prediction only), and
// the run continues on the new partition the same way.
#include <algorithm>
#include <cmath>
#include <vector>

#include "lbdem/core/Log.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace lbdem {
namespace {

// each rank's speed: the work it was given (in predicted seconds) over its measured compute time;
// a faster rank gets a larger share of strips (the ranks of a shared machine need not be equally fast)
std::vector<double> rankSpeeds(double given, double compute, const Comm& comm) {
    return comm.allGather(compute > 0 && given > 0 ? given / compute : 1.0);
}

// the largest over the mean of the ranks' predicted compute times, costOf(r) / speed[r]
template <class CostOf> double predictedImbalance(const std::vector<double>& speed, CostOf costOf) {
    double worst = 0.0, all = 0.0;
    const int ranks = static_cast<int>(speed.size());
    for (int r = 0; r < ranks; ++r) {
        const double c = costOf(r) / speed[static_cast<std::size_t>(r)];
        worst = std::max(worst, c);
        all += c;
    }
    return all > 0 ? worst / (all / ranks) : 1.0;
}

} // namespace

bool Simulation::checkBalance(RunStats& stats) {
    const StageTimers now = timers_;
    auto since = [&](std::initializer_list<Stage> stages) {
        double t = 0.0;
        for (Stage s : stages) t += now.get(s) - balanceTimers_.get(s);
        return t;
    };
    const double fluidT = since({Stage::Interior, Stage::Edges, Stage::Boundaries});
    const double linkT = since({Stage::Links, Stage::ForceReduce});
    const double mapT = since({Stage::SolidMap});
    const double demT = since({Stage::DemPairs, Stage::DemIntegrate});
    balanceTimers_ = now;
    const double compute = fluidT + linkT + mapT + demT;
    const double mx = mpi_.max(compute), sum = mpi_.sum(compute);
    const double imbalance = sum > 0 ? mx / (sum / ranks_) : 1.0;
    // threshold 1: rebalance at every check whose strips would differ (tests)
    const bool always = config_.balance.threshold <= 1.0;
    if (!always && imbalance <= config_.balance.threshold) {
        log::info(log::cat("balance: step ", step_, ": measured imbalance ", imbalance,
                           " (largest / mean compute time)"));
        return false;
    }
    if (config_.decomposition.metis) { // the frames' boundary passes and copies apart: a cost per block
        const double times[5] = {since({Stage::Interior, Stage::Edges}), linkT, mapT, demT,
                                 since({Stage::Boundaries})};
        return checkBlockBalance(stats, times, compute, imbalance, always);
    }

    // the work per global column: cells (all: the kernel updates solid ones too), links, circles
    // mapped again since the last check, grains (owned, by centre)
    const int nx = setup_.nx, x0 = layout_.begin(rank_), nxl = layout_.width(rank_);
    std::vector<double> work(4 * static_cast<std::size_t>(nx) + 8, 0.0);
    double* cells = work.data();
    double* links = cells + nx;
    double* moved = links + nx;
    double* grains = moved + nx;
    if (!blockCouplings_.empty()) { // one block per rank: its strip
        std::vector<double> fc, lk, mv;
        blockCouplings_[0]->columnWork(fc, lk, mv);
        for (int lx = 0; lx < nxl; ++lx) {
            cells[x0 + lx] = setup_.ny;
            links[x0 + lx] = lk[static_cast<std::size_t>(lx)];
            moved[x0 + lx] = mv[static_cast<std::size_t>(lx)];
        }
    } else if (lattice_) {
        for (int lx = 0; lx < nxl; ++lx) cells[x0 + lx] = setup_.ny;
    }
    if (particles_) {
        const dem::ParticleStore& s = particles_->store();
        for (int i = 0; i < s.owned(); ++i)
            grains[std::clamp(setup_.units().cellOf(s.x[i]), 0, nx - 1)] +=
                static_cast<double>(config_.time.substeps);
    }
    double* totals = grains + nx; // this rank's times and work, summed over the ranks below
    totals[0] = fluidT;
    totals[1] = linkT;
    totals[2] = mapT;
    totals[3] = demT;
    for (int lx = 0; lx < nxl; ++lx) {
        totals[4] += cells[x0 + lx];
        totals[5] += links[x0 + lx];
        totals[6] += moved[x0 + lx];
    }
    if (particles_)
        for (int x = 0; x < nx; ++x) totals[7] += grains[x];
    mpi_.sum(work);
    // unit costs (per step of the links, cells and grains; per circle mapped for the map): the
    // interval's length cancels in the weights
    auto unit = [](double t, double n) { return n > 0 ? t / n : 0.0; };
    const double tCell = unit(totals[0], totals[4]), tLink = unit(totals[1], totals[5]),
                 tMap = unit(totals[2], totals[6]), tGrain = unit(totals[3], totals[7]);
    std::vector<double> weights(static_cast<std::size_t>(nx));
    for (int x = 0; x < nx; ++x)
        weights[static_cast<std::size_t>(x)] =
            tCell * cells[x] + tLink * links[x] + tMap * moved[x] + tGrain * grains[x];

    auto strip = [&](const StripLayout& l, int r) {
        double c = 0.0;
        for (int x = l.begin(r); x < l.end(r); ++x) c += weights[static_cast<std::size_t>(x)];
        return c;
    };
    const std::vector<double> speed = rankSpeeds(strip(layout_, rank_), compute, mpi_);
    auto predicted = [&](const StripLayout& l) {
        return predictedImbalance(speed, [&](int r) { return strip(l, r); });
    };
    int minWidth = 4;
    if (particles_) minWidth = std::max(minWidth, static_cast<int>(std::ceil(dem_.ghostRange / setup_.dx)));
    StripLayout better(nx, ranks_, weights, std::min(minWidth, nx / ranks_), speed);
    const double before = predicted(layout_), after = predicted(better);
    log::info(log::cat("balance: step ", step_, ": measured imbalance ", imbalance,
                       " (largest / mean compute time), "
                       "predicted ",
                       before, " now and ", after, " on strips ", better.describe()));
    if (better.starts() == layout_.starts() || (!always && after > 0.98 * before)) return false;
    stats.columnWeights = std::move(weights);
    stats.rankShares = speed;
    stats.imbalance = imbalance;
    stats.predictedImbalance = after;
    return true;
}

bool Simulation::checkBlockBalance(RunStats& stats, const double* times, double compute, double imbalance,
                                   bool always) {
    // the work per block: cells (the kernel updates solid ones too), links, circles mapped again
    // since the last check, grains (owned, by centre) x sub-steps, and the block's frame itself
    const int nb = blockLayout_->blocks();
    const std::vector<int>& mine = blockLayout_->owned(rank_);
    std::vector<double> work(4 * static_cast<std::size_t>(nb) + 10, 0.0);
    double* cells = work.data();
    double* links = cells + nb;
    double* moved = links + nb;
    double* grains = moved + nb;
    for (std::size_t k = 0; k < mine.size(); ++k) {
        const StripFrame f = blockLayout_->frame(mine[k]);
        if (setup_.fluid) cells[mine[k]] = static_cast<double>(f.nx) * f.ny;
        if (!blockCouplings_.empty()) {
            links[mine[k]] = static_cast<double>(blockCouplings_[k]->stats().links);
            moved[mine[k]] = blockCouplings_[k]->takeMovedInFrame();
        }
    }
    if (particles_) {
        const dem::ParticleStore& s = particles_->store();
        for (int i = 0; i < s.owned(); ++i) {
            const int x = std::clamp(setup_.units().cellOf(s.x[i]), 0, setup_.nx - 1),
                      y = std::clamp(setup_.units().cellOf(s.y[i]), 0, setup_.ny - 1);
            grains[blockLayout_->blockAt(x, y)] += static_cast<double>(config_.time.substeps);
        }
    }
    double* totals = grains + nb; // the ranks' times and work, summed
    for (int q = 0; q < 4; ++q) totals[q] = times[q];
    totals[8] = times[4];
    for (int id : mine) {
        totals[4] += cells[id];
        totals[5] += links[id];
        totals[6] += moved[id];
        totals[7] += grains[id];
    }
    totals[9] = static_cast<double>(mine.size());
    mpi_.sum(work);
    auto unit = [](double t, double n) { return n > 0 ? t / n : 0.0; };
    const double tCell = unit(totals[0], totals[4]), tLink = unit(totals[1], totals[5]),
                 tMap = unit(totals[2], totals[6]), tGrain = unit(totals[3], totals[7]),
                 tFrame = unit(totals[8], totals[9]);
    std::vector<double> weights(static_cast<std::size_t>(nb));
    for (int b = 0; b < nb; ++b)
        weights[static_cast<std::size_t>(b)] =
            tFrame + tCell * cells[b] + tLink * links[b] + tMap * moved[b] + tGrain * grains[b];
    auto blocks = [&](const BlockLayout& l, int r) {
        double c = 0.0;
        for (int id : l.owned(r)) c += weights[static_cast<std::size_t>(id)];
        return c;
    };
    const std::vector<double> speed = rankSpeeds(blocks(*blockLayout_, rank_), compute, mpi_);
    auto predicted = [&](const BlockLayout& l) {
        return predictedImbalance(speed, [&](int r) { return blocks(l, r); });
    };
    // the ranks' speeds enter the prediction, not the partition: METIS gives every rank an equal share
    const BlockLayout better(setup_.nx, setup_.ny, config_.decomposition.block, ranks_,
                             blockLayout_->periodicX(), blockLayout_->periodicY(), weights, {});
    const double before = predicted(*blockLayout_), after = predicted(better);
    bool same = true;
    for (int b = 0; b < nb && same; ++b) same = better.owner(b) == blockLayout_->owner(b);
    std::string counts;
    for (int r = 0; r < ranks_; ++r) counts += log::cat(r ? " " : "", better.owned(r).size());
    log::info(log::cat("balance: step ", step_, ": measured imbalance ", imbalance,
                       " (largest / mean compute time), "
                       "predicted ",
                       before, " now and ", after, " on METIS blocks by rank ", counts));
    if (same || (!always && after > 0.98 * before)) return false;
    stats.blockWeights = std::move(weights);
    stats.rankShares.clear(); // equal shares (speeds made the partitions oscillate: docs/scaling.md)
    stats.imbalance = imbalance;
    stats.predictedImbalance = after;
    return true;
}

} // namespace lbdem
