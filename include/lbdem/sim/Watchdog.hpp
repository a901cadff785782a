// Watchdog: every watchdog.every_steps steps one small reduction over the state, so a run
// that goes wrong stops at once with where and when, instead of writing nonsense for hours.
//   fluid      non-finite populations, local Mach number above watchdog.max_mach (default 0.7: past
//              it the D2Q9 equilibrium carries compressibility errors of order Ma^2 ~ 50 %)
//   particles  non-finite or outside the domain, pair overlap above watchdog.max_overlap x the
//              smaller radius
//   mass       at the series rows, in closed domains (inlets and outlets change the mass by right):
//              relative drift of the fluid mass (with the covered and refilled mass booked in
//              coupled runs) above watchdog.max_mass_drift
// On a trip: UnstableRun (exit code 3) naming the rank, the position, the step, the quantity and
// its value; Simulation::run() then writes snapshot_STEP_unstable.h5 beside the last good snapshot.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

#include "lbdem/decomposition/Comm.hpp"
#include "lbdem/dem/ParticleSystem.hpp"
#include "lbdem/sim/Config.hpp"

namespace lbdem {

/// A run that went unstable (non-finite or out-of-range values): exit code 3.
class UnstableRun : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class Watchdog {
public:
    Watchdog(const Config& config, const Comm& comm);

    /// What this rank sees at a check: its largest lattice Mach number and the global cell (NaN:
    /// a non-finite population there), whether it owns a particle that is non-finite or outside
    /// the domain, its largest relative pair overlap and that pair's index.
    struct Probe {
        double mach = 0.0;
        int cellX = 0, cellY = 0;
        bool badParticle = false;
        double overlap = 0.0;
        int pair = -1;
    };
    /// One check, collective: throws UnstableRun naming the rank, the place, the quantity, its
    /// bound and the keys that set it. `particleError` throws the bad particle's own message.
    void check(long step, double time, const Probe& probe, const dem::ParticleSystem* particles,
               const std::function<void()>& particleError) const;
    /// At a series row of a closed domain: the relative mass drift against watchdog.max_mass_drift.
    void checkMassDrift(long step, double time, double drift, const char* what) const;
    /// "; the keys that set it: ..." for a message about the fluid or the particles.
    std::string causes(bool fluid) const;
    /// Grains (from any source) overlapping by more than watchdog.max_overlap of the smaller
    /// radius are refused before the first step (SceneError naming the source and the pair).
    void refuseInitialOverlaps(const std::string& sceneName) const;

private:
    const Config& config_;
    const Comm& comm_;
};

} // namespace lbdem
