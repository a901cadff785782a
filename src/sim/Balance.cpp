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

// The work arrays (n entries each: cells, links, circles mapped again, grains) and then `totals`
// zeros, in one buffer for one reduction.
std::vector<double> packWork(const Balance::Work& w, std::size_t n, std::size_t totals) {
    std::vector<double> v(4 * n + totals, 0.0);
    std::size_t at = 0;
    for (const std::vector<double>* a : {&w.cells, &w.links, &w.moved, &w.grains}) {
        std::copy(a->begin(), a->end(), v.begin() + static_cast<std::ptrdiff_t>(at));
        at += n;
    }
    return v;
}

} // namespace

Balance::Balance(const Config& config, const Comm& comm) : config_(config), comm_(comm) {}

Balance::Decision Balance::check(long step, const StageTimers& now, const StripLayout& stripLayout,
                                 const BlockLayout& blockLayout, const std::function<Work()>& work) {
    auto since = [&](std::initializer_list<Stage> stages) {
        double t = 0.0;
        for (Stage s : stages) t += now.get(s) - last_.get(s);
        return t;
    };
    const double fluidT = since({Stage::Interior, Stage::Edges, Stage::Boundaries});
    const double linkT = since({Stage::Links, Stage::ForceReduce});
    const double mapT = since({Stage::SolidMap});
    const double demT = since({Stage::DemPairs, Stage::DemIntegrate});
    const double boundaryT = since({Stage::Boundaries}), kernelT = since({Stage::Interior, Stage::Edges});
    last_ = now;
    const double compute = fluidT + linkT + mapT + demT;
    const double mx = comm_.max(compute), sum = comm_.sum(compute);
    const double imbalance = sum > 0 ? mx / (sum / comm_.size()) : 1.0;
    // threshold 1: rebalance at every check whose partition would differ (tests)
    const bool always = config_.balance.threshold <= 1.0;
    if (!always && imbalance <= config_.balance.threshold) {
        log::info(log::cat("balance: step ", step, ": measured imbalance ", imbalance,
                           " (largest / mean compute time)"));
        return {};
    }
    if (config_.decomposition.metis) { // the frames' boundary passes and copies apart: a cost per block
        const double times[5] = {kernelT, linkT, mapT, demT, boundaryT};
        return onBlocks(step, times, compute, imbalance, always, blockLayout, work());
    }
    const double times[4] = {fluidT, linkT, mapT, demT};
    return onStrips(step, times, compute, imbalance, always, stripLayout, work());
}

Balance::Decision Balance::onStrips(long step, const double* times, double compute, double imbalance,
                                    bool always, const StripLayout& layout, const Work& w) const {
    const int rank = comm_.rank(), ranks = comm_.size();
    const int nx = config_.fluid.nx, x0 = layout.begin(rank), nxl = layout.width(rank);
    // the work per global column, and this rank's times and work summed over the ranks, in one
    // reduction
    std::vector<double> work = packWork(w, static_cast<std::size_t>(nx), 8);
    double* cells = work.data();
    double* links = cells + nx;
    double* moved = links + nx;
    double* grains = moved + nx;
    double* totals = grains + nx;
    for (int q = 0; q < 4; ++q) totals[q] = times[q];
    for (int lx = 0; lx < nxl; ++lx) {
        totals[4] += cells[x0 + lx];
        totals[5] += links[x0 + lx];
        totals[6] += moved[x0 + lx];
    }
    if (config_.dem.enabled)
        for (int x = 0; x < nx; ++x) totals[7] += grains[x];
    comm_.sum(work);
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
    const std::vector<double> speed = rankSpeeds(strip(layout, rank), compute, comm_);
    auto predicted = [&](const StripLayout& l) {
        return predictedImbalance(speed, [&](int r) { return strip(l, r); });
    };
    int minWidth = 4;
    if (config_.dem.enabled)
        minWidth = std::max(minWidth, static_cast<int>(std::ceil(config_.dem.ghostRange / config_.fluid.dx)));
    StripLayout better(nx, ranks, weights, std::min(minWidth, nx / ranks), speed);
    const double before = predicted(layout), after = predicted(better);
    log::info(log::cat("balance: step ", step, ": measured imbalance ", imbalance,
                       " (largest / mean compute time), "
                       "predicted ",
                       before, " now and ", after, " on strips ", better.describe()));
    if (better.starts() == layout.starts() || (!always && after > 0.98 * before)) return {};
    Decision d;
    d.rebalance = true;
    d.columnWeights = std::move(weights);
    d.rankShares = speed;
    d.imbalance = imbalance;
    d.predicted = after;
    return d;
}

Balance::Decision Balance::onBlocks(long step, const double* times, double compute, double imbalance,
                                    bool always, const BlockLayout& layout, const Work& w) const {
    const int rank = comm_.rank(), ranks = comm_.size();
    const int nb = layout.blocks();
    const std::vector<int>& mine = layout.owned(rank);
    std::vector<double> work = packWork(w, static_cast<std::size_t>(nb), 10);
    double* cells = work.data();
    double* links = cells + nb;
    double* moved = links + nb;
    double* grains = moved + nb;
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
    comm_.sum(work);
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
    const std::vector<double> speed = rankSpeeds(blocks(layout, rank), compute, comm_);
    auto predicted = [&](const BlockLayout& l) {
        return predictedImbalance(speed, [&](int r) { return blocks(l, r); });
    };
    // the ranks' speeds enter the prediction, not the partition: METIS gives every rank an equal share
    const BlockLayout better(config_.fluid.nx, config_.fluid.ny, config_.decomposition.block, ranks,
                             layout.periodicX(), layout.periodicY(), weights, {});
    const double before = predicted(layout), after = predicted(better);
    bool same = true;
    for (int b = 0; b < nb && same; ++b) same = better.owner(b) == layout.owner(b);
    std::string counts;
    for (int r = 0; r < ranks; ++r) counts += log::cat(r ? " " : "", better.owned(r).size());
    log::info(log::cat("balance: step ", step, ": measured imbalance ", imbalance,
                       " (largest / mean compute time), "
                       "predicted ",
                       before, " now and ", after, " on METIS blocks by rank ", counts));
    if (same || (!always && after > 0.98 * before)) return {};
    Decision d;
    d.rebalance = true;
    d.blockWeights = std::move(weights);
    // equal shares (speeds made the partitions oscillate: docs/scaling.md): rankShares empty
    d.imbalance = imbalance;
    d.predicted = after;
    return d;
}

} // namespace lbdem
