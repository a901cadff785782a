// UnitConverter: the one place where SI meets lattice units (dx = dt = 1, rho0 = 1).
// 2D slab of unit thickness: a lattice force per cell is converted to N per metre of thickness.
#pragma once

namespace lbdem {

class UnitConverter {
public:
    UnitConverter(double dx, double dt, double rhoRef) : dx_(dx), dt_(dt), rho_(rhoRef) {}

    double dx() const { return dx_; }
    double dt() const { return dt_; }
    double rhoRef() const { return rho_; }
    double latticeSpeed() const { return dx_ / dt_; } // c = dx/dt, m/s
    /// The cell column (or row) holding position x (m), counted from 0 at the domain's edge; not
    /// clamped (x < 0 or beyond the domain give indices outside it).
    int cellOf(double x) const { return static_cast<int>(x / dx_); }
    /// The lattice coordinate of position x (m), cell centres at integers: x / dx - 1/2.
    double positionToLattice(double x) const { return x / dx_ - 0.5; }
    double lengthToLattice(double l) const { return l / dx_; }
    double angularVelocityToLattice(double w) const { return w * dt_; }

    double velocityToLattice(double u) const { return u * dt_ / dx_; }
    double velocityToSI(double u) const { return u * dx_ / dt_; }
    double viscosityToLattice(double nu) const { return nu * dt_ / (dx_ * dx_); }
    double accelerationToLattice(double a) const { return a * dt_ * dt_ / dx_; }
    double densityToSI(double rhoLb) const { return rhoLb * rho_; }
    /// Gauge pressure p (Pa) to lattice density: p = c_s^2 (rho_lb - 1) rho c^2, c_s^2 = 1/3.
    double pressureToLatticeDensity(double p) const {
        return 1.0 + 3.0 * p / (rho_ * latticeSpeed() * latticeSpeed());
    }
    double latticeDensityToPressure(double rhoLb) const {
        return (rhoLb - 1.0) / 3.0 * rho_ * latticeSpeed() * latticeSpeed();
    }
    /// Mass of one cell per metre of thickness at lattice density rhoLb (kg/m).
    double cellMass(double rhoLb) const { return rhoLb * rho_ * dx_ * dx_; }
    /// Lattice force (per cell, per unit thickness) to N/m.
    double forceToSI(double fLb) const { return fLb * rho_ * dx_ * dx_ * dx_ / (dt_ * dt_); }

    /// tau for a kinematic viscosity nu (m^2/s): nu_lb = (tau - 1/2)/3.
    double tauFor(double nu) const { return 3.0 * viscosityToLattice(nu) + 0.5; }

private:
    double dx_, dt_, rho_;
};

} // namespace lbdem
