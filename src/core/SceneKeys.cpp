// The scene key table. To add a key: one entry here (in the order of its README table), then read
// it with its getter and no default or range at the call site (src/sim/...), then regenerate the
// README tables: `build/lbdem --list-keys --format markdown` (ctest docs.readme_keys shows the diff).
#include "lbdem/core/SceneKeys.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace lbdem {

namespace {
using T = KeyType;
constexpr double kMaxSteps = 1e12; // step counts and output intervals: far beyond any run

const std::vector<std::string> kSideKinds = {"wall", "velocity", "inlet", "pressure", "outlet", "periodic"};
const std::vector<std::string> kWalls = {"left", "right", "bottom", "top"};

std::vector<KeySpec> makeKeys() {
    const Range positive = Range::positive(), nonNegative = Range::nonNegative();
    return {
        // ---------------------------------------------------------------- domain and fluid
        {.key = "scene.description",
         .type = T::Text,
         .fallback = "\"\"",
         .section = "fluid",
         .meaning = "what the scene shows (free text, for the reader)"},
        {.key = "domain.length",
         .type = T::Number,
         .unit = "m",
         .range = positive,
         .section = "fluid",
         .meaning = "width of the box; cells = round(length / dx)"},
        {.key = "domain.height",
         .type = T::Number,
         .unit = "m",
         .range = positive,
         .section = "fluid",
         .meaning = "height of the box; cells = round(height / dx)"},
        {.key = "domain.dx",
         .type = T::Number,
         .unit = "m",
         .range = positive,
         .section = "fluid",
         .meaning = "lattice spacing (also the cell size of a particle-only scene's blocks)"},
        {.key = "fluid.density",
         .type = T::Number,
         .unit = "kg/m^3",
         .range = Range::closed(1e-3, 1e5),
         .section = "fluid",
         .meaning = "rho of the fluid"},
        {.key = "fluid.viscosity",
         .type = T::Number,
         .unit = "m^2/s",
         .range = Range::closed(1e-12, 1e2),
         .section = "fluid",
         .meaning = "kinematic viscosity nu"},
        {.key = "fluid.lattice_speed",
         .type = T::Number,
         .unit = "m/s",
         .derived = "one of lattice_speed, dt, tau",
         .range = Range::closed(1e-6, 1e6),
         .section = "fluid",
         .meaning = "the time step as the lattice speed c = dx / dt"},
        {.key = "fluid.dt",
         .type = T::Number,
         .unit = "s",
         .derived = "one of lattice_speed, dt, tau",
         .range = positive,
         .section = "fluid",
         .meaning = "the lattice time step"},
        {.key = "fluid.tau",
         .type = T::Number,
         .unit = "1",
         .derived = "one of lattice_speed, dt, tau",
         .range = Range{0.5, 100.0, true, false},
         .section = "fluid",
         .meaning =
             "the time step as the relaxation time: dt = (tau - 1/2) dx^2 / (3 nu); tau must exceed 0.5"},
        {.key = "fluid.collision",
         .type = T::Name,
         .fallback = "\"mrt\"",
         .names = {"mrt", "bgk"},
         .section = "fluid",
         .meaning = "collision operator"},
        {.key = "fluid.mrt.s_e",
         .type = T::Number,
         .unit = "1",
         .fallback = "1.64",
         .range = Range::open(0.0, 2.0),
         .section = "fluid",
         .meaning = "MRT relaxation rate of the energy moment"},
        {.key = "fluid.mrt.s_eps",
         .type = T::Number,
         .unit = "1",
         .fallback = "1.54",
         .range = Range::open(0.0, 2.0),
         .section = "fluid",
         .meaning = "MRT relaxation rate of the energy-square moment"},
        {.key = "fluid.mrt.s_q",
         .type = T::Number,
         .unit = "1",
         .fallback = "1.9",
         .range = Range::open(0.0, 2.0),
         .section = "fluid",
         .meaning = "MRT relaxation rate of the energy-flux moments"},
        {.key = "fluid.stores",
         .type = T::Name,
         .fallback = "\"auto\"",
         .names = {"auto", "cache", "stream"},
         .section = "fluid",
         .meaning = "how the update writes its populations: ordinary (cache) or non-temporal (stream) "
                    "stores, or chosen (auto); the same bits in every mode"},
        {.key = "fluid.body_force",
         .type = T::Pair,
         .unit = "m/s^2",
         .fallback = "[0.0, 0.0]",
         .range = Range::closed(-1e4, 1e4),
         .section = "fluid",
         .meaning = "[gx, gy] acceleration of the fluid, Guo forcing"},
        {.key = "fluid.initial_velocity",
         .type = T::Pair,
         .unit = "m/s",
         .fallback = "[0.0, 0.0]",
         .section = "fluid",
         .meaning = "[ux, uy] of the fluid at the start"},
        {.key = "fluid.mach_limit",
         .type = T::Number,
         .unit = "1",
         .fallback = "0.3",
         .range = Range::open(0.0, 1.0),
         .section = "fluid",
         .meaning = "refuse a scene whose boundary or initial speed is above this Mach number"},
        {.key = "fluid.mach_warn",
         .type = T::Number,
         .unit = "1",
         .fallback = "0.2",
         .range = Range::open(0.0, 1.0),
         .section = "fluid",
         .meaning = "warn above this Mach number"},

        // ---------------------------------------------------------------- boundaries
        {.key = "boundary.SIDE",
         .type = T::Name,
         .names = kSideKinds,
         .section = "boundary",
         .meaning = "each of left, right, bottom, top: a name for the whole side (wall, periodic, outlet), "
                    "or [[boundary.SIDE]] segments"},
        {.key = "boundary.SIDE[].kind",
         .type = T::Name,
         .names = kSideKinds,
         .section = "boundary",
         .meaning = "a segment's boundary: wall, velocity (= inlet), pressure (= outlet), periodic"},
        {.key = "boundary.SIDE[].from",
         .type = T::Number,
         .unit = "m",
         .fallback = "0.0",
         .rangeText = "[0, the side's length]",
         .section = "boundary",
         .meaning = "where the segment starts, along the side"},
        {.key = "boundary.SIDE[].to",
         .type = T::Number,
         .unit = "m",
         .derived = "the side's length",
         .rangeText = "[0, the side's length]",
         .section = "boundary",
         .meaning = "where the segment ends, along the side"},
        {.key = "boundary.SIDE[].velocity",
         .type = T::Pair,
         .unit = "m/s",
         .fallback = "[0.0, 0.0]",
         .section = "boundary",
         .meaning = "[ux, uy] of a wall or inlet (required for an inlet; the mean for a parabolic profile)"},
        {.key = "boundary.SIDE[].profile",
         .type = T::Name,
         .fallback = "\"uniform\"",
         .names = {"uniform", "parabolic"},
         .section = "boundary",
         .meaning = "an inlet's velocity profile"},
        {.key = "boundary.SIDE[].ramp_time",
         .type = T::Number,
         .unit = "s",
         .fallback = "0.0",
         .range = nonNegative,
         .section = "boundary",
         .meaning = "an inlet's velocity rises from 0 over this time"},
        {.key = "boundary.SIDE[].pressure",
         .type = T::Number,
         .unit = "Pa",
         .fallback = "0.0",
         .section = "boundary",
         .meaning = "an outlet's gauge pressure"},
        {.key = "boundary.SIDE[].backflow",
         .type = T::Name,
         .fallback = "\"free\"",
         .names = {"free", "blocked"},
         .section = "boundary",
         .meaning =
             "an outlet's inflow: free, or blocked (the inflow part of the velocity is dropped at the face)"},

        // ---------------------------------------------------------------- run and output
        {.key = "run.steps",
         .type = T::Integer,
         .unit = "steps",
         .derived = "one of steps, end_time",
         .range = Range::closed(0, kMaxSteps),
         .section = "run",
         .meaning = "length of the run in lattice steps"},
        {.key = "run.end_time",
         .type = T::Number,
         .unit = "s",
         .derived = "one of steps, end_time",
         .range = nonNegative,
         .section = "run",
         .meaning = "length of the run in time (at most 1e12 steps)"},
        {.key = "run.stop_kinetic_energy",
         .type = T::Number,
         .unit = "J/m",
         .fallback = "-1.0",
         .section = "run",
         .meaning =
             "end a settling run early once the grains' total kinetic energy is below this (< 0: never)"},
        {.key = "run.stop_after",
         .type = T::Number,
         .unit = "s",
         .fallback = "0.0",
         .range = nonNegative,
         .section = "run",
         .meaning = "... but not before this time"},
        {.key = "output.enabled",
         .type = T::Boolean,
         .fallback = "true",
         .section = "run",
         .meaning = "write anything at all"},
        {.key = "output.snapshot_interval",
         .type = T::Number,
         .unit = "s",
         .fallback = "0.0",
         .range = nonNegative,
         .section = "run",
         .meaning = "time between snapshots (0: none; at most 1e12 steps)"},
        {.key = "output.series_interval",
         .type = T::Number,
         .unit = "s",
         .derived = "run length / 100",
         .range = nonNegative,
         .section = "run",
         .meaning = "time between series.csv rows (at least one step)"},
        {.key = "output.fields",
         .type = T::Names,
         .fallback = "[\"rho\", \"ux\", \"uy\"]",
         .names = {"rho", "ux", "uy", "pressure"},
         .section = "run",
         .meaning = "the fields of a snapshot"},
        {.key = "output.track",
         .type = T::Integers,
         .fallback = "[]",
         .rangeText = "[0, particle count - 1]",
         .section = "run",
         .meaning =
             "particle ids whose position, velocity, force, torque and fluid force are written (see below)"},
        {.key = "output.track_interval",
         .type = T::Number,
         .unit = "s",
         .fallback = "0.0",
         .range = nonNegative,
         .section = "run",
         .meaning = "time between track.csv rows (0: the tracked grains go to series.csv)"},
        {.key = "output.bed",
         .type = T::Text,
         .fallback = "\"\"",
         .section = "run",
         .meaning =
             "a file name ending in .h5: save the final particles (trimmed, renumbered, at rest) as a bed"},
        {.key = "checkpoint.every_steps",
         .type = T::Integer,
         .unit = "steps",
         .fallback = "0",
         .range = Range::closed(0, kMaxSteps),
         .section = "run",
         .meaning = "write a checkpoint this often (0: off)"},
        {.key = "checkpoint.every_minutes",
         .type = T::Number,
         .unit = "min",
         .fallback = "30.0",
         .range = nonNegative,
         .section = "run",
         .meaning = "... and this often in wall time (0: off)"},
        {.key = "checkpoint.keep",
         .type = T::Integer,
         .fallback = "2",
         .range = Range::closed(1, 1000),
         .section = "run",
         .meaning = "the newest checkpoints kept"},
        {.key = "checkpoint.at_end",
         .type = T::Boolean,
         .fallback = "false",
         .section = "run",
         .meaning = "write a checkpoint at the end of the run"},
        {.key = "watchdog.every_steps",
         .type = T::Integer,
         .unit = "steps",
         .fallback = "50",
         .range = Range::closed(0, kMaxSteps),
         .section = "run",
         .meaning = "check the state for trouble this often (0: at series rows only)"},
        {.key = "watchdog.max_mach",
         .type = T::Number,
         .unit = "1",
         .fallback = "0.7",
         .range = positive,
         .section = "run",
         .meaning = "stop above this local Mach number"},
        {.key = "watchdog.max_overlap",
         .type = T::Number,
         .unit = "r",
         .fallback = "0.5",
         .range = positive,
         .section = "run",
         .meaning = "stop above this pair overlap (of the smaller radius); also the largest initial overlap "
                    "accepted"},
        {.key = "watchdog.max_mass_drift",
         .type = T::Number,
         .unit = "1",
         .fallback = "0.05",
         .range = positive,
         .section = "run",
         .meaning = "stop above this relative mass drift (closed boxes)"},

        // ---------------------------------------------------------------- particles
        {.key = "particles.density",
         .type = T::Number,
         .unit = "kg/m^3",
         .range = Range::closed(1.0, 1e5),
         .section = "particles",
         .meaning = "rho_s of the grains"},
        {.key = "particles.fluid_density",
         .type = T::Number,
         .unit = "kg/m^3",
         .derived = "fluid.density, or 0 without [fluid]",
         .range = nonNegative,
         .section = "particles",
         .meaning = "rho_f for buoyancy: the grains feel g (1 - rho_f / rho_s); below particles.density"},
        {.key = "particles.gravity",
         .type = T::Pair,
         .unit = "m/s^2",
         .fallback = "[0.0, -9.81]",
         .range = Range::closed(-1e4, 1e4),
         .section = "particles",
         .meaning = "g acting on the grains"},
        {.key = "particles.erosion_threshold",
         .type = T::Number,
         .unit = "J/m",
         .fallback = "2e-05",
         .range = positive,
         .section = "particles",
         .meaning = "kinetic energy above which a grain counts as eroded"},
        {.key = "particles.walls",
         .type = T::Names,
         .fallback = "[\"left\", \"right\", \"bottom\", \"top\"]",
         .names = kWalls,
         .section = "particles",
         .meaning = "the sides of the box acting on grains"},
        {.key = "particles.top_wall",
         .type = T::Number,
         .unit = "m",
         .derived = "domain.height",
         .rangeText = "(0, domain.height]",
         .section = "particles",
         .meaning = "height of the top wall (the jet scenes keep grains 6 mm below the nozzle)"},
        {.key = "particles.source",
         .type = T::Name,
         .names = {"grains", "csv", "bed", "generate"},
         .section = "particles",
         .meaning = "where the grains come from: [[particles.grain]], a CSV or bed file, or the generator"},
        {.key = "particles.prepare",
         .type = T::Text,
         .fallback = "\"\"",
         .section = "particles",
         .meaning = "with source = \"bed\": the scene that writes a missing particles.file (see below)"},
        {.key = "particles.file",
         .type = T::Text,
         .fallback = "\"\"",
         .section = "particles",
         .meaning =
             "source = \"csv\": x, y, r[, kind, vx, vy, omega] rows; \"bed\": an lbdem bed or snapshot"},
        {.key = "particles.at_rest",
         .type = T::Boolean,
         .fallback = "true",
         .section = "particles",
         .meaning = "source = \"bed\": start the grains of the bed at rest"},
        {.key = "particles.grain[].x",
         .type = T::Number,
         .unit = "m",
         .section = "particles",
         .meaning = "source = \"grains\": a grain's centre x"},
        {.key = "particles.grain[].y",
         .type = T::Number,
         .unit = "m",
         .section = "particles",
         .meaning = "... its centre y"},
        {.key = "particles.grain[].r",
         .type = T::Number,
         .unit = "m",
         .range = positive,
         .section = "particles",
         .meaning = "... its radius"},
        {.key = "particles.grain[].kind",
         .type = T::Name,
         .fallback = "\"free\"",
         .names = {"free", "fixed", "driven"},
         .section = "particles",
         .meaning = "... its motion: free, fixed, or driven at its velocity and omega"},
        {.key = "particles.grain[].velocity",
         .type = T::Pair,
         .unit = "m/s",
         .fallback = "[0.0, 0.0]",
         .range = Range::closed(-1e3, 1e3),
         .section = "particles",
         .meaning = "... its initial velocity"},
        {.key = "particles.grain[].omega",
         .type = T::Number,
         .unit = "rad/s",
         .fallback = "0.0",
         .range = Range::closed(-1e6, 1e6),
         .section = "particles",
         .meaning = "... its initial spin"},
        {.key = "particles.generate.seed",
         .type = T::Integer,
         .fallback = "1",
         .range = nonNegative,
         .section = "particles",
         .meaning = "source = \"generate\": the random seed"},
        {.key = "particles.generate.count",
         .type = T::Integer,
         .range = Range::closed(1, 1e7),
         .section = "particles",
         .meaning = "... the number of grains"},
        {.key = "particles.generate.diameter_min",
         .type = T::Number,
         .unit = "m",
         .range = positive,
         .section = "particles",
         .meaning = "... the smallest diameter"},
        {.key = "particles.generate.diameter_max",
         .type = T::Number,
         .unit = "m",
         .range = positive,
         .section = "particles",
         .meaning = "... the largest diameter (at least diameter_min)"},
        {.key = "particles.generate.box_min",
         .type = T::Pair,
         .unit = "m",
         .fallback = "[0.0, 0.0]",
         .section = "particles",
         .meaning = "... the lower left corner of the box they are placed in"},
        {.key = "particles.generate.box_max",
         .type = T::Pair,
         .unit = "m",
         .derived = "[domain.length, domain.height]",
         .section = "particles",
         .meaning = "... its upper right corner (in the domain)"},
        {.key = "particles.generate.trim_height",
         .type = T::Number,
         .unit = "m",
         .fallback = "-1.0",
         .section = "particles",
         .meaning = "... an output.bed keeps the grains below this height (< 0: all)"},
        {.key = "contact.kn",
         .type = T::Number,
         .unit = "N/m",
         .fallback = "1.1e5",
         .range = Range::closed(1e-3, 1e13),
         .section = "particles",
         .meaning = "normal contact stiffness"},
        {.key = "contact.ks",
         .type = T::Number,
         .unit = "N/m",
         .derived = "= contact.kn",
         .range = Range::closed(1e-3, 1e13),
         .section = "particles",
         .meaning = "tangential contact stiffness"},
        {.key = "contact.restitution",
         .type = T::Number,
         .unit = "1",
         .fallback = "0.3",
         .range = Range{0.0, 1.0, true, false},
         .section = "particles",
         .meaning = "normal restitution coefficient"},
        {.key = "contact.damping",
         .type = T::Name,
         .fallback = "\"calibrated\"",
         .names = {"calibrated", "textbook"},
         .section = "particles",
         .meaning =
             "normal damping from the restitution: calibrated (gives it exactly) or the textbook formula"},
        {.key = "contact.friction",
         .type = T::Number,
         .unit = "1",
         .fallback = "0.3",
         .range = nonNegative,
         .section = "particles",
         .meaning = "Coulomb friction coefficient mu"},
        {.key = "contact.tangential",
         .type = T::Name,
         .fallback = "\"elastic\"",
         .names = {"elastic", "viscous"},
         .section = "particles",
         .meaning = "tangential law (dem/laws/Registry.hpp): elastic spring, or viscous"},
        {.key = "contact.gamma_s",
         .type = T::Number,
         .unit = "N s/m",
         .range = positive,
         .section = "particles",
         .meaning = "viscous tangential coefficient (required with tangential = \"viscous\")"},
        {.key = "contact.rolling_stiffness",
         .type = T::Number,
         .unit = "contact.kn",
         .fallback = "0.1",
         .range = nonNegative,
         .section = "particles",
         .meaning = "rolling stiffness k_omega / kn"},
        {.key = "contact.rolling_friction",
         .type = T::Number,
         .unit = "1",
         .derived = "contact.friction / 3",
         .range = nonNegative,
         .section = "particles",
         .meaning = "rolling friction mu_omega"},
        {.key = "bonds.strength",
         .type = T::Number,
         .unit = "N",
         .fallback = "0.0",
         .range = nonNegative,
         .section = "particles",
         .meaning = "bond strength C (0: no bonds)"},
        {.key = "bonds.normal_stiffness",
         .type = T::Number,
         .unit = "contact.kn",
         .fallback = "0.5",
         .range = positive,
         .section = "particles",
         .meaning = "bond normal stiffness k_nb / kn"},
        {.key = "bonds.shear_stiffness",
         .type = T::Number,
         .unit = "contact.kn",
         .fallback = "0.2",
         .range = positive,
         .section = "particles",
         .meaning = "bond shear stiffness k_sb / kn"},
        {.key = "bonds.gap",
         .type = T::Number,
         .unit = "D_min",
         .fallback = "0.05",
         .range = nonNegative,
         .section = "particles",
         .meaning = "grains closer than this are bonded at the start"},
        {.key = "bonds.damping_ratio",
         .type = T::Number,
         .unit = "1",
         .derived = "that of contact.restitution",
         .range = Range::closed(0.0, 1.0),
         .section = "particles",
         .meaning = "damping ratio of the bond springs"},
        {.key = "bonds.yield_force",
         .type = T::Name,
         .fallback = "\"bond\"",
         .names = {"bond", "pair"},
         .section = "particles",
         .meaning = "what the yield test sees: the bond springs' force (bond, SPEC), or the pair's with the "
                    "contact's elastic compression (pair, the seed's wording)"},
        {.key = "dem.dt",
         .type = T::Number,
         .unit = "s",
         .derived = "from dem.dt_fraction",
         .range = positive,
         .section = "particles",
         .meaning = "the DEM step (at most dem.max_dt_fraction x dt_crit)"},
        {.key = "dem.dt_fraction",
         .type = T::Number,
         .unit = "dt_crit",
         .fallback = "0.1",
         .rangeText = "(0, dem.max_dt_fraction]",
         .section = "particles",
         .meaning = "the DEM step as a fraction of dt_crit = 2 sqrt(m_min / k_max), without dem.dt"},
        {.key = "dem.max_dt_fraction",
         .type = T::Number,
         .unit = "dt_crit",
         .fallback = "0.2",
         .range = Range::open(0.0, 1.0),
         .section = "particles",
         .meaning = "the largest DEM step allowed"},
        {.key = "dem.skin",
         .type = T::Number,
         .unit = "D_min",
         .fallback = "0.1",
         .range = positive,
         .section = "particles",
         .meaning = "neighbour list skin"},
        {.key = "dem.check_bonds_every",
         .type = T::Integer,
         .unit = "steps",
         .fallback = "0",
         .range = nonNegative,
         .section = "particles",
         .meaning = "check the bond bookkeeping this often (0: never; every step in Debug)"},
        {.key = "coupling.hydraulic_radius",
         .type = T::Number,
         .unit = "r",
         .fallback = "0.8",
         .range = Range{0.0, 1.0, true, false},
         .section = "particles",
         .meaning = "with a [fluid]: R_h, the radius of the circle the fluid sees"},
        {.key = "coupling.substeps",
         .type = T::Integer,
         .derived = "from dem.dt_fraction",
         .range = Range::closed(1, 100000),
         .section = "particles",
         .meaning = "DEM steps per lattice step (checked against dt_crit)"},
        {.key = "coupling.remap_tolerance",
         .type = T::Number,
         .unit = "cells",
         .fallback = "0.01",
         .range = Range::closed(0.0, 0.1),
         .section = "particles",
         .meaning = "how far a grain moves before its circle is mapped again"},
        {.key = "coupling.refill",
         .type = T::Name,
         .fallback = "\"extrapolated\"",
         .names = {"extrapolated", "equilibrium"},
         .section = "particles",
         .meaning = "a cell a grain uncovers: the equilibrium at the wall velocity and the neighbours' mean "
                    "density, plus the non-equilibrium part of the neighbour along the grain's normal "
                    "(extrapolated), or not (equilibrium, the rule before)"},
        {.key = "coupling.fill_ahead",
         .type = T::Boolean,
         .fallback = "true",
         .section = "particles",
         .meaning = "between two steps no output reads: fill the next step's links while this step's kernel "
                    "writes their populations (the same results; false: the plain order, for comparisons)"},
        {.key = "coupling.ring[].x",
         .type = T::Number,
         .unit = "m",
         .section = "particles",
         .meaning = "a fixed solid ring (a circle the fluid sees, no grain): its centre x"},
        {.key = "coupling.ring[].y",
         .type = T::Number,
         .unit = "m",
         .section = "particles",
         .meaning = "... its centre y"},
        {.key = "coupling.ring[].r",
         .type = T::Number,
         .unit = "m",
         .range = positive,
         .section = "particles",
         .meaning = "... its radius"},

        // ---------------------------------------------------------------- parallel
        {.key = "decomposition.kind",
         .type = T::Name,
         .fallback = "\"strips\"",
         .names = {"strips", "metis"},
         .section = "parallel",
         .meaning = "strips, or METIS blocks of block x block cells (see below)"},
        {.key = "decomposition.block",
         .type = T::Integer,
         .unit = "cells",
         .fallback = "0",
         .range = Range::closed(0, 1 << 20),
         .section = "parallel",
         .meaning = "side of a METIS block (0: chosen by lbdem; 1 is refused)"},
        {.key = "decomposition.grain_cost",
         .type = T::Number,
         .unit = "cell updates",
         .fallback = "400.0",
         .range = Range::closed(0.0, 1e7),
         .section = "parallel",
         .meaning = "METIS weighs a block by its cells plus this per initial grain of a coupled scene"},
        {.key = "balance.every_steps",
         .type = T::Integer,
         .unit = "steps",
         .fallback = "0",
         .range = Range::closed(0, kMaxSteps),
         .section = "parallel",
         .meaning = "compare the ranks' compute times this often (0: off)"},
        {.key = "balance.threshold",
         .type = T::Number,
         .unit = "1",
         .fallback = "1.1",
         .range = Range::atLeast(1.0),
         .section = "parallel",
         .meaning = "rebalance above this ratio of the slowest rank to the mean"},
    };
}

std::string joinNames(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
}
} // namespace

const std::vector<KeySection>& keySections() {
    static const std::vector<KeySection> s = {
        {"fluid", "Domain and fluid"},
        {"boundary", "Boundaries"},
        {"run", "Run, output, checkpoints, watchdog"},
        {"particles", "Particles, contacts, bonds, DEM step, coupling"},
        {"parallel", "Decomposition and balance"},
    };
    return s;
}

const std::vector<KeySpec>& sceneKeys() {
    static const std::vector<KeySpec> keys = makeKeys();
    return keys;
}

std::string keyPattern(std::string_view fullKey) {
    std::string out;
    std::size_t start = 0;
    while (start <= fullKey.size()) {
        const std::size_t dot = std::min(fullKey.find('.', start), fullKey.size());
        const std::string_view part = fullKey.substr(start, dot - start);
        const bool index = !part.empty() && std::all_of(part.begin(), part.end(), [](char c) {
            return std::isdigit(static_cast<unsigned char>(c)) != 0;
        });
        if (index)
            out += "[]";
        else if (out == "boundary" && std::find(kWalls.begin(), kWalls.end(), part) != kWalls.end())
            out += ".SIDE";
        else {
            if (!out.empty()) out += '.';
            out += part;
        }
        start = dot + 1;
    }
    return out;
}

const KeySpec* findKey(std::string_view fullKey) {
    const std::string p = keyPattern(fullKey);
    for (const KeySpec& k : sceneKeys())
        if (k.key == p) return &k;
    return nullptr;
}

std::string typeText(const KeySpec& k) {
    switch (k.type) {
    case KeyType::Number:
        return "number";
    case KeyType::Integer:
        return "integer";
    case KeyType::Boolean:
        return "boolean";
    case KeyType::Name:
        return "name";
    case KeyType::Text:
        return "text";
    case KeyType::Pair:
        return "[x, y]";
    case KeyType::Names:
        return "list of names";
    case KeyType::Integers:
        return "list of integers";
    }
    return "";
}

std::string defaultText(const KeySpec& k) {
    if (!k.fallback.empty()) return std::string(k.fallback);
    if (!k.derived.empty()) return std::string(k.derived);
    return "required";
}

std::string allowedText(const KeySpec& k) {
    if (!k.rangeText.empty()) return std::string(k.rangeText);
    switch (k.type) {
    case KeyType::Name:
        return joinNames(k.names);
    case KeyType::Names:
        return "each of " + joinNames(k.names);
    case KeyType::Boolean:
        return "true, false";
    case KeyType::Text:
        return "any";
    default:
        return k.range.text();
    }
}

std::string listKeys(bool markdown) {
    std::ostringstream out;
    for (const KeySection& s : keySections()) {
        if (markdown)
            out << "<!-- keys:begin " << s.id << " -->\n"
                << s.title
                << ":\n\n| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
        else
            out << s.title << "\n";
        for (const KeySpec& k : sceneKeys()) {
            if (k.section != s.id) continue;
            const std::string_view unit = k.unit.empty() ? "-" : k.unit;
            const std::string_view tick = k.fallback.empty() ? "" : "`"; // a TOML value, as code
            if (markdown)
                out << "| `" << k.key << "` | " << typeText(k) << " | " << unit << " | " << tick
                    << defaultText(k) << tick << " | " << allowedText(k) << " | " << k.meaning << " |\n";
            else
                out << "  " << k.key << "\n      " << typeText(k) << (k.unit.empty() ? "" : " in ") << k.unit
                    << ", default " << defaultText(k) << ", allowed " << allowedText(k) << "\n      "
                    << k.meaning << "\n";
        }
        out << (markdown ? "<!-- keys:end " + std::string(s.id) + " -->\n" : "\n");
    }
    return out.str();
}

} // namespace lbdem
