// Domain boundaries as ghost-value rules on the links that leave the domain (lattice units).
// A side is cut into segments, each of one kind. Schemes (all "half-way", wall at mid-link):
//   wall      bounce-back; with a wall velocity, Ladd's moving-wall term 2 w_i rho0 c_i.u_w / c_s^2
//   velocity  the same moving-wall rule with the inlet profile as wall velocity (rho0 = 1)
//   pressure  non-equilibrium extrapolation (Guo, Zheng & Shi 2002) on the ghost node, with the
//             density extrapolated linearly so that the given one holds at the face (mid-link)
//   periodic  copy from the opposite side (through the halo between blocks; in y within a strip,
//             which holds whole columns, a copy)
// BoundaryLinks is built once per strip or block: plain lists of (ghost, direction, target)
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
enum class Side { Left = 0, Right = 1, Bottom = 2, Top = 3 };
enum class Profile { Uniform, Parabolic };

struct BoundarySegment {
    BoundaryKind kind = BoundaryKind::Wall;
    int begin = 0, end = 0;    // cells along the side, [begin, end), x for bottom/top, y for left/right
    double ux = 0.0, uy = 0.0; // wall or inlet velocity (mean over the segment for parabolic)
    Profile profile = Profile::Uniform;
    int profileBegin = 0, profileEnd = 0; // cells the parabola spans (the segment as written)
    double rho = 1.0;                     // pressure: lattice density
    double rampSteps = 0.0;               // velocity: smooth start over this many steps
    bool blockBackflow = false;           // pressure: no inflow through it (backflow = "blocked")
};

/// The four sides of the global lattice.
struct BoundarySpec {
    int nx = 0, ny = 0;
    std::array<std::vector<BoundarySegment>, 4> sides; // by Side; segments tile the side
    bool periodicX() const;
    bool periodicY() const;
    const BoundarySegment& segmentAt(Side s, int cell) const;
    /// Empty when consistent; otherwise a description of what is wrong.
    std::string validate() const;
};

class BoundaryLinks {
public:
    BoundaryLinks() = default;
    BoundaryLinks(const BoundarySpec& spec, const BlockFrame& frame, double gx, double gy);

    /// Fills every ghost value that needs only this frame's interior (call before the update).
    void fillLocal(PopulationField<D2Q9>& f, long step) const;
    /// Fills the ghost values that depend on halo data (periodic-y corners of the ghost columns,
    /// pressure links whose inward node is a ghost cell).
    void fillAfterHalo(PopulationField<D2Q9>& f) const;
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
        double nx = 0.0, ny = 0.0; // outward normal of the side
        bool block = false;        // backflow blocked: the inflow part of the velocity is dropped
    };
    void fillPressure(PopulationField<D2Q9>& f, const Links& links, const PressureSegment& seg) const;
    Links wall_;
    std::vector<VelocitySegment> velocity_;
    std::vector<PressureSegment> pressure_;
    Links copyLocal_, copyAfterHalo_; // periodic-y: target holds the source cell
    double gx_ = 0.0, gy_ = 0.0;
};

} // namespace lbdem
