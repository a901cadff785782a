// Load balance of the strips. Every balance.every_steps steps the ranks compare their compute time
// since the last check (the stages that are not exchanges, waits or output). If the largest
// exceeds the mean by more than balance.threshold, the column costs are measured from the work
// actually done: per column, fluid cells x t_cell + solid links x t_link + grains x t_grain, the
// unit costs being the ranks' stage times over the work they did. If the strips these weights
// give are predicted better by 2 %, the run writes a checkpoint and stops with RunStats::rebalance; the
// caller (src/app/main.cpp) continues it from that checkpoint on the new strips. Lattice columns
// and grains thus move between ranks through the restart path, which is bitwise exact at any
// layout: the results are those of the unbalanced run (tests/mpi/balance.py).
#include <algorithm>
#include <cmath>

#include "lbdem/core/Log.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace lbdem {

void Simulation::readBalanceSetup(const Scene& scene) {
    const SceneTable b = scene["balance"];
    balanceSteps_ = b.integer("every_steps", 0, Range::closed(0, 1e12));
    balanceThreshold_ = b.number("threshold", 1.1, Range::atLeast(1.0));
}

bool Simulation::checkBalance(RunStats& stats) {
    const StageTimers now = timers_;
    auto since = [&](std::initializer_list<Stage> stages) {
        double t = 0.0;
        for (Stage s : stages) t += now.get(s) - balanceTimers_.get(s);
        return t;
    };
    const double fluidT = since({Stage::Interior, Stage::Edges, Stage::Boundaries});
    const double linkT = since({Stage::SolidMap, Stage::Links, Stage::ForceReduce});
    const double demT = since({Stage::DemPairs, Stage::DemIntegrate});
    balanceTimers_ = now;
    const double compute = fluidT + linkT + demT;
    double mx = compute, sum = compute;
    MPI_Allreduce(MPI_IN_PLACE, &mx, 1, MPI_DOUBLE, MPI_MAX, comm_);
    MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_DOUBLE, MPI_SUM, comm_);
    const double imbalance = sum > 0 ? mx / (sum / ranks_) : 1.0;
    // threshold 1: rebalance at every check whose strips would differ (tests)
    const bool always = balanceThreshold_ <= 1.0;
    if (!always && imbalance <= balanceThreshold_) return false;

    // the work per global column: fluid cells, links, grains (owned, by centre)
    const int nx = setup_.nx, x0 = layout_.begin(rank_), nxl = layout_.width(rank_);
    std::vector<double> work(3 * static_cast<std::size_t>(nx) + 6, 0.0);
    double* cells = work.data();
    double* links = cells + nx;
    double* grains = links + nx;
    if (coupling_) {
        std::vector<double> fc, lk;
        coupling_->columnWork(fc, lk);
        for (int lx = 0; lx < nxl; ++lx) {
            cells[x0 + lx] = fc[static_cast<std::size_t>(lx)];
            links[x0 + lx] = lk[static_cast<std::size_t>(lx)];
        }
    } else if (fluid_) {
        for (int lx = 0; lx < nxl; ++lx) cells[x0 + lx] = setup_.ny;
    }
    if (particles_) {
        const dem::ParticleStore& s = particles_->store();
        for (int i = 0; i < s.owned(); ++i)
            grains[std::clamp(static_cast<int>(s.x[i] / setup_.dx), 0, nx - 1)] += static_cast<double>(substeps_);
    }
    double* totals = grains + nx;  // this rank's times and work, summed over the ranks below
    totals[0] = fluidT;
    totals[1] = linkT;
    totals[2] = demT;
    for (int lx = 0; lx < nxl; ++lx) {
        totals[3] += cells[x0 + lx];
        totals[4] += links[x0 + lx];
    }
    if (particles_)
        for (int x = 0; x < nx; ++x) totals[5] += grains[x];
    MPI_Allreduce(MPI_IN_PLACE, work.data(), static_cast<int>(work.size()), MPI_DOUBLE, MPI_SUM, comm_);
    const double tCell = totals[3] > 0 ? totals[0] / totals[3] : 0.0;
    const double tLink = totals[4] > 0 ? totals[1] / totals[4] : 0.0;
    const double tGrain = totals[5] > 0 ? totals[2] / totals[5] : 0.0;
    std::vector<double> weights(static_cast<std::size_t>(nx));
    for (int x = 0; x < nx; ++x) weights[static_cast<std::size_t>(x)] = tCell * cells[x] + tLink * links[x] + tGrain * grains[x];

    auto predicted = [&](const StripLayout& l) {
        double worst = 0.0, all = 0.0;
        for (int r = 0; r < ranks_; ++r) {
            double c = 0.0;
            for (int x = l.begin(r); x < l.end(r); ++x) c += weights[static_cast<std::size_t>(x)];
            worst = std::max(worst, c);
            all += c;
        }
        return all > 0 ? worst / (all / ranks_) : 1.0;
    };
    int minWidth = 4;
    if (particles_) minWidth = std::max(minWidth, static_cast<int>(std::ceil(dem_.ghostRange / setup_.dx)));
    StripLayout better(nx, ranks_, weights, std::min(minWidth, nx / ranks_));
    const double before = predicted(layout_), after = predicted(better);
    log::info(log::cat("balance: step ", step_, ": measured imbalance ", imbalance, " (largest / mean compute time), "
                       "predicted ", before, " now and ", after, " on strips ", better.describe()));
    if (better.starts() == layout_.starts() || (!always && after > 0.98 * before)) return false;
    stats.columnWeights = std::move(weights);
    stats.imbalance = imbalance;
    stats.predictedImbalance = after;
    return true;
}

} // namespace lbdem
