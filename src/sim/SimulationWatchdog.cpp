// The watchdog's probe of this rank's state (the checks and messages: Watchdog).
#include <cmath>

#include "lbdem/sim/Simulation.hpp"

namespace lbdem {

void Simulation::checkWatchdog() {
    requireSettled("the watchdog");
    ScopedStage timer(timers_, Stage::Diagnostics);
    Watchdog::Probe p;
    if (setup_.fluid) p.mach = localMaxSpeed(p.cellX, p.cellY) * std::sqrt(3.0);
    if (particles_) {
        p.badParticle = findBadParticle() >= 0;
        p.overlap = particles_->maxRelativeOverlap(&p.pair);
    }
    watchdog_.check(counters_.step, time(), p, particles_.get(), [&] { checkParticles(); });
}

} // namespace lbdem
