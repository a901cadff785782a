// Checkpoints: the checkpoint and restart of a Simulation (its part, sim/Checkpoints.hpp).
//
// What a checkpoint holds (io/Checkpoint.hpp for the layout): the post-collision populations of
// every interior cell; per particle, everything the integrator carries between steps (position,
// velocities, the forces of the last evaluation for the first half kick, the held hydrodynamic
// load, the position at the last neighbour build, wall-contact history, erosion flag) and the
// circle the solid map last placed for it; every pair record (contact and bond history); the
// broken bonds; the counters (step, neighbour builds, initial mass, bond checksum) and the
// cumulative mass bookkeeping of the map.
//
// Why a restart is bitwise identical. The run's results do not depend on where a particle is
// stored or which rank owns it (mpi.rank_invariance and mpi.coupling check that). They depend on
// the global state above and on the neighbour-build schedule, which is global too (the largest
// displacement since the last build, kept in x0). So the restart redistributes the particles by
// their position at the last build (x0): migration, ghosts and the pair list are then those the
// last build made, and the records carry their history into it. The solid map is rebuilt afresh
// from the circles as last placed (the incremental map equals a fresh one: TestSolidCoupling), so
// the next remap makes the same choices. This holds at any rank count.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <type_traits>

#include "lbdem/core/Log.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/sim/Checkpoints.hpp"

#include "lbdem/decomposition/LatticeBlocks.hpp"
#include "lbdem/decomposition/ParticleExchange.hpp"
#include "lbdem/dem/ParticleSystem.hpp"

#include "lbdem/io/OutputFolder.hpp"

namespace lbdem {

namespace fs = std::filesystem;
using dem::Pair;

namespace {
std::string stepName(const char* prefix, long step) {
    std::ostringstream s;
    s << prefix << std::setw(8) << std::setfill('0') << step << ".h5";
    return s.str();
}
constexpr const char* kPopulation[9] = {"f0", "f1", "f2", "f3", "f4", "f5", "f6", "f7", "f8"};
// The per-particle arrays a checkpoint carries, by their dataset name under /particles (the
// writer and the reader use this one list).
template <class Store> auto stateArrays(Store& s) {
    using Array = std::conditional_t<std::is_const_v<Store>, const std::vector<double>, std::vector<double>>;
    return std::vector<std::pair<const char*, Array*>>{
        {"x", &s.x},     {"y", &s.y},     {"vx", &s.vx},    {"vy", &s.vy}, {"omega", &s.w}, {"r", &s.r},
        {"fx", &s.fx},   {"fy", &s.fy},   {"torque", &s.t}, {"hx", &s.hx}, {"hy", &s.hy},   {"ht", &s.ht},
        {"dvx", &s.dvx}, {"dvy", &s.dvy}, {"dw", &s.dw},    {"x0", &s.x0}, {"y0", &s.y0}};
}
/// What a checkpoint's particle and pair records hold that this scene cannot continue from: a
/// length, an id, a kind or a flag out of its range, a grain whose radius or kind is not the
/// scene's (another bed), a record naming a particle that does not exist ("" if none). One pass
/// over each array, on the rank that reads it.
std::string recordProblem(const io::CheckpointReader& r, const DemSetup& dem, bool coupled, long bonds) {
    const std::vector<dem::ParticleSpec>& scene = dem.particles; // id k at row k (DemSetup)
    const std::size_t n = scene.size();
    const std::vector<std::int64_t> ids = r.i64("particles/id"), kind = r.i64("particles/kind"),
                                    eroded = r.i64("particles/eroded");
    auto length = [&](const std::string& path, std::size_t have, std::size_t want) {
        return have == want
                   ? std::string()
                   : log::cat("/", path, " holds ", have, " values, not the ", want, " of ", n, " particles");
    };
    std::string bad = length("particles/id", ids.size(), n);
    if (bad.empty()) bad = length("particles/kind", kind.size(), n);
    if (bad.empty()) bad = length("particles/eroded", eroded.size(), n);
    std::vector<std::string> names;
    dem::ParticleStore probe;
    for (const auto& [name, a] : stateArrays(probe)) names.emplace_back(name);
    if (coupled) names.insert(names.end(), {"map_x", "map_y", "map_ux", "map_uy", "map_omega"});
    std::vector<double> radius;
    for (const auto& name : names) {
        if (!bad.empty()) break;
        const std::vector<double> v = r.f64("particles/" + name);
        bad = length("particles/" + name, v.size(), n);
        if (name == "r") radius = v;
    }
    for (const char* name : {"particles/wall_xi", "particles/wall_theta"})
        if (bad.empty()) bad = length(name, r.f64(name).size(), n * dem::kWalls);
    if (!bad.empty()) return bad;
    std::vector<char> seen(n, 0);
    // the key the scene's grains come from, named where a record is not of them
    const std::string grainsKey =
        dem.source == "grains" ? std::string("particles.grain")
        : dem.source == "generate"
            ? std::string("particles.generate")
            : "particles.file" +
                  (dem.source == "bed" || dem.source == "csv" ? " = " + dem.inputFile : std::string());
    static const char* kKinds[3] = {"free", "fixed", "driven"};
    for (std::size_t k = 0; k < n; ++k) {
        const std::int64_t id = ids[k];
        if (id < 0 || id >= static_cast<std::int64_t>(n))
            return log::cat("/particles/id of row ", k, " is ", id, ", outside the particle ids [0, ", n - 1,
                            "]");
        if (seen[static_cast<std::size_t>(id)]++)
            return log::cat("/particles/id holds particle ", id, " twice (row ", k, ")");
        const dem::ParticleSpec& p = scene[static_cast<std::size_t>(id)];
        if (kind[k] < 0 || kind[k] > 2)
            return log::cat("/particles/kind of particle ", id, " is ", kind[k],
                            ", not a grain kind (allowed 0 free, 1 fixed, 2 driven)");
        if (kind[k] != static_cast<std::int64_t>(p.motion))
            return log::cat("/particles/kind of particle ", id, " is ", kind[k], " (", kKinds[kind[k]],
                            "), the scene's is ", static_cast<int>(p.motion), " (",
                            kKinds[static_cast<int>(p.motion)], "): written with other grains (", grainsKey,
                            ")");
        if (eroded[k] != 0 && eroded[k] != 1)
            return log::cat("/particles/eroded of particle ", id, " is ", eroded[k], " (allowed 0 or 1)");
        if (radius[k] != p.r)
            return log::cat("/particles/r of particle ", id, " is ", radius[k], " m, the scene's is ", p.r,
                            " m: written with other grains (", grainsKey, ")");
    }
    auto inRange = [&](const std::vector<std::int64_t>& v, const std::string& path, std::int64_t lo,
                       std::int64_t hi, const char* what) {
        for (std::size_t k = 0; k < v.size(); ++k)
            if (v[k] < lo || v[k] > hi)
                return log::cat("/", path, " of row ", k, " is ", v[k], ", outside [", lo, ", ", hi, "] (",
                                what, ")");
        return std::string();
    };
    const auto last = static_cast<std::int64_t>(n) - 1;
    const std::vector<std::int64_t> lo = r.i64("pairs/lo"), hi = r.i64("pairs/hi"),
                                    bondId = r.i64("pairs/bond_id"), bonded = r.i64("pairs/bonded");
    for (const char* name : {"pairs/xi", "pairs/theta", "pairs/d0", "pairs/tension", "pairs/shear"})
        if (bad.empty()) bad = length(name, r.f64(name).size(), lo.size());
    if (bad.empty()) bad = length("pairs/hi", hi.size(), lo.size());
    if (bad.empty()) bad = length("pairs/bond_id", bondId.size(), lo.size());
    if (bad.empty()) bad = length("pairs/bonded", bonded.size(), lo.size());
    if (bad.empty()) bad = inRange(lo, "pairs/lo", 0, last, "the particle ids");
    if (bad.empty()) bad = inRange(hi, "pairs/hi", 0, last, "the particle ids");
    if (bad.empty()) bad = inRange(bonded, "pairs/bonded", 0, 1, "0 or 1");
    if (bad.empty())
        bad = inRange(bondId, "pairs/bond_id", -1, bonds - 1, "-1 or a bond id below /state bonds");
    for (std::size_t k = 0; bad.empty() && k < lo.size(); ++k)
        if (lo[k] == hi[k]) bad = log::cat("/pairs of row ", k, " pairs particle ", lo[k], " with itself");
    if (!bad.empty()) return bad;
    const std::vector<std::int64_t> bId = r.i64("broken_bonds/bond_id"), bLo = r.i64("broken_bonds/lo"),
                                    bHi = r.i64("broken_bonds/hi");
    for (const char* name : {"broken_bonds/tension", "broken_bonds/shear", "broken_bonds/time"})
        if (bad.empty()) bad = length(name, r.f64(name).size(), bId.size());
    if (bad.empty()) bad = length("broken_bonds/lo", bLo.size(), bId.size());
    if (bad.empty()) bad = length("broken_bonds/hi", bHi.size(), bId.size());
    if (bad.empty()) bad = inRange(bLo, "broken_bonds/lo", 0, last, "the particle ids");
    if (bad.empty()) bad = inRange(bHi, "broken_bonds/hi", 0, last, "the particle ids");
    if (bad.empty()) bad = inRange(bId, "broken_bonds/bond_id", 0, bonds - 1, "a bond id below /state bonds");
    return bad;
}

std::int64_t asInt(std::uint64_t v) {
    std::int64_t r;
    std::memcpy(&r, &v, sizeof r);
    return r;
}
} // namespace

Checkpoints::Checkpoints(const Config& config, const Comm& comm, std::filesystem::path outDir)
    : config_(config), comm_(comm), outDir_(std::move(outDir)) {}

fs::path Checkpoints::write(const Engines& e) const {
    const RunCounters& c = *e.counters;
    const fs::path file = outDir_ / stepName("checkpoint_", c.step);
    {
        io::CheckpointWriter w(comm_.raw(), file);
        w.attribute("step", static_cast<std::int64_t>(c.step));
        w.attribute("time", c.step * config_.fluid.dt);
        w.attribute("ranks", static_cast<std::int64_t>(comm_.size()));
        w.attribute("scene", config_.resolvedScene);
        w.attribute("has_fluid", static_cast<std::int64_t>(config_.fluid.fluid ? 1 : 0));
        w.attribute("has_particles", static_cast<std::int64_t>(e.particles ? 1 : 0));
        w.attribute("nx", static_cast<std::int64_t>(config_.fluid.nx));
        w.attribute("ny", static_cast<std::int64_t>(config_.fluid.ny));
        w.attribute("dx", config_.fluid.dx);
        w.attribute("dt", config_.fluid.dt);
        w.attribute("substeps", static_cast<std::int64_t>(config_.time.substeps));
        w.attribute("mass_initial", c.massInitial);
        w.attribute("particles", static_cast<std::int64_t>(c.particles));
        w.attribute("bonds", static_cast<std::int64_t>(c.bonds));
        w.attribute("bond_strength", e.particles ? config_.dem.laws.bondStrength : 0.0);
        w.attribute("bond_checksum", asInt(c.bondChecksum));
        w.attribute("neighbour_builds", static_cast<std::int64_t>(c.neighbourBuilds));
        w.attribute("particle_mass", c.particleMass);
        if (config_.fluid.fluid) writeLattice(w, e);
        if (e.particles) {
            writeParticles(w, e);
            writePairs(w, e);
        }
        w.commit();
    }
    rotate();
    log::info(
        log::cat("checkpoint: step ", c.step, " (t = ", c.step * config_.fluid.dt, " s) -> ", file.string()));
    return file;
}

void Checkpoints::writeLattice(io::CheckpointWriter& w, const Engines& e) const {
    const std::vector<io::FieldBox> boxes = e.fieldBoxes();
    std::vector<double> plane;
    for (int i = 0; i < d2q9::Q; ++i) {
        e.lattice->populationPlane(i, plane);
        w.lattice(kPopulation[i], plane, config_.fluid.ny, config_.fluid.nx, boxes);
    }
    if (config_.coupled) { // the map's layout, and the cumulative mass bookkeeping per cell
        w.attribute("map_layout",
                    static_cast<std::int64_t>((*e.couplings).empty() ? e.counters->neighbourBuilds
                                                                     : (*e.couplings)[0]->mappedLayout()));
        couplingMassPlane(e, false, plane);
        w.lattice("covered_mass", plane, config_.fluid.ny, config_.fluid.nx, boxes);
        couplingMassPlane(e, true, plane);
        w.lattice("refilled_mass", plane, config_.fluid.ny, config_.fluid.nx, boxes);
    }
}

void Checkpoints::writeParticles(io::CheckpointWriter& w, const Engines& e) const {
    const dem::ParticleStore& s = e.particles->store();
    const int n = s.owned();
    const auto nn = static_cast<std::size_t>(n);
    std::vector<std::int64_t> ids(s.id.begin(), s.id.begin() + n), motion(nn), eroded(nn);
    for (int i = 0; i < n; ++i) {
        motion[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(s.motion[i]);
        eroded[static_cast<std::size_t>(i)] = s.eroded[i];
    }
    std::deque<std::vector<double>> cols; // stable addresses for the table columns
    std::vector<io::TableColumn> tc{
        {"id", nullptr, &ids, "", 1}, {"kind", nullptr, &motion, "", 1}, {"eroded", nullptr, &eroded, "", 1}};
    for (const auto& [name, a] : stateArrays(s)) {
        cols.emplace_back(a->begin(), a->begin() + n);
        tc.push_back({name, &cols.back(), nullptr, "", 1});
    }
    cols.emplace_back();
    cols.emplace_back();
    auto& wxi = cols[cols.size() - 2];
    auto& wth = cols.back();
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < dem::kWalls; ++k) {
            wxi.push_back(s.wallHistory[static_cast<std::size_t>(i * dem::kWalls + k)].xi);
            wth.push_back(s.wallHistory[static_cast<std::size_t>(i * dem::kWalls + k)].theta);
        }
    tc.push_back({"wall_xi", &wxi, nullptr, "", dem::kWalls});
    tc.push_back({"wall_theta", &wth, nullptr, "", dem::kWalls});
    if (config_.coupled) {
        for (int q = 0; q < 5; ++q) cols.emplace_back(nn);
        const std::size_t b = cols.size() - 5;
        for (int i = 0; i < n; ++i) { // blocks: one that follows the particle (all map it alike)
            const coupling::SolidCoupling* c = nullptr;
            for (std::size_t k = 0; !c && k < (*e.couplings).size(); ++k)
                if ((*e.couplings)[k]->sees(i)) c = (*e.couplings)[k].get();
            if (!c)
                throw std::logic_error("checkpoint: no block of this rank follows its particle " +
                                       std::to_string(s.id[i]));
            const auto m = c->mapped(i);
            const double v[5] = {m.x, m.y, m.ux, m.uy, m.w};
            for (int q = 0; q < 5; ++q)
                cols[b + static_cast<std::size_t>(q)][static_cast<std::size_t>(i)] = v[q];
        }
        const char* names[5] = {"map_x", "map_y", "map_ux", "map_uy", "map_omega"};
        for (int q = 0; q < 5; ++q)
            tc.push_back({names[q], &cols[b + static_cast<std::size_t>(q)], nullptr, "lattice units", 1});
    }
    w.table({"particles", e.counters->particles, &ids, tc});
}

void Checkpoints::writePairs(io::CheckpointWriter& w, const Engines& e) const {
    // records, in rank order
    auto offset = [&](long count, long& total) {
        total = comm_.sum(count);
        return comm_.exclusiveSum(count);
    };
    const auto& pairs = e.particles->pairs();
    long total = 0;
    const long first = offset(static_cast<long>(pairs.size()), total);
    std::vector<std::int64_t> rows, lo, hi, bondId, bonded;
    std::vector<double> xi, theta, d0, tension, shear;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        const Pair& q = pairs[k];
        rows.push_back(first + static_cast<long>(k));
        lo.push_back(q.lo);
        hi.push_back(q.hi);
        bondId.push_back(q.bondId);
        bonded.push_back(q.bonded);
        xi.push_back(q.h.xi);
        theta.push_back(q.h.theta);
        d0.push_back(q.d0);
        tension.push_back(q.tension);
        shear.push_back(q.shear);
    }
    w.table({"pairs",
             total,
             &rows,
             {{"lo", nullptr, &lo, "", 1},
              {"hi", nullptr, &hi, "", 1},
              {"bond_id", nullptr, &bondId, "", 1},
              {"bonded", nullptr, &bonded, "", 1},
              {"xi", &xi, nullptr, "m", 1},
              {"theta", &theta, nullptr, "rad", 1},
              {"d0", &d0, nullptr, "m", 1},
              {"tension", &tension, nullptr, "N/m", 1},
              {"shear", &shear, nullptr, "N/m", 1}}});
    // broken bonds in bond-id order (where a bond broke does not matter): row = broken bonds
    // with a smaller id, counted over all ranks
    const auto& broken = e.particles->brokenBonds();
    std::vector<int> isBroken(static_cast<std::size_t>(e.counters->bonds) + 1, 0);
    for (const auto& b : broken) isBroken[static_cast<std::size_t>(b.bondId) + 1] = 1;
    comm_.sum(isBroken);
    for (std::size_t k = 1; k < isBroken.size(); ++k) isBroken[k] += isBroken[k - 1];
    total = isBroken.back();
    std::vector<std::int64_t> bRows, bId, bLo, bHi;
    std::vector<double> bT, bS, bTime;
    for (std::size_t k = 0; k < broken.size(); ++k) {
        bRows.push_back(isBroken[static_cast<std::size_t>(broken[k].bondId)]);
        bId.push_back(broken[k].bondId);
        bLo.push_back(broken[k].lo);
        bHi.push_back(broken[k].hi);
        bT.push_back(broken[k].tension);
        bS.push_back(broken[k].shear);
        bTime.push_back(broken[k].time);
    }
    w.table({"broken_bonds",
             total,
             &bRows,
             {{"bond_id", nullptr, &bId, "", 1},
              {"lo", nullptr, &bLo, "", 1},
              {"hi", nullptr, &bHi, "", 1},
              {"tension", &bT, nullptr, "N/m", 1},
              {"shear", &bS, nullptr, "N/m", 1},
              {"time", &bTime, nullptr, "s", 1}}});
}

void Checkpoints::rotate() const {
    // keep the newest checkpoint.keep files
    if (comm_.rank() == 0) {
        const auto all = io::listCheckpoints(outDir_);
        for (std::size_t k = 0; k + static_cast<std::size_t>(config_.checkpoint.keep) < all.size(); ++k) {
            std::error_code ec;
            if (io::isRecorded(outDir_,
                               all[k].filename().string())) // never a file lbdem did not write
                fs::remove(all[k], ec);
        }
    }
}

long Checkpoints::validate(const fs::path& file) const {
    try {
        const io::CheckpointReader r(file);
        check(r);
        const long step = static_cast<long>(r.integer("step"));
        // every value finite, before anything is written (rank 0 reads the file once more)
        int failure = 0;
        std::string bad;
        if (comm_.rank() == 0) bad = r.firstNonFinite();
        failure = bad.empty() ? 0 : 1;
        comm_.shareOutcome(failure, bad);
        if (failure)
            throw SceneError(
                "--restart: " + file.string() + ": " + bad +
                " is not finite: the checkpoint of a run that went unstable, or a damaged file; it "
                "cannot be continued");
        // the counters and the records in their ranges and those of this scene (rank 0 again)
        if (comm_.rank() == 0) {
            try {
                // every counter the restore reads is there, and every lattice plane of this lattice
                (void)r.number("mass_initial");
                const std::int64_t builds = r.integer("neighbour_builds");
                if (builds < 0) bad = log::cat("/state neighbour_builds is ", builds, " (allowed >= 0)");
                if (bad.empty() && config_.coupled && r.integer("map_layout") < 0)
                    bad = log::cat("/state map_layout is ", r.integer("map_layout"), " (allowed >= 0)");
                std::vector<std::string> planes;
                if (config_.fluid.fluid)
                    for (const char* f : kPopulation) planes.push_back(std::string("lattice/") + f);
                if (config_.coupled)
                    planes.insert(planes.end(), {"lattice/covered_mass", "lattice/refilled_mass"});
                const std::vector<std::uint64_t> want{static_cast<std::uint64_t>(config_.fluid.ny),
                                                      static_cast<std::uint64_t>(config_.fluid.nx)};
                for (const auto& plane : planes)
                    if (bad.empty() && r.shape(plane) != want) {
                        std::string dims;
                        for (const auto d : r.shape(plane))
                            dims += (dims.empty() ? "" : " x ") + std::to_string(d);
                        bad = log::cat("/", plane, " is ", dims.empty() ? std::string("a scalar") : dims,
                                       ", not the ", config_.fluid.ny, " x ", config_.fluid.nx,
                                       " of this lattice");
                    }
                if (bad.empty() && config_.dem.enabled) {
                    (void)r.number("particle_mass");
                    (void)r.integer("bond_checksum");
                }
                if (bad.empty() && config_.dem.enabled) {
                    const std::int64_t bonds = r.integer("bonds");
                    if (bonds < 0 || bonds > std::numeric_limits<std::int32_t>::max())
                        bad = log::cat("/state bonds is ", bonds, " (allowed [0, 2147483647])");
                    else
                        bad = recordProblem(r, config_.dem, config_.coupled, static_cast<long>(bonds));
                }
            } catch (const std::runtime_error& e) {
                bad = e.what();
            }
        }
        failure = bad.empty() ? 0 : 1;
        comm_.shareOutcome(failure, bad);
        if (failure)
            throw SceneError("--restart: " + file.string() + ": " + bad +
                             "; a damaged file, or the checkpoint of another scene: it cannot be continued");
        return step;
    } catch (const SceneError&) {
        throw;
    } catch (const std::runtime_error& e) {
        throw SceneError(std::string("--restart: ") + e.what());
    }
}

void Checkpoints::couplingMassPlane(const Engines& e, bool refilled, std::vector<double>& plane) const {
    e.lattice->plane(
        [&](std::size_t k, int x, int y) {
            const coupling::SolidCoupling& c = *(*e.couplings)[k];
            const std::vector<double>& m = refilled ? c.stats().refilledMass : c.stats().coveredMass;
            return m[static_cast<std::size_t>(x) * static_cast<std::size_t>(c.frame().ny) +
                     static_cast<std::size_t>(y)];
        },
        plane);
}

std::vector<double> Checkpoints::couplingMassCells(const Engines& e, std::size_t block,
                                                   const std::vector<double>& plane) const {
    const BlockFrame& fr = (*e.couplings)[block]->frame();
    std::vector<double> cells(static_cast<std::size_t>(fr.nx) * static_cast<std::size_t>(fr.ny));
    e.lattice->unplane(plane, [&](std::size_t k, int x, int y, double v) {
        if (k == block)
            cells[static_cast<std::size_t>(x) * static_cast<std::size_t>(fr.ny) +
                  static_cast<std::size_t>(y)] = v;
    });
    return cells;
}

void Checkpoints::check(const io::CheckpointReader& r) const {
    const fs::path& file = r.file();
    auto same = [&](const char* what, double have, double want) {
        if (have != want)
            throw SceneError(log::cat(
                "--restart: ", file.string(), " was written for ", what, " = ", have, ", this scene gives ",
                want, ": restart with the scene (and --set values) the checkpoint was written with"));
    };
    // every other key of the scene must be the one the checkpoint was written with; the run's
    // length, output, checkpoints, balance, decomposition, watchdog, the update's stores, the order
    // of the link fills and the scene that prepares the bed (no bit depends on them) may change
    const auto differ = io::sceneDifferences(r.text("scene"), config_.resolvedScene,
                                             {"run.end_time", "run.steps", "output.", "checkpoint.",
                                              "balance.", "decomposition.", "watchdog.", "scene.",
                                              "fluid.stores", "coupling.fill_ahead", "particles.prepare"});
    if (!differ.empty()) {
        std::string list;
        for (std::size_t k = 0; k < differ.size() && k < 8; ++k) list += "\n  " + differ[k];
        if (differ.size() > 8) list += log::cat("\n  ... and ", differ.size() - 8, " more");
        throw SceneError(
            "--restart: " + file.string() + " was written with another scene; these keys differ:" + list +
            "\nrestart with the scene (and --set values) the checkpoint was written with (only run.end_time, "
            "output.*, checkpoint.*, balance.*, decomposition.*, watchdog.*, fluid.stores, "
            "coupling.fill_ahead and particles.prepare may change)");
    }
    same("a fluid (has_fluid)", static_cast<double>(r.integer("has_fluid")), config_.fluid.fluid ? 1.0 : 0.0);
    same("particles (has_particles)", static_cast<double>(r.integer("has_particles")),
         config_.dem.enabled ? 1.0 : 0.0);
    same("the lattice width nx", static_cast<double>(r.integer("nx")), config_.fluid.nx);
    same("the lattice height ny", static_cast<double>(r.integer("ny")), config_.fluid.ny);
    same("dx", r.number("dx"), config_.fluid.dx);
    same("dt", r.number("dt"), config_.fluid.dt);
    same("coupling.substeps", static_cast<double>(r.integer("substeps")),
         static_cast<double>(config_.time.substeps));
    const std::int64_t step = r.integer("step");
    if (step < 0 || step > config_.fluid.steps)
        throw SceneError(log::cat("--restart: ", file.string(), " says it was written at step ", step,
                                  ", outside this run's steps [0, ", config_.fluid.steps, "]",
                                  step > config_.fluid.steps ? " (its end: raise run.end_time to continue)"
                                                             : " (a damaged file)"));

    if (config_.dem.enabled) {
        same("the particle count", static_cast<double>(r.integer("particles")),
             static_cast<double>(config_.dem.particles.size()));
        same("bonds.strength", r.number("bond_strength"), config_.dem.laws.bondStrength);
    }
}

long Checkpoints::restore(const fs::path& file, const Engines& e) const {
    std::unique_ptr<io::CheckpointReader> reader;
    try {
        reader = std::make_unique<io::CheckpointReader>(file);
    } catch (const std::runtime_error& err) {
        throw SceneError(std::string("--restart: ") + err.what());
    }
    const io::CheckpointReader& r = *reader;
    try {
        check(r);
        if (r.text("scene") != config_.resolvedScene)
            log::warn(
                "--restart: the scene differs from the one " + file.string() +
                " was written with (e.g. run.end_time or output); the lattice, the particles and the bond "
                "strength are the same");
        e.counters->step = static_cast<long>(r.integer("step"));
        e.counters->massInitial = r.number("mass_initial");
        e.counters->neighbourBuilds = static_cast<long>(r.integer("neighbour_builds"));
        if (e.particles) restoreParticles(r, e);
        if (config_.fluid.fluid) {
            const std::vector<io::FieldBox> boxes = e.fieldBoxes();
            for (int i = 0; i < d2q9::Q; ++i)
                e.lattice->setPopulationPlane(
                    i, r.lattice(kPopulation[i], config_.fluid.ny, config_.fluid.nx, boxes));
            if (config_.coupled) {
                dem::ParticleStore& s = e.particles->store();
                std::vector<coupling::SolidCoupling::MappedDisc> discs(static_cast<std::size_t>(s.size()));
                const auto ids = r.i64("particles/id");
                std::vector<std::vector<double>> m;
                for (const char* name : {"particles/map_x", "particles/map_y", "particles/map_ux",
                                         "particles/map_uy", "particles/map_omega"})
                    m.push_back(r.f64(name));
                std::vector<std::size_t> row(ids.size());
                for (std::size_t k = 0; k < ids.size(); ++k) row[static_cast<std::size_t>(ids[k])] = k;
                for (int i = 0; i < s.size(); ++i) {
                    const std::size_t k = row[static_cast<std::size_t>(s.id[i])];
                    discs[static_cast<std::size_t>(i)] = {m[0][k], m[1][k], m[2][k], m[3][k], m[4][k]};
                }
                const long mapLayout = static_cast<long>(r.integer("map_layout"));
                const std::vector<double> covered = r.lattice("covered_mass", config_.fluid.ny,
                                                              config_.fluid.nx, boxes),
                                          refilled = r.lattice("refilled_mass", config_.fluid.ny,
                                                               config_.fluid.nx, boxes);
                for (std::size_t k = 0; k < (*e.couplings).size(); ++k)
                    (*e.couplings)[k]->restore(s, (*e.lattice)[k].current(), mapLayout, discs,
                                               couplingMassCells(e, k, covered),
                                               couplingMassCells(e, k, refilled));
            }
        }
    } catch (const std::runtime_error& err) {
        if (dynamic_cast<const SceneError*>(&err)) throw;
        throw SceneError(std::string("--restart: ") + err.what());
    }
    log::info(log::cat("restart: step ", e.counters->step, " (t = ", e.counters->step * config_.fluid.dt,
                       " s) from ", file.string(), ", written on ", r.integer("ranks"), " rank(s)"));
    return e.counters->step;
}

void Checkpoints::restoreParticles(const io::CheckpointReader& r, const Engines& e) const {
    dem::ParticleSystem& p = *e.particles;
    dem::ParticleStore& s = p.store();
    e.counters->particles = static_cast<long>(config_.dem.particles.size());
    e.counters->particleMass = r.number("particle_mass");
    e.counters->bonds = static_cast<long>(r.integer("bonds"));
    const std::int64_t sum = r.integer("bond_checksum");
    std::memcpy(&e.counters->bondChecksum, &sum, sizeof sum);

    const auto ids = r.i64("particles/id");
    const auto kind = r.i64("particles/kind");
    const auto eroded = r.i64("particles/eroded");
    // where the solid map last placed each circle: it travels with the grain (ghosts get it below)
    std::vector<double> mapX, mapY;
    if (config_.coupled) {
        mapX = r.f64("particles/map_x");
        mapY = r.f64("particles/map_y");
    }
    std::map<std::string, std::vector<double>> col;
    for (const auto& [name, a] : stateArrays(s)) {
        col[name] = r.f64(std::string("particles/") + name);
        for (std::size_t k = 0; k < col[name].size(); ++k)
            if (!std::isfinite(col[name][k]))
                throw SceneError(log::cat("--restart: ", r.file().string(), ": /particles/", name,
                                          " of particle row ", k, " is ", col[name][k],
                                          ": the checkpoint of a run that went unstable, or a damaged "
                                          "file; it cannot be continued"));
    }
    const auto wxi = r.f64("particles/wall_xi"), wth = r.f64("particles/wall_theta");
    const std::size_t n = ids.size();
    for (const auto& [name, c] : col)
        if (c.size() != n)
            throw std::runtime_error(r.file().string() + ": /particles/" + name + " differs in length");
    if (static_cast<long>(n) != e.counters->particles || wxi.size() != n * dem::kWalls ||
        wth.size() != n * dem::kWalls)
        throw std::runtime_error(r.file().string() + ": /particles does not hold " +
                                 std::to_string(e.counters->particles) + " particles");
    const auto& x0 = col.at("x0");
    const auto& y0 = col.at("y0");
    // owners as of the last neighbour build; the build's positions first (ghosts and pair list as it made
    // them)
    std::vector<int> owner(n, -1);
    for (std::size_t k = 0; k < n; ++k) {
        if (ids[k] < 0 || ids[k] >= static_cast<std::int64_t>(n))
            throw std::runtime_error(r.file().string() + ": /particles/id holds " + std::to_string(ids[k]));
        owner[static_cast<std::size_t>(ids[k])] = e.exchange->ownerOf(x0[k], y0[k]);
    }
    std::vector<std::size_t> mine;
    for (std::size_t k = 0; k < n; ++k)
        if (owner[static_cast<std::size_t>(ids[k])] == comm_.rank()) mine.push_back(k);
    for (std::size_t k : mine) {
        dem::ParticleSpec spec;
        spec.id = ids[k];
        spec.x = x0[k];
        spec.y = y0[k];
        spec.r = col.at("r")[k];
        spec.motion = static_cast<dem::Motion>(kind[k]);
        s.addOwned(spec);
        const auto i = static_cast<std::size_t>(s.owned() - 1);
        s.eroded[i] = static_cast<std::uint8_t>(eroded[k]);
        if (config_.coupled && k < mapX.size() && k < mapY.size()) {
            s.mapX[i] = mapX[k];
            s.mapY[i] = mapY[k];
        }
        // every carried array but the position, which waits for the build at x0
        for (const auto& [name, a] : stateArrays(s))
            if (std::string(name) != "x" && std::string(name) != "y") (*a)[i] = col.at(name)[k];
        for (int w = 0; w < dem::kWalls; ++w)
            s.wallHistory[i * dem::kWalls + static_cast<std::size_t>(w)] = {wxi[k * dem::kWalls + w],
                                                                            wth[k * dem::kWalls + w]};
    }
    // the pair records of the pairs this rank owns: min(owner of lo, owner of hi)
    {
        const auto lo = r.i64("pairs/lo"), hi = r.i64("pairs/hi"), bondId = r.i64("pairs/bond_id"),
                   bonded = r.i64("pairs/bonded");
        const auto xi = r.f64("pairs/xi"), theta = r.f64("pairs/theta"), d0 = r.f64("pairs/d0"),
                   tension = r.f64("pairs/tension"), shear = r.f64("pairs/shear");
        auto& pairs = p.pairs();
        pairs.clear();
        for (std::size_t k = 0; k < lo.size(); ++k) {
            if (lo[k] < 0 || hi[k] < 0 || lo[k] >= static_cast<std::int64_t>(n) ||
                hi[k] >= static_cast<std::int64_t>(n))
                throw std::runtime_error(r.file().string() + ": /pairs holds a particle id out of range");
            if (std::min(owner[static_cast<std::size_t>(lo[k])], owner[static_cast<std::size_t>(hi[k])]) !=
                comm_.rank())
                continue;
            Pair q;
            q.lo = lo[k];
            q.hi = hi[k];
            q.h = {xi[k], theta[k]};
            q.d0 = d0[k];
            q.bondId = static_cast<std::int32_t>(bondId[k]);
            q.bonded = static_cast<std::uint8_t>(bonded[k]);
            q.tension = tension[k];
            q.shear = shear[k];
            pairs.push_back(q);
        }
        const auto bId = r.i64("broken_bonds/bond_id"), bLo = r.i64("broken_bonds/lo"),
                   bHi = r.i64("broken_bonds/hi");
        const auto bT = r.f64("broken_bonds/tension"), bS = r.f64("broken_bonds/shear"),
                   bTime = r.f64("broken_bonds/time");
        std::vector<dem::BrokenBond> broken;
        for (std::size_t k = 0; k < bId.size(); ++k) {
            if (bLo[k] < 0 || bLo[k] >= static_cast<std::int64_t>(n)) continue;
            if (owner[static_cast<std::size_t>(bLo[k])] != comm_.rank()) continue;
            broken.push_back({static_cast<std::int32_t>(bId[k]), bLo[k], bHi[k], bT[k], bS[k], bTime[k]});
        }
        p.restoreBrokenBonds(std::move(broken));
    }
    e.exchange->borders(p);
    p.buildPairs();
    e.exchange->announceReactions(p);
    // the positions now, and the ghosts' copies of them
    for (std::size_t u = 0; u < mine.size(); ++u) {
        const std::size_t k = mine[u];
        s.x[u] = col.at("x")[k];
        s.y[u] = col.at("y")[k];
    }
    e.exchange->forward(p);
}

} // namespace lbdem
