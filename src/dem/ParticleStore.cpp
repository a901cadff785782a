#include "lbdem/dem/ParticleStore.hpp"

#include <cassert>
#include <cmath>
#include <iterator>
#include <limits>

namespace lbdem::dem {

void ParticleStore::resize(int n) {
    const auto s = static_cast<std::size_t>(n);
    id.resize(s);
    motion.resize(s);
    eroded.resize(s);
    rank.resize(s);
    for (auto* v : {&x,  &y, &vx, &vy, &w,  &r,   &m,   &invM, &inertia, &invI, &fx,
                    &fy, &t, &hx, &hy, &ht, &dvx, &dvy, &dw,   &x0,      &y0})
        v->resize(s, 0.0);
    mapX.resize(s, std::numeric_limits<double>::quiet_NaN());
    mapY.resize(s, std::numeric_limits<double>::quiet_NaN());
    wallHistory.resize(s * kWalls);
}

void ParticleStore::setMass(int i) {
    m[i] = density_ * std::numbers::pi * r[i] * r[i];
    inertia[i] = 0.5 * m[i] * r[i] * r[i];
    // Fixed and driven particles do not respond to forces: an infinite mass for the integrator,
    // but their true mass for the contact laws (effective mass, damping).
    invM[i] = motion[i] == Motion::Free ? 1.0 / m[i] : 0.0;
    invI[i] = motion[i] == Motion::Free ? 1.0 / inertia[i] : 0.0;
}

void ParticleStore::addOwned(const ParticleSpec& p) {
    assert(ghosts() == 0);
    const int i = size();
    resize(i + 1);
    id[i] = p.id;
    motion[i] = p.motion;
    eroded[i] = 0;
    rank[i] = -1;
    x[i] = p.x;
    y[i] = p.y;
    r[i] = p.r;
    vx[i] = p.vx;
    vy[i] = p.vy;
    w[i] = p.w;
    dvx[i] = p.motion == Motion::Driven ? p.vx : 0.0;
    dvy[i] = p.motion == Motion::Driven ? p.vy : 0.0;
    dw[i] = p.motion == Motion::Driven ? p.w : 0.0;
    if (p.motion == Motion::Fixed) vx[i] = vy[i] = w[i] = 0.0;
    x0[i] = x[i];
    y0[i] = y[i];
    setMass(i);
    owned_ = i + 1;
}

void ParticleStore::removeOwned(const std::vector<std::uint8_t>& remove) {
    assert(ghosts() == 0);
    int k = 0;
    for (int i = 0; i < owned_; ++i) {
        if (remove[static_cast<std::size_t>(i)]) continue;
        if (k != i) {
            id[k] = id[i];
            motion[k] = motion[i];
            eroded[k] = eroded[i];
            rank[k] = rank[i];
            for (auto* v : {&x, &y,  &vx, &vy, &w,   &r,   &m,  &invM, &inertia, &invI, &fx,  &fy,
                            &t, &hx, &hy, &ht, &dvx, &dvy, &dw, &x0,   &y0,      &mapX, &mapY})
                (*v)[k] = (*v)[i];
            for (int s = 0; s < kWalls; ++s) wallHistory[k * kWalls + s] = wallHistory[i * kWalls + s];
        }
        ++k;
    }
    owned_ = k;
    resize(k);
}

void ParticleStore::packMigrate(int i, std::vector<double>& out) const {
    const double v[kMigrateDoubles - 2 * kWalls] = {static_cast<double>(id[i]),
                                                    static_cast<double>(motion[i]),
                                                    static_cast<double>(eroded[i]),
                                                    x[i],
                                                    y[i],
                                                    vx[i],
                                                    vy[i],
                                                    w[i],
                                                    r[i],
                                                    hx[i],
                                                    hy[i],
                                                    ht[i],
                                                    dvx[i],
                                                    dvy[i],
                                                    dw[i],
                                                    x0[i],
                                                    y0[i],
                                                    mapX[i],
                                                    mapY[i]};
    out.insert(out.end(), std::begin(v), std::end(v));
    for (int s = 0; s < kWalls; ++s) {
        out.push_back(wallHistory[i * kWalls + s].xi);
        out.push_back(wallHistory[i * kWalls + s].theta);
    }
}

void ParticleStore::unpackMigrate(const double* in) {
    assert(ghosts() == 0);
    const int i = size();
    resize(i + 1);
    id[i] = static_cast<std::int64_t>(in[0]);
    motion[i] = static_cast<Motion>(static_cast<int>(in[1]));
    eroded[i] = static_cast<std::uint8_t>(in[2]);
    rank[i] = -1;
    x[i] = in[3];
    y[i] = in[4];
    vx[i] = in[5];
    vy[i] = in[6];
    w[i] = in[7];
    r[i] = in[8];
    hx[i] = in[9];
    hy[i] = in[10];
    ht[i] = in[11];
    dvx[i] = in[12];
    dvy[i] = in[13];
    dw[i] = in[14];
    x0[i] = in[15];
    y0[i] = in[16];
    mapX[i] = in[17];
    mapY[i] = in[18];
    for (int s = 0; s < kWalls; ++s) wallHistory[i * kWalls + s] = {in[19 + 2 * s], in[20 + 2 * s]};
    setMass(i);
    owned_ = i + 1;
}

void ParticleStore::packGhost(int i, std::vector<double>& out) const {
    const double v[kGhostDoubles] = {static_cast<double>(id[i]),
                                     static_cast<double>(motion[i]),
                                     x[i],
                                     y[i],
                                     vx[i],
                                     vy[i],
                                     w[i],
                                     r[i],
                                     mapX[i],
                                     mapY[i]};
    out.insert(out.end(), v, v + kGhostDoubles);
}

void ParticleStore::unpackGhost(const double* in, int ownerRank) {
    const int i = size();
    resize(i + 1);
    id[i] = static_cast<std::int64_t>(in[0]);
    motion[i] = static_cast<Motion>(static_cast<int>(in[1]));
    eroded[i] = 0;
    rank[i] = ownerRank;
    x[i] = in[2];
    y[i] = in[3];
    vx[i] = in[4];
    vy[i] = in[5];
    w[i] = in[6];
    r[i] = in[7];
    mapX[i] = in[8];
    mapY[i] = in[9];
    setMass(i);
}

void ParticleStore::packForward(int i, double* out) const {
    out[0] = x[i];
    out[1] = y[i];
    out[2] = vx[i];
    out[3] = vy[i];
    out[4] = w[i];
}

void ParticleStore::unpackForward(int i, const double* in) {
    x[i] = in[0];
    y[i] = in[1];
    vx[i] = in[2];
    vy[i] = in[3];
    w[i] = in[4];
}

} // namespace lbdem::dem
