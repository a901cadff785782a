#include "lbdem/decomposition/Partitioner.hpp"

#include <algorithm>
#include <stdexcept>

#include "lbdem/decomposition/StripLayout.hpp"

namespace lbdem {

namespace {
// The units as one rank's blocks: BlockLayout's cuts and lookups serve the partitioner too.
BlockLayout unitGrid(std::vector<int> xs, std::vector<int> ys, std::vector<int> zs) {
    const std::vector<int> owners((xs.size() - 1) * (ys.size() - 1) * (zs.size() - 1), 0);
    return BlockLayout(std::move(xs), std::move(ys), owners, 1, false, false, std::move(zs));
}
} // namespace

Partitioner::Partitioner(std::vector<int> xs, std::vector<int> ys, int ranks, std::vector<int> zs)
    : grid_(unitGrid(std::move(xs), std::move(ys), std::move(zs))), ranks_(ranks) {}

std::vector<int> Partitioner::ownersIn(const BlockLayout& layout) const {
    std::vector<int> o(static_cast<std::size_t>(units()));
    for (int u = 0; u < units(); ++u) {
        const BlockFrame f = grid_.frame(u);
        o[static_cast<std::size_t>(u)] = layout.owner(layout.blockAt(f.x0, f.y0, f.z0));
    }
    return o;
}

namespace {

std::vector<int> cuts(int n, int block) {
    std::vector<int> c;
    for (int v = 0; v < n; v += block) c.push_back(v);
    c.push_back(n);
    return c;
}

// "[a, b, c]": a JSON list
std::string list(const std::vector<int>& v) {
    std::string s = "[";
    for (std::size_t k = 0; k < v.size(); ++k) {
        if (k) s += ", ";
        s += std::to_string(v[k]);
    }
    s += "]";
    return s;
}

// The 1-D partitioner: columns (3D: y-z planes), owned in contiguous runs (StripLayout), one
// full-height (and full-depth) frame a rank: strips in 2D, slabs across x in 3D. A strip or slab
// holds whole columns, so a periodic y or z is its own boundary rule and the halo never wraps them.
class Strips final : public Partitioner {
public:
    Strips(int nx, int ny, int ranks, bool periodicX, int minWidth, int weightedMinWidth, int nz)
        : Partitioner(cuts(nx, 1), {0, ny}, ranks, {0, nz}), nx_(nx), ny_(ny), nz_(nz), periodicX_(periodicX),
          minWidth_(minWidth), weightedMinWidth_(std::max(minWidth, weightedMinWidth)) {}

    std::string kind() const override { return "strips"; }
    std::vector<double> initialWeights(const std::vector<std::pair<double, double>>&) const override {
        return {};
    }
    std::vector<int> owners(const std::vector<double>& weights,
                            const std::vector<double>& shares) const override {
        const StripLayout l(nx_, ranks(), weights, weights.empty() ? minWidth_ : weightedMinWidth_, shares);
        std::vector<int> o(static_cast<std::size_t>(nx_));
        for (int r = 0; r < ranks(); ++r)
            for (int x = l.begin(r); x < l.end(r); ++x) o[static_cast<std::size_t>(x)] = r;
        return o;
    }
    BlockLayout layout(const std::vector<int>& owners) const override {
        std::vector<int> starts{0}, frameOwners{owners.front()};
        for (int x = 1; x < nx_; ++x)
            if (owners[static_cast<std::size_t>(x)] != owners[static_cast<std::size_t>(x) - 1]) {
                starts.push_back(x);
                frameOwners.push_back(owners[static_cast<std::size_t>(x)]);
            }
        starts.push_back(nx_);
        std::vector<int> inOrder(static_cast<std::size_t>(ranks()));
        for (int r = 0; r < ranks(); ++r) inOrder[static_cast<std::size_t>(r)] = r;
        if (frameOwners != inOrder)
            throw std::logic_error("strips: the owners are not one run of columns a rank in rank order");
        return BlockLayout(std::move(starts), {0, ny_}, frameOwners, ranks(), periodicX_, false, {0, nz_},
                           false);
    }
    bool unitsAreFrames() const override { return false; }
    std::string describe(const BlockLayout& l) const override {
        std::string s = nz_ > 1 ? "slabs" : "strips";
        for (int r = 0; r < l.ranks(); ++r) {
            s += " [";
            s += std::to_string(l.columnStart(r));
            s += ",";
            s += std::to_string(l.columnStart(r + 1));
            s += ")";
        }
        return s;
    }
    std::vector<std::pair<std::string, std::string>> record(const BlockLayout& l) const override {
        std::string s = "[";
        for (int r = 0; r < l.ranks(); ++r) {
            if (r) s += ", ";
            s += list({l.columnStart(r), l.columnStart(r + 1)});
        }
        s += "]";
        return {{"strips", s}};
    }
    int narrowestPart(const BlockLayout& l, int& rank) const override {
        int w = nx_ + 1;
        for (int r = 0; r < l.ranks(); ++r)
            if (l.columnStart(r + 1) - l.columnStart(r) < w) {
                w = l.columnStart(r + 1) - l.columnStart(r);
                rank = r;
            }
        return w;
    }

private:
    int nx_, ny_, nz_;
    bool periodicX_;
    int minWidth_, weightedMinWidth_;
};

// The graph partitioner: square blocks, each a frame, owned as METIS k-way splits the block graph.
class Metis final : public Partitioner {
public:
    Metis(int nx, int ny, int block, int ranks, bool periodicX, bool periodicY, double grainCost, int nz,
          bool periodicZ)
        : Partitioner(cuts(nx, block), cuts(ny, block), ranks, cuts(nz, block)), nx_(nx), ny_(ny), nz_(nz),
          block_(block), periodicX_(periodicX), periodicY_(periodicY), periodicZ_(periodicZ),
          grainCost_(grainCost) {
        if (units() < ranks)
            throw std::invalid_argument("blocks of " + std::to_string(block) + " cells cut the " +
                                        std::to_string(nx) + " x " + std::to_string(ny) + " lattice into " +
                                        std::to_string(units()) + " blocks, fewer than the " +
                                        std::to_string(ranks) + " ranks");
    }

    std::string kind() const override { return "metis"; }
    std::vector<double> initialWeights(const std::vector<std::pair<double, double>>& grains) const override {
        // a block's cells (one unit of cost each) and grainCost cells' worth for each grain in it
        return BlockGraph(nx_, ny_, block_, 1.0, grains, grainCost_, nz_).costs();
    }
    // METIS gives every rank an equal share: the ranks' speeds enter the balance's prediction, not
    // the partition (with them the partitions oscillated from one check to the next: docs/scaling.md)
    std::vector<int> owners(const std::vector<double>& weights, const std::vector<double>&) const override {
        if (ranks() <= 1) return std::vector<int>(static_cast<std::size_t>(units()), 0);
        if (static_cast<int>(weights.size()) != units())
            throw std::invalid_argument("METIS blocks: " + std::to_string(weights.size()) + " weights for " +
                                        std::to_string(units()) + " blocks");
        BlockGraph g(nx_, ny_, block_, 1.0, {}, 0.0, nz_);
        g.setCosts(weights);
        return g.partition(ranks());
    }
    BlockLayout layout(const std::vector<int>& owners) const override {
        return grid().withOwners(owners, ranks(), periodicX_, periodicY_, periodicZ_);
    }
    bool unitsAreFrames() const override { return true; }
    std::string describe(const BlockLayout& l) const override {
        std::string counts;
        for (int r = 0; r < l.ranks(); ++r) {
            if (r) counts += " ";
            counts += std::to_string(l.owned(r).size());
        }
        const std::string b = std::to_string(block_);
        return "METIS blocks of " + b + " x " + b + (nz_ > 1 ? " x " + b : std::string()) +
               " cells: " + std::to_string(l.blocks()) + " (" + std::to_string(l.blocksX()) + " x " +
               std::to_string(l.blocksY()) + (nz_ > 1 ? " x " + std::to_string(l.blocksZ()) : std::string()) +
               "), by rank: " + counts;
    }
    std::vector<std::pair<std::string, std::string>> record(const BlockLayout& l) const override {
        std::vector<int> per, owner;
        for (int r = 0; r < l.ranks(); ++r) per.push_back(static_cast<int>(l.owned(r).size()));
        for (int id = 0; id < l.blocks(); ++id) owner.push_back(l.owner(id));
        return {{"block", std::to_string(block_)},
                {"blocks_per_rank", list(per)},
                {"blocks_x", std::to_string(l.blocksX())},
                {"blocks_y", std::to_string(l.blocksY())},
                {"block_owners", list(owner)}}; // by block id = i * blocks_y + j
    }
    int narrowestPart(const BlockLayout&, int&) const override { return 0; }

private:
    int nx_, ny_, nz_, block_;
    bool periodicX_, periodicY_, periodicZ_;
    double grainCost_;
};

} // namespace

std::unique_ptr<Partitioner> stripPartitioner(int nx, int ny, int ranks, bool periodicX, int minWidth,
                                              int weightedMinWidth, int nz) {
    if (ranks < 1) throw std::invalid_argument("strip layout: at least one rank is needed");
    return std::make_unique<Strips>(nx, ny, ranks, periodicX, minWidth, weightedMinWidth, nz);
}

std::unique_ptr<Partitioner> metisPartitioner(int nx, int ny, int block, int ranks, bool periodicX,
                                              bool periodicY, double grainCost, int nz, bool periodicZ) {
    return std::make_unique<Metis>(nx, ny, block, ranks, periodicX, periodicY, grainCost, nz, periodicZ);
}

} // namespace lbdem
