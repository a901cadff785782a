#include "lbdem/decomposition/BlockPartition.hpp"

#include <metis.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>

#include "lbdem/decomposition/StripLayout.hpp"

namespace lbdem {

namespace {
constexpr double kFaceBytes = 2.0 * 9 * 8; // per face cell, both directions: nine populations
constexpr double kCornerBytes = 2.0 * 8;   // a corner: one population each way
} // namespace

BlockGraph::BlockGraph(int nx, int ny, int block, double cellCost,
                       const std::vector<std::pair<double, double>>& points, double pointCost, int nz)
    : nx_(nx), ny_(ny), nz_(nz), block_(block), bx_((nx + block - 1) / block), by_((ny + block - 1) / block),
      bz_((nz + block - 1) / block) {
    if (nx < 1 || ny < 1 || nz < 1 || block < 1)
        throw std::invalid_argument("BlockGraph: sizes must be positive");
    if (nz > 1 && !points.empty()) throw std::invalid_argument("BlockGraph: points are 2D only");
    cost_.assign(static_cast<std::size_t>(bx_) * by_ * bz_, 0.0);
    columnCost_.assign(static_cast<std::size_t>(nx), cellCost * ny * nz);
    auto width = [&](int b, int total) { return std::min(block_, total - b * block_); };
    for (int i = 0; i < bx_; ++i)
        for (int j = 0; j < by_; ++j)
            for (int k = 0; k < bz_; ++k)
                cost_[(static_cast<std::size_t>(i) * by_ + j) * bz_ + k] =
                    cellCost * width(i, nx) * width(j, ny) * width(k, nz);
    for (const auto& [x, y] : points) {
        const int cx = std::clamp(static_cast<int>(x), 0, nx - 1),
                  cy = std::clamp(static_cast<int>(y), 0, ny - 1);
        cost_[static_cast<std::size_t>(cx / block_) * by_ + cy / block_] += pointCost;
        columnCost_[static_cast<std::size_t>(cx)] += pointCost;
    }
    // the halo bytes of a cut, both directions: in 2D all nine populations of a face cell (as the
    // coupled halo sends) and one through a corner; in 3D all nineteen of a face cell and one
    // through an edge cell (no D3Q19 velocity crosses a corner: corner blocks are no neighbours)
    const int kDk = bz_ > 1 ? 1 : 0;
    xadj_.push_back(0);
    for (int i = 0; i < bx_; ++i)
        for (int j = 0; j < by_; ++j)
            for (int k = 0; k < bz_; ++k) {
                for (int di = -1; di <= 1; ++di)
                    for (int dj = -1; dj <= 1; ++dj)
                        for (int dk = -kDk; dk <= kDk; ++dk) {
                            const int a = i + di, b = j + dj, c = k + dk;
                            const int moved = (di != 0) + (dj != 0) + (dk != 0);
                            if (moved == 0 || a < 0 || a >= bx_ || b < 0 || b >= by_ || c < 0 || c >= bz_)
                                continue;
                            double bytes = 0.0;
                            if (bz_ == 1) {
                                bytes = kCornerBytes;
                                if (di == 0)
                                    bytes = kFaceBytes * width(i, nx); // shared horizontal face
                                else if (dj == 0)
                                    bytes = kFaceBytes * width(j, ny); // shared vertical face
                            } else {
                                if (moved == 3) continue;
                                const int wi = width(i, nx), wj = width(j, ny), wk = width(k, nz);
                                if (moved == 1)
                                    bytes = 2.0 * 19 * 8 * (di ? wj * wk : dj ? wi * wk : wi * wj);
                                else
                                    bytes = 2.0 * 8 * (di == 0 ? wi : dj == 0 ? wj : wk);
                            }
                            adjncy_.push_back((a * by_ + b) * bz_ + c);
                            edgeBytes_.push_back(bytes);
                        }
                xadj_.push_back(static_cast<int>(adjncy_.size()));
            }
}

std::vector<int> BlockGraph::partition(int parts, const std::vector<double>& shares) const {
    const int n = blocks();
    std::vector<int> part(static_cast<std::size_t>(n), 0);
    if (parts <= 1) return part;
    if (parts > n) throw std::runtime_error("BlockGraph: more parts than blocks (" + std::to_string(n) + ")");
    // METIS takes 32-bit integer weights whose sums must not overflow: costs scaled to 1..1000 per
    // block, bytes as they are
    const double top = *std::max_element(cost_.begin(), cost_.end());
    std::vector<idx_t> xadj(xadj_.begin(), xadj_.end()), adjncy(adjncy_.begin(), adjncy_.end()),
        vwgt(cost_.size()), adjwgt(edgeBytes_.size()), out(static_cast<std::size_t>(n));
    for (std::size_t k = 0; k < cost_.size(); ++k)
        vwgt[k] = std::max<idx_t>(1, static_cast<idx_t>(std::lround(1000.0 * cost_[k] / top)));
    for (std::size_t k = 0; k < edgeBytes_.size(); ++k)
        adjwgt[k] = static_cast<idx_t>(std::lround(edgeBytes_[k]));
    idx_t nv = n, ncon = 1, np = parts, cut = 0;
    std::vector<real_t> tpwgts; // the parts' target fractions of the total weight
    if (static_cast<int>(shares.size()) == parts) {
        double all = 0.0;
        for (double v : shares) all += v;
        for (double v : shares) tpwgts.push_back(static_cast<real_t>(v / all));
    }
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_SEED] = 1;     // the same partition every time
    options[METIS_OPTION_UFACTOR] = 10; // 1 % imbalance allowed
    const int status =
        METIS_PartGraphKway(&nv, &ncon, xadj.data(), adjncy.data(), vwgt.data(), nullptr, adjwgt.data(), &np,
                            tpwgts.empty() ? nullptr : tpwgts.data(), nullptr, options, &cut, out.data());
    if (status != METIS_OK)
        throw std::runtime_error("METIS_PartGraphKway failed with status " + std::to_string(status));
    for (int k = 0; k < n; ++k)
        part[static_cast<std::size_t>(k)] = static_cast<int>(out[static_cast<std::size_t>(k)]);
    return part;
}

PartitionMetrics BlockGraph::metrics(const std::vector<int>& part, int parts) const {
    PartitionMetrics m;
    m.parts = parts;
    std::vector<double> load(static_cast<std::size_t>(parts), 0.0),
        halo(static_cast<std::size_t>(parts), 0.0);
    std::vector<std::set<int>> nb(static_cast<std::size_t>(parts));
    for (int v = 0; v < blocks(); ++v) {
        const int p = part[static_cast<std::size_t>(v)];
        load[static_cast<std::size_t>(p)] += cost_[static_cast<std::size_t>(v)];
        for (int e = xadj_[static_cast<std::size_t>(v)]; e < xadj_[static_cast<std::size_t>(v) + 1]; ++e) {
            const int q = part[static_cast<std::size_t>(adjncy_[static_cast<std::size_t>(e)])];
            if (q == p) continue;
            halo[static_cast<std::size_t>(p)] +=
                0.5 * edgeBytes_[static_cast<std::size_t>(e)]; // this part's sends
            nb[static_cast<std::size_t>(p)].insert(q);
        }
    }
    const double mean = std::accumulate(load.begin(), load.end(), 0.0) / parts;
    m.imbalance = *std::max_element(load.begin(), load.end()) / mean;
    m.haloBytes = std::accumulate(halo.begin(), halo.end(), 0.0);
    m.maxPartHalo = *std::max_element(halo.begin(), halo.end());
    for (const auto& s : nb) m.maxNeighbours = std::max(m.maxNeighbours, static_cast<int>(s.size()));
    return m;
}

PartitionMetrics BlockGraph::strips(int parts, int minWidth) const {
    PartitionMetrics m;
    m.parts = parts;
    const int width = std::max(1, std::min(minWidth, nx_ / parts));
    m.feasible = nx_ >= parts * minWidth;
    const double face = 0.5 * kFaceBytes * ny_; // one direction of one strip edge
    m.haloBytes = 2.0 * (parts - 1) * face;
    m.maxPartHalo = parts > 2 ? 2.0 * face : face;
    m.maxNeighbours = std::min(parts - 1, 2);
    if (parts > nx_) { // not even one column each
        m.imbalance = std::numeric_limits<double>::infinity();
        return m;
    }
    const StripLayout l(nx_, parts, columnCost_, width);
    double worst = 0.0, all = 0.0;
    for (int r = 0; r < parts; ++r) {
        double c = 0.0;
        for (int x = l.begin(r); x < l.end(r); ++x) c += columnCost_[static_cast<std::size_t>(x)];
        worst = std::max(worst, c);
        all += c;
    }
    m.imbalance = worst / (all / parts);
    return m;
}

BlockLayout::BlockLayout(std::vector<int> xs, std::vector<int> ys, const std::vector<int>& owners, int ranks,
                         bool periodicX, bool periodicY, std::vector<int> zs, bool periodicZ)
    : periodicX_(periodicX), periodicY_(periodicY), periodicZ_(periodicZ), xs_(std::move(xs)),
      ys_(std::move(ys)), zs_(std::move(zs)), owner_(owners), owned_(static_cast<std::size_t>(ranks)) {
    bx_ = static_cast<int>(xs_.size()) - 1;
    by_ = static_cast<int>(ys_.size()) - 1;
    bz_ = static_cast<int>(zs_.size()) - 1;
    nx_ = xs_.back();
    ny_ = ys_.back();
    nz_ = zs_.back();
    if (static_cast<int>(owner_.size()) != blocks())
        throw std::logic_error("BlockLayout: " + std::to_string(owner_.size()) + " owners for " +
                               std::to_string(blocks()) + " blocks");
    columnOf_.resize(static_cast<std::size_t>(nx_));
    rowOf_.resize(static_cast<std::size_t>(ny_));
    for (int i = 0; i < bx_; ++i)
        for (int x = columnStart(i); x < columnStart(i + 1); ++x) columnOf_[static_cast<std::size_t>(x)] = i;
    for (int j = 0; j < by_; ++j)
        for (int y = rowStart(j); y < rowStart(j + 1); ++y) rowOf_[static_cast<std::size_t>(y)] = j;
    layerOf_.resize(static_cast<std::size_t>(nz_));
    for (int k = 0; k < bz_; ++k)
        for (int z = layerStart(k); z < layerStart(k + 1); ++z) layerOf_[static_cast<std::size_t>(z)] = k;
    for (int id = 0; id < blocks(); ++id) owned_[static_cast<std::size_t>(owner(id))].push_back(id);
}

BlockFrame BlockLayout::frame(int id) const {
    const int k = id % bz_, i = id / bz_ / by_, j = id / bz_ % by_;
    BlockFrame f;
    f.x0 = columnStart(i);
    f.y0 = rowStart(j);
    f.nx = columnStart(i + 1) - f.x0;
    f.ny = rowStart(j + 1) - f.y0;
    f.leftIsDomainEdge = f.x0 == 0 && !periodicX_;
    f.rightIsDomainEdge = f.x0 + f.nx == nx_ && !periodicX_;
    f.haloBelow = f.y0 > 0 || periodicY_;
    f.haloAbove = f.y0 + f.ny < ny_ || periodicY_;
    f.z0 = layerStart(k);
    f.nz = layerStart(k + 1) - f.z0;
    f.haloBack = f.z0 > 0 || periodicZ_;
    f.haloFront = f.z0 + f.nz < nz_ || periodicZ_;
    return f;
}

} // namespace lbdem
