// Domain boundaries as ghost-value rules on the links that leave the domain (lattice units), for
// any stencil L: the four sides of a 2D lattice, the six faces of a 3D one. A 2D side is cut into
// segments along it; a 3D face is one segment over the whole face with patches on it (rectangles
// or circles, the last that holds a cell wins). Schemes (all "half-way", wall at mid-link):
//   wall      bounce-back; with a wall velocity, Ladd's moving-wall term 2 w_i rho0 c_i.u_w / c_s^2
//   velocity  the same moving-wall rule with the inlet profile as wall velocity (rho0 = 1)
//   pressure  non-equilibrium extrapolation (Guo, Zheng & Shi 2002) on the ghost node, with the
//             density extrapolated linearly so that the given one holds at the face (mid-link)
//   periodic  copy from the opposite side (through the halo between blocks; in y within a strip,
//             which holds whole columns, a copy)
// Edges and corners: a link that leaves through more than one boundary face (a ghost at an edge or
// corner of the frame) takes the rule of the first of those faces (in the order x, y, z) that is a
// wall there, else of the first face; a periodic face is never chosen (its copy is the halo's or
// the frame's own wrap), and a link that leaves only through periodic faces is a copy of its image.
// BoundaryLinks is built once per strip, slab or block: plain lists of (ghost, direction, target)
// triplets, so the bulk update never branches on a cell type. Every choice is made on global
// positions, so a block and a strip fill the same global ghost with the same rule and the same
// values (bitwise: the results do not depend on the decomposition).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lbdem/lbm/Frame.hpp"
#include "lbdem/lbm/PopulationField.hpp"

namespace lbdem {

enum class BoundaryKind { Periodic, Wall, Velocity, Pressure };
/// The faces: 2 axis + (0 low, 1 high). 2D has the first four.
enum class Side { Left = 0, Right = 1, Bottom = 2, Top = 3, Back = 4, Front = 5 };
enum class Profile { Uniform, Parabolic };

struct BoundarySegment {
    BoundaryKind kind = BoundaryKind::Wall;
    // 2D: cells along the side, [begin, end), x for bottom/top, y for left/right.
    // 3D: the face's first segment covers it whole; a patch is the rectangle [begin, end) x
    // [begin2, end2) of the face's two other axes in order (x faces: y, z; y faces: x, z; z faces:
    // x, y), or with `circle` the cells whose centres lie within `radius` of `centre` (cells).
    int begin = 0, end = 0;
    int begin2 = 0, end2 = 0;
    bool circle = false;
    std::array<double, 2> centre{};
    double radius = 0.0;
    double ux = 0.0, uy = 0.0, uz = 0.0; // wall or inlet velocity (mean over the segment for parabolic)
    // parabolic: 2D 6 s (1 - s) over the cells [profileBegin, profileEnd); a 3D rectangle the
    // product of that over both of its axes (profileBegin2, profileEnd2); a circle 2 (1 - r^2 / R^2):
    // mean 1 over the patch in each case
    Profile profile = Profile::Uniform;
    int profileBegin = 0, profileEnd = 0; // cells the parabola spans (the segment as written)
    int profileBegin2 = 0, profileEnd2 = 0;
    double rho = 1.0;           // pressure: lattice density
    double rampSteps = 0.0;     // velocity: smooth start over this many steps
    bool blockBackflow = false; // pressure: no inflow through it (backflow = "blocked")

    /// Does the segment hold the face cell at (a, b) (b unused in 2D)?
    bool holds(int a, int b, int dimension) const;
};

/// The sides (faces) of the global lattice.
struct BoundarySpec {
    int dimension = 2;
    int nx = 0, ny = 0, nz = 1;
    std::array<std::vector<BoundarySegment>, 6> sides; // by Side; 2D: segments tile the side
    int n(int axis) const { return axis == 0 ? nx : axis == 1 ? ny : nz; }
    bool periodicX() const { return periodic(0); }
    bool periodicY() const { return periodic(1); }
    /// Is axis d periodic (both its faces one periodic segment)?
    bool periodic(int axis) const;
    /// The segment of side s at cell `cell` along it (2D), at (a, b) on it (3D).
    const BoundarySegment& segmentAt(Side s, int cell, int b = 0) const;
    /// Empty when consistent; otherwise a description of what is wrong.
    std::string validate() const;
};

const char* sideName(Side s);

template <class L> class BoundaryLinks {
public:
    static constexpr int D = L::D;
    BoundaryLinks() = default;
    /// `g`: the body acceleration (lattice units), which the pressure rule's velocity accounts for.
    BoundaryLinks(const BoundarySpec& spec, const BlockFrame& frame, const std::array<double, D>& g);

    /// Fills every ghost value that needs only this frame's interior (call before the update).
    void fillLocal(PopulationField<L>& f, long step) const;
    /// Fills the ghost values that depend on halo data (periodic-y corners of the ghost columns,
    /// pressure links whose inward node is a ghost cell).
    void fillAfterHalo(PopulationField<L>& f) const;
    /// The cells whose every population a rule reads (the inward nodes of the pressure links;
    /// the other rules read one population, the one leaving the domain).
    std::vector<int> wholeCellReads() const;

private:
    struct Links { // f_dir[ghost] = rule(f at target)
        std::vector<int> ghost, target;
        std::vector<std::uint8_t> dir;
        void push(int g, int t, int d) {
            ghost.push_back(g);
            target.push_back(t);
            dir.push_back(static_cast<std::uint8_t>(d));
        }
        std::size_t size() const { return ghost.size(); }
    };
    struct VelocitySegment {
        Links links;
        std::vector<double> delta; // 6 w_i c_i.u_w at full speed
        double rampSteps = 0.0;
    };
    struct PressureSegment {
        Links links;     // target holds the inward node whose state is extrapolated
        Links afterHalo; // the same, where that node is a ghost cell (filled by the halo)
        double rho = 1.0;
        std::array<double, D> normal{}; // outward normal of the side
        bool block = false;             // backflow blocked: the inflow part of the velocity is dropped
    };
    void fillPressure(PopulationField<L>& f, const Links& links, const PressureSegment& seg) const;
    Links wall_;
    std::vector<VelocitySegment> velocity_;
    std::vector<PressureSegment> pressure_;
    Links copyLocal_, copyAfterHalo_; // periodic within the frame: target holds the source cell
    std::array<double, D> g_{};
};

} // namespace lbdem
