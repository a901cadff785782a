#include "lbdem/sim/Simulation.hpp"

#include "SeriesColumns.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "lbdem/core/Log.hpp"
#include "lbdem/core/Signals.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/decomposition/Reduction.hpp"
#include "lbdem/sim/Plugins.hpp"

namespace lbdem {

namespace fs = std::filesystem;

namespace {
/// Bytes of memory this process may still use: /proc/meminfo's MemAvailable, or less under a cgroup
/// limit (a batch job's). LBDEM_FAULT_MEMORY=BYTES stands in for both (tests). 0: unknown.
double availableMemoryBytes() {
    if (const char* fake = std::getenv("LBDEM_FAULT_MEMORY")) return std::strtod(fake, nullptr);
    double have = 0.0;
    {
        std::ifstream in("/proc/meminfo");
        std::string key;
        double kb = 0;
        std::string unit;
        while (in >> key >> kb >> unit)
            if (key == "MemAvailable:") have = kb * 1024.0;
    }
    auto readNumber = [](const char* path, double& v) {
        std::ifstream in(path);
        std::string t;
        if (!(in >> t) || t == "max") return false;
        try {
            v = std::stod(t);
        } catch (const std::exception&) {
            return false;
        }
        return true;
    };
    double limit = 0, used = 0;
    if (readNumber("/sys/fs/cgroup/memory.max", limit)) { // cgroup v2
        readNumber("/sys/fs/cgroup/memory.current", used);
        if (have <= 0 || limit - used < have) have = limit - used;
    } else if (readNumber("/sys/fs/cgroup/memory/memory.limit_in_bytes", limit) && limit < 1e18) { // v1
        readNumber("/sys/fs/cgroup/memory/memory.usage_in_bytes", used);
        if (have <= 0 || limit - used < have) have = limit - used;
    }
    return have;
}
} // namespace

Simulation::Simulation(MPI_Comm comm, const Scene& scene, RunOptions options)
    : comm_(comm), mpi_(comm), rank_(mpi_.rank()), ranks_(mpi_.size()), config_(readConfig(scene)),
      setup_(config_.fluid), dem_(config_.dem), watchdog_(config_, mpi_), balance_(config_, mpi_),
      options_(std::move(options)), output_(config_, mpi_, options_),
      checkpoints_(config_, mpi_, options_.outDir) {
    const bool coupled = config_.coupled;
    buildDecomposition(scene);
    checkMemory(); // before anything large is allocated
    // --check: the lattice is not allocated (the particles are, to check their overlaps)
    if (setup_.fluid && !options_.checkOnly) buildLattice();
    if (lattice_) { // for the log: what each rank sends per step
        haloBytes_ = mpi_.allGather(static_cast<double>(lattice_->halo().bytesPerExchange()));
    }
    if (dem_.enabled) {
        int narrow = 0;
        const int width = partitioner_->narrowestPart(*blockLayout_, narrow);
        if (ranks_ > 1 && width > 0 && width * setup_.dx < dem_.ghostRange)
            throw SceneError(
                scene.name() + ": strip " + std::to_string(narrow) + " is " +
                std::to_string(width * setup_.dx) + " m wide, narrower than the particle ghost range " +
                std::to_string(dem_.ghostRange) +
                (dem_.ghostRange > 2.0 * dem_.rmax + dem_.skin * (1.0 + 1e-12)
                     ? " m (2 r_max + the reach of an intact bond: bonds.gap x D_min + "
                       "bonds.strength / "
                       "k_nb + skin/2; a weaker bonds.strength or a stiffer bonds.normal_stiffness "
                       "shortens it)"
                     : " m (2 r_max + dem.skin)") +
                ": use at most " +
                std::to_string(std::max(1, static_cast<int>(setup_.length / dem_.ghostRange))) +
                " ranks for this scene");
        particles_ = std::make_unique<dem::ParticleSystem>(dem_.laws, dem_.walls, dem_.density,
                                                           dem_.reducedGravity, dem_.erosionThreshold, rank_);
        particles_->setGeometry(dem_.rmax, dem_.skin);
        exchange_ = std::make_unique<ParticleExchange>(
            comm_, ParticleDomain::blocks(*blockLayout_, setup_.dx), dem_.ghostRange, dem_.skin);
    }

    if (coupled && config_.coupling.hydraulicRatio * dem_.rmin < 0.75 * setup_.dx * (1.0 - 1e-9))
        throw SceneError(
            log::cat(scene.name(), ": the smallest grain (r_min = ", dem_.rmin,
                     " m) has a hydraulic circle of radius coupling.hydraulic_radius x r_min = ",
                     config_.coupling.hydraulicRatio * dem_.rmin,
                     " m = ", config_.coupling.hydraulicRatio * dem_.rmin / setup_.dx,
                     " domain.dx; the lattice needs at least 0.75 dx (a circle below dx / sqrt(2) covers no "
                     "cell centre at some positions and its force is noise): use domain.dx <= ",
                     config_.coupling.hydraulicRatio * dem_.rmin / 0.75, " m or larger grains"));
    if (dem_.enabled) watchdog_.refuseInitialOverlaps(scene.name());
    if (setup_.fluid && setup_.mach > setup_.machWarn)
        log::warn(log::cat("boundary Mach number ", setup_.mach,
                           " is above fluid.mach_warn = ", setup_.machWarn,
                           ": expect compressibility errors of order Ma^2 = ", setup_.mach * setup_.mach));

    // a restart: the checkpoint must be readable before anything is written; then the folder
    output_.open(options_.restart.empty() ? -1 : checkpoints_.validate(options_.restart));
}

Simulation::~Simulation() = default;

double Simulation::estimatedBytesPerRank(double* cells, double* grains) const {
    // populations twice (source and destination, 2 x 9 doubles) with the halo ring, the
    // macroscopic fields and output buffers (4 doubles), the solid map and links of a coupled scene
    // (an int and about 2 doubles a cell); the particles: each rank holds the scene's list of every
    // grain and its own share with contacts, bonds and history (about 1 kB a grain in all)
    double c = 0.0; // the cells of the largest rank's frames, with their ghost rings
    if (setup_.fluid)
        for (int r = 0; r < ranks_; ++r) {
            double cr = 0.0;
            for (int id : blockLayout_->owned(r)) {
                const BlockFrame f = blockLayout_->frame(id);
                cr += static_cast<double>(f.nx + 2) * (f.ny + 2);
            }
            c = std::max(c, cr);
        }
    const double perCell = 144.0 + 32.0 + (config_.coupled ? 20.0 : 0.0);
    const double g = dem_.enabled ? static_cast<double>(dem_.particles.size()) : 0.0;
    if (cells) *cells = c;
    if (grains) *grains = g;
    return c * perCell + g * 1024.0;
}

void Simulation::checkMemory() const {
    double cells = 0, grains = 0;
    const double need = estimatedBytesPerRank(&cells, &grains);
    // the memory of this node (the smaller of what the kernel has available and a cgroup limit,
    // e.g. a batch job's), shared by the ranks on it
    int onNode = 1;
    const double needNode = mpi_.nodeSum(need, onNode);
    const double have = availableMemoryBytes();
    const double ratio = mpi_.max(have > 0 ? needNode / have : 0.0);
    if (ratio <= 0.9) return;
    const std::string what =
        setup_.fluid
            ? log::cat("domain.dx = ", setup_.dx, " m gives ", setup_.nx, " x ", setup_.ny, " cells, ", cells,
                       " on the largest rank at about ",
                       static_cast<int>(std::lround((need - grains * 1024.0) / std::max(cells, 1.0))),
                       " bytes each")
            : std::string();
    const std::string who =
        grains > 0 ? log::cat(setup_.fluid ? ", and " : "", grains, " grains (particles) at about 1 kB each")
                   : "";
    throw SceneError(log::cat(config_.sceneName, ": ", what, who, ": about ", need / 1e9, " GB per rank, ",
                              needNode / 1e9, " GB for the ", onNode,
                              " rank(s) on this node, more than 90 % of the memory available there (",
                              have / 1e9, " GB): use a larger domain.dx, fewer grains, or more nodes"));
}

const coupling::CouplingStats* Simulation::couplingStats() const {
    if (blockCouplings_.empty()) return nullptr;
    if (blockCouplings_.size() == 1) return &blockCouplings_[0]->stats();
    if (!blockStats_) blockStats_ = std::make_unique<coupling::CouplingStats>();
    coupling::CouplingStats& t = *blockStats_; // the counters of this rank's blocks, summed
    t = coupling::CouplingStats{};
    for (const auto& c : blockCouplings_) {
        const coupling::CouplingStats& b = c->stats();
        t.links += b.links;
        t.solidCells += b.solidCells;
        t.refilled += b.refilled;
        t.covered += b.covered;
        t.remaps = b.remaps; // every block maps at every step
        t.fullRemaps = b.fullRemaps;
        t.columnsRemapped += b.columnsRemapped;
        t.discsMoved += b.discsMoved;
        t.distancesOnly += b.distancesOnly;
        t.columnFills += b.columnFills;
        t.columnFillsAhead += b.columnFillsAhead;
    }
    return &t;
}

std::string Simulation::summary() const {
    std::string s;
    if (setup_.fluid) {
        s += setup_.summary(ranks_,
                            lattice_ ? fluidBytes() : static_cast<std::size_t>(estimatedBytesPerRank()));
        if (lattice_)
            s += log::cat("  stores         ", name(lattice_->stores()), " (", lattice_->storesReason(),
                          ")\n");
    } else
        s += log::cat("  domain         ", setup_.length, " m x ", setup_.height,
                      " m, cells of dx = ", setup_.dx, " m\n  run            ", setup_.steps, " steps, ",
                      setup_.endTime, " s\n");
    if (dem_.enabled) s += dem_.summary();
    if (config_.coupled)
        s += log::cat("  coupling       hydraulic radius ", config_.coupling.hydraulicRatio, " r, ",
                      config_.time.substeps, " DEM sub-steps per lattice step (DEM dt = ", dem_.dt, " s), ",
                      config_.coupling.rings.size(), " fixed ring(s)\n");
    return s + decompositionSummary();
}

io::JsonObject Simulation::describe() {
    return output_.describe(engines(), {haloBytes_,
                                        config_.coupled ? couplingStats() : nullptr,
                                        lattice_ ? 0.0 : estimatedBytesPerRank(),
                                        {}});
}

void Simulation::initialise(const InitialState& state) {
    counters_.step = 0;
    if (particles_) initialiseParticles();
    if (!lattice_) return;
    const UnitConverter u = setup_.units();
    const double dx = setup_.dx;
    const auto u0 = setup_.initialVelocity;
    const auto cell = [&](int gx, int gy, double& rho, double& ux, double& uy) {
        double r = setup_.density, vx = u0[0], vy = u0[1];
        if (state) state((gx + 0.5) * dx, (gy + 0.5) * dx, r, vx, vy);
        rho = r / setup_.density;
        ux = u.velocityToLattice(vx);
        uy = u.velocityToLattice(vy);
    };
    lattice_->initialise(cell);
    counters_.step = 0;
    // the particles' cells are solid from the start (mass bookkeeping, output)
    for (std::size_t k = 0; k < blockCouplings_.size(); ++k) {
        PopulationField<D2Q9>& f = (*lattice_)[k].current();
        blockCouplings_[k]->remap(particles_->store(), f, counters_.neighbourBuilds);
        blockCouplings_[k]->settleSolid(f);
        blockCouplings_[k]->clearMassBookkeeping(); // the initial cover is not a change of the fluid
    }
    counters_.massInitial = totalMass();
}

void Simulation::advance(bool observed) {
    if (!setup_.fluid) {
        advanceParticles(time());
        ++counters_.step;
        return;
    }
    if (config_.coupled) {
        advanceCoupled(!observed);
        return;
    }
    lattice_->step(counters_.step, timers_);
    ++counters_.step;
}

void Simulation::requireSettled(const char* what) const {
    if (aheadPending_)
        throw std::logic_error(std::string("Simulation: ") + what +
                               " after advance(false): the lattice holds the next step's map and fills");
}

double Simulation::totalMass() {
    requireSettled("totalMass");
    if (!setup_.fluid) return 0.0;
    if (config_.coupled) { // fluid cells only, one running sum per column (as FluidLattice::columnMass)
        const std::vector<double> sums =
            blockColumnSums(comm_, *blockLayout_, 1, [&](std::size_t k, double* s, int) {
                (*lattice_)[k].continueMaskedColumnSums(s);
            });
        double m = 0.0;
        for (double v : sums) m += v;
        return setup_.units().cellMass(m);
    }
    return setup_.units().cellMass(blockColumnMass(comm_, *blockLayout_, lattice_->all()));
}

void Simulation::localFields() {
    if (!setup_.fluid) return;
    LatticeBlocks<D2Q9>::Paint2 paint;
    if (config_.coupled)
        paint = [&](std::size_t k, std::vector<double>& r, std::vector<double>& x, std::vector<double>& y) {
            blockCouplings_[k]->paintSolid(r, x, y);
        };
    lattice_->macroscopic(rho_, ux_, uy_, paint);
    const UnitConverter u = setup_.units();
    p_.resize(rho_.size());
    for (std::size_t k = 0; k < rho_.size(); ++k) {
        p_[k] = u.latticeDensityToPressure(rho_[k]);
        rho_[k] = u.densityToSI(rho_[k]);
        ux_[k] = u.velocityToSI(ux_[k]);
        uy_[k] = u.velocityToSI(uy_[k]);
    }
}

std::vector<double> Simulation::gather(const std::string& field) {
    requireSettled("gather");
    localFields();
    const std::vector<double>* src = field == "rho"  ? &rho_
                                     : field == "ux" ? &ux_
                                     : field == "uy" ? &uy_
                                                     : &p_;
    return gatherRowMajor(comm_, *blockLayout_, *src);
}

void Simulation::writeUnstableSnapshot() {
    if (!output_.enabled()) return;
    try {
        const fs::path f = writeSnapshot("_unstable");
        if (rank_ == 0)
            log::warn("the state at the trip is in " + f.string() +
                      " (marked unstable, left out of the XDMF series)");
    } catch (const std::exception& e) {
        log::error(std::string("could not write the unstable snapshot: ") + e.what());
    }
}

void Simulation::checkHealth(double ulb) {
    if (!std::isfinite(ulb) || ulb > 1.0 / std::sqrt(3.0)) {
        const int firstBad = mpi_.min(localFinite() ? ranks_ : rank_);
        std::ostringstream s;
        s << "the fluid went unstable at step " << counters_.step << " (t = " << time() << " s): ";
        if (!std::isfinite(ulb))
            s << "non-finite populations";
        else
            s << "lattice speed " << ulb << " above the lattice sound speed";
        s << watchdog_.causes(true);
        if (firstBad < ranks_) {
            s << " (first on rank " << firstBad;
            const std::vector<int>& part = blockLayout_->owned(firstBad);
            if (part.size() == 1 && blockLayout_->blocksY() == 1) { // a strip: its columns
                const BlockFrame f = blockLayout_->frame(part[0]);
                s << ", columns " << f.x0 << "-" << f.x0 + f.nx - 1;
            }
            s << ")";
        }
        s << "; the last snapshot written before this step is intact";
        throw UnstableRun(s.str());
    }
}

void Simulation::writeSeriesRow() {
    requireSettled("a series row");
    ScopedStage t(timers_, Stage::Diagnostics);
    std::vector<double> row;
    // each group's values, in the order of its names (seriesColumns): a mismatch is a bug
    auto put = [&](const auto& names, std::initializer_list<double> values) {
        if (names.size() != values.size())
            throw std::logic_error(log::cat("series.csv: ", values.size(), " values for the ", names.size(),
                                            " columns from ", names[0]));
        for (const double v : values) row.push_back(v);
    };
    put(series::kTime, {time(), static_cast<double>(counters_.step)});
    if (config_.watchdog.everySteps > 0 && counters_.step % config_.watchdog.everySteps != 0)
        checkWatchdog(); // where and what, if it trips
    if (setup_.fluid) {
        const double mass = totalMass();
        int gx = 0, gy = 0;
        const double umaxLb = globalMax(comm_, localMaxSpeed(gx, gy)); // NaN anywhere wins
        checkHealth(umaxLb);
        const double umax = setup_.units().velocityToSI(umaxLb);
        put(series::kFluid,
            {mass, (mass - counters_.massInitial) / counters_.massInitial, umax, umaxLb * std::sqrt(3.0)});
        if (!config_.coupled)
            watchdog_.checkMassDrift(counters_.step, time(),
                                     (mass - counters_.massInitial) / counters_.massInitial,
                                     "the relative mass drift");
        if (config_.coupled) {
            // mass that covered cells took away and refilled cells brought (cumulative, kg/m)
            const UnitConverter u = setup_.units();
            double covered = 0.0, refilled = 0.0;
            couplingMass(covered, refilled);
            covered = u.cellMass(covered);
            refilled = u.cellMass(refilled);
            put(series::kCoupling,
                {covered, refilled,
                 (mass + covered - refilled - counters_.massInitial) / counters_.massInitial});
            watchdog_.checkMassDrift(
                counters_.step, time(),
                (mass + covered - refilled - counters_.massInitial) / counters_.massInitial,
                "the relative mass drift with covered and refilled cells booked (mass_balance_drift)");
        }
    }
    if (particles_) {
        checkParticles();
        const ParticleDiagnostics d = particleDiagnostics();
        lastDiagnostics_ = d;
        put(series::kParticles,
            {d.kinetic, static_cast<double>(d.intactBonds), static_cast<double>(d.brokenBonds),
             static_cast<double>(d.eroded), d.erodedMassFraction, d.maxOverlap,
             static_cast<double>(counters_.neighbourBuilds)});
        if (setup_.output.trackEvery == 0) {
            const auto tracked = trackedState();
            row.insert(row.end(), tracked.begin(), tracked.end());
        }
    }
    output_.seriesRow(row);
}

void Simulation::writeTrackRow() {
    if (!particles_ || dem_.track.empty() || !output_.enabled()) return; // costs nothing then
    ScopedStage t(timers_, Stage::Diagnostics);
    std::vector<double> row{time(), static_cast<double>(counters_.step)};
    const auto tracked = trackedState(); // one small reduction
    row.insert(row.end(), tracked.begin(), tracked.end());
    output_.trackRow(row);
}

Engines Simulation::engines() {
    return {rank_,           partitioner_.get(), blockLayout_.get(), lattice_.get(), particles_.get(),
            exchange_.get(), &blockCouplings_,   &counters_};
}

fs::path Simulation::writeSnapshot(const std::string& tag) {
    if (tag != "_unstable") requireSettled("a snapshot"); // the state at a trip: as it is
    if (!output_.enabled()) return {};
    ScopedStage t(timers_, Stage::Output);
    localFields();
    return output_.snapshot(engines(), {&rho_, &ux_, &uy_, &p_}, tag);
}

void Simulation::writeRunJson(const std::string& status, const RunStats* stats, const Plugins* plugins) {
    Output::RunFacts facts{haloBytes_, config_.coupled ? couplingStats() : nullptr, 0.0, {}};
    if (plugins)
        for (const auto& p : *plugins) facts.plugins.push_back({p->name(), p->every()});
    output_.runJson(status, engines(), facts, stats);
}

fs::path Simulation::writeCheckpoint() {
    requireSettled("a checkpoint");
    ScopedStage timer(timers_, Stage::Output);
    return checkpoints_.write(engines());
}

void Simulation::restore(const fs::path& file) {
    checkpoints_.restore(file, engines());
    if (particles_) checkBonds();
    restarted_ = true;
    output_.restarted(engines(), file);
}

// The loop over the step and the plug-ins (Plugins.hpp): each step is observed (advance(true)) when
// the run ends after it or a plug-in will read its end; after it, every plug-in due acts in turn, until
// one stops the run.
RunStats Simulation::run() {
    const Plugins plugins = runPlugins(*this);
    writeRunJson("running", nullptr, &plugins);
    RunStats stats;
    stats.massInitial = counters_.massInitial;
    RunContext c{*this, stats, setup_.steps};
    c.start = c.lastCheckpoint = wallSeconds();
    const long firstStep = counters_.step;
    auto observed = [&](long s) {
        bool read = s >= c.total;
        for (const auto& p : plugins) read = read || p->reads(s);
        return read;
    };
    try {
        for (const auto& p : plugins)
            if (!c.stop) p->start(c, !restarted_);
        while (counters_.step < c.total && !c.stop && !c.last) {
            advance(observed(counters_.step + 1));
            c.last = counters_.step == c.total;
            for (const auto& p : plugins)
                if (!c.stop && p->due(c, counters_.step)) p->after(c);
        }
    } catch (const UnstableRun&) {
        writeUnstableSnapshot();
        output_.closeSeries();
        writeRunJson("unstable", nullptr, &plugins);
        throw;
    }
    finish(stats, c.start, firstStep, plugins);
    return stats;
}

void Simulation::finish(RunStats& stats, double start, long firstStep, const Plugins& plugins) {
    stats.wallSeconds = wallSeconds() - start;
    stats.steps = counters_.step - firstStep;
    stats.mlups = setup_.fluid && stats.wallSeconds > 0
                      ? static_cast<double>(setup_.nx) * setup_.ny * static_cast<double>(stats.steps) /
                            stats.wallSeconds / 1e6
                      : 0;
    stats.demSteps = stats.steps * config_.time.substeps;
    stats.particleSteps = static_cast<double>(counters_.particles) * static_cast<double>(stats.demSteps);
    stats.neighbourBuilds = counters_.neighbourBuilds;
    if (particles_) checkBonds();
    if (particles_ && !dem_.bedOutput.empty() && output_.enabled() && !stats.stoppedBySignal &&
        !stats.rebalance)
        output_.bed(engines());
    stats.massFinal = totalMass();
    stats.timers = timers_;
    output_.closeSeries();
    writeRunJson(stats.stoppedBySignal ? "interrupted"
                 : stats.rebalance     ? "rebalancing"
                                       : "completed",
                 &stats, &plugins);
}

} // namespace lbdem
