// lbdem-partition: strips against METIS block partitions for N = 2 ... 4096 parts, from the
// partitions alone (no run): load imbalance (largest / mean part cost) and halo bytes per lattice
// step, for the JET scene (1144 x 652 cells, the prepared bed's grains) or a 1 m bed (4348 x 2174
// cells, grains spread over a 0.3 m deep bed). Costs per cell and per grain as measured here
// (cluster/perf_model.py prints them: per grain = its links x t_link + the map + n_sub DEM steps).
//
// usage: lbdem-partition [--bed BED.h5 --dx 2.3e-4 --nx 1144 --ny 652] [--metre] [--block 8]
//                        [--t-cell 4.5e-9] [--t-grain 2.0e-6] [--ghost-columns 17]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "lbdem/decomposition/BlockPartition.hpp"
#include "lbdem/io/Snapshot.hpp"

int main(int argc, char** argv) {
    std::string bed;
    double dx = 2.3e-4, tCell = 4.5e-9, tGrain = 2.0e-6;
    int nx = 1144, ny = 652, block = 8, ghostColumns = 17;
    bool metre = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) std::exit(2);
            return argv[++i];
        };
        if (a == "--bed")
            bed = next();
        else if (a == "--dx")
            dx = std::atof(next().c_str());
        else if (a == "--nx")
            nx = std::atoi(next().c_str());
        else if (a == "--ny")
            ny = std::atoi(next().c_str());
        else if (a == "--block")
            block = std::atoi(next().c_str());
        else if (a == "--t-cell")
            tCell = std::atof(next().c_str());
        else if (a == "--t-grain")
            tGrain = std::atof(next().c_str());
        else if (a == "--ghost-columns")
            ghostColumns = std::atoi(next().c_str());
        else if (a == "--metre")
            metre = true;
        else {
            std::fprintf(stderr, "lbdem-partition: unknown option %s\n", a.c_str());
            return 2;
        }
    }
    std::vector<std::pair<double, double>> grains;
    const char* what = "";
    if (metre) {
        // 1 m bed: 4348 x 2174 cells; grains (D = 3 mm, 2D packing 0.82) uniform over 0.3 m depth
        nx = static_cast<int>(1.0 / dx);
        ny = static_cast<int>(0.5 / dx);
        const double D = 3e-3;
        const long n = std::lround(0.82 * 1.0 * 0.3 / (M_PI * D * D / 4));
        std::mt19937_64 rng(7);
        std::uniform_real_distribution<double> ux(0.0, 1.0 / dx), uy(0.0, 0.3 / dx);
        for (long k = 0; k < n; ++k) grains.emplace_back(ux(rng), uy(rng));
        what = "1 m bed (0.3 m deep)";
    } else if (!bed.empty()) {
        const auto t = lbdem::io::readParticleTable(bed);
        for (std::size_t k = 0; k < t.x.size(); ++k) grains.emplace_back(t.x[k] / dx, t.y[k] / dx);
        what = "JET scene";
    }
    const lbdem::BlockGraph g(nx, ny, block, tCell, grains, tGrain);
    std::printf(
        "# %s: %d x %d cells, %zu grains, blocks of %d x %d cells (%d blocks); t_cell %.3g s, t_grain %.3g s;"
        " strips need %d columns (the ghost range)\n",
        what, nx, ny, grains.size(), block, block, g.blocks(), tCell, tGrain, ghostColumns);
    std::printf("| parts | strips: imbalance | strips: halo MB/step | strips: largest part kB/step | METIS: "
                "imbalance | "
                "METIS: halo MB/step | METIS: largest part kB/step | METIS: most neighbours "
                "|\n|---|---|---|---|---|---|---|---|\n");
    for (int n = 2; n <= 4096; n *= 2) {
        const auto s = g.strips(n, ghostColumns);
        std::string m = "| - | - | - | - |";
        if (n <= g.blocks() / 2) {
            const auto mm = g.metrics(g.partition(n), n);
            char buf[200];
            std::snprintf(buf, sizeof buf, "| %.3f | %.2f | %.1f | %d |", mm.imbalance, mm.haloBytes / 1e6,
                          mm.maxPartHalo / 1e3, mm.maxNeighbours);
            m = buf;
        }
        if (s.feasible)
            std::printf("| %d | %.3f | %.2f | %.1f %s\n", n, s.imbalance, s.haloBytes / 1e6,
                        s.maxPartHalo / 1e3, m.c_str());
        else
            std::printf("| %d | (strips < %d columns) | %.2f | %.1f %s\n", n, ghostColumns, s.haloBytes / 1e6,
                        s.maxPartHalo / 1e3, m.c_str());
        std::fflush(stdout);
    }
    return 0;
}
