// lbdem: the command line. Exit codes: 0 done, 2 bad input (nothing written), 3 unstable run,
// 4 output failure (disk, HDF5), 5 stopped by a signal after a checkpoint, 1 anything else.
#include <mpi.h>

#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "lbdem/core/Log.hpp"
#include "lbdem/core/Scene.hpp"
#include "lbdem/core/SceneKeys.hpp"
#include "lbdem/core/Signals.hpp"
#include "lbdem/core/Version.hpp"
#include "lbdem/io/OutputFolder.hpp"
#include "lbdem/io/Series.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace {

constexpr const char* kHelp =
    R"(lbdem - coupled lattice-Boltzmann / discrete-element solver (2D, unit thickness, SI units)

usage:
  mpirun -np N lbdem SCENE.toml [--set key.path=value]... [--out DIR] [--overwrite] [--quiet]
  mpirun -np N lbdem SCENE.toml --restart CHECKPOINT.h5|DIR [--set ...] [--out DIR]
  lbdem --check [--json] SCENE.toml [--set key.path=value]...
  lbdem --list-keys [--format text|markdown]
  lbdem --help | --version

options:
  --set key.path=value  override any scene key; the value is read with TOML's rules
                        (numbers as numbers, strings in quotes: --set fluid.collision='"bgk"';
                        a bare word is taken as a string). Repeatable.
  --out DIR             output folder (default: runs/<scene file stem>)
  --overwrite           replace an earlier lbdem run in DIR: removes only the files its
                        lbdem_files.txt lists and keeps everything else; refuses a folder that
                        is not an lbdem run, holds an input of this run or the current folder,
                        or is a symbolic link
  --restart FILE|DIR    continue from a checkpoint (a folder: its newest checkpoint_STEP.h5), on
                        any rank count, with the same scene (and --set values; run.end_time and
                        output may change). Output continues in the checkpoint's folder unless
                        --out names another; on the same rank count the run is bitwise the one
                        that was interrupted
  --check               validate the scene, print the derived quantities (lattice size, dt, tau,
                        lattice inlet velocity, Mach, memory per rank) and exit without running
  --json                with --check: print one JSON object on stdout and nothing else: the
                        resolved keys ("scene"), ranks and decomposition, the derived quantities,
                        the inputs a run would prepare first ("prepare") and the warnings; bad
                        input exits 2 with {"valid": false, "error": {"file", "key", "value",
                        "allowed", "message"}} on stdout (and the message on stderr)
  --list-keys           every scene key with its type, unit, default, allowed values and meaning,
                        from the table the reader validates against; --format markdown prints the
                        README's key tables
  --quiet               no progress lines (results and warnings still print)
  --log FILE            also write everything rank 0 prints (progress lines too, quiet or not) to
                        FILE, opened once the output folder is ready (listed in its lbdem_files.txt
                        when FILE is in it); an existing FILE is refused unless it is an lbdem log
                        and --overwrite is given (replaced) or --restart (continued)
  --help                this text
  --version             the version and the git commit of this build

output (in DIR):
  snapshot_STEP.h5      /fields/{rho,ux,uy} [ny][nx] in kg/m^3 and m/s; attributes time, step, dx, dt
  snapshot_STEP.xmf     XDMF for ParaView; series.xmf holds every snapshot as a time series
  series.csv            time, step, mass (kg/m), mass_drift, max_speed (m/s), max_mach
                        (series.csv.part while running)
  run.json              the scene as resolved, ranks, strips, derived quantities, wall time, MLUPS
  checkpoint_STEP.h5    everything needed to continue (populations, particles, pair and bond
                        records, counters): every checkpoint.every_steps steps, every
                        checkpoint.every_minutes of wall time (default 30), and on SIGTERM, SIGINT
                        or SIGUSR1 (then the run stops); the newest checkpoint.keep (2) are kept

exit codes: 0 done; 2 bad input or refused output folder (nothing written); 3 the run went
unstable (the last good snapshot is kept); 4 output failed (disk full, HDF5 error); 5 stopped by
SIGTERM/SIGINT/SIGUSR1 after writing a checkpoint (continue with --restart); 1 other.
stopping: send SIGTERM or Ctrl-C to cluster/mpirun.sh (it forwards SIGUSR1 to mpirun), or
SIGUSR1 to mpirun; Open MPI's mpirun aborts the job on SIGTERM/SIGINT and exits 1.

inputs: a scene whose particles.file is missing and that names particles.prepare (the scene
that writes it) runs that scene first, on the same ranks, into the file's folder, and says so.

scene keys: lbdem --list-keys, README.md and the commented scenes in cases/.
)";

struct Args {
    std::string scene;
    std::vector<std::string> sets;
    std::string out, restart, log, format;
    bool overwrite = false, check = false, quiet = false, help = false, json = false, listKeys = false;
    bool outGiven = false, restartGiven = false, version = false, logGiven = false;
};

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        auto value = [&](const char* opt) -> std::string {
            if (i + 1 >= argc) throw lbdem::SceneError(std::string(opt) + " needs a value");
            return argv[++i];
        };
        if (s == "--help" || s == "-h")
            a.help = true;
        else if (s == "--version")
            a.version = true;
        else if (s == "--check")
            a.check = true;
        else if (s == "--json")
            a.json = true;
        else if (s == "--list-keys")
            a.listKeys = true;
        else if (s == "--format")
            a.format = value("--format");
        else if (s.rfind("--format=", 0) == 0)
            a.format = s.substr(9);
        else if (s == "--overwrite")
            a.overwrite = true;
        else if (s == "--quiet")
            a.quiet = true;
        else if (s == "--out")
            a.out = value("--out"), a.outGiven = true;
        else if (s.rfind("--out=", 0) == 0)
            a.out = s.substr(6), a.outGiven = true;
        else if (s == "--restart")
            a.restart = value("--restart"), a.restartGiven = true;
        else if (s.rfind("--restart=", 0) == 0)
            a.restart = s.substr(10), a.restartGiven = true;
        else if (s == "--log")
            a.log = value("--log"), a.logGiven = true;
        else if (s.rfind("--log=", 0) == 0)
            a.log = s.substr(6), a.logGiven = true;
        else if (s == "--set")
            a.sets.push_back(value("--set"));
        else if (s.rfind("--set=", 0) == 0)
            a.sets.push_back(s.substr(6));
        else if (s.rfind("--", 0) == 0)
            throw lbdem::SceneError("unknown option '" + s + "' (see lbdem --help)");
        else if (a.scene.empty())
            a.scene = s;
        else
            throw lbdem::SceneError("more than one scene file given: '" + a.scene + "' and '" + s + "'");
    }
    if (!a.format.empty() && !a.listKeys) throw lbdem::SceneError("--format goes with --list-keys");
    if (!a.format.empty() && a.format != "text" && a.format != "markdown")
        throw lbdem::SceneError("--format " + a.format + ": allowed are text and markdown");
    if (a.json && !a.check) throw lbdem::SceneError("--json goes with --check");
    if (a.listKeys && !a.scene.empty())
        throw lbdem::SceneError("--list-keys takes no scene file (given '" + a.scene + "')");
    if (!a.help && !a.version && !a.listKeys && a.scene.empty())
        throw lbdem::SceneError("no scene file given (see lbdem --help)");
    if (a.outGiven && a.out.empty())
        throw lbdem::SceneError(
            "--out '': the output folder name is empty; give a folder, e.g. --out runs/test");
    if (a.logGiven && a.log.empty())
        throw lbdem::SceneError(
            "--log '': the log file name is empty; give a file, e.g. --log runs/test/log.txt");
    if (a.logGiven && a.check) throw lbdem::SceneError("--log with --check: --check writes nothing");
    if (a.restartGiven && a.restart.empty())
        throw lbdem::SceneError(
            "--restart '': empty; give a checkpoint_STEP.h5 file or the run folder holding it");
    return a;
}

/// The closing lines of a run (its segments summed: `wall` seconds and `steps` lattice steps).
void report(lbdem::Simulation& sim, const lbdem::RunStats& st, double wall, long steps) {
    using namespace lbdem;
    const char* verb = st.stoppedBySignal ? "lbdem: stopped, " : "lbdem: done, ";
    if (sim.hasFluid())
        log::result(log::cat(verb, steps, " steps in ", wall, " s: ",
                             wall > 0 ? static_cast<double>(sim.setup().nx) * sim.setup().ny *
                                            static_cast<double>(steps) / wall / 1e6
                                      : 0.0,
                             " MLUPS; mass ", st.massInitial, " -> ", st.massFinal, " kg/m (relative drift ",
                             (st.massFinal - st.massInitial) / st.massInitial, ")"));
    if (sim.hasParticles()) {
        const auto d = sim.particleDiagnostics();
        const double demSteps = static_cast<double>(steps) * static_cast<double>(sim.substeps());
        log::result(log::cat(
            verb, demSteps, " DEM steps in ", wall,
            " s: ", wall > 0 ? demSteps * static_cast<double>(sim.demSetup().particles.size()) / wall : 0.0,
            " particle-steps/s, ", st.neighbourBuilds, " neighbour builds",
            st.stoppedEarly ? ", settled" : "", "; bonds intact ", d.intactBonds, " of ", sim.totalBonds(),
            " (bookkeeping checked), eroded ", d.eroded, ", kinetic energy ", d.kinetic, " J/m"));
    }
    std::string split = "lbdem: time split (rank 0, since the last start or rebalance):";
    for (int s = 0; s < static_cast<int>(Stage::Count); ++s)
        split += log::cat(" ", kStageNames[static_cast<std::size_t>(s)], " ",
                          st.timers.get(static_cast<Stage>(s)), " s;");
    log::result(split);
}

/// --log FILE: rank 0's lines are kept in memory until the run's output folder is ready (so that
/// bad input writes nothing and FILE may lie in that folder), then go to FILE line by line.
class LogFile {
public:
    static constexpr const char* kHeader = "# lbdem log: ";
    /// Refuses, before anything is written, a FILE that lbdem must not write.
    LogFile(const std::string& file, bool overwrite, bool restart) : file_(file), append_(restart) {
        namespace fs = std::filesystem;
        if (file_.empty()) return;
        if (fs::is_directory(file_)) throw lbdem::SceneError("--log " + file + ": is a folder, not a file");
        if (fs::exists(file_)) {
            std::ifstream in(file_);
            std::string first;
            std::getline(in, first);
            if (first.rfind(kHeader, 0) != 0)
                throw lbdem::SceneError("--log " + file +
                                        ": the file exists and is not an lbdem log (its first "
                                        "line is not '" +
                                        std::string(kHeader) +
                                        "...'): lbdem never changes a file it did not write; name another");
            if (!overwrite && !restart)
                throw lbdem::SceneError("--log " + file +
                                        ": an lbdem log is there already; --overwrite "
                                        "replaces it, --restart continues it, or name another file");
        }
        lbdem::log::copyTo(&buffer_);
    }
    /// The output folder `outDir` is ready: FILE is opened (listed in the folder's file list when
    /// it lies in it) and what was kept is written.
    void open(const std::filesystem::path& outDir, const std::vector<std::string>& commandLine, int rank) {
        namespace fs = std::filesystem;
        if (file_.empty() || opened_) return;
        opened_ = true;
        if (rank != 0) return;
        const fs::path folder = file_.parent_path().empty() ? fs::path(".") : file_.parent_path();
        std::error_code ec;
        if (fs::exists(outDir) && fs::equivalent(folder, outDir, ec))
            lbdem::io::recordOutput(outDir, {file_.filename().string()});
        const bool continuing = append_ && fs::exists(file_);
        out_.open(file_, continuing ? std::ios::app : std::ios::trunc);
        if (!out_) throw lbdem::io::OutputError("--log " + file_.string() + ": cannot be written");
        if (!continuing) {
            std::string line = kHeader;
            for (const auto& a : commandLine) line += a + " ";
            out_ << line << "\n";
        }
        out_ << buffer_.str() << std::flush;
        lbdem::log::copyTo(&out_);
    }

private:
    std::filesystem::path file_;
    bool append_, opened_ = false;
    std::ostringstream buffer_;
    std::ofstream out_;
};

/// Runs a scene to its end and prints its closing lines. A rebalance (balance.every_steps) ends a
/// segment at a checkpoint; the next one continues from it on the new strips or blocks.
lbdem::RunStats runScene(const lbdem::Scene& scene, lbdem::RunOptions opt, int rank,
                         LogFile* logFile = nullptr) {
    using namespace lbdem;
    RunStats st;
    double wall = 0.0;
    long steps = 0;
    while (true) {
        Simulation sim(MPI_COMM_WORLD, scene, opt);
        if (logFile) logFile->open(opt.outDir, opt.commandLine, rank); // the folder is ready now
        // fault injection for tests (tests/hostile): LBDEM_FAULT_RANK_ERROR=R makes rank R alone
        // fail here, while the other ranks go on into the run's collective calls
        if (const char* r = std::getenv("LBDEM_FAULT_RANK_ERROR"); r && std::atoi(r) == rank)
            throw SceneError(
                log::cat("fault injection (LBDEM_FAULT_RANK_ERROR): an error on rank ", rank, " only"));
        if (opt.rebalances == 0)
            log::info(log::cat("lbdem: ", scene.name(), " on ", sim.blocks().ranks(), " rank(s)\n",
                               sim.summary(), "  output         ", opt.outDir.string()));
        else
            log::info("balance: continuing on\n" + sim.decompositionSummary());
        if (opt.restart.empty())
            sim.initialise();
        else
            sim.restore(opt.restart);
        st = sim.run();
        wall += st.wallSeconds;
        steps += st.steps;
        if (!st.rebalance) {
            report(sim, st, wall, steps);
            return st;
        }
        log::info(log::cat("balance: rebalancing: measured imbalance ", st.imbalance, ", expected ",
                           st.predictedImbalance, " on the new partition"));
        opt.restart = st.lastCheckpoint;
        opt.unitWeights = st.unitWeights;
        opt.rankShares = st.rankShares;
        ++opt.rebalances;
    }
}

/// The scene that prepares a missing bed: particles.prepare (source "bed"), a scene file relative
/// to this scene's folder that writes particles.file (its output.bed, in the file's folder).
/// Returns an empty path when there is nothing to prepare.
std::filesystem::path preparer(const lbdem::Scene& scene, std::filesystem::path& bed) {
    namespace fs = std::filesystem;
    const lbdem::SceneTable root = scene.root();
    if (!root.has("particles")) return {};
    const lbdem::SceneTable pt = scene["particles"];
    if (!pt.has("prepare") || pt.choice("source") != "bed") return {};
    bed = pt.text("file");
    if (bed.empty() || fs::exists(bed)) return {};
    const std::string name = pt.text("prepare");
    const fs::path file = fs::path(scene.name()).parent_path() / name;
    if (!fs::is_regular_file(file))
        pt.fail("prepare", "'" + name + "': no such scene file (looked for " + file.string() +
                               ", relative to the scene's folder)");
    return file;
}

/// What --check found: the scene it checked (the one that prepares a missing input, if any) and the
/// inputs a run would prepare first, each {"file", "scene", "folder"} (for --check --json).
struct CheckReport {
    bool json = false; // say it as JSON (at the end), not in lines
    std::string checkedName;
    lbdem::io::JsonObject checked;
    std::vector<std::string> prepare;
};

/// Runs the scenes that prepare this one's missing input first (theirs before them), on the same
/// ranks, each into the folder of the file it must write, and checks that it wrote it. With
/// `check`, validates them instead and says what a run would prepare.
void prepareInputs(const lbdem::Scene& scene, const lbdem::RunOptions& opt, int rank, int depth,
                   CheckReport* check = nullptr) {
    namespace fs = std::filesystem;
    using namespace lbdem;
    if (!opt.restart.empty()) return; // a checkpoint holds the particles
    fs::path bed;
    const fs::path file = preparer(scene, bed);
    if (file.empty()) return;
    constexpr int kMaxDepth = 8;
    if (depth >= kMaxDepth)
        scene["particles"].fail("prepare", log::cat("prepares scenes ", kMaxDepth,
                                                    " deep; is there a loop of particles.prepare?"));
    const Scene prep = Scene::fromFile(file);
    const std::string writes = prep["output"].text("bed");
    if (writes != bed.filename().string())
        scene["particles"].fail("prepare", "'" + file.string() + "' writes output.bed = \"" + writes +
                                               "\", not the " + bed.filename().string() +
                                               " that particles.file = \"" + bed.string() + "\" names");
    RunOptions p;
    p.outDir = bed.parent_path().empty() ? fs::path(".") : bed.parent_path();
    p.overwrite = opt.overwrite;
    p.commandLine = opt.commandLine;
    p.commandLine.push_back("(particles.prepare: " + file.string() + ")");
    if (check) {
        io::JsonObject step;
        step.addString("file", bed.string())
            .addString("scene", file.string())
            .addString("folder", p.outDir.string());
        check->prepare.push_back(step.str(2));
        fs::path before;
        if (!preparer(prep, before).empty()) { // its own input is missing too: check that first
            if (!check->json)
                log::result(log::cat(scene.name(), ": particles.file = \"", bed.string(),
                                     "\" is missing; a run prepares it with ", file.string(),
                                     ", whose own particles.file is missing too"));
            prepareInputs(prep, p, rank, depth + 1, check);
            return;
        }
        RunOptions c;
        c.checkOnly = true;
        Simulation sim(MPI_COMM_WORLD, prep, c);
        check->checkedName = prep.name();
        check->checked = sim.describe();
        if (!check->json)
            log::result(log::cat(scene.name(), ": particles.file = \"", bed.string(),
                                 "\" is missing; a run prepares it first with ", file.string(),
                                 " (particles.prepare) into ", p.outDir.string(), "\n", prep.name(),
                                 ": valid\n", sim.summary(), scene.name(),
                                 ": check it again once the bed is there"));
        return;
    }
    log::result(log::cat("lbdem: ", bed.string(), " is missing: preparing it with ", file.string(),
                         " (particles.prepare of ", scene.name(), ") in ", p.outDir.string()));
    prepareInputs(prep, p, rank, depth + 1);
    const RunStats st = runScene(prep, p, rank);
    if (st.stoppedBySignal)
        throw SceneError("stopped while preparing " + bed.string() + " with " + file.string() +
                         "; run the command again to prepare it afresh (with --overwrite)");
    if (!fs::exists(bed))
        throw SceneError(file.string() + " (particles.prepare of " + scene.name() +
                         ") ended without writing " + bed.string());
    log::result(log::cat("lbdem: prepared ", bed.string(), "; now ", scene.name()));
}

/// How this rank's part of the run ended: the exit code, the message (for an error) and whether
/// MPI can still be shut down cleanly (not after an output failure: parallel HDF5 holds files it
/// could not close).
struct Outcome {
    int code = 0;
    std::string message;
    bool abort = false;
    std::string json; // --check --json: the error as JSON, for stdout
};

/// --check --json: the answer, one JSON object.
std::string checkJson(const lbdem::Scene& scene, const CheckReport& report,
                      const std::vector<std::string>& warnings) {
    using namespace lbdem;
    io::JsonObject j;
    j.addString("program", "lbdem").addString("version", kVersion).addString("git_commit", kGitCommit);
    j.add("valid", "true");
    j.addString("scene_file", scene.name()).addString("checked_scene_file", report.checkedName);
    std::string prepare;
    for (const auto& p : report.prepare) prepare += (prepare.empty() ? "" : ", ") + p;
    j.add("prepare", "[" + prepare + "]");
    j.add(report.checked);
    std::string w;
    for (const auto& m : warnings) w += (w.empty() ? "" : ", ") + io::jsonQuote(m);
    j.add("warnings", "[" + w + "]");
    return j.str();
}

/// --check --json: a refusal as JSON; the fields a refusal does not know are null.
std::string errorJson(int code, const std::string& message, const lbdem::SceneError::About& about) {
    using namespace lbdem;
    auto field = [](const std::string& v) { return v.empty() ? std::string("null") : io::jsonQuote(v); };
    io::JsonObject e;
    e.add("file", field(about.file)).add("key", field(about.key)).add("value", field(about.value));
    e.add("allowed", field(about.allowed)).addString("message", message);
    io::JsonObject j;
    j.addString("program", "lbdem").add("valid", "false").addNumber("exit_code", code).add("error", e.str(2));
    return j.str();
}

Outcome runMain(int argc, char** argv, int rank, std::filesystem::path& outDir) {
    using namespace lbdem;
    Args args;
    // --json is known before the command line is: its refusal is JSON too
    bool json = false;
    for (int i = 1; i < argc; ++i) json = json || std::string(argv[i]) == "--json";
    static std::vector<std::string> warnings;
    if (json) log::keepStdout(&warnings);
    auto refused = [&](int code, const std::string& message, bool abort,
                       const SceneError::About& about = {}) {
        return Outcome{code, message, abort, json ? errorJson(code, message, about) : std::string()};
    };
    try {
        args = parse(argc, argv);
        if (args.listKeys) {
            if (rank == 0) std::cout << listKeys(args.format == "markdown");
            return {};
        }
        if (args.version) {
            if (rank == 0) std::cout << versionText() << "\n";
            return {};
        }
        if (args.help) {
            if (rank == 0) std::cout << kHelp;
            return {};
        }
        log::setQuiet(args.quiet);
        const Scene scene = Scene::fromFile(args.scene, args.sets);
        RunOptions opt;
        if (!args.restart.empty()) {
            namespace fs = std::filesystem;
            opt.restart = args.restart;
            if (fs::is_directory(opt.restart)) { // a run folder: its newest checkpoint
                const auto all = io::listCheckpoints(opt.restart);
                if (all.empty())
                    throw SceneError("--restart " + args.restart +
                                     ": the folder holds no checkpoint_STEP.h5");
                opt.restart = all.back();
            } else if (!fs::exists(opt.restart)) {
                throw SceneError("--restart " + args.restart + ": no such checkpoint file or folder");
            }
            // the run continues in a folder whose checkpoint and snapshot names are read back as
            // step numbers: one beyond the steps a run may have is refused, named
            for (const fs::path& dir :
                 {opt.restart.parent_path().empty() ? fs::path(".") : opt.restart.parent_path(),
                  fs::path(args.out)})
                if (!dir.empty() && fs::is_directory(dir))
                    if (const std::string bad = io::stepNameOutOfRange(dir); !bad.empty())
                        throw SceneError("--restart " + args.restart + ": " + bad + "; rename or move it");
        }
        if (!args.check)
            opt.outDir = !args.out.empty() ? std::filesystem::path(args.out)
                         : !opt.restart.empty()
                             ? (opt.restart.parent_path().empty() ? std::filesystem::path(".")
                                                                  : opt.restart.parent_path())
                             : std::filesystem::path("runs") / scene.stem();
        opt.overwrite = args.overwrite;
        outDir = opt.outDir;
        for (int i = 0; i < argc; ++i) opt.commandLine.emplace_back(argv[i]);
        if (args.check) {
            CheckReport report;
            report.json = args.json;
            std::filesystem::path bed;
            if (!preparer(scene, bed).empty()) { // the bed is not there yet: check what prepares it
                prepareInputs(scene, opt, rank, 0, &report);
            } else {
                RunOptions check;
                check.checkOnly = true;
                Simulation sim(MPI_COMM_WORLD, scene, check);
                report.checkedName = scene.name();
                report.checked = sim.describe();
                if (!args.json) log::result(scene.name() + ": valid\n" + sim.summary());
            }
            if (args.json && rank == 0) std::cout << checkJson(scene, report, warnings) << std::endl;
            return {};
        }
        static LogFile logFile(args.log, args.overwrite, !args.restart.empty()); // lives to the last line
        prepareInputs(scene, opt, rank, 0);
        const RunStats st = runScene(scene, opt, rank, &logFile);
        return {st.stoppedBySignal ? 5 : 0, {}, false, {}};
    } catch (const SceneError& e) {
        return refused(2, e.what(), false, e.about());
    } catch (const UnstableRun& e) {
        return refused(3, e.what(), false);
    } catch (const io::OutputError& e) {
        return refused(4, std::string("output failed: ") + e.what(), true);
    } catch (const std::bad_alloc&) {
        return refused(
            1, "out of memory (std::bad_alloc): the scene needs more memory than this rank could get", true);
    } catch (const std::exception& e) {
        return refused(1, e.what(), true);
    }
}

/// After an output failure: the .tmp files of this run (named in the folder's file list) would
/// only hold a partial file; remove them so that the disk space comes back and nothing half
/// written is left beside the complete snapshots and checkpoints.
void removePartialFiles(const std::filesystem::path& dir) {
    if (dir.empty()) return;
    for (const std::string& name : lbdem::io::readManifest(dir))
        if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0) {
            std::error_code ec;
            std::filesystem::remove(dir / name, ec);
        }
}

/// Every rank ends here. When every rank arrives within kAgreeSeconds, they agree on one exit code
/// (the largest) and the lowest rank with an error prints it, once. When a rank does not arrive
/// (it waits in a collective call that a failing rank will never join), or MPI cannot be shut down
/// cleanly, the rank with the error prints it and ends the whole job with MPI_Abort and its code:
/// an error on one rank never leaves another one hanging.
int finish(const lbdem::MpiSession& mpi, const Outcome& o, const std::filesystem::path& outDir) {
    constexpr double kAgreeSeconds = 5.0;
    auto abortJob = [&](int code, const std::string& msg) {
        lbdem::log::error(msg);
        if (!o.json.empty()) std::cout << o.json << std::endl;
        std::fflush(stdout);
        std::fflush(stderr);
        if (code == 4) removePartialFiles(outDir); // any rank: the first to fail may end the job
        lbdem::MpiSession::abortJob(code);
    };
    if (o.abort) abortJob(o.code, o.message);
    bool lowestFailing = false;
    const int code = mpi.agreeOnExit(o.code, kAgreeSeconds, lowestFailing);
    if (code < 0) {
        if (o.code != 0) abortJob(o.code, o.message);
        abortJob(1, lbdem::log::cat("rank ", mpi.rank(), ": the other ranks did not end within ",
                                    kAgreeSeconds, " s of this one; ending the job"));
    }
    if (lowestFailing && !o.message.empty()) lbdem::log::error(o.message);
    if (lowestFailing && !o.json.empty()) std::cout << o.json << std::endl;
    return code;
}

} // namespace

int main(int argc, char** argv) {
    // before MPI_Init: a stop signal that mpirun forwards while the ranks start is kept for the run
    // to poll (Open MPI's MPI_Init leaves these handlers in place)
    lbdem::signals::installStopHandlers();
    const lbdem::MpiSession mpi(argc, argv);
    lbdem::log::setRank(mpi.rank());
    std::filesystem::path outDir;
    const Outcome outcome = runMain(argc, argv, mpi.rank(), outDir);
    return finish(mpi, outcome, outDir);
}
