// A program outside the tree, built against the installed package: a closed box of fluid at rest
// with a wall moving on top (lid-driven), 200 steps on the ranks it is given; the mass must stay
// within 1e-12 of the initial one. Prints the version it was built against.
#include <mpi.h>

#include <cmath>
#include <cstdio>

#include "lbdem/core/Version.hpp"
#include "lbdem/sim/Simulation.hpp"

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0, code = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    try {
        const lbdem::Scene scene = lbdem::Scene::fromString(R"(
[domain]
length = 0.04
height = 0.04
dx = 0.001
[fluid]
density = 1000.0
viscosity = 1e-4
tau = 0.8
[boundary]
left = "wall"
right = "wall"
bottom = "wall"
[[boundary.top]]
kind = "wall"
velocity = [0.05, 0.0]
[run]
steps = 200
[output]
enabled = false
)",
                                                            "consumer.toml");
        lbdem::Simulation sim(MPI_COMM_WORLD, scene, lbdem::RunOptions{});
        sim.initialise();
        const lbdem::RunStats s = sim.run();
        const double drift = std::abs(s.massFinal - s.massInitial) / s.massInitial;
        if (rank == 0)
            std::printf("lbdem %s (%s): %ld steps, %.1f MLUPS, relative mass drift %.3e\n",
                        std::string(lbdem::kVersion).c_str(), std::string(lbdem::kGitCommit).c_str(), s.steps,
                        s.mlups, drift);
        code = s.steps == 200 && drift < 1e-12 ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "consumer: %s\n", e.what());
        code = 1;
    }
    MPI_Finalize();
    return code;
}
