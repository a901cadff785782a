// LatticeHalo: the strip-edge exchange of populations, in the five steps of a halo copy
// (post receives, pack and send, [interior work], wait, unpack). Only the three populations that
// cross an edge travel: c_x = +1 to the right neighbour's left ghost column, c_x = -1 to the left
// neighbour's right ghost column, ny values each, plus all nine populations of the first and
// last rows (for outlets on the bottom and top). Buffers and requests are made once.
// Neighbours are MPI_PROC_NULL at a physical domain edge; with periodic x the last strip's right
// neighbour is strip 0 (itself when there is one rank).
#pragma once

#include <mpi.h>

#include <array>
#include <vector>

#include "decomposition/StripLayout.hpp"
#include "lbdem/lbm/PopulationField.hpp"

namespace lbdem {

class LatticeHalo {
public:
    /// `allPopulations`: send all nine populations of the edge columns (particles need the density
    /// of ghost cells to refill the cells they uncover), not just the three that cross.
    LatticeHalo(MPI_Comm comm, const StripLayout& layout, bool periodicX, int ny,
                bool allPopulations = false);

    /// Posts the receives, packs the edge columns of `f` and sends them (non-blocking).
    void start(const PopulationField& f);
    /// Waits for the messages and writes them into the ghost columns of `f`.
    void finish(PopulationField& f);

    int left() const { return left_; }
    int right() const { return right_; }
    bool leftIsDomainEdge() const { return left_ == MPI_PROC_NULL; }
    bool rightIsDomainEdge() const { return right_ == MPI_PROC_NULL; }
    /// Sends the nine populations of the given rows of column 0 (left) and nx-1 (right) and receives
    /// those of the given rows of the ghost columns -1 and nx (blocking; both sides know the rows).
    void exchangeCells(PopulationField& f, const std::vector<int>& sendLeft,
                       const std::vector<int>& sendRight, const std::vector<int>& recvLeft,
                       const std::vector<int>& recvRight);
    /// Bytes sent per exchange by this rank.
    std::size_t bytesPerExchange() const;

private:
    MPI_Comm comm_;
    int left_ = MPI_PROC_NULL, right_ = MPI_PROC_NULL;
    int ny_;
    bool all_ = false;
    std::vector<double> cellSendL_, cellSendR_, cellRecvL_, cellRecvR_;
    std::vector<double> sendLeft_, sendRight_, recvLeft_, recvRight_;
    std::array<MPI_Request, 4> req_{};
};

} // namespace lbdem
