// The run loop's plug-ins (as LAMMPS's fixes and waLBerla's time loop): each does one thing after the
// steps it is due at: the watchdog, the series and track rows, snapshots, the signal and wall-clock
// poll, checkpoints, the load balance, the progress line. Simulation::run() is the loop over the step
// and these; runPlugins() lists them, one line each, in the order they act after a step. A plug-in
// says which steps it is due at and whether it then reads the lattice or the solid map (so that the
// step is observed: Simulation::advance(true)); a step whose end no plug-in reads may begin the next
// one. Not in the hot loop: a few calls a step.
//
// A new plug-in: a class here (or in its own file) with due(), after() and, if it reads the lattice,
// reads(); one line in runPlugins(). docs/architecture.md shows one.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "lbdem/sim/RunState.hpp"

namespace lbdem {

class Simulation;

/// What the plug-ins share at a step.
struct RunContext {
    Simulation& sim;
    RunStats& stats;
    long total = 0;                // the run's last step
    bool last = false;             // the run ends after this step (a plug-in may end it here: settling)
    bool stop = false;             // a plug-in stopped the run after this step (signal, rebalance)
    bool checkpointWanted = false; // a plug-in asks for a checkpoint at this step (the wall clock)
    double start = 0;              // wall clock at the run's start, and at its last checkpoint
    double lastCheckpoint = 0;
};

class Plugin {
public:
    explicit Plugin(long every = 0) : every_(every) {}
    virtual ~Plugin() = default;
    /// The name run.json records it under, with its interval.
    virtual std::string name() const = 0;
    /// Steps between calls (0: none by interval).
    long every() const { return every_; }
    /// Is it called after step s (c.last: the run's last)? By default at every multiple of every().
    virtual bool due(const RunContext&, long s) const { return every_ > 0 && s % every_ == 0; }
    /// Will it read the lattice or the solid map at the end of step s (asked before the step)?
    virtual bool reads(long) const { return false; }
    /// Before the first step of a run (`fresh`: not continued from a checkpoint).
    virtual void start(RunContext&, bool /*fresh*/) {}
    /// After a step it is due at.
    virtual void after(RunContext& c) = 0;

protected:
    long every_;
};

using Plugins = std::vector<std::unique_ptr<Plugin>>;

/// The plug-ins a scene's run needs, in the order they act after a step.
Plugins runPlugins(Simulation& sim);

} // namespace lbdem
