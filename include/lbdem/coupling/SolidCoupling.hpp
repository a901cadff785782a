// SolidCoupling: the particles seen by the lattice of one block (a strip is a full-height block). Each
// particle's hydraulic circle (radius R_h r) marks the cells whose centre it covers as solid; the lattice
// links from fluid cells of this block into them get the interpolated bounce-back of Bouzidi, Firdaouss &
// Lallemand (2001) with the moving-wall term, and the momentum they exchange is the hydrodynamic force and
// torque, in the Galilean-invariant form of Wen et al. (2014). Cells a particle uncovers are refilled
// with the equilibrium at the local wall velocity and the mean density of their old fluid
// neighbours, plus (by default, coupling.refill = "extrapolated") the non-equilibrium part of the
// fluid neighbour nearest the outward normal of the circle that left them (Caiazzo 2008): a bare
// equilibrium lacks the shear of the boundary layer the cell joins, and the force of the links
// around it jumped for one step at every uncovering. Serial, lattice units; the caller converts
// forces to SI and reduces them to owners.
//
// Incremental. A particle's circle stays where it was last mapped until its centre has moved more
// than `remap_tolerance` cells (0: every move), then it is mapped at its exact position. Only the
// rows around the circles that moved (their box plus two cells, in their columns; a column keeps a
// list of such intervals) are marked again, and only the links in those rows rebuilt: a bed at rest
// costs the link fills alone. A circle that moved but covers the same cells (most moves of a grain
// at rest: its edge crossed no cell centre) marks nothing: only its links get their new wall
// distances. Where a circle was last placed travels with the grain (the store's
// mapX, mapY: migration and ghosts carry it), so every rank holds or moves it alike; after a
// neighbour build (migration, new ghosts, a new local order) the map is renumbered by id and only
// the circles that moved, came or went are marked again.
//
// Pinched cells. A fluid cell with no fluid neighbour on both sides along x or along y (a one-cell
// gap between a grain and the floor or another grain) gets its links without the moving-wall
// term: with it, the gap's few cells and the grain's contact spring form an explicitly coupled
// loop that grows without bound (seen under grains resting on the floor at tau = 0.54). The
// momentum exchange of those links still acts on the grain.
//
// Invariants. The map covers the block's columns and its ghost columns ([-1, nx]); links start from
// fluid cells of this block only. A block with fewer rows than the domain (a METIS block: y0 > 0
// or fewer rows) has its map cover the ghost rows too, within the domain's rows, and a
// (particle, column) whose links may reach past the block's rows is "split": its links' terms are
// kept one by one so that the owner can sum them with the other blocks' in the column's row order.
// Writes go to the solid end of a link, the slot the fluid cell pulls next step, so the
// stream-collide kernel needs no branch. Work touching the edge columns
// (0, 1, nx-2, nx-1) or the ghost columns waits for the halo ("late"); the rest runs before the
// interior update ("early"). The halo must carry all nine populations (for the refill densities).
// Forces come as per-(particle, column) partial sums, each summed over the column's links in
// (y, direction) order: summed in column order by the owner they give the same bits at any rank count.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "lbdem/core/Units.hpp"
#include "lbdem/coupling/Loads.hpp"
#include "lbdem/dem/ParticleStore.hpp"
#include "lbdem/lbm/Boundary.hpp"
#include "lbdem/lbm/PopulationField.hpp"

namespace lbdem::coupling {

using ColumnForce = PartialLoad;

struct CouplingStats {
    long links = 0, solidCells = 0, refilled = 0, covered = 0;
    long remaps = 0, fullRemaps = 0, columnsRemapped = 0, discsMoved = 0; // cumulative
    long distancesOnly = 0; // of the circles moved, those that covered the same cells (cumulative)
    // columns whose links were filled, and of them those filled during the kernel before (cumulative)
    long columnFills = 0, columnFillsAhead = 0;
    std::vector<double> refilledMass, coveredMass; // per local cell (x * ny + y), lattice units, cumulative
};

class SolidCoupling {
public:
    /// `hydraulicRatio` R_h; `units` (the lattice's dx and dt) puts the particles in lattice units.
    /// `domainRows`: the lattice's rows (-1: the frame's, a strip). `margin` (cells): how far a
    /// particle may move between two layouts; between them the block looks only at the particles
    /// that can come within reach (-1: at every particle, for tests).
    SolidCoupling(const BlockFrame& frame, double hydraulicRatio, const UnitConverter& units,
                  double remapTolerance = 0.0, int domainRows = -1, double margin = -1.0);

    /// A fixed ring: the cells outside the circle of centre (x, y) and radius r (m) are wall, with
    /// the same interpolated bounce-back (circular Couette validation). Its force partials carry
    /// negative ids and go to no particle.
    void addRing(double x, double y, double r) { rings_.push_back({x, y, r}); }

    /// How an uncovered cell is refilled: the equilibrium at the wall velocity and the mean density
    /// of its fluid neighbours, plus (Extrapolated, the default) the non-equilibrium
    /// part of the fluid neighbour nearest the outward normal of the circle that left it.
    enum class Refill { Equilibrium, Extrapolated };
    void setRefill(Refill r) { refillMode_ = r; }

    /// Marks the cells covered by the particles (owned and ghosts) at their current positions
    /// (held within the tolerance; the held place is written to p.mapX, p.mapY), schedules refills
    /// for cells that stopped being solid and builds the links, in the columns around the particles
    /// that moved. Reads `f` (post-collision populations) for the mass bookkeeping of newly covered
    /// cells. `layout` counts the changes of the store's layout (neighbour builds): a new value
    /// renumbers the map by the store's ids.
    void remap(dem::ParticleStore& p, const PopulationField<D2Q9>& f, long layout);

    // --- the next step's fills during this step's kernel (Simulation::advanceCoupled) ---
    /// The map of the next step, made before this step's kernel has written the populations: the
    /// same as remap(), but the mass of the newly covered cells is booked later, by bookCovered(f)
    /// once the kernel has written them (remap() is remapAhead() then bookCovered()).
    void remapAhead(dem::ParticleStore& p, long layout);
    void bookCovered(const PopulationField<D2Q9>& f);
    /// After remapAhead and before any fillAhead: chooses the columns whose link fills can run as soon as the
    /// kernel has written their right neighbour column, with the same inputs and the same bits as after the
    /// next step's halo, boundaries and refills. A chosen column reads and writes only columns
    /// [lx - 1, lx + 1] of this frame away from its edges (kEdgeWidth: the halo sends the edge
    /// columns and the edge fills read ghosts), and none of its reads or writes meets a cell
    /// refilled or newly covered by this map or a solid cell a boundary rule reads whole (the
    /// `watched` cells: the inward nodes of pressure boundaries). A frame cutting columns (a
    /// METIS block: ghost rows, split partials) chooses none.
    void planAhead();
    /// Did planAhead choose column lx?
    bool aheadAt(int lx) const { return ahead_[static_cast<std::size_t>(lx)] != 0; }
    /// The link fill of column lx if planAhead chose it; the fills of the next step then skip it.
    /// True if it filled.
    bool fillAhead(PopulationField<D2Q9>& f, int lx) {
        if (!ahead_[static_cast<std::size_t>(lx)]) return false;
        fillColumn(f, lx);
        done_[static_cast<std::size_t>(lx)] = 1;
        ++stats_.columnFillsAhead;
        return true;
    }
    /// Cells (PopulationField indexing) whose every population a boundary rule reads.
    void setWatchedCells(std::vector<int> cells) { watched_ = std::move(cells); }
    /// Before the interior update, the work that needs no halo data, in two parts so that the link
    /// fills of a block of columns run just before the kernel updates that block (its populations
    /// are then in cache): first the refills, then the fills of links starting in local columns
    /// [x0, x1) of the interior.
    void applyEarlyRefills(PopulationField<D2Q9>& f);
    void fillEarlyColumns(PopulationField<D2Q9>& f, int x0, int x1);
    /// After the halo: refills of cells in the edge columns (their neighbours include ghost cells).
    void applyLateRefills(PopulationField<D2Q9>& f);
    /// The link fills of the edge columns (after the refilled ghost cells have arrived); then the
    /// partial forces of the step are ready.
    void applyLateLinks(PopulationField<D2Q9>& f);
    /// After the update: solid cells back to the equilibrium at their wall velocity (keeps them
    /// finite and makes the output show the particles' velocity there).
    void settleSolid(PopulationField<D2Q9>& f) const;

    /// Row-major [ny][nx] fields of this block: density 1 and the wall velocity in solid cells.
    void paintSolid(std::vector<double>& rho, std::vector<double>& ux, std::vector<double>& uy) const;

    /// Partial forces of the step, column by column (so each particle's come in column order).
    const std::vector<ColumnForce>& forces() const { return forces_; }
    /// Blocks: is partial k split (its column's links continue in another block)? Then its terms
    /// are linkLoads()[splitFirst()[k] ...], splitCount()[k] of them, in (row, direction) order.
    /// Strips: never.
    const std::vector<std::uint8_t>& split() const { return partialSplit_; }
    const std::vector<int>& splitFirst() const { return partialLoadStart_; }
    const std::vector<int>& splitCount() const { return partialLoadCount_; }
    const std::vector<LinkLoad>& linkLoads() const { return linkLoads_; }
    const BlockFrame& frame() const { return frame_; }
    /// The link fills of the links starting in local columns [x0, x1), after the halo and the
    /// exchange of refilled cells.
    void fillColumns(PopulationField<D2Q9>& f, int x0, int x1) {
        for (int lx = x0; lx < x1; ++lx) fillColumn(f, lx);
    }
    /// The refilled cells (local x, y) of the outer ring, which neighbour blocks hold as ghosts, and
    /// the ghost cells refilled by the blocks owning them, of the last remap (for BlockRefill: the
    /// link fills read them).
    const std::vector<std::array<int, 2>>& refilledEdgeCells() const { return edgeCells_; }
    const std::vector<std::array<int, 2>>& refilledGhostCells() const { return ghostCells_; }
    /// The running column sums of the covered and refilled mass continued over this frame's rows
    /// (sums[lx] in, rows increasing): the same bits whatever cuts the column.
    void continueMassColumns(double* covered, double* refilled) const {
        const std::size_t ny = static_cast<std::size_t>(frame_.ny);
        for (std::size_t lx = 0; lx < static_cast<std::size_t>(frame_.nx); ++lx) {
            double c = covered[lx], r = refilled[lx];
            for (std::size_t y = 0; y < ny; ++y) {
                c += stats_.coveredMass[lx * ny + y];
                r += stats_.refilledMass[lx * ny + y];
            }
            covered[lx] = c;
            refilled[lx] = r;
        }
    }
    /// Per cell (PopulationField indexing): >= 0 solid (local particle index at remap), -1 fluid.
    const std::vector<int>& solid() const { return solid_; }
    const CouplingStats& stats() const { return stats_; }
    void clearMassBookkeeping() {
        std::fill(stats_.coveredMass.begin(), stats_.coveredMass.end(), 0.0);
        std::fill(stats_.refilledMass.begin(), stats_.refilledMass.end(), 0.0);
        stats_.covered = stats_.refilled = 0;
    }
    static constexpr int kEdgeWidth = 2; // the kernel's edge columns on each side

    // --- checkpoints ---
    /// A particle's circle as the last map placed it: centre (global lattice coordinates) and
    /// velocity (lattice units). The same on every rank that sees the particle.
    struct MappedDisc {
        double x, y, ux, uy, w;
    };
    /// Work per local column for the load balance: fluid cells, links now, and circles mapped
    /// again since the last call whose centre lies in the frame (which resets that count).
    void columnWork(std::vector<double>& fluidCells, std::vector<double>& links, std::vector<double>& moved) {
        fluidCells.assign(static_cast<std::size_t>(frame_.nx), 0.0);
        links.assign(static_cast<std::size_t>(frame_.nx), 0.0);
        moved = movedPerColumn_;
        std::fill(movedPerColumn_.begin(), movedPerColumn_.end(), 0.0);
        for (int lx = 0; lx < frame_.nx; ++lx) {
            const int* col =
                solid_.data() + static_cast<std::size_t>(lx + 1) * static_cast<std::size_t>(stride_) + 1;
            int fluid = 0;
            for (int y = 0; y < frame_.ny; ++y) fluid += col[y] < 0;
            fluidCells[static_cast<std::size_t>(lx)] = fluid;
            links[static_cast<std::size_t>(lx)] =
                static_cast<double>(links_[static_cast<std::size_t>(lx)].size());
        }
    }
    /// The `layout` value of the last remap (a neighbour build since then renumbers the map next time).
    long mappedLayout() const { return mappedLayout_; }
    /// Does this frame follow particle k (store index) until the next layout? (Its mapped() is valid.)
    bool sees(int k) const { return seen_[static_cast<std::size_t>(k)] != 0; }
    MappedDisc mapped(int k) const {
        const Disc& d = discs_[static_cast<std::size_t>(k)];
        return {d.x, d.y, d.ux, d.uy, d.w};
    }
    /// After a restart: the map of the last remap, rebuilt afresh from the circles of the
    /// checkpoint (`discs`, per store index) and the cumulative mass bookkeeping per local cell.
    /// The next remap then makes the choices the uninterrupted run made.
    void restore(dem::ParticleStore& p, const PopulationField<D2Q9>& f, long layout,
                 const std::vector<MappedDisc>& discs, const std::vector<double>& coveredMass,
                 const std::vector<double>& refilledMass);

private:
    // 16 bytes: the fill streams them (the wall point and its velocity are recomputed there). The
    // fluid cell's row and the second node x_f - c_i follow from the cell and the direction, the
    // disc from the partial (partials_ of the column).
    struct Link {
        double q;              // wall distance along the link, (0, 1]
        int cell;              // fluid cell x_f
        std::uint16_t partial; // this link's (particle, column): index into its column's partials
        std::uint8_t i;        // direction from x_f into the solid
        std::uint8_t flags;    // kPinched, kSecond
    };
    static constexpr std::uint8_t kPinched = 1; // x_f has no fluid neighbour on both sides along x or along y
    static constexpr std::uint8_t kSecond = 2;  // x_f - c_i is a fluid cell (else half-way bounce-back)
    struct SolidCell {
        int cell;
        int lx, y; // local column, row
        int owner; // disc index in the map that made it solid
    };
    struct Disc {
        double x, y, r, ux, uy, w; // global lattice coordinates (x, y rounded) and lattice units
        std::int64_t id;
    };
    struct Span { // covered rows [lo, hi] per column x0 + j of one disc (lo > hi: none)
        int x0 = 0;
        std::vector<int> lo, hi;
    };
    static std::size_t slot(int lx) { return static_cast<std::size_t>(lx + 1); } // column lx in [-1, nx]
    void fillColumn(PopulationField<D2Q9>& f, int lx) {
        if (done_[static_cast<std::size_t>(lx)]) return; // filled during the last kernel (fillAhead)
        ++stats_.columnFills;
        if (columnSplit_[static_cast<std::size_t>(lx)])
            fillColumnT<true>(f, lx);
        else
            fillColumnT<false>(f, lx);
    }
    template <bool Record> void fillColumnT(PopulationField<D2Q9>& f, int lx);
    // the steps of remap()
    Disc placed(dem::ParticleStore& p, int k) const;   // particle k's disc now
    void placeRings();                                 // the rings after the particles
    void placeDiscs(dem::ParticleStore& p, bool full); // discs_ from the particles (and rings)
    void chooseCandidates(int n);                      // candidates_, seen_ (the margin)
    void movedDisc(int k);                             // counts a circle mapped again
    void carryOver(dem::ParticleStore& p);             // a new layout: the map renumbered, then what moved
    void findDirtyColumns(const dem::ParticleStore& p, bool full); // dirtyNow_ and their rows
    static bool sameCells(const Span& a, const Span& b);           // do two spans cover the same cells?
    /// Disc k moved from `was` (covering wasSpan): its new span, then its links' distances only
    /// (the same cells) or its old and new places marked again. Every map (a step, a new layout).
    void moved(int k, const Disc& was, const Span& wasSpan);
    void updateDistances(); // the links of the circles that moved over the same cells
    /// The wall distance q in (0, 1] along c_i from the fluid cell (gx, gy) to the circle d (a
    /// particle: the ray's first crossing; a ring: where it leaves the circle).
    static double wallDistance(const Disc& d, bool ring, int gx, int gy, int i);
    void markAndLink();  // the dirty columns' cells, refills and links
    void listPartials(); // forces_ and the split partials' bookkeeping
    /// Global rows [ylo, yhi] (clipped to the domain) of the links of disc k in global column gx.
    void linkRows(int k, int gx, int& ylo, int& yhi) const;
    void refill(PopulationField<D2Q9>& f, const std::vector<SolidCell>& cells);
    void computeSpan(int k);
    /// Marks the column lx in [-1, nx] afresh, books its covered cells and schedules its refills.
    void markColumn(int lx);
    void markRows(int lx, int y0, int y1); // one interval of it (local rows)
    /// Rebuilds the links that start in local column lx in [0, nx), in its changed rows.
    void linkColumn(int lx);
    /// The links of cell (lx, y), their discs in linkDiscs_.
    void linkCell(std::vector<Link>& out, int lx, int y);
    void addLink(std::vector<Link>& out, int disc, int cell, int lx, int gy, int i, double q);
    /// The local column cell of global row gy, and the global row of a cell of column lx.
    int cellOf(int lx, int gy) const { return (lx + 1) * stride_ + gy - frame_.y0 + 1; }
    int rowOf(int lx, int cell) const { return cell - (lx + 1) * stride_ - 1 + frame_.y0; }
    /// Global columns [gxa, gxb] (clipped to [-1, nx]) and global rows [ya, yb] (clipped to the
    /// frame's rows and ghost rows within the domain) to map again.
    void dirtyRange(int gxa, int gxb, int ya, int yb);
    void dirtyDisc(const Disc& d, const Span& sp); // around a circle, placed by d and its span sp

    BlockFrame frame_;
    double ratio_;
    UnitConverter units_; // SI to lattice units (positions, radii, velocities)
    double tolerance_;
    int stride_;
    int rows_;                       // the domain's rows (global)
    double margin_;                  // cells a particle may move between layouts (-1: no limit)
    std::vector<int> candidates_;    // the discs this frame looks at, ascending
    std::vector<std::uint8_t> seen_; // per disc: among them
    int rowLo_, rowHi_;              // the local rows the map covers: [-1, ny] within the domain
    std::vector<int> solid_;
    std::vector<std::uint8_t> wasSolid_;
    std::vector<Disc> discs_, previousDiscs_;
    std::vector<std::int64_t> mappedIds_;      // the store's ids at the last map (layout check)
    std::vector<int> oldIndexOfId_, renumber_; // scratch of carryOver
    long mappedLayout_ = -1;
    std::vector<Span> spans_;
    Span oldSpan_;                  // scratch of findDirtyColumns
    std::vector<int> newDistances_; // circles moved over the same cells (findDirtyColumns)
    std::vector<std::array<double, 3>> rings_;
    std::vector<SolidCell> earlyRefill_, lateRefill_;
    std::vector<std::array<int, 2>> edgeCells_, ghostCells_;
    std::vector<std::uint8_t> dirty_;         // per column [-1, nx] (index lx + 1)
    std::vector<int> dirtyNow_, dirtyBefore_; // dirty columns (lx + 1) of this and the last map
    struct Rows {
        int lo, hi;
    };
    std::vector<std::vector<Rows>> dirtyRows_;    // per column: the rows to map again now (sorted, disjoint)
    std::vector<std::vector<Rows>> previousRows_; // and those of the last map
    std::vector<Link> oldLinks_;                  // scratch: a column's last links
    std::vector<int> linkDiscs_;                  // scratch of linkColumn: the disc of each of its links
    std::vector<int> columnDiscStart_, columnDiscs_; // CSR: discs whose span meets column lx + 1
    std::vector<std::vector<Link>> links_;           // per local column, order: row, direction
    std::vector<int> discSlot_;                      // scratch of linkColumn: per disc, -1 or its partial
    std::vector<std::uint8_t> nearRows_;             // scratch of linkColumn: per local row, near a circle
    std::vector<std::vector<int>> partials_;         // per local column: the disc of each partial
    std::vector<int> partialOffset_;                 // per local column: its first entry in forces_
    std::vector<int> oldParts_;                      // scratch of linkColumn: the column's partials before
    bool partialsChanged_ = true;                    // since the last listPartials
    std::vector<int> oldColumn_;                     // scratch: a column's owners before re-marking
    std::vector<int> scratch_;
    std::vector<ColumnForce> forces_;        // column-major: per column, its partials
    std::vector<std::uint8_t> partialSplit_; // per entry of forces_ (blocks)
    std::vector<int> partialLoadStart_, partialLoadCount_, partialTermsDone_; // per entry of forces_
    std::vector<std::uint8_t> columnSplit_; // per local column: has a split partial
    std::vector<LinkLoad> linkLoads_;       // the terms of the split partials' links
    CouplingStats stats_;
    const std::vector<MappedDisc>* restoring_ = nullptr; // set during restore()
    std::vector<double> movedPerColumn_; // circles mapped again, by centre column (load balance)
    Refill refillMode_ = Refill::Extrapolated;
    std::vector<SolidCell> coveredNow_; // newly covered by the last map, until bookCovered
    std::vector<std::uint8_t> ahead_;   // per local column: filled during the kernel (planAhead)
    std::vector<std::uint8_t> done_;    // per local column: filled already for this map
    std::vector<int> watched_;          // cells a boundary rule reads whole
};

} // namespace lbdem::coupling
