// The box of the global lattice that one block holds (a strip or slab is one block through the whole
// height and depth): the frame every per-rank piece of the fluid (populations, boundary links, solid
// map, halo) is laid out in. 2D lattices have one layer in z (nz = 1) and no z ghosts.
#pragma once

#include <array>

namespace lbdem {

/// Where one block sits in the global lattice (a strip, a full-height block, spans all rows: y0 = 0).
struct BlockFrame {
    int x0 = 0;                   // global x of local column 0
    int nx = 0;                   // local columns
    int ny = 0;                   // local rows
    bool leftIsDomainEdge = true; // a physical (non-periodic) boundary is on this frame's left
    bool rightIsDomainEdge = true;
    int y0 = 0;             // global y of local row 0
    bool haloBelow = false; // the ghost row below (above) is filled by the halo: a block
    bool haloAbove = false; // under (over) it or the periodic image; strips: never
    int z0 = 0;             // 3D: global z of local layer 0
    int nz = 1;             // local layers (1 in 2D)
    bool haloBack = false;  // 3D: the ghost layer at z = -1 (z = nz) is filled by the halo
    bool haloFront = false;

    /// Axis d (0 x, 1 y, 2 z): the global coordinate of local cell 0, the local cells.
    int origin(int d) const { return d == 0 ? x0 : d == 1 ? y0 : z0; }
    int size(int d) const { return d == 0 ? nx : d == 1 ? ny : nz; }
    /// Is the ghost layer on side `high` (0 low, 1 high) of axis d filled by the halo (a neighbour
    /// block or the periodic image through it) rather than by a boundary rule of this frame?
    bool halo(int d, int high) const {
        if (d == 0) return high ? !rightIsDomainEdge : !leftIsDomainEdge;
        if (d == 1) return high ? haloAbove : haloBelow;
        return high ? haloFront : haloBack;
    }
};

/// The frame's extent as stencil L's field extent (nx, ny) or (nx, ny, nz).
template <class L> std::array<int, L::D> extentOf(const BlockFrame& f) {
    std::array<int, L::D> n{};
    for (int d = 0; d < L::D; ++d) n[d] = f.size(d);
    return n;
}

} // namespace lbdem
