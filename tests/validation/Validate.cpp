// lbdem-validate CASE [--csv FILE] [--resolutions 16,32,64]: runs one analytic validation case at
// several resolutions (diffusive scaling: tau fixed, u_lb ~ 1/N) through the full solver on all
// ranks of MPI_COMM_WORLD, prints `resolution, L2 error, wall seconds, MLUPS`, the observed order,
// and exits 1 if the finest error exceeds the case's bound or the order is below 1.8.
//
// Cases (SI: H = 1 mm, nu = 1e-6 m^2/s, rho = 1000 kg/m^3, U = 1 mm/s, Re = 1):
//   poiseuille_force     periodic channel, body force, walls by bounce-back; steady at t = 2 H^2/nu
//   poiseuille_pressure  channel of length 2H between anti-bounce-back pressure ends; t = 2 H^2/nu
//   couette              impulsively started lid over a still wall, series solution at t = 0.1 H^2/nu
//   taylor_green         periodic vortex decay to half amplitude, t = ln 2 / (2 nu k^2)
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "lbdem/core/Log.hpp"
#include "lbdem/core/Scene.hpp"
#include "lbdem/core/Types.hpp"
#include "lbdem/sim/Simulation.hpp"

using namespace lbdem;

namespace {

constexpr double H = 1e-3, NU = 1e-6, RHO = 1000.0, U = 1e-3, TAU = 0.8;

struct Case {
    std::string name;
    double bound;      // relative L2 error allowed at the finest resolution
    std::string scene; // TOML with {N}-dependent parts filled in by make()
};

std::string num(double v) {
    std::ostringstream s;
    s << std::setprecision(17) << v;
    return s.str();
}

std::string common(double dx, double length, double height) {
    return "[domain]\nlength = " + num(length) + "\nheight = " + num(height) + "\ndx = " + num(dx) +
           "\n[fluid]\ndensity = " + num(RHO) + "\nviscosity = " + num(NU) + "\ntau = " + num(TAU) + "\n";
}

struct Result {
    int n;
    double error, seconds, mlups;
};

// Runs one resolution; returns the relative L2 error of the velocity (rank 0) and timings.
Result runOne(const std::string& which, int n) {
    const double dx = H / n;
    std::string text;
    Simulation::InitialState init;
    double endTime = 0;
    const double k = 2.0 * std::numbers::pi / H;
    if (which == "poiseuille_force") {
        const double g = 8.0 * NU * U / (H * H);
        endTime = 2.0 * H * H / NU;
        text = common(dx, 8 * dx, H) + "body_force = [" + num(g) + ", 0.0]\n" +
               "[boundary]\nleft = \"periodic\"\nright = \"periodic\"\nbottom = \"wall\"\ntop = \"wall\"\n";
    } else if (which == "poiseuille_pressure") {
        const double L = 2.0 * H;
        const double dp = 8.0 * RHO * NU * U * L / (H * H);
        endTime = 2.0 * H * H / NU;
        text = common(dx, L, H) +
               "[boundary]\nbottom = \"wall\"\ntop = \"wall\"\n[[boundary.left]]\nkind = "
               "\"pressure\"\npressure = " +
               num(dp) + "\n[[boundary.right]]\nkind = \"pressure\"\npressure = 0.0\n";
        init = [=](double x, double y, double& rho, double& ux, double& uy) {
            const double c = dx / ((TAU - 0.5) / 3.0 * dx * dx / NU);
            rho = RHO + 3.0 * dp * (1.0 - x / L) / (c * c);
            ux = 4.0 * U * y * (H - y) / (H * H);
            uy = 0.0;
        };
    } else if (which == "couette") {
        endTime = 0.1 * H * H / NU;
        text = common(dx, 8 * dx, H) +
               "[boundary]\nleft = \"periodic\"\nright = \"periodic\"\nbottom = \"wall\"\n"
               "[[boundary.top]]\nkind = \"wall\"\nvelocity = [" +
               num(U) + ", 0.0]\n";
    } else if (which == "taylor_green") {
        endTime = std::log(2.0) / (2.0 * NU * k * k);
        text = common(dx, H, H) + "[boundary]\nleft = \"periodic\"\nright = \"periodic\"\nbottom = "
                                  "\"periodic\"\ntop = \"periodic\"\n";
        init = [=](double x, double y, double& rho, double& ux, double& uy) {
            const double c = dx / ((TAU - 0.5) / 3.0 * dx * dx / NU);
            const double p = -RHO * U * U / 4.0 * (std::cos(2 * k * x) + std::cos(2 * k * y));
            rho = RHO + 3.0 * p / (c * c);
            ux = -U * std::cos(k * x) * std::sin(k * y);
            uy = U * std::sin(k * x) * std::cos(k * y);
        };
    } else {
        throw SceneError("unknown validation case '" + which +
                         "' (poiseuille_force, poiseuille_pressure, couette, taylor_green)");
    }
    text += "[run]\nend_time = " + num(endTime) + "\n[output]\nenabled = false\n";
    const Scene scene = Scene::fromString(text, which + "-" + std::to_string(n));
    Simulation sim(MPI_COMM_WORLD, scene, RunOptions{});
    sim.initialise(init);
    const RunStats st = sim.run();
    const std::vector<double> ux = sim.gather("ux"), uy = sim.gather("uy");
    Result r{n, 0.0, st.wallSeconds, st.mlups};
    if (ux.empty()) return r; // not rank 0
    const int nx = sim.setup().nx, ny = sim.setup().ny;
    const double t = sim.time();
    double num2 = 0, den2 = 0;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const double x = (i + 0.5) * dx, y = (j + 0.5) * dx;
            double ax = 0, ay = 0;
            if (which == "poiseuille_force" || which == "poiseuille_pressure") {
                ax = 4.0 * U * y * (H - y) / (H * H);
            } else if (which == "couette") {
                ax = U * y / H;
                for (int m = 1; m <= 400; ++m)
                    ax -= 2.0 * U / std::numbers::pi * ((m % 2) ? 1.0 : -1.0) / m *
                          std::sin(m * std::numbers::pi * y / H) *
                          std::exp(-m * m * std::numbers::pi * std::numbers::pi * NU * t / (H * H));
            } else {
                const double decay = std::exp(-2.0 * NU * k * k * t);
                ax = -U * std::cos(k * x) * std::sin(k * y) * decay;
                ay = U * std::sin(k * x) * std::cos(k * y) * decay;
            }
            const std::size_t o = static_cast<std::size_t>(j) * nx + i;
            num2 += (ux[o] - ax) * (ux[o] - ax) + (uy[o] - ay) * (uy[o] - ay);
            den2 += ax * ax + ay * ay;
        }
    r.error = std::sqrt(num2 / den2);
    return r;
}

} // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    log::setRank(rank);
    log::setQuiet(true);
    int code = 0;
    try {
        if (argc < 2) throw SceneError("usage: lbdem-validate CASE [--csv FILE] [--resolutions 16,32,64]");
        const std::string which = argv[1];
        std::string csv;
        std::vector<int> res{16, 32, 64};
        for (int i = 2; i + 1 < argc; i += 2) {
            const std::string o = argv[i];
            if (o == "--csv")
                csv = argv[i + 1];
            else if (o == "--resolutions") {
                res.clear();
                std::stringstream ss(argv[i + 1]);
                std::string tok;
                while (std::getline(ss, tok, ',')) res.push_back(std::stoi(tok));
            }
        }
        const double bound = which == "poiseuille_force"      ? 2e-3
                             : which == "poiseuille_pressure" ? 5e-3
                             : which == "couette"             ? 5e-3
                                                              : 2e-3;
        std::vector<Result> rs;
        for (int n : res) rs.push_back(runOne(which, n));
        if (rank == 0) {
            std::cout << "validation " << which << " on " << ranks << " rank(s), tau = " << TAU
                      << ", bound at the finest resolution " << bound << "\n"
                      << "resolution, L2 error, wall seconds, MLUPS, order\n";
            for (std::size_t i = 0; i < rs.size(); ++i) {
                std::cout << std::setw(10) << rs[i].n << ", " << std::scientific << std::setprecision(4)
                          << rs[i].error << ", " << std::fixed << std::setprecision(3) << rs[i].seconds
                          << ", " << std::setprecision(1) << rs[i].mlups << ", ";
                if (i)
                    std::cout << std::setprecision(3)
                              << std::log(rs[i - 1].error / rs[i].error) /
                                     std::log(double(rs[i].n) / rs[i - 1].n);
                else
                    std::cout << "-";
                std::cout << "\n";
            }
            // least-squares slope of log error against log resolution
            std::vector<double> lx, ly;
            for (const auto& r : rs) {
                lx.push_back(std::log(r.n));
                ly.push_back(std::log(r.error));
            }
            const double order = -fitLine(lx, ly)[1];
            const bool ok = rs.back().error <= bound && order >= 1.8;
            std::cout << "observed order (least squares) " << std::setprecision(3) << order
                      << "; finest error " << std::scientific << rs.back().error << (ok ? " <= " : " > ")
                      << bound << " -> " << (ok ? "PASS" : "FAIL") << std::endl;
            if (!csv.empty()) {
                std::filesystem::create_directories(std::filesystem::path(csv).parent_path());
                std::ofstream out(csv);
                out << "case,resolution,l2_error,wall_seconds,mlups,ranks,bound,order\n"
                    << std::setprecision(10);
                for (const auto& r : rs)
                    out << which << "," << r.n << "," << r.error << "," << r.seconds << "," << r.mlups << ","
                        << ranks << "," << bound << "," << order << "\n";
            }
            code = ok ? 0 : 1;
        }
        MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
    } catch (const std::exception& e) {
        if (rank == 0) std::cerr << "lbdem-validate: " << e.what() << std::endl;
        code = 2;
    }
    MPI_Finalize();
    return code;
}
