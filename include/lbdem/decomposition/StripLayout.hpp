// StripLayout: the global lattice cut into N vertical strips, contiguous column ranges chosen
// from per-column cost weights (uniform for a fluid-only scene). Pure arithmetic, no MPI: every
// rank builds the same layout from the same inputs.
#pragma once

#include <string>
#include <vector>

namespace lbdem {

class StripLayout {
public:
    /// Splits nx columns among `ranks` strips of at least `minWidth` columns each, balancing the
    /// summed weights (empty weights = uniform). Throws std::invalid_argument if it cannot.
    /// `shares` (one per rank, empty = equal) are the fractions of the total each strip should
    /// carry: a rank measured twice as fast gets twice the share.
    StripLayout(int nx, int ranks, const std::vector<double>& columnWeights = {}, int minWidth = 2,
                const std::vector<double>& shares = {});

    int ranks() const { return static_cast<int>(starts_.size()) - 1; }
    int nx() const { return starts_.back(); }
    int begin(int rank) const { return starts_[static_cast<std::size_t>(rank)]; }
    int end(int rank) const { return starts_[static_cast<std::size_t>(rank) + 1]; }
    int width(int rank) const { return end(rank) - begin(rank); }

private:
    std::vector<int> starts_; // ranks + 1 entries, starts_[0] = 0, starts_[ranks] = nx
};

} // namespace lbdem
