// Wall-clock timers: a monotonic clock and named stage accumulators for the time split.
#pragma once

#include <array>
#include <chrono>
#include <string_view>

namespace lbdem {

inline double wallSeconds() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

/// Stages of a step, in the order of the step; the time split reports them in this order.
/// Fluid: boundaries, interior, halo_wait, edges. Coupling: solid_map (cells and links of the
/// particles that moved), links (refills and interpolated bounce-back fills with their momentum
/// exchange), force_reduce (partials to the owners). Particles: dem_pairs (pair kernel), dem_comm
/// (ghost forward, reactions, neighbour builds with migration, the rebuild vote), dem_integrate
/// (kicks, drift, per-particle sums, walls).
enum class Stage : int {
    Boundaries,
    Interior,
    HaloWait,
    Edges,
    SolidMap,
    Links,
    ForceReduce,
    DemPairs,
    DemComm,
    DemIntegrate,
    Diagnostics,
    Output,
    Count
};

inline constexpr std::array<std::string_view, static_cast<int>(Stage::Count)> kStageNames = {
    "boundaries",   "interior",  "halo_wait", "edges",         "solid_map",   "links",
    "force_reduce", "dem_pairs", "dem_comm",  "dem_integrate", "diagnostics", "output"};

class StageTimers {
public:
    void add(Stage s, double seconds) { t_[static_cast<int>(s)] += seconds; }
    double get(Stage s) const { return t_[static_cast<int>(s)]; }
    double total() const {
        double sum = 0;
        for (double v : t_) sum += v;
        return sum;
    }

private:
    std::array<double, static_cast<int>(Stage::Count)> t_{};
};

/// RAII: adds the elapsed time to a stage when it goes out of scope.
class ScopedStage {
public:
    ScopedStage(StageTimers& timers, Stage s) : timers_(timers), stage_(s), start_(wallSeconds()) {}
    ~ScopedStage() { timers_.add(stage_, wallSeconds() - start_); }
    ScopedStage(const ScopedStage&) = delete;
    ScopedStage& operator=(const ScopedStage&) = delete;

private:
    StageTimers& timers_;
    Stage stage_;
    double start_;
};

/// The scoped timer of a step whose stages follow one another or interleave (the link fills and the
/// kernel, column by column): to(s) charges the time since the last switch to the stage then running
/// and starts s, one clock read a switch; pause() charges it and runs none (a part that times its own
/// stages comes next); the destructor charges the last stage.
class StageClock {
public:
    StageClock(StageTimers& timers, Stage s) : timers_(timers), stage_(s), since_(wallSeconds()) {}
    ~StageClock() { to(Stage::Count); }
    StageClock(const StageClock&) = delete;
    StageClock& operator=(const StageClock&) = delete;
    void to(Stage s) {
        const double now = wallSeconds();
        if (stage_ != Stage::Count) timers_.add(stage_, now - since_);
        since_ = now;
        stage_ = s;
    }
    void pause() { to(Stage::Count); }

private:
    StageTimers& timers_;
    Stage stage_;
    double since_;
};

} // namespace lbdem
