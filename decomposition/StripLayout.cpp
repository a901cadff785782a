#include "lbdem/decomposition/StripLayout.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace lbdem {

StripLayout::StripLayout(int nx, int ranks, const std::vector<double>& weights, int minWidth,
                         const std::vector<double>& shares) {
    if (ranks < 1) throw std::invalid_argument("strip layout: at least one rank is needed");
    if (nx < ranks * minWidth)
        throw std::invalid_argument("strip layout: " + std::to_string(nx) + " columns cannot make " +
                                    std::to_string(ranks) + " strips of at least " +
                                    std::to_string(minWidth) + " columns; use at most " +
                                    std::to_string(nx / minWidth) + " ranks");
    if (!weights.empty() && static_cast<int>(weights.size()) != nx)
        throw std::invalid_argument("strip layout: one weight per column is needed");
    if (!shares.empty() && static_cast<int>(shares.size()) != ranks)
        throw std::invalid_argument("strip layout: one share per rank is needed");
    std::vector<double> cumShare(static_cast<std::size_t>(ranks) + 1, 0.0);
    for (int r = 0; r < ranks; ++r)
        cumShare[static_cast<std::size_t>(r) + 1] =
            cumShare[static_cast<std::size_t>(r)] +
            (shares.empty() ? 1.0 : shares[static_cast<std::size_t>(r)]);
    std::vector<double> cum(static_cast<std::size_t>(nx) + 1, 0.0);
    for (int x = 0; x < nx; ++x)
        cum[static_cast<std::size_t>(x) + 1] =
            cum[static_cast<std::size_t>(x)] + (weights.empty() ? 1.0 : weights[static_cast<std::size_t>(x)]);
    const double total = cum.back();
    starts_.assign(static_cast<std::size_t>(ranks) + 1, 0);
    starts_.back() = nx;
    for (int r = 1; r < ranks; ++r) {
        const double target = total * cumShare[static_cast<std::size_t>(r)] / cumShare.back();
        // first column boundary whose cumulative weight reaches the target, then the nearer of it and its
        // left
        int b = static_cast<int>(std::lower_bound(cum.begin(), cum.end(), target) - cum.begin());
        if (b > 0 && std::abs(cum[static_cast<std::size_t>(b) - 1] - target) <=
                         std::abs(cum[static_cast<std::size_t>(b)] - target))
            --b;
        const int lo = starts_[static_cast<std::size_t>(r) - 1] + minWidth;
        const int hi = nx - (ranks - r) * minWidth;
        starts_[static_cast<std::size_t>(r)] = std::clamp(b, lo, hi);
    }
}

} // namespace lbdem
