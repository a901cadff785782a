#include "lbdem/decomposition/Comm.hpp"

#include <time.h>

#include <cstdlib>

namespace lbdem {

Comm::Comm(MPI_Comm c) : comm_(c) {
    MPI_Comm_rank(c, &rank_);
    MPI_Comm_size(c, &size_);
}

double Comm::sum(double v) const {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, comm_);
    return v;
}

long Comm::sum(long v) const {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_LONG, MPI_SUM, comm_);
    return v;
}

void Comm::sum(std::vector<double>& v) const {
    MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_SUM, comm_);
}

void Comm::sum(std::vector<int>& v) const {
    MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_INT, MPI_SUM, comm_);
}

void Comm::sum(std::uint64_t* v, int n) const {
    static_assert(sizeof(unsigned long long) == sizeof(std::uint64_t));
    MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm_);
}

double Comm::max(double v) const {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, comm_);
    return v;
}

void Comm::max(int* v, int n) const {
    MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_INT, MPI_MAX, comm_);
}

int Comm::min(int v) const {
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_MIN, comm_);
    return v;
}

void Comm::maxLoc(ValueRank* v, int n) const {
    MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE_INT, MPI_MAXLOC, comm_);
}

std::vector<double> Comm::allGather(double v) const {
    std::vector<double> all(static_cast<std::size_t>(size_));
    MPI_Allgather(&v, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, comm_);
    return all;
}

long Comm::exclusiveSum(long v) const {
    long first = 0;
    MPI_Exscan(&v, &first, 1, MPI_LONG, MPI_SUM, comm_);
    return rank_ == 0 ? 0 : first; // MPI leaves rank 0's undefined
}

void Comm::shareOutcome(int& failure, std::string& message) const {
    MPI_Bcast(&failure, 1, MPI_INT, 0, comm_);
    if (failure == 0) return;
    int n = static_cast<int>(message.size());
    MPI_Bcast(&n, 1, MPI_INT, 0, comm_);
    message.resize(static_cast<std::size_t>(n));
    MPI_Bcast(message.data(), n, MPI_CHAR, 0, comm_);
}

double Comm::nodeSum(double v, int& ranksOnNode) const {
    MPI_Comm node;
    MPI_Comm_split_type(comm_, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node);
    MPI_Comm_size(node, &ranksOnNode);
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, node);
    MPI_Comm_free(&node);
    return v;
}

MpiSession::MpiSession(int& argc, char**& argv) {
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm_dup(MPI_COMM_WORLD, &exit_);
}

MpiSession::~MpiSession() {
    MPI_Comm_free(&exit_);
    MPI_Finalize();
}

int MpiSession::agreeOnExit(int code, double seconds, bool& lowestFailing) const {
    int v[2] = {code, code != 0 ? size_ - rank_ : 0};
    MPI_Request req;
    MPI_Iallreduce(MPI_IN_PLACE, v, 2, MPI_INT, MPI_MAX, exit_, &req);
    const double t0 = MPI_Wtime();
    int done = 0;
    while (true) {
        MPI_Test(&req, &done, MPI_STATUS_IGNORE);
        if (done || MPI_Wtime() - t0 > seconds) break;
        struct timespec pause {
            0, 2000000
        };
        nanosleep(&pause, nullptr);
    }
    if (!done) return -1; // a rank did not arrive
    lowestFailing = code != 0 && size_ - v[1] == rank_;
    return v[0];
}

void MpiSession::abortJob(int code) {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);
}

} // namespace lbdem
