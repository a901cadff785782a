#include "lbdem/sim/DemSetup.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <tuple>
#include <utility>

#include "lbdem/core/Log.hpp"
#include "lbdem/dem/BedGenerator.hpp"
#include "lbdem/io/OutputFolder.hpp"
#include "lbdem/io/Snapshot.hpp"

namespace lbdem {

namespace {
const std::vector<std::string> kMotions = {"free", "fixed", "driven"};
const std::vector<std::string> kWallNames = {"left", "right", "bottom", "top"};

// a number in its shortest form for messages (0.0015, not 0.001500)
std::string shortNum(double v) {
    std::ostringstream o;
    o << std::setprecision(6) << v;
    return o.str();
}

dem::Motion motionOf(const std::string& k) {
    return k == "fixed" ? dem::Motion::Fixed : k == "driven" ? dem::Motion::Driven : dem::Motion::Free;
}

// Physical bounds of a grain's given motion (SI): far above any jet test, far below overflow. For a
// CSV or bed file; [[particles.grain]] velocity and omega have the same ranges in the key table.
constexpr double kMaxGrainSpeed = 1e3; // m/s
constexpr double kMaxGrainSpin = 1e6;  // rad/s

/// A grain CSV: an optional header naming the columns (x, y, r required; kind, vx, vy, omega
/// optional; any order), else the columns x, y, r[, kind, vx, vy, omega] in that order; '#'
/// comments; a UTF-8 byte-order mark is skipped. Every error names the file and the line.
std::vector<dem::ParticleSpec> readCsv(const SceneTable& t, const std::string& file) {
    static const std::vector<std::string> kColumns{"x", "y", "r", "kind", "vx", "vy", "omega"};
    std::error_code ec;
    if (file.empty()) t.fail("file", "is required with particles.source = \"csv\" (a file of x, y, r rows)");
    if (std::filesystem::is_directory(file, ec))
        t.fail("file", "'" + file + "' is a folder, not a grain CSV file");
    std::ifstream in(file);
    if (!in) t.fail("file", "cannot open '" + file + "'");
    std::vector<dem::ParticleSpec> out;
    std::vector<int> column; // column[k]: which of kColumns the k-th cell is
    std::string line;
    int lineNo = 0;
    bool first = true;
    auto at = [&](int n) { return file + " line " + std::to_string(n) + ": "; };
    while (std::getline(in, line)) {
        ++lineNo;
        if (lineNo == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3); // UTF-8 BOM
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> cells;
        {
            std::string cell;
            std::istringstream ls(line);
            while (std::getline(ls, cell, ',')) {
                const auto b = cell.find_first_not_of(" \t"), e = cell.find_last_not_of(" \t");
                cells.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
            }
        }
        if (cells.empty()) continue;
        if (first) {
            first = false;
            const bool header = !cells[0].empty() &&
                                (std::isalpha(static_cast<unsigned char>(cells[0][0])) != 0) &&
                                cells[0] != "nan" && cells[0] != "inf";
            if (header) {
                for (const auto& c : cells) {
                    const auto it = std::find(kColumns.begin(), kColumns.end(), c);
                    if (it == kColumns.end())
                        t.fail("file", at(lineNo) + "unknown column '" + c +
                                           "' in the header (allowed: x, y, r, kind, vx, vy, omega)");
                    const int k = static_cast<int>(it - kColumns.begin());
                    if (std::find(column.begin(), column.end(), k) != column.end())
                        t.fail("file", at(lineNo) + "column '" + c + "' appears twice in the header");
                    column.push_back(k);
                }
                for (int k = 0; k < 3; ++k)
                    if (std::find(column.begin(), column.end(), k) == column.end())
                        t.fail("file", at(lineNo) + "the header has no column '" +
                                           kColumns[static_cast<std::size_t>(k)] +
                                           "' (x, y and r are required)");
                continue;
            }
        }
        if (column.empty()) { // no header: x, y, r[, kind, vx, vy, omega]
            if (cells.size() < 3 || cells.size() > kColumns.size())
                t.fail("file", at(lineNo) + std::to_string(cells.size()) +
                                   " values; expected x, y, r[, kind, vx, vy, omega] (3 to 7, or a header "
                                   "naming the columns)");
        } else if (cells.size() > column.size() ||
                   std::any_of(column.begin() + static_cast<std::ptrdiff_t>(cells.size()), column.end(),
                               [](int c) { return c < 3; })) {
            std::string names;
            for (int c : column) names += (names.empty() ? "" : ", ") + kColumns[static_cast<std::size_t>(c)];
            t.fail("file", at(lineNo) + std::to_string(cells.size()) + " values; the header names " +
                               std::to_string(column.size()) + " columns (" + names +
                               "; the optional ones may be left off the end of a row)");
        }
        auto num = [&](std::size_t k, const std::string& what, double bound) {
            double v = 0;
            try {
                std::size_t used = 0;
                v = std::stod(cells[k], &used);
                if (used != cells[k].size()) throw std::invalid_argument("trailing");
            } catch (const std::exception&) {
                t.fail("file", at(lineNo) + what + " '" + cells[k] + "' is not a number");
            }
            if (!std::isfinite(v) || std::fabs(v) > bound)
                t.fail("file", at(lineNo) + what + " = " + cells[k] +
                                   " is not a finite number of size up to " + shortNum(bound));
            return v;
        };
        dem::ParticleSpec p;
        for (std::size_t k = 0; k < cells.size(); ++k) {
            const int c = column.empty() ? static_cast<int>(k) : column[k];
            const std::string& name = kColumns[static_cast<std::size_t>(c)];
            switch (c) {
            case 0:
                p.x = num(k, name, kAbsurdlyLarge);
                break;
            case 1:
                p.y = num(k, name, kAbsurdlyLarge);
                break;
            case 2:
                p.r = num(k, name, kAbsurdlyLarge);
                if (!(p.r > 0.0))
                    t.fail("file", at(lineNo) + "r = " + cells[k] + " is not a radius (allowed (0, inf) m)");
                break;
            case 3:
                if (std::find(kMotions.begin(), kMotions.end(), cells[k]) == kMotions.end())
                    t.fail("file", at(lineNo) + "kind '" + cells[k] + "' is not one of free, fixed, driven");
                p.motion = motionOf(cells[k]);
                break;
            case 4:
                p.vx = num(k, name, kMaxGrainSpeed);
                break;
            case 5:
                p.vy = num(k, name, kMaxGrainSpeed);
                break;
            default:
                p.w = num(k, name, kMaxGrainSpin);
                break;
            }
        }
        p.id = static_cast<std::int64_t>(out.size());
        out.push_back(p);
    }
    if (out.empty())
        t.fail("file",
               file +
                   (lineNo == 0 ? " is empty"
                                : " holds no grain rows (" + std::to_string(lineNo) + " lines read)") +
                   ": expected rows of x, y, r");
    return out;
}

/// Explicit grains are placed as written: two that overlap would start with a contact force of
/// kn x overlap, so they are refused (a settled bed from a file may press its grains together).
/// Sweep over the grains sorted by their left edge; names the first pair and counts them all.
void refuseOverlaps(const SceneTable& pt, const std::vector<dem::ParticleSpec>& ps) {
    std::vector<std::size_t> order(ps.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        const double la = ps[a].x - ps[a].r, lb = ps[b].x - ps[b].r;
        return la != lb ? la < lb : a < b;
    });
    std::size_t pairs = 0, first = 0, second = 0;
    for (std::size_t m = 0; m < order.size(); ++m) {
        const auto& a = ps[order[m]];
        for (std::size_t n = m + 1; n < order.size(); ++n) {
            const auto& b = ps[order[n]];
            if (b.x - b.r > a.x + a.r) break; // sorted by left edge: no later grain reaches a
            const double reach = a.r + b.r;
            const double dist = std::hypot(b.x - a.x, b.y - a.y);
            if (reach - dist <= 1e-12 * reach) continue; // apart or touching
            const std::size_t i = std::min(order[m], order[n]), j = std::max(order[m], order[n]);
            if (pairs == 0 || std::make_pair(i, j) < std::make_pair(first, second)) {
                first = i;
                second = j;
            }
            ++pairs;
        }
    }
    if (pairs == 0) return;
    const auto& a = ps[first];
    const auto& b = ps[second];
    const double dist = std::hypot(b.x - a.x, b.y - a.y);
    const std::string ia = std::to_string(first), ib = std::to_string(second);
    auto at = [](const dem::ParticleSpec& p) {
        std::ostringstream o;
        o << std::setprecision(6) << '(' << p.x << ", " << p.y << ") m, r = " << p.r << " m";
        return o.str();
    };
    std::string why = "grain " + ib + " at " + at(b) + " overlaps grain " + ia + " (particles.grain." + ia +
                      ") at " + at(a) + " by " + shortNum(a.r + b.r - dist) + " m: centre distance " +
                      shortNum(dist) + " m < r" + ia + " + r" + ib + " = " + shortNum(a.r + b.r) +
                      " m; explicit grains must not overlap (allowed: centre distance >= r" + ia + " + r" +
                      ib + ")";
    if (pairs > 1) why += "; " + std::to_string(pairs) + " overlapping pairs in all";
    pt.fail("grain." + ib, why);
}
} // namespace

namespace {
/// particles.source: the grains from the scene's [[particles.grain]] tables, a CSV file, a prepared
/// bed or the generator (d.particles, d.inputFile, d.trimHeight).
void readGrains(const SceneTable& pt, DemSetup& d, double length, double height) {
    d.source = pt.choice("source");
    // the scene that writes a missing bed (run by the command line first: src/app/Prepare.cpp)
    const std::string prepare = pt.text("prepare");
    if (!prepare.empty() && d.source != "bed")
        pt.fail("prepare", "names the scene that writes particles.file; it needs particles.source = \"bed\"");
    if (d.source == "grains") {
        for (const SceneTable& g : pt.tableArray("grain")) {
            dem::ParticleSpec p;
            p.x = g.number("x");
            p.y = g.number("y");
            p.r = g.number("r");
            p.motion = motionOf(g.choice("kind"));
            const auto v = g.vec2("velocity");
            p.vx = v[0];
            p.vy = v[1];
            p.w = g.number("omega");
            p.id = static_cast<std::int64_t>(d.particles.size());
            d.particles.push_back(p);
        }
        if (d.particles.empty())
            pt.fail("grain", "source = \"grains\" needs at least one [[particles.grain]]");
        refuseOverlaps(pt, d.particles);
    } else if (d.source == "csv") {
        d.inputFile = pt.text("file");
        d.particles = readCsv(pt, d.inputFile);
    } else if (d.source == "bed") {
        const std::string file = pt.text("file");
        d.inputFile = file;
        io::ParticleTable t;
        try {
            t = io::readParticleTable(file);
        } catch (const std::exception& e) {
            pt.fail("file", e.what());
        }
        for (std::size_t k = 0; k < t.x.size(); ++k) {
            dem::ParticleSpec p;
            p.id = t.id[k];
            p.x = t.x[k];
            p.y = t.y[k];
            p.r = t.r[k];
            if (t.kind[k] < 0 || t.kind[k] > 2)
                pt.fail("file", file + ": particle " + std::to_string(t.id[k]) + " has kind " +
                                    std::to_string(t.kind[k]) + " (allowed 0 free, 1 fixed, 2 driven)");
            p.motion = static_cast<dem::Motion>(t.kind[k]);
            p.vx = t.vx[k];
            p.vy = t.vy[k];
            p.w = t.omega[k];
            for (const auto& [what, v, bound] :
                 {std::tuple{"x", p.x, kAbsurdlyLarge}, std::tuple{"y", p.y, kAbsurdlyLarge},
                  std::tuple{"r", p.r, kAbsurdlyLarge}, std::tuple{"vx", p.vx, kMaxGrainSpeed},
                  std::tuple{"vy", p.vy, kMaxGrainSpeed}, std::tuple{"omega", p.w, kMaxGrainSpin}})
                if (!std::isfinite(v) || std::fabs(v) > bound)
                    pt.fail("file", file + ": particle " + std::to_string(t.id[k]) + " has " + what + " = " +
                                        shortNum(v) + " (allowed: finite, of size up to " + shortNum(bound) +
                                        ")");
            d.particles.push_back(p);
        }
        std::sort(d.particles.begin(), d.particles.end(),
                  [](const auto& a, const auto& b) { return a.id < b.id; });
        for (std::size_t k = 0; k < d.particles.size(); ++k)
            if (d.particles[k].id != static_cast<std::int64_t>(k))
                pt.fail("file", file + ": particle ids are not 0.." + std::to_string(d.particles.size() - 1) +
                                    (k > 0 && d.particles[k].id == d.particles[k - 1].id
                                         ? ": id " + std::to_string(d.particles[k].id) + " appears twice"
                                         : ": id " + std::to_string(k) + " is missing") +
                                    " (each id once)");
        if (pt.boolean("at_rest"))
            for (auto& p : d.particles) p.vx = p.vy = p.w = 0.0;
    } else {
        const SceneTable g = pt.table("generate");
        dem::PackingRequest q;
        q.seed = static_cast<std::uint64_t>(g.integer("seed"));
        q.count = g.integer("count");
        q.dmin = g.number("diameter_min");
        q.dmax = g.number("diameter_max");
        if (q.dmax < q.dmin)
            g.fail("diameter_max", "is below particles.generate.diameter_min = " + shortNum(q.dmin) +
                                       " m (allowed [diameter_min, inf) = [" + shortNum(q.dmin) +
                                       ", inf) m)");
        const auto lo = g.vec2("box_min"), hi = g.vec2("box_max", {.fallback = {{length, height}}});
        q.box = {lo[0], lo[1], hi[0], hi[1]};
        if (lo[0] < 0 || lo[1] < 0 || hi[0] > length || hi[1] > height || hi[0] - lo[0] < q.dmax ||
            hi[1] - lo[1] < q.dmax)
            g.fail("box_max", "the box must lie in the domain [0, " + std::to_string(length) + "] x [0, " +
                                  std::to_string(height) + "] m and be wider and taller than diameter_max");
        // the discs must fit before any is placed: their area at diameter_min against the densest
        // packing of discs (pi / sqrt(12) = 0.907), else the generator would try in vain
        const double need = static_cast<double>(q.count) * std::numbers::pi * 0.25 * q.dmin * q.dmin;
        const double room = 0.9069 * (hi[0] - lo[0]) * (hi[1] - lo[1]);
        if (need > room)
            g.fail("count",
                   log::cat("discs of diameter >= ", shortNum(q.dmin), " m cover at least ", shortNum(need),
                            " m^2, more than the densest packing leaves in the box (", shortNum(room),
                            " m^2): at most ",
                            static_cast<long>(room / (std::numbers::pi * 0.25 * q.dmin * q.dmin)),
                            " fit; a random packing places far fewer"));
        try {
            d.particles = dem::randomPacking(q);
        } catch (const std::exception& e) {
            g.fail("count", e.what());
        }
        d.trimHeight = g.number("trim_height");
    }
}

/// Every grain has a positive radius and lies inside the domain (d.rmin, d.rmax).
void checkGrains(const SceneTable& pt, DemSetup& d, double length, double height) {
    if (d.particles.empty()) {
        if (!d.inputFile.empty())
            pt.fail("file",
                    d.inputFile +
                        " holds no particles (its /particles table has no rows): particles.source = \"" +
                        d.source + "\" needs at least one");
        pt.fail("source", "gives no particles");
    }

    // every grain inside the domain; a settled bed presses into the walls by a small overlap
    d.rmin = d.particles.front().r;
    d.rmax = d.rmin;
    // a bad grain is named by the key it came from: its [[particles.grain]] table, the file, or the source
    auto where = [&](const dem::ParticleSpec& p) {
        return d.source == "grains"     ? "grain." + std::to_string(p.id)
               : d.source == "generate" ? std::string("source")
                                        : std::string("file");
    };
    for (const auto& p : d.particles) {
        if (!(p.r > 0.0))
            pt.fail(where(p), "particle " + std::to_string(p.id) + " has radius " + shortNum(p.r) +
                                  " m (allowed (0, inf))");
        // allowed: wall overlaps up to 20 % of the radius (a settled bed 0.16 m deep,
        // cases/jet_bed_wide.toml, presses its lowest grains 10.4 % of r into the floor at k_n = 1.1e5 N/m)
        const double in = 0.8 * p.r;
        if (!(p.x - in >= 0 && p.x + in <= length && p.y - in >= 0 && p.y + in <= height))
            pt.fail(where(p),
                    "particle " + std::to_string(p.id) + " at (" + shortNum(p.x) + ", " + shortNum(p.y) +
                        ") m with r = " + shortNum(p.r) + " m is not inside the domain [0, " +
                        shortNum(length) + "] x [0, " + shortNum(height) + "] m (particles.source = \"" +
                        d.source +
                        "\"; allowed: centre within 0.8 r of the box, wall overlaps up to 20 % of r)");
        d.rmin = std::min(d.rmin, p.r);
        d.rmax = std::max(d.rmax, p.r);
    }
}

/// The pair laws: [contact] and [bonds] (dem::LawParams; the tangential law's own keys by it).
void readLaws(const Scene& scene, DemSetup& d) {
    const SceneTable c = scene["contact"];
    dem::LawParams& L = d.laws;
    // N/m per metre of thickness: a soft gel to a hard mineral, with room on both sides
    L.kn = c.number("kn");
    L.ks = c.number("ks", {.fallback = L.kn});
    L.restitution = c.number("restitution");
    L.calibratedDamping = c.choice("damping") == "calibrated";
    L.mu = c.number("friction");
    // the tangential law by name (dem/laws/Registry.hpp), then its own keys
    L.tangential = static_cast<std::uint8_t>(dem::TangentialLaws::indexOf(c.choice("tangential")));
    dem::TangentialLaws::with(L.tangential, [&]<class Law>() { Law::read(c, L); });
    L.kRollRatio = c.number("rolling_stiffness");
    L.muRoll = c.number("rolling_friction", {.fallback = L.mu / 3.0});

    const SceneTable b = scene["bonds"];
    // read (and checked) even at strength 0, so a sweep can switch bonds off with one --set
    L.bondStrength = b.number("strength");
    L.knb = b.number("normal_stiffness") * L.kn;
    L.ksb = b.number("shear_stiffness") * L.kn;
    L.bondGap = b.number("gap") * 2.0 * d.rmin;
    L.bondDampingRatio = b.number("damping_ratio", {.fallback = dem::dampingRatio(L.restitution)});
    L.yieldOnPairForce = b.choice("yield_force") == "pair";
}

/// Derived from the grains and the laws: the critical DEM step and the step (dem.dt or
/// dem.dt_fraction), the neighbour skin and the ghost range that covers the longest bond.
void deriveDemStep(const Scene& scene, DemSetup& d) {
    dem::LawParams& L = d.laws;
    const SceneTable st = scene["dem"];
    d.mMin = d.density * std::numbers::pi * d.rmin * d.rmin;
    d.kMax = L.kn;
    d.kMaxFrom = "contact.kn";
    auto stiffer = [&](double k, const char* from) {
        if (k > d.kMax) {
            d.kMax = k;
            d.kMaxFrom = from;
        }
    };
    dem::TangentialLaws::with(L.tangential,
                              [&]<class Law>() { stiffer(Law::stiffness(L), Law::kStiffnessKey); });
    if (L.bonds()) {
        stiffer(L.knb, "bonds.normal_stiffness x contact.kn");
        stiffer(L.ksb, "bonds.shear_stiffness x contact.kn");
    }
    d.dtCritical = 2.0 * std::sqrt(d.mMin / d.kMax);
    const double maxFraction = st.number("max_dt_fraction");
    d.dtLimit = maxFraction * d.dtCritical;
    if (st.has("dt")) {
        d.dtAsked = st.number("dt");
        if (d.dtAsked > d.dtLimit) {
            std::ostringstream m;
            m << std::setprecision(4) << "= " << d.dtAsked
              << " s exceeds dem.max_dt_fraction x dt_crit = " << maxFraction << " x " << d.dtCritical
              << " = " << d.dtLimit << " s; dt_crit = 2 sqrt(m_min / k_max) with m_min = " << d.mMin
              << " kg/m (r_min = " << d.rmin << " m, particles.density = " << d.density
              << " kg/m^3) and k_max = " << d.kMax << " N/m (" << d.kMaxFrom << ")";
            st.fail("dt", m.str());
        }
    } else {
        d.dtAsked = st.number("dt_fraction", {.range = Range{0.0, maxFraction, true, false}}) * d.dtCritical;
    }
    d.skin = st.number("skin") * 2.0 * d.rmin;
    // the ghost shell covers the longest intact bond (bonding gap plus the stretch at rupture) as
    // well as the contact range: checked here, once, as LAMMPS does for its bonds
    const double bondReach = L.bonds() ? L.bondGap + L.bondStrength / L.knb : 0.0;
    d.ghostRange = 2.0 * d.rmax + std::max(d.skin, bondReach + 0.5 * d.skin);
    d.checkBondsEvery = st.integer("check_bonds_every");
#ifndef NDEBUG
    if (d.checkBondsEvery == 0) d.checkBondsEvery = 1;
#endif
}

} // namespace

DemSetup readDemSetup(const Scene& scene, double length, double height, double fluidDensity) {
    DemSetup d;
    const SceneTable root = scene.root();
    if (!root.has("particles")) return d;
    const SceneTable pt = scene["particles"];
    d.enabled = true;
    d.density = pt.number("density"); // kg/m^3: cork to tungsten, with room
    d.fluidDensity = pt.number("fluid_density", {.fallback = fluidDensity});
    if (d.fluidDensity >= d.density)
        pt.fail("fluid_density", "must be below particles.density = " + std::to_string(d.density) +
                                     " (the grains would float)");
    d.gravity = pt.vec2("gravity"); // m/s^2, up to 1000 g
    const double reduce = 1.0 - d.fluidDensity / d.density;
    d.reducedGravity = {d.gravity[0] * reduce, d.gravity[1] * reduce};
    d.erosionThreshold = pt.number("erosion_threshold");
    const auto walls = pt.choiceList("walls");
    for (int w = 0; w < dem::kWalls; ++w)
        d.walls.on[w] =
            std::find(walls.begin(), walls.end(), kWallNames[static_cast<std::size_t>(w)]) != walls.end();
    d.walls.xmin = 0;
    d.walls.xmax = length;
    d.walls.ymin = 0;
    // the top wall may sit below the domain's top, to keep grains clear of an outlet or inlet there
    d.walls.ymax = pt.number("top_wall", {.fallback = height, .range = Range{0.0, height, true, false}});

    readGrains(pt, d, length, height);
    checkGrains(pt, d, length, height);
    readLaws(scene, d);
    deriveDemStep(scene, d);
    const SceneTable run = scene["run"];
    d.stopKineticEnergy = run.number("stop_kinetic_energy");
    d.stopAfter = run.number("stop_after");
    d.bedOutput = scene["output"].text("bed");
    if (!d.bedOutput.empty() &&
        (d.bedOutput.find('/') != std::string::npos || d.bedOutput == "." || d.bedOutput == ".." ||
         io::isOutputName(d.bedOutput) || d.bedOutput.size() < 4 ||
         d.bedOutput.substr(d.bedOutput.size() - 3) != ".h5"))
        scene["output"].fail(
            "bed", "must be a plain file name ending in .h5, other than the names of lbdem's own output "
                   "(it is written in the output folder), e.g. \"bed.h5\"");
    for (long id : scene["output"].integerList(
             "track", {.range = Range::closed(0, static_cast<double>(d.particles.size()) - 1)}))
        d.track.push_back(static_cast<std::int64_t>(id));
    return d;
}

std::string DemSetup::summary() const {
    std::ostringstream o;
    o << std::setprecision(6);
    o << "  particles      " << particles.size() << " from " << source << ", r = " << rmin << " - " << rmax
      << " m, density " << density << " kg/m^3, reduced gravity (" << reducedGravity[0] << ", "
      << reducedGravity[1] << ") m/s^2\n"
      << "  contact        kn = " << laws.kn << " N/m, e_n = " << laws.restitution << " ("
      << (laws.calibratedDamping ? "calibrated" : "textbook") << " damping), mu = " << laws.mu << ", "
      << dem::TangentialLaws::names()[laws.tangential] << " tangential, rolling k_omega = " << laws.kRollRatio
      << " kn, mu_omega = " << laws.muRoll << "\n";
    if (laws.bonds())
        o << "  bonds          C = " << laws.bondStrength << " N, k_nb = " << laws.knb
          << ", k_sb = " << laws.ksb << " N/m, gap " << laws.bondGap << " m, damping ratio "
          << laws.bondDampingRatio << ", yield on the " << (laws.yieldOnPairForce ? "pair" : "bond")
          << " force\n";
    else
        o << "  bonds          none\n";
    o << "  DEM step       dt = " << dt << " s = " << dt / dtCritical
      << " dt_crit (dt_crit = 2 sqrt(m_min/k_max) = " << dtCritical << " s, m_min = " << mMin
      << " kg/m, k_max = " << kMax << " N/m from " << kMaxFrom << "; allowed up to " << dtLimit << " s)\n"
      << "  neighbours     skin " << skin << " m, ghost range " << ghostRange << " m\n";
    return o.str();
}

} // namespace lbdem
