#include "lbdem/sim/Balance.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "lbdem/core/Log.hpp"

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

Balance::Balance(const Config& config, const Comm& comm) : config_(config), comm_(comm) {}

Balance::Decision Balance::check(long step, const StageTimers& now, const Partitioner& partitioner,
                                 const BlockLayout& layout, const std::function<Work()>& work) {
    auto since = [&](std::initializer_list<Stage> stages) {
        double t = 0.0;
        for (Stage s : stages) t += now.get(s) - last_.get(s);
        return t;
    };
    const double boundaryT = since({Stage::Boundaries}), kernelT = since({Stage::Interior, Stage::Edges});
    const double linkT = since({Stage::Links, Stage::ForceReduce});
    const double mapT = since({Stage::SolidMap});
    const double demT = since({Stage::DemPairs, Stage::DemIntegrate});
    last_ = now;
    const double compute = boundaryT + kernelT + linkT + mapT + demT;
    const double mx = comm_.max(compute), sum = comm_.sum(compute);
    const double imbalance = sum > 0 ? mx / (sum / comm_.size()) : 1.0;
    // threshold 1: rebalance at every check whose partition would differ (tests)
    const bool always = config_.balance.threshold <= 1.0;
    if (!always && imbalance <= config_.balance.threshold) {
        log::info(log::cat("balance: step ", step, ": measured imbalance ", imbalance,
                           " (largest / mean compute time)"));
        return {};
    }
    // the work per unit (this rank's: zero elsewhere) and, after it, this rank's times and work
    // summed over the ranks, in one reduction
    const Work w = work();
    const std::size_t n = static_cast<std::size_t>(partitioner.units());
    std::vector<double> all(4 * n + 10, 0.0);
    std::size_t at = 0;
    for (const std::vector<double>* a : {&w.cells, &w.links, &w.moved, &w.grains}) {
        std::copy(a->begin(), a->end(), all.begin() + static_cast<std::ptrdiff_t>(at));
        at += n;
    }
    const double* cells = all.data();
    const double* links = cells + n;
    const double* moved = links + n;
    const double* grains = moved + n;
    double* totals = all.data() + 4 * n;
    // a unit that is a frame of its own costs its boundary passes and copies apart from its cells
    // (METIS blocks: small blocks are dear); a strip's boundary work goes with its cells
    const bool frames = partitioner.unitsAreFrames();
    totals[0] = frames ? kernelT : kernelT + boundaryT;
    totals[1] = linkT;
    totals[2] = mapT;
    totals[3] = demT;
    totals[4] = frames ? boundaryT : 0.0;
    for (std::size_t u = 0; u < n; ++u) {
        totals[5] += cells[u];
        totals[6] += links[u];
        totals[7] += moved[u];
        totals[8] += grains[u];
    }
    totals[9] = frames ? static_cast<double>(layout.owned(comm_.rank()).size()) : 0.0;
    comm_.sum(all);
    // unit costs (per step of the cells, links and grains; per circle mapped for the map; per frame):
    // the interval's length cancels in the weights
    auto unit = [](double t, double count) { return count > 0 ? t / count : 0.0; };
    const double tCell = unit(totals[0], totals[5]), tLink = unit(totals[1], totals[6]),
                 tMap = unit(totals[2], totals[7]), tGrain = unit(totals[3], totals[8]),
                 tFrame = unit(totals[4], totals[9]);
    std::vector<double> weights(n);
    for (std::size_t u = 0; u < n; ++u)
        weights[u] = tFrame + tCell * cells[u] + tLink * links[u] + tMap * moved[u] + tGrain * grains[u];

    const std::vector<int> owners = partitioner.ownersIn(layout);
    auto cost = [&](const std::vector<int>& o, int r) {
        double c = 0.0;
        for (std::size_t u = 0; u < n; ++u)
            if (o[u] == r) c += weights[u];
        return c;
    };
    const std::vector<double> speed = rankSpeeds(cost(owners, comm_.rank()), compute, comm_);
    auto predicted = [&](const std::vector<int>& o) {
        return predictedImbalance(speed, [&](int r) { return cost(o, r); });
    };
    const std::vector<int> better = partitioner.owners(weights, speed);
    const double before = predicted(owners), after = predicted(better);
    log::info(log::cat("balance: step ", step, ": measured imbalance ", imbalance,
                       " (largest / mean compute time), predicted ", before, " now and ", after, " on ",
                       partitioner.describe(partitioner.layout(better))));
    if (better == owners || (!always && after > 0.98 * before)) return {};
    Decision d;
    d.rebalance = true;
    d.unitWeights = std::move(weights);
    d.rankShares = speed;
    d.imbalance = imbalance;
    d.predicted = after;
    return d;
}

} // namespace lbdem
