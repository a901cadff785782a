// The run loop's plug-ins (Plugins.hpp), in the order they act after a step.
#include "lbdem/sim/Plugins.hpp"

#include <functional>
#include <iomanip>
#include <utility>

#include "lbdem/core/Log.hpp"
#include "lbdem/core/Signals.hpp"
#include "lbdem/core/Timer.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace lbdem {

namespace {

/// dem.check_bonds_every: the bond bookkeeping across ranks (reads the particles only).
class BondCheck final : public Plugin {
public:
    using Plugin::Plugin;
    std::string name() const override { return "bond_check"; }
    void after(RunContext& c) override { c.sim.checkBonds(); }
};

/// watchdog.every_steps: the state's checks (throws UnstableRun), the initial state's too.
class WatchdogCheck final : public Plugin {
public:
    using Plugin::Plugin;
    std::string name() const override { return "watchdog"; }
    bool reads(long s) const override { return every_ > 0 && s % every_ == 0; }
    void start(RunContext& c, bool fresh) override {
        if (fresh) c.sim.checkWatchdog();
    }
    void after(RunContext& c) override { c.sim.checkWatchdog(); }
};

/// run.stop_kinetic_energy (settling): at a series step after run.stop_after, the run ends there once
/// the grains' kinetic energy is below it; the plug-ins after this one then see the last step.
class SettlingStop final : public Plugin {
public:
    SettlingStop(long every, double below, double after) : Plugin(every), below_(below), after_(after) {}
    std::string name() const override { return "settling_stop"; }
    bool due(const RunContext& c, long s) const override { return !c.last && Plugin::due(c, s); }
    void after(RunContext& c) override {
        if (c.sim.time() >= after_ && c.sim.particleDiagnostics().kinetic < below_) {
            c.last = true;
            c.stats.stoppedEarly = true;
        }
    }

private:
    double below_, after_;
};

/// An output at its interval, at the start of a fresh run and after the last step: the series.csv
/// and track.csv rows, the snapshots.
class Writes final : public Plugin {
public:
    Writes(std::string name, long every, bool readsLattice, std::function<void(Simulation&)> write)
        : Plugin(every), name_(std::move(name)), readsLattice_(readsLattice), write_(std::move(write)) {}
    std::string name() const override { return name_; }
    bool due(const RunContext& c, long s) const override { return c.last || Plugin::due(c, s); }
    bool reads(long s) const override { return readsLattice_ && every_ > 0 && s % every_ == 0; }
    void start(RunContext& c, bool fresh) override {
        if (fresh) write_(c.sim);
    }
    void after(RunContext& c) override { write_(c.sim); }

private:
    std::string name_;
    bool readsLattice_;
    std::function<void(Simulation&)> write_;
};

/// The stop signals (lbdem/core/Signals.hpp) and the wall clock's checkpoint (checkpoint.every_minutes),
/// polled together every kPoll steps, and before the first (a signal that came during the set-up), in
/// one small reduction, so that every rank stops at the same step. The poll comes one step before the
/// step that acts on it (a multiple of kPoll), so that only a step that must stop or write a checkpoint
/// is observed; the last step polls and acts at once. A signal writes a checkpoint (with an output
/// folder) and stops the run.
class StopSignals final : public Plugin {
public:
    static constexpr long kPoll = 10;
    StopSignals(bool checkpoints, double everyMinutes)
        : Plugin(kPoll), checkpoints_(checkpoints), everyMinutes_(everyMinutes) {}
    std::string name() const override { return "signals"; }
    bool due(const RunContext& c, long s) const override {
        return c.last || s % kPoll == 0 || (s + 1) % kPoll == 0;
    }
    bool reads(long s) const override { return s % kPoll == 0 && (signal_ != 0 || wallClock_); }
    void start(RunContext& c, bool) override {
        bool unused = false;
        if (c.sim.step() < c.total) act(c, poll(c, false, unused));
    }
    void after(RunContext& c) override {
        const long s = c.sim.step();
        if (c.last) {
            bool unused = false;
            poll(c, true, unused);
        } else if (s % kPoll == 0) {
            c.checkpointWanted = c.checkpointWanted || (checkpoints_ && wallClock_);
            const int signal = signal_;
            signal_ = 0;
            wallClock_ = false;
            act(c, signal);
        } else {
            signal_ = poll(c, false, wallClock_);
        }
    }

private:
    int poll(RunContext& c, bool last, bool& timeForCheckpoint) const {
        const Comm& mpi = c.sim.comm();
        int flags[2] = {signals::stopRequested(),
                        checkpoints_ && mpi.rank() == 0 && everyMinutes_ > 0 &&
                            wallSeconds() - c.lastCheckpoint >= 60.0 * everyMinutes_};
        mpi.max(flags, 2);
        timeForCheckpoint = flags[1] != 0 && !last;
        if (last && flags[0] != 0)
            log::result(log::cat("lbdem: ", signals::name(flags[0]),
                                 " received at the last step: the run is complete"));
        return last ? 0 : flags[0];
    }
    void act(RunContext& c, int signal) const {
        if (signal == 0) return;
        c.stats.stoppedBySignal = signal;
        c.stop = true;
        if (checkpoints_) c.stats.lastCheckpoint = c.sim.writeCheckpoint();
        log::result(log::cat("lbdem: ", signals::name(signal), " received: stopped at step ", c.sim.step(),
                             " (t = ", c.sim.time(), " s)",
                             checkpoints_
                                 ? log::cat(" after writing ", c.stats.lastCheckpoint.string(),
                                            "; continue with --restart ", c.stats.lastCheckpoint.string())
                                 : std::string(" (no output folder: no checkpoint)")));
    }

    bool checkpoints_;
    double everyMinutes_;
    int signal_ = 0;         // polled at the step before a multiple of kPoll
    bool wallClock_ = false; // and the wall clock's checkpoint
};

/// checkpoint.every_steps, checkpoint.at_end and the wall clock's (StopSignals asks): a checkpoint.
class CheckpointFiles final : public Plugin {
public:
    CheckpointFiles(long every, bool atEnd) : Plugin(every), atEnd_(atEnd) {}
    std::string name() const override { return "checkpoints"; }
    bool due(const RunContext& c, long s) const override {
        return c.checkpointWanted || Plugin::due(c, s) || (c.last && atEnd_);
    }
    bool reads(long s) const override { return every_ > 0 && s % every_ == 0; }
    void after(RunContext& c) override {
        c.stats.lastCheckpoint = c.sim.writeCheckpoint();
        c.lastCheckpoint = wallSeconds();
        c.checkpointWanted = false;
    }

private:
    bool atEnd_;
};

/// balance.every_steps: the load balance (Balance); a better partition ends the run at a checkpoint
/// that src/app/main.cpp continues from on it.
class LoadBalance final : public Plugin {
public:
    using Plugin::Plugin;
    std::string name() const override { return "balance"; }
    bool due(const RunContext& c, long s) const override { return !c.last && Plugin::due(c, s); }
    bool reads(long s) const override { return every_ > 0 && s % every_ == 0; }
    void after(RunContext& c) override {
        if (!c.sim.checkBalance(c.stats)) return;
        c.stats.lastCheckpoint = c.sim.writeCheckpoint();
        c.stats.rebalance = true;
        c.stop = true;
    }
};

/// Rank 0's progress line, every 5 s of wall time (the particle figures of the last series row).
class Progress final : public Plugin {
public:
    Progress(long firstStep, double start)
        : Plugin(1), firstStep_(firstStep), start_(start), lastReport_(start) {}
    std::string name() const override { return "progress"; }
    void after(RunContext& c) override {
        const double now = wallSeconds();
        if (now - lastReport_ <= 5.0 || c.sim.comm().rank() != 0) return;
        lastReport_ = now;
        const long step = c.sim.step();
        const double rate = static_cast<double>(step - firstStep_) / (now - start_);
        const Simulation::ParticleDiagnostics& d = c.sim.lastDiagnostics();
        log::info(log::cat(
            "step ", step, "/", c.total, "  t = ", c.sim.time(), " s  wall ", std::setprecision(3),
            now - start_, " s  ", rate, " steps/s  ETA ", static_cast<double>(c.total - step) / rate, " s",
            c.sim.hasParticles() ? log::cat("  eroded ", d.erodedMassFraction, "  intact bonds ",
                                            d.intactBonds, "  kinetic energy ", d.kinetic, " J/m")
                                 : std::string()));
    }

private:
    long firstStep_;
    double start_, lastReport_;
};

} // namespace

Plugins runPlugins(Simulation& sim) {
    const Config& cfg = sim.config();
    const OutputSetup& out = cfg.fluid.output;
    const bool particles = sim.hasParticles(), files = sim.hasOutputFolder(),
               ranks = sim.blocks().ranks() > 1;
    if (!files && cfg.balance.everySteps > 0 && ranks)
        log::warn("balance.every_steps is set, but the run has no output folder (output.enabled = false): a "
                  "rebalance continues from a checkpoint, so the run keeps its first partition");
    Plugins p;
    if (particles && cfg.dem.checkBondsEvery > 0)
        p.push_back(std::make_unique<BondCheck>(cfg.dem.checkBondsEvery));
    if (cfg.watchdog.everySteps > 0) p.push_back(std::make_unique<WatchdogCheck>(cfg.watchdog.everySteps));
    if (particles && cfg.dem.stopKineticEnergy >= 0)
        p.push_back(
            std::make_unique<SettlingStop>(out.seriesEvery, cfg.dem.stopKineticEnergy, cfg.dem.stopAfter));
    p.push_back(
        std::make_unique<Writes>("series", out.seriesEvery, true, [](Simulation& s) { s.writeSeriesRow(); }));
    if (out.trackEvery > 0) // the tracked grains only: no lattice read
        p.push_back(std::make_unique<Writes>("track", out.trackEvery, false,
                                             [](Simulation& s) { s.writeTrackRow(); }));
    p.push_back(std::make_unique<Writes>("snapshots", out.snapshotEvery, true,
                                         [](Simulation& s) { s.writeSnapshot(); }));
    p.push_back(std::make_unique<StopSignals>(files, cfg.checkpoint.everyMinutes));
    if (files)
        p.push_back(std::make_unique<CheckpointFiles>(cfg.checkpoint.everySteps, cfg.checkpoint.atEnd));
    if (files && ranks && cfg.balance.everySteps > 0)
        p.push_back(std::make_unique<LoadBalance>(cfg.balance.everySteps));
    p.push_back(std::make_unique<Progress>(sim.step(), wallSeconds()));
    return p;
}

} // namespace lbdem
