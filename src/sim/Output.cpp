// Output: the files of a run (sim/Output.hpp).
#include "lbdem/sim/Output.hpp"

#include "SeriesColumns.hpp"

#include "lbdem/core/Log.hpp"
#include "lbdem/core/Version.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/decomposition/LatticeBlocks.hpp"
#include "lbdem/dem/ParticleSystem.hpp"
#include "lbdem/io/OutputFolder.hpp"

namespace lbdem {

namespace fs = std::filesystem;
using dem::Pair;

Output::Output(const Config& config, const Comm& comm, const RunOptions& options)
    : config_(config), comm_(comm), options_(options) {}

void Output::open(long restartStep) {
    if (options_.outDir.empty() || !config_.fluid.output.enabled) return;
    // a restart continues in the checkpoint's folder (no --overwrite needed), or starts a new one.
    // Rank 0 checks everything (the earlier series, the folder) before it writes anything, and
    // every rank learns the outcome, so a refusal ends all ranks alike
    std::error_code ec;
    const fs::path restartDir = options_.restart.empty()                 ? fs::path()
                                : options_.restart.parent_path().empty() ? fs::path(".")
                                                                         : options_.restart.parent_path();
    const bool continuing = restartStep >= 0 && fs::exists(options_.outDir, ec) &&
                            fs::equivalent(restartDir, options_.outDir, ec);
    const std::vector<std::string> cols = seriesColumns();
    const bool tracking = config_.fluid.output.trackEvery > 0 && !config_.dem.track.empty();
    std::vector<std::string> keptRows, keptTrackRows;
    std::string problem;
    int failure = 0; // 1 bad input, 2 output failure
    if (comm_.rank() == 0) {
        try {
            if (restartStep >= 0) {
                try {
                    keptRows = io::readSeriesRows(restartDir / "series.csv", cols, restartStep);
                    std::error_code missing;
                    if (tracking && fs::exists(restartDir / "track.csv", missing)) // output.* may change
                        keptTrackRows =
                            io::readSeriesRows(restartDir / "track.csv", trackColumns(), restartStep);
                } catch (const std::invalid_argument& e) {
                    throw std::invalid_argument(std::string("--restart: ") + e.what());
                }
            }
            if (!continuing) {
                io::FolderRequest req{
                    options_.outDir, options_.overwrite, {{"the scene file", config_.sceneName}}};
                if (!config_.dem.inputFile.empty())
                    req.inputs.emplace_back("the particle file", config_.dem.inputFile);
                if (!options_.restart.empty())
                    req.inputs.emplace_back("the restart checkpoint", options_.restart);
                const io::FolderPlan plan = io::prepareOutputFolder(req);
                if (!plan.remove.empty())
                    log::info(log::cat("--overwrite: removed the ", plan.remove.size(),
                                       " files of the earlier run in ", options_.outDir.string(),
                                       plan.kept.empty()
                                           ? std::string()
                                           : log::cat("; kept ", plan.kept.size(),
                                                      " entries lbdem did not write (", plan.kept.front(),
                                                      plan.kept.size() > 1 ? ", ..." : "", ")")));
            }
        } catch (const io::OutputError& e) {
            failure = 2;
            problem = e.what();
        } catch (const std::exception& e) {
            failure = 1;
            problem = e.what();
        }
    }
    comm_.shareOutcome(failure, problem);
    if (failure == 2) throw io::OutputError(problem);
    if (failure) throw SceneError(problem);
    snapshots_ = std::make_unique<io::SnapshotWriter>(comm_.raw(), options_.outDir);
    if (comm_.rank() == 0) {
        io::recordOutput(options_.outDir,
                         {io::kManifestName, "run.json", "run.json.tmp", "series.csv", "series.csv.part"});
        series_ = io::SeriesWriter(options_.outDir / "series.csv", cols, keptRows);
        if (tracking) {
            io::recordOutput(options_.outDir, {"track.csv", "track.csv.part"});
            track_ = io::SeriesWriter(options_.outDir / "track.csv", trackColumns(), keptTrackRows);
        }
    }
    continuing_ = continuing;
}

std::vector<std::string> Output::seriesColumns() const {
    std::vector<std::string> cols;
    auto add = [&](const auto& names) { cols.insert(cols.end(), names.begin(), names.end()); };
    add(series::kTime);
    if (config_.fluid.fluid) add(series::kFluid);
    if (config_.coupled) add(series::kCoupling);
    if (config_.dem.enabled) add(series::kParticles);
    if (config_.fluid.output.trackEvery == 0) addTracked(cols);
    return cols;
}

std::vector<std::string> Output::trackColumns() const {
    std::vector<std::string> cols(series::kTime.begin(), series::kTime.end());
    addTracked(cols);
    return cols;
}

void Output::addTracked(std::vector<std::string>& cols) const {
    for (std::int64_t id : config_.dem.track) {
        std::string p = "p";
        p.append(std::to_string(id)).push_back('_');
        for (const char* q : series::kTracked) cols.push_back(p + q);
        if (config_.fluid.fluid)
            for (const char* q : series::kTrackedFluid) cols.push_back(p + q);
    }
}

fs::path Output::snapshot(const Engines& e, const Fields& f, const std::string& tag) {
    if (!snapshots_) return {};
    std::vector<io::FieldSlab> slabs;
    for (const auto& name : config_.fluid.output.fields) {
        if (name == "rho")
            slabs.push_back({"rho", f.rho, "kg/m^3"});
        else if (name == "ux")
            slabs.push_back({"ux", f.ux, "m/s"});
        else if (name == "uy")
            slabs.push_back({"uy", f.uy, "m/s"});
        else if (name == "pressure")
            slabs.push_back({"pressure", f.pressure, "Pa (gauge)"});
    }
    io::SnapshotMeta m;
    m.time = e.counters->step * config_.fluid.dt;
    m.step = e.counters->step;
    m.dx = config_.fluid.dx;
    m.dt = config_.fluid.dt;
    m.nx = config_.fluid.nx;
    m.ny = config_.fluid.ny;
    m.boxes = e.fieldBoxes();
    return snapshots_->write(m, slabs, particleTables(e), tag);
}

void Output::restarted(const Engines& e, const fs::path& file) {
    restartedFrom_ = file;
    restartStep_ = e.counters->step;
    if (!snapshots_ || !continuing_) return;
    // the snapshots already in the folder up to this step stay in the XDMF series
    io::SnapshotMeta m;
    m.nx = config_.fluid.nx;
    m.ny = config_.fluid.ny;
    m.dx = config_.fluid.dx;
    std::vector<io::FieldSlab> fields;
    for (const auto& name : config_.fluid.output.fields) fields.push_back({name, nullptr, ""});
    snapshots_->adopt(e.counters->step, config_.fluid.dt, m, fields, particleTables(e));
}

void Output::seriesRow(const std::vector<double>& row) {
    series_.row(row);
}

void Output::trackRow(const std::vector<double>& row) {
    track_.row(row);
}

void Output::closeSeries() {
    series_.close();
    track_.close();
}

io::JsonObject Output::describe(const Engines& e, const RunFacts& facts) const {
    io::JsonObject j;
    j.add("scene", config_.resolvedScene);
    j.addNumber("ranks", comm_.size());
    j.addString("decomposition", e.partitioner->kind());
    for (const auto& [key, value] : e.partitioner->record(*e.blocks)) j.add(key, value);
    double halo = 0.0;
    for (double b : facts.haloBytes) halo += b;
    if (!options_.checkOnly) j.addNumber("halo_bytes_per_step", halo); // (--check: no lattice, no halo)
    io::JsonObject d;
    const UnitConverter u = config_.fluid.units();
    d.addNumber("nx", config_.fluid.nx)
        .addNumber("ny", config_.fluid.ny)
        .addNumber("dx", config_.fluid.dx)
        .addNumber("dt", config_.fluid.dt);
    d.addNumber("tau", config_.fluid.tau).addNumber("nu_lattice", config_.fluid.nuLattice);
    d.addNumber("lattice_speed", u.latticeSpeed())
        .addNumber("max_boundary_speed", config_.fluid.maxBoundarySpeed);
    d.addNumber("u_lattice", u.velocityToLattice(config_.fluid.maxBoundarySpeed))
        .addNumber("mach", config_.fluid.mach);
    d.addNumber("steps", static_cast<double>(config_.fluid.steps))
        .addNumber("end_time", config_.fluid.endTime);
    d.addString("collision", lbdem::describe(config_.fluid.collision));
    d.addNumber("length", config_.fluid.length).addNumber("height", config_.fluid.height);
    d.addNumber("snapshot_every_steps", static_cast<double>(config_.fluid.output.snapshotEvery))
        .addNumber("series_every_steps", static_cast<double>(config_.fluid.output.seriesEvery))
        .addNumber("track_every_steps", static_cast<double>(config_.fluid.output.trackEvery));
    if (e.lattice) {
        d.addNumber("memory_per_rank_bytes", static_cast<double>(e.lattice->bytes()));
        d.addString("stores", name(e.lattice->stores()))
            .addString("stores_reason", e.lattice->storesReason());
        if (e.lattice->storesTrial()[0] > 0)
            d.addNumber("stores_trial_cache_seconds", e.lattice->storesTrial()[0])
                .addNumber("stores_trial_stream_seconds", e.lattice->storesTrial()[1]);
    } else if (config_.fluid.fluid) {
        d.addNumber("memory_per_rank_bytes", facts.estimatedBytesPerRank);
    }
    if (e.particles) {
        if (options_.checkOnly) // the bonds are formed when the run starts
            d.addNumber("particles", static_cast<double>(config_.dem.particles.size()));
        else
            d.addNumber("particles", static_cast<double>(e.counters->particles))
                .addNumber("bonds", static_cast<double>(e.counters->bonds));
        d.addNumber("dem_dt", config_.dem.dt)
            .addNumber("dem_dt_critical", config_.dem.dtCritical)
            .addNumber("dem_dt_limit", config_.dem.dtLimit);
        d.addNumber("skin", config_.dem.skin).addNumber("ghost_range", config_.dem.ghostRange);
        d.addNumber("reduced_gravity_y", config_.dem.reducedGravity[1])
            .addNumber("reduced_gravity_x", config_.dem.reducedGravity[0]);
        d.addNumber("r_min", config_.dem.rmin).addNumber("r_max", config_.dem.rmax);
        d.addNumber("m_min", config_.dem.mMin)
            .addNumber("k_max", config_.dem.kMax)
            .addString("k_max_from", config_.dem.kMaxFrom);
        if (config_.coupled)
            d.addNumber("coupling_substeps", static_cast<double>(config_.time.substeps))
                .addNumber("hydraulic_radius", config_.coupling.hydraulicRatio)
                .addNumber("remap_tolerance", config_.coupling.remapTolerance);
        if (config_.coupled && facts.coupling) {
            const auto& c = *facts.coupling; // this rank's, at the end of the run
            d.addNumber("rank0_remaps", static_cast<double>(c.remaps))
                .addNumber("rank0_full_remaps", static_cast<double>(c.fullRemaps));
            d.addNumber("rank0_columns_remapped", static_cast<double>(c.columnsRemapped))
                .addNumber("rank0_discs_moved", static_cast<double>(c.discsMoved))
                .addNumber("rank0_discs_moved_same_cells", static_cast<double>(c.distancesOnly));
            d.addNumber("rank0_links", static_cast<double>(c.links))
                .addNumber("rank0_solid_cells", static_cast<double>(c.solidCells));
            d.addNumber("rank0_cells_refilled", static_cast<double>(c.refilled))
                .addNumber("rank0_cells_covered", static_cast<double>(c.covered));
            d.addNumber("rank0_column_fills", static_cast<double>(c.columnFills))
                .addNumber("rank0_column_fills_ahead", static_cast<double>(c.columnFillsAhead));
        }
    }
    j.add("derived", d.str(2));
    return j;
}

void Output::runJson(const std::string& status, const Engines& e, const RunFacts& facts,
                     const RunStats* stats) {
    if (comm_.rank() != 0 || options_.outDir.empty() || !config_.fluid.output.enabled) return;
    io::JsonObject j;
    j.addString("program", "lbdem");
    j.addString("version", kVersion).addString("git_commit", kGitCommit);
    j.addString("manifest", io::kManifestName); // the files lbdem wrote here (--overwrite removes those only)
    j.addString("status", status);
    if (restartStep_ >= 0)
        j.addString("restarted_from", restartedFrom_.string())
            .addNumber("restarted_at_step", static_cast<double>(restartStep_));
    if (options_.rebalances > 0) j.addNumber("rebalances", options_.rebalances);
    j.addString("scene_file", config_.sceneName);
    std::string cmd = "[";
    for (std::size_t i = 0; i < options_.commandLine.size(); ++i)
        cmd += (i ? ", " : "") + io::jsonQuote(options_.commandLine[i]);
    j.add("command_line", cmd + "]");
    j.add(describe(e, facts));
    io::JsonObject loop; // the run loop's plug-ins in the order they act, each with its interval in steps
    for (const auto& [name, every] : facts.plugins) loop.addNumber(name, static_cast<double>(every));
    j.add("run_loop", loop.str(2));
    if (stats) {
        j.addNumber("steps_done", static_cast<double>(stats->steps));
        j.addNumber("last_step", static_cast<double>(e.counters->step));
        if (!stats->lastCheckpoint.empty()) j.addString("last_checkpoint", stats->lastCheckpoint.string());
        j.addNumber("wall_seconds", stats->wallSeconds);
        j.addNumber("mlups", stats->mlups);
        if (e.particles) {
            j.addNumber("particle_steps_per_second",
                        stats->wallSeconds > 0 ? stats->particleSteps / stats->wallSeconds : 0);
            j.addNumber("neighbour_builds", static_cast<double>(stats->neighbourBuilds));
            j.addString("stopped_by", stats->stoppedEarly ? "run.stop_kinetic_energy" : "run end");
        }
        j.addNumber("mass_initial", stats->massInitial);
        j.addNumber("mass_final", stats->massFinal);
        io::JsonObject t;
        for (int s = 0; s < static_cast<int>(Stage::Count); ++s)
            t.addNumber(std::string(kStageNames[static_cast<std::size_t>(s)]),
                        stats->timers.get(static_cast<Stage>(s)));
        j.add("time_split_rank0_seconds", t.str(2));
    }
    io::writeFileAtomically(options_.outDir / "run.json", j.str() + "\n");
}

std::vector<io::TableSlab> Output::particleTables(const Engines& e) {
    std::vector<io::TableSlab> out;
    if (!e.particles) return out;
    const dem::ParticleStore& s = e.particles->store();
    const int n = s.owned();
    pId_.assign(s.id.begin(), s.id.begin() + n);
    auto take = [n](const std::vector<double>& src, std::vector<double>& dst) {
        dst.assign(src.begin(), src.begin() + n);
    };
    take(s.x, pX_);
    take(s.y, pY_);
    take(s.r, pR_);
    take(s.vx, pVx_);
    take(s.vy, pVy_);
    take(s.w, pW_);
    take(s.fx, pFx_);
    take(s.fy, pFy_);
    take(s.t, pT_);
    if (config_.coupled) {
        take(s.hx, pHx_);
        take(s.hy, pHy_);
    }
    pEroded_.resize(static_cast<std::size_t>(n));
    pRank_.assign(static_cast<std::size_t>(n), comm_.rank());
    pKind_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        pEroded_[static_cast<std::size_t>(i)] = s.eroded[i];
        pKind_[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(s.motion[i]);
    }
    io::TableSlab pt{"particles", e.counters->particles, &pId_, {}};
    pt.columns = {{"id", nullptr, &pId_, "", 1},
                  {"x", &pX_, nullptr, "m", 1},
                  {"y", &pY_, nullptr, "m", 1},
                  {"r", &pR_, nullptr, "m", 1},
                  {"vx", &pVx_, nullptr, "m/s", 1},
                  {"vy", &pVy_, nullptr, "m/s", 1},
                  {"omega", &pW_, nullptr, "rad/s", 1},
                  {"fx", &pFx_, nullptr, "N/m", 1},
                  {"fy", &pFy_, nullptr, "N/m", 1},
                  {"torque", &pT_, nullptr, "N m/m", 1},
                  {"eroded", nullptr, &pEroded_, "", 1},
                  {"rank", nullptr, &pRank_, "", 1},
                  {"kind", nullptr, &pKind_, "0 free, 1 fixed, 2 driven", 1}};
    if (config_.coupled) { // the held hydrodynamic load of the last lattice step
        pt.columns.push_back({"hfx", &pHx_, nullptr, "N/m", 1});
        pt.columns.push_back({"hfy", &pHy_, nullptr, "N/m", 1});
    }
    out.push_back(std::move(pt));
    if (e.counters->bonds > 0) {
        bRows_.clear();
        bI_.clear();
        bJ_.clear();
        bIntact_.clear();
        bNodes_.clear();
        bFn_.clear();
        bFs_.clear();
        auto add = [&](std::int32_t row, std::int64_t i, std::int64_t j, bool intact, double fn, double fs) {
            bRows_.push_back(row);
            bI_.push_back(i);
            bJ_.push_back(j);
            bNodes_.push_back(i);
            bNodes_.push_back(j);
            bIntact_.push_back(intact ? 1 : 0);
            bFn_.push_back(fn);
            bFs_.push_back(fs);
        };
        for (const Pair& q : e.particles->pairs())
            if (q.bonded) add(q.bondId, q.lo, q.hi, true, q.tension, q.shear);
        for (const auto& b : e.particles->brokenBonds()) add(b.bondId, b.lo, b.hi, false, b.tension, b.shear);
        io::TableSlab bt{"bonds", e.counters->bonds, &bRows_, {}};
        bt.columns = {{"i", nullptr, &bI_, "", 1},
                      {"j", nullptr, &bJ_, "", 1},
                      {"nodes", nullptr, &bNodes_, "", 2},
                      {"intact", nullptr, &bIntact_, "", 1},
                      {"normal_force", &bFn_, nullptr, "N/m (tension > 0; at rupture for broken bonds)", 1},
                      {"shear_force", &bFs_, nullptr, "N/m (at rupture for broken bonds)", 1}};
        out.push_back(std::move(bt));
    }
    return out;
}

// A prepared bed: the particles at rest, trimmed to the scene's height (centres above it removed)
// and renumbered 0..N-1 in the order of their old ids; no bonds (a run bonds its bed at the start).
void Output::bed(const Engines& e) {
    const dem::ParticleStore& s = e.particles->store();
    const int n = s.owned();
    std::vector<double> keep(static_cast<std::size_t>(e.counters->particles), 0.0);
    for (int i = 0; i < n; ++i)
        keep[static_cast<std::size_t>(s.id[i])] =
            (config_.dem.trimHeight < 0 || s.y[i] <= config_.dem.trimHeight) ? 1.0 : 0.0;
    comm_.sum(keep);
    std::vector<std::int64_t> newId(keep.size(), -1);
    long kept = 0;
    for (std::size_t k = 0; k < keep.size(); ++k)
        if (keep[k] > 0.5) newId[k] = kept++;
    pId_.clear();
    pX_.clear();
    pY_.clear();
    pR_.clear();
    pKind_.clear();
    for (int i = 0; i < n; ++i) {
        const std::int64_t id = newId[static_cast<std::size_t>(s.id[i])];
        if (id < 0) continue;
        pId_.push_back(id);
        pX_.push_back(s.x[i]);
        pY_.push_back(s.y[i]);
        pR_.push_back(s.r[i]);
        pKind_.push_back(static_cast<std::int64_t>(s.motion[i]));
    }
    io::TableSlab pt{"particles", kept, &pId_, {}};
    pt.columns = {{"id", nullptr, &pId_, "", 1},
                  {"x", &pX_, nullptr, "m", 1},
                  {"y", &pY_, nullptr, "m", 1},
                  {"r", &pR_, nullptr, "m", 1},
                  {"kind", nullptr, &pKind_, "0 free, 1 fixed, 2 driven", 1}};
    io::SnapshotMeta m;
    m.time = e.counters->step * config_.fluid.dt;
    m.step = e.counters->step;
    snapshots_->writeTables(options_.outDir / config_.dem.bedOutput, {pt}, m);
    log::info(log::cat("bed: ", kept, " of ", e.counters->particles, " grains kept",
                       config_.dem.trimHeight >= 0
                           ? log::cat(" (centres at or below ", config_.dem.trimHeight, " m)")
                           : std::string(),
                       ", written to ", (options_.outDir / config_.dem.bedOutput).string()));
}

} // namespace lbdem
