#include "decomposition/LatticeHalo.hpp"

#include <algorithm>

namespace lbdem {

namespace {
constexpr int kTagToRight = 101; // eastward populations travelling to the right neighbour
constexpr int kTagToLeft = 102;
} // namespace

LatticeHalo::LatticeHalo(MPI_Comm comm, const StripLayout& layout, bool periodicX, int ny,
                         bool allPopulations)
    : comm_(comm), ny_(ny), all_(allPopulations) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    const int n = layout.ranks();
    if (rank > 0)
        left_ = rank - 1;
    else if (periodicX)
        left_ = n - 1;
    if (rank < n - 1)
        right_ = rank + 1;
    else if (periodicX)
        right_ = 0;
    const std::size_t len =
        all_ ? d2q9::Q * static_cast<std::size_t>(ny) : 3 * static_cast<std::size_t>(ny) + 2 * d2q9::Q;
    sendLeft_.resize(len);
    sendRight_.resize(len);
    recvLeft_.resize(len);
    recvRight_.resize(len);
    req_.fill(MPI_REQUEST_NULL);
}

std::size_t LatticeHalo::bytesPerExchange() const {
    std::size_t n = 0;
    if (left_ != MPI_PROC_NULL) n += sendLeft_.size() * sizeof(double);
    if (right_ != MPI_PROC_NULL) n += sendRight_.size() * sizeof(double);
    return n;
}

void LatticeHalo::start(const PopulationField& f) {
    const int len = static_cast<int>(sendLeft_.size());
    MPI_Irecv(recvLeft_.data(), len, MPI_DOUBLE, left_, kTagToRight, comm_, &req_[0]);
    MPI_Irecv(recvRight_.data(), len, MPI_DOUBLE, right_, kTagToLeft, comm_, &req_[1]);
    const int last = f.nx() - 1;
    if (all_) {
        for (int i = 0; i < d2q9::Q; ++i) {
            const double* east = f.dir(i) + f.index(last, 0);
            const double* west = f.dir(i) + f.index(0, 0);
            std::copy(east, east + ny_, sendRight_.begin() + i * ny_);
            std::copy(west, west + ny_, sendLeft_.begin() + i * ny_);
        }
        MPI_Isend(sendRight_.data(), len, MPI_DOUBLE, right_, kTagToRight, comm_, &req_[2]);
        MPI_Isend(sendLeft_.data(), len, MPI_DOUBLE, left_, kTagToLeft, comm_, &req_[3]);
        return;
    }
    for (int k = 0; k < 3; ++k) {
        const double* east = f.dir(d2q9::eastward[k]) + f.index(last, 0);
        const double* west = f.dir(d2q9::westward[k]) + f.index(0, 0);
        std::copy(east, east + ny_, sendRight_.begin() + k * ny_);
        std::copy(west, west + ny_, sendLeft_.begin() + k * ny_);
    }
    // full populations of the first and last rows (outlets on the bottom or top extrapolate them)
    for (int i = 0; i < d2q9::Q; ++i) {
        sendRight_[3 * ny_ + i] = f.at(i, last, 0);
        sendRight_[3 * ny_ + d2q9::Q + i] = f.at(i, last, ny_ - 1);
        sendLeft_[3 * ny_ + i] = f.at(i, 0, 0);
        sendLeft_[3 * ny_ + d2q9::Q + i] = f.at(i, 0, ny_ - 1);
    }
    MPI_Isend(sendRight_.data(), len, MPI_DOUBLE, right_, kTagToRight, comm_, &req_[2]);
    MPI_Isend(sendLeft_.data(), len, MPI_DOUBLE, left_, kTagToLeft, comm_, &req_[3]);
}

void LatticeHalo::finish(PopulationField& f) {
    MPI_Waitall(4, req_.data(), MPI_STATUSES_IGNORE);
    if (all_) {
        for (int i = 0; i < d2q9::Q; ++i) {
            if (left_ != MPI_PROC_NULL)
                std::copy(recvLeft_.begin() + i * ny_, recvLeft_.begin() + (i + 1) * ny_,
                          f.dir(i) + f.index(-1, 0));
            if (right_ != MPI_PROC_NULL)
                std::copy(recvRight_.begin() + i * ny_, recvRight_.begin() + (i + 1) * ny_,
                          f.dir(i) + f.index(f.nx(), 0));
        }
        return;
    }
    for (int k = 0; k < 3; ++k) {
        if (left_ != MPI_PROC_NULL)
            std::copy(recvLeft_.begin() + k * ny_, recvLeft_.begin() + (k + 1) * ny_,
                      f.dir(d2q9::eastward[k]) + f.index(-1, 0));
        if (right_ != MPI_PROC_NULL)
            std::copy(recvRight_.begin() + k * ny_, recvRight_.begin() + (k + 1) * ny_,
                      f.dir(d2q9::westward[k]) + f.index(f.nx(), 0));
    }
    for (int i = 0; i < d2q9::Q; ++i) {
        if (left_ != MPI_PROC_NULL) {
            f.at(i, -1, 0) = recvLeft_[3 * ny_ + i];
            f.at(i, -1, ny_ - 1) = recvLeft_[3 * ny_ + d2q9::Q + i];
        }
        if (right_ != MPI_PROC_NULL) {
            f.at(i, f.nx(), 0) = recvRight_[3 * ny_ + i];
            f.at(i, f.nx(), ny_ - 1) = recvRight_[3 * ny_ + d2q9::Q + i];
        }
    }
}

void LatticeHalo::exchangeCells(PopulationField& f, const std::vector<int>& sendLeft,
                                const std::vector<int>& sendRight, const std::vector<int>& recvLeft,
                                const std::vector<int>& recvRight) {
    auto pack = [&](const std::vector<int>& rows, int x, std::vector<double>& buf) {
        buf.clear();
        for (int y : rows)
            for (int i = 0; i < d2q9::Q; ++i) buf.push_back(f.at(i, x, y));
    };
    const bool toLeft = left_ != MPI_PROC_NULL && !sendLeft.empty(),
               toRight = right_ != MPI_PROC_NULL && !sendRight.empty();
    const bool fromLeft = left_ != MPI_PROC_NULL && !recvLeft.empty(),
               fromRight = right_ != MPI_PROC_NULL && !recvRight.empty();
    if (!toLeft && !toRight && !fromLeft && !fromRight) return;
    if (toLeft) pack(sendLeft, 0, cellSendL_);
    if (toRight) pack(sendRight, f.nx() - 1, cellSendR_);
    cellRecvL_.resize(recvLeft.size() * d2q9::Q);
    cellRecvR_.resize(recvRight.size() * d2q9::Q);
    MPI_Request q[4];
    int n = 0;
    if (fromLeft)
        MPI_Irecv(cellRecvL_.data(), static_cast<int>(cellRecvL_.size()), MPI_DOUBLE, left_, 111, comm_,
                  &q[n++]);
    if (fromRight)
        MPI_Irecv(cellRecvR_.data(), static_cast<int>(cellRecvR_.size()), MPI_DOUBLE, right_, 112, comm_,
                  &q[n++]);
    if (toRight)
        MPI_Isend(cellSendR_.data(), static_cast<int>(cellSendR_.size()), MPI_DOUBLE, right_, 111, comm_,
                  &q[n++]);
    if (toLeft)
        MPI_Isend(cellSendL_.data(), static_cast<int>(cellSendL_.size()), MPI_DOUBLE, left_, 112, comm_,
                  &q[n++]);
    MPI_Waitall(n, q, MPI_STATUSES_IGNORE);
    for (std::size_t k = 0; fromLeft && k < recvLeft.size(); ++k)
        for (int i = 0; i < d2q9::Q; ++i) f.at(i, -1, recvLeft[k]) = cellRecvL_[k * d2q9::Q + i];
    for (std::size_t k = 0; fromRight && k < recvRight.size(); ++k)
        for (int i = 0; i < d2q9::Q; ++i) f.at(i, f.nx(), recvRight[k]) = cellRecvR_[k * d2q9::Q + i];
}

} // namespace lbdem
