#include "lbdem/decomposition/ParticleDomain.hpp"

#include <algorithm>
#include <limits>

namespace lbdem {

namespace {
/// Gap between the intervals [a0, a1] and [b0, b1] (0 if they overlap).
double gap(double a0, double a1, double b0, double b1) {
    return std::max({b0 - a1, a0 - b1, 0.0});
}
} // namespace

ParticleDomain::ParticleDomain(std::vector<double> xEdges, std::vector<double> yEdges, std::vector<int> owner,
                               int ranks)
    : xe_(std::move(xEdges)), ye_(std::move(yEdges)), owner_(std::move(owner)),
      rows_(static_cast<int>(ye_.size()) - 1), ranks_(ranks) {}

ParticleDomain ParticleDomain::blocks(const BlockLayout& layout, double dx) {
    std::vector<double> xe, ye;
    for (int i = 0; i <= layout.blocksX(); ++i) xe.push_back(layout.columnStart(i) * dx);
    for (int j = 0; j <= layout.blocksY(); ++j) ye.push_back(layout.rowStart(j) * dx);
    std::vector<int> owner(static_cast<std::size_t>(layout.blocks()));
    for (int id = 0; id < layout.blocks(); ++id) owner[static_cast<std::size_t>(id)] = layout.owner(id);
    return ParticleDomain(std::move(xe), std::move(ye), std::move(owner), layout.ranks());
}

int ParticleDomain::slot(const std::vector<double>& e, double v) {
    // the last rectangle whose lower edge is <= v (the outer edges do not count: unbounded)
    const auto it = std::upper_bound(e.begin() + 1, e.end() - 1, v);
    return static_cast<int>(it - (e.begin() + 1));
}

double ParticleDomain::lower(const std::vector<double>& e, int i) {
    return i == 0 ? -std::numeric_limits<double>::infinity() : e[static_cast<std::size_t>(i)];
}

double ParticleDomain::upper(const std::vector<double>& e, int i) {
    return i + 2 == static_cast<int>(e.size()) ? std::numeric_limits<double>::infinity()
                                               : e[static_cast<std::size_t>(i) + 1];
}

int ParticleDomain::ownerOf(double x, double y) const {
    return owner_[static_cast<std::size_t>(slot(xe_, x)) * rows_ + slot(ye_, y)];
}

void ParticleDomain::ranksNear(double x, double y, double range, int self, std::vector<int>& out) const {
    out.clear();
    const int i0 = slot(xe_, x - range), i1 = slot(xe_, x + range);
    const int j0 = slot(ye_, y - range), j1 = slot(ye_, y + range);
    for (int i = i0; i <= i1; ++i) {
        const double gx = gap(x, x, lower(xe_, i), upper(xe_, i));
        for (int j = j0; j <= j1; ++j) {
            const int o = owner_[static_cast<std::size_t>(i) * rows_ + j];
            if (o == self || std::find(out.begin(), out.end(), o) != out.end()) continue;
            const double gy = gap(y, y, lower(ye_, j), upper(ye_, j));
            if (gx * gx + gy * gy < range * range) out.push_back(o);
        }
    }
    std::sort(out.begin(), out.end());
}

std::vector<int> ParticleDomain::peers(int rank, double range) const {
    const int cols = static_cast<int>(xe_.size()) - 1;
    std::vector<char> near(static_cast<std::size_t>(ranks_), 0);
    for (int a = 0; a < cols * rows_; ++a) {
        if (owner_[static_cast<std::size_t>(a)] != rank) continue;
        const int ai = a / rows_, aj = a % rows_;
        // only the rectangles whose edges lie within range of this one's can be closer than range
        const int i0 = slot(xe_, xe_[static_cast<std::size_t>(ai)] - range),
                  i1 = slot(xe_, xe_[static_cast<std::size_t>(ai) + 1] + range);
        const int j0 = slot(ye_, ye_[static_cast<std::size_t>(aj)] - range),
                  j1 = slot(ye_, ye_[static_cast<std::size_t>(aj) + 1] + range);
        for (int bi = i0; bi <= i1; ++bi) {
            const double gx = gap(lower(xe_, ai), upper(xe_, ai), lower(xe_, bi), upper(xe_, bi));
            for (int bj = j0; bj <= j1; ++bj) {
                const int o = owner_[static_cast<std::size_t>(bi) * rows_ + bj];
                if (o == rank || near[static_cast<std::size_t>(o)]) continue;
                const double gy = gap(lower(ye_, aj), upper(ye_, aj), lower(ye_, bj), upper(ye_, bj));
                if (gx * gx + gy * gy < range * range) near[static_cast<std::size_t>(o)] = 1;
            }
        }
    }
    std::vector<int> out;
    for (int r = 0; r < ranks_; ++r)
        if (near[static_cast<std::size_t>(r)]) out.push_back(r);
    return out;
}

} // namespace lbdem
