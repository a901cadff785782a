// The rectangle of the global lattice that one block holds (a strip is one full-height block): the
// frame every per-rank piece of the fluid (populations, boundary links, solid map, halo) is laid out in.
#pragma once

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
};

} // namespace lbdem
