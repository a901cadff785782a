// Comm: the collective operations the simulation's global decisions need, on one communicator, so
// that src/sim and src/app make no MPI call of their own (the MPI stays in decomposition/ and io/).
// Every member but rank() and size() is collective. Sums of values that one rank holds and the
// others give as zeros are exact, whatever the order of the reduction.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <string>
#include <vector>

namespace lbdem {

class Comm {
public:
    explicit Comm(MPI_Comm c);
    MPI_Comm raw() const { return comm_; }
    int rank() const { return rank_; }
    int size() const { return size_; }

    double sum(double v) const;
    long sum(long v) const;
    /// Element-wise sums (and maxima) over the ranks, in place.
    void sum(std::vector<double>& v) const;
    void sum(std::vector<int>& v) const;
    void sum(std::uint64_t* v, int n) const;
    double max(double v) const;
    void max(int* v, int n) const;
    int min(int v) const;
    /// The largest value over the ranks and the lowest rank holding it, for each of n values.
    struct ValueRank {
        double value;
        int rank;
    };
    void maxLoc(ValueRank* v, int n) const;
    /// Every rank's v, by rank.
    std::vector<double> allGather(double v) const;
    /// The sum of v over the lower ranks (0 on rank 0).
    long exclusiveSum(long v) const;
    /// Rank 0's outcome of a step only it performs (`failure` != 0 and its message), made every rank's.
    void shareOutcome(int& failure, std::string& message) const;
    /// The sum of v over the ranks of this node (shared memory), and how many they are.
    double nodeSum(double v, int& ranksOnNode) const;

private:
    MPI_Comm comm_;
    int rank_ = 0, size_ = 1;
};

/// The MPI library for the lifetime of a program: MPI_Init in the constructor, MPI_Finalize in the
/// destructor, and the end of the run agreed by every rank on a communicator of its own.
class MpiSession {
public:
    MpiSession(int& argc, char**& argv);
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;
    int rank() const { return rank_; }
    /// Every rank's exit code, agreed: the largest over the ranks when they all arrive within
    /// `seconds` (`lowestFailing`: this rank is the lowest one with an error); -1 when one does not
    /// arrive (it waits in a collective call that a failing rank will never join).
    int agreeOnExit(int code, double seconds, bool& lowestFailing) const;
    /// Ends the whole job with `code` (MPI_Abort).
    [[noreturn]] static void abortJob(int code);

private:
    int rank_ = 0, size_ = 1;
    MPI_Comm exit_ = MPI_COMM_NULL; // its own communicator: never meets the run's collectives
};

} // namespace lbdem
