#include "lbdem/sim/Watchdog.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "lbdem/core/Log.hpp"
#include "lbdem/decomposition/Reduction.hpp"

namespace lbdem {

Watchdog::Watchdog(const Config& config, const Comm& comm) : config_(config), comm_(comm) {}

void Watchdog::refuseInitialOverlaps(const std::string& sceneName) const {
    const auto& g = config_.dem.particles;
    if (g.size() < 2) return;
    // linked cells of the largest diameter: each grain against its own and the next cells
    const double cell = 2.0 * config_.dem.rmax;
    double xlo = g[0].x, ylo = g[0].y;
    for (const auto& p : g) {
        xlo = std::min(xlo, p.x);
        ylo = std::min(ylo, p.y);
    }
    std::map<std::pair<long, long>, std::vector<std::size_t>> cells;
    for (std::size_t k = 0; k < g.size(); ++k)
        cells[{static_cast<long>((g[k].x - xlo) / cell), static_cast<long>((g[k].y - ylo) / cell)}].push_back(
            k);
    double worst = 0.0;
    std::size_t wi = 0, wj = 0;
    for (const auto& [key, items] : cells)
        for (long ax = key.first - 1; ax <= key.first + 1; ++ax)
            for (long ay = key.second - 1; ay <= key.second + 1; ++ay) {
                const auto it = cells.find({ax, ay});
                if (it == cells.end()) continue;
                for (std::size_t i : items)
                    for (std::size_t j : it->second) {
                        if (j <= i) continue;
                        const double d = std::hypot(g[j].x - g[i].x, g[j].y - g[i].y);
                        const double o = (g[i].r + g[j].r - d) / std::min(g[i].r, g[j].r);
                        if (o > worst) {
                            worst = o;
                            wi = i;
                            wj = j;
                        }
                    }
            }
    if (worst <= config_.watchdog.maxOverlap) return;
    throw SceneError(log::cat(sceneName, ": particles.source = \"", config_.dem.source, "\": grains ",
                              g[wi].id, " at (", g[wi].x, ", ", g[wi].y, ") m and ", g[wj].id, " at (",
                              g[wj].x, ", ", g[wj].y, ") m overlap by ", worst,
                              " of the smaller radius before the first step, above "
                              "watchdog.max_overlap = ",
                              config_.watchdog.maxOverlap,
                              " (a settled bed overlaps by a few percent; "
                              "such a spring would throw the grains apart)"));
}

std::string Watchdog::causes(bool fluid) const {
    // the scene keys that set the quantity that tripped, with their values: where no physical
    // range can be stated up front, these are the ones to look at
    std::ostringstream c;
    c << std::setprecision(6) << "; the keys that set it: ";
    if (fluid) {
        c << "fluid.tau = " << config_.fluid.tau << " (" << config_.fluid.dtFrom
          << ", fluid.viscosity = " << config_.fluid.viscosity
          << " m^2/s), the largest boundary or initial speed " << config_.fluid.maxBoundarySpeed
          << " m/s = Mach " << config_.fluid.mach
          << " (boundary.*.velocity, fluid.initial_velocity, against fluid.lattice_speed), fluid.body_force "
             "= ["
          << config_.fluid.collision.gx * config_.fluid.dx / (config_.fluid.dt * config_.fluid.dt) << ", "
          << config_.fluid.collision.gy * config_.fluid.dx / (config_.fluid.dt * config_.fluid.dt)
          << "] m/s^2, fluid.collision";
    } else {
        double vmax = 0.0, wmax = 0.0;
        for (const auto& p : config_.dem.particles) {
            vmax = std::max(vmax, std::hypot(p.vx, p.vy));
            wmax = std::max(wmax, std::abs(p.w) * p.r);
        }
        c << "contact.kn = " << config_.dem.laws.kn << " N/m (k_max " << config_.dem.kMax << " from "
          << config_.dem.kMaxFrom << "), the DEM step " << config_.dem.dt
          << " s = " << config_.dem.dt / config_.dem.dtCritical
          << " dt_crit (dem.dt, dem.dt_fraction, coupling.substeps), the fastest given grain " << vmax
          << " m/s and rim speed " << wmax
          << " m/s (particles.grain.*.velocity and omega, or particles.file), "
          << "particles.gravity = [" << config_.dem.gravity[0] << ", " << config_.dem.gravity[1] << "] m/s^2";
        if (config_.coupled)
            c << ", and the fluid's load (" << config_.fluid.maxBoundarySpeed << " m/s at the boundaries)";
    }
    return c.str();
}

void Watchdog::check(long step, double time, const Probe& probe, const dem::ParticleSystem* particles,
                     const std::function<void()>& particleError) const {
    const int rank = comm_.rank();
    Comm::ValueRank all[3] = {{0.0, rank}, {0.0, rank}, {0.0, rank}};
    if (config_.fluid.fluid)
        all[0].value = std::isfinite(probe.mach) ? probe.mach : std::numeric_limits<double>::max();
    if (particles) {
        all[1].value = probe.badParticle ? 1.0 : 0.0;
        all[2].value = std::isfinite(probe.overlap) ? probe.overlap : std::numeric_limits<double>::max();
    }
    comm_.maxLoc(all, 3);
    if (all[1].value > 0.0) particleError(); // throws, with the particle
    const UnitConverter u = config_.fluid.units();
    std::ostringstream m;
    int where = -1;
    if (all[0].value > config_.watchdog.maxMach) {
        where = all[0].rank;
        if (rank == where) {
            const int fx = probe.cellX, fy = probe.cellY;
            const double x = (fx + 0.5) * config_.fluid.dx, y = (fy + 0.5) * config_.fluid.dx;
            m << "watchdog: the fluid went unstable at step " << step << " (t = " << time << " s) on rank "
              << rank << ": ";
            if (!std::isfinite(probe.mach))
                m << "non-finite populations in cell (" << fx << ", " << fy << ")";
            else
                m << "local Mach number " << probe.mach << " (speed "
                  << u.velocityToSI(probe.mach / std::sqrt(3.0)) << " m/s) in cell (" << fx << ", " << fy
                  << ")";
            m << " at (" << x << ", " << y << ") m, above watchdog.max_mach = " << config_.watchdog.maxMach
              << causes(true);
        }
    } else if (all[2].value > config_.watchdog.maxOverlap) {
        where = all[2].rank;
        if (rank == where) {
            const dem::ParticleStore& s = particles->store();
            const dem::Pair& q = particles->pairs()[static_cast<std::size_t>(probe.pair)];
            m << "watchdog: the particles went unstable at step " << step << " (t = " << time
              << " s) on rank " << rank << ": particles " << q.lo << " at (" << s.x[q.a] << ", " << s.y[q.a]
              << ") m and " << q.hi << " at (" << s.x[q.b] << ", " << s.y[q.b] << ") m overlap by "
              << probe.overlap
              << " of the smaller radius, above watchdog.max_overlap = " << config_.watchdog.maxOverlap
              << " (contact stiffness too low for the load, or a DEM step too long)" << causes(false);
        }
    }
    if (where < 0) return;
    m << "; the last snapshot written before this step is intact";
    throw UnstableRun(broadcastText(comm_.raw(), where, m.str()));
}

void Watchdog::checkMassDrift(long step, double time, double drift, const char* what) const {
    if (!config_.watchdog.closedDomain ||
        (!(std::abs(drift) > config_.watchdog.maxMassDrift) && std::isfinite(drift)))
        return;
    std::ostringstream m;
    m << "watchdog: the fluid mass went wrong at step " << step << " (t = " << time << " s): " << what
      << " = " << drift << ", above watchdog.max_mass_drift = " << config_.watchdog.maxMassDrift
      << "; the last snapshot written before this step is intact";
    throw UnstableRun(m.str());
}

} // namespace lbdem
