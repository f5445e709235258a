// Newton's starting points from a lattice of exact roots (beyond the paper's sec. 3.5, whose seed
// is the element's one affine inverse). The affine seed is exact for an affine image and off by
// O(h^2) for a curved one, h the element's size: a full-sensor quad8 with midside nodes at 45 %
// starts up to 80 px from its root and needs three evaluations. Here the sensor is cut into cells of
// kSeedCellPx ideal pixels, fixed in sensor coordinates; the inverse map is solved exactly at the
// cell corners (the lattice nodes), and each cell gets the affine map fitted to its four corner
// roots. Its error is O(kSeedCellPx^2) instead: the same element starts 0.03 px from its root on
// average (0.12 px at worst) and needs two evaluations.
//
// The seed of a sample depends only on the element and on which cell the sample lies in, not on
// the tile, the overlap box or the thread, so images stay bit-identical for any tile size and
// thread count. Both the SIMD hull pass (one call per cell segment of a row) and the scalar
// reference (per sample) take the cell's map through affineStart, so they start from the same
// point.
#pragma once

#include "../geometry.hpp"
#include "../sensor.hpp"

#include <dicraster/inverse_map.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace dicraster::detail {

// Cell side in ideal-raster pixels. A smaller cell seeds closer but solves more corners per
// overlap (at 32 px and 64 px tiles, 9 corners per tile against 4096 samples).
constexpr double kSeedCellPx = 32.0;

// xi ~ seed[0] qx + seed[1] qy + seed[2], eta ~ seed[3] qx + seed[4] qy + seed[5], clamped into the
// parent domain: the Newton start point of a sample at ideal raster position (qx, qy).
template <ElementType T>
inline void affineStart(const double* seed, double qx, double qy, double& xi, double& eta) {
    xi = seed[0] * qx + seed[1] * qy + seed[2];
    eta = seed[3] * qx + seed[4] * qy + seed[5];
    if constexpr (ElementTraits<T>::kTriangle) {
        xi = xi < 0.0 ? 0.0 : xi;
        eta = eta < 0.0 ? 0.0 : eta;
        const double sum = xi + eta;
        if (sum > 1.0) xi /= sum, eta /= sum;
    } else {
        xi = xi < -1.0 ? -1.0 : (xi > 1.0 ? 1.0 : xi);
        eta = eta < -1.0 ? -1.0 : (eta > 1.0 ? 1.0 : eta);
    }
}

inline int seedCell(double q) { return static_cast<int>(std::floor(q / kSeedCellPx)); }

// The cells an overlap box reaches, with their corner roots and fitted maps. Kept in the tile
// scratch so that its buffers are reused from overlap to overlap.
class SeedLattice {
public:
    // Solves the corners of the cells that the regular sample box [x0, x1) x [y0, y1) reaches, for an
    // element at least two cells wide or high. False, and no lattice, otherwise: a smaller element
    // is seeded about as well by its own affine map (its error shrinks with the element's size
    // squared), and the corner solves would cost it more than they save.
    template <ElementType T, ElementType G>
    bool build(const PreparedElement<T>& el, const ClipNodes<G>& clip, const TileSamples& samples, int x0, int y0,
               int x1, int y1, const NewtonSettings& settings) {
        if (!samples.regular || x0 >= x1 || y0 >= y1) return false;
        if (el.box.x1 - el.box.x0 < 2.0 * kSeedCellPx && el.box.y1 - el.box.y0 < 2.0 * kSeedCellPx) return false;
        const auto at = [&](int i, int j) { return static_cast<std::size_t>(j) * samples.nx + i; };
        a0_ = seedCell(samples.qx[at(x0, y0)]), b0_ = seedCell(samples.qy[at(x0, y0)]);
        cols_ = seedCell(samples.qx[at(x1 - 1, y0)]) - a0_ + 1;
        rows_ = seedCell(samples.qy[at(x0, y1 - 1)]) - b0_ + 1;
        // Corner roots, (cols + 1) x (rows + 1), from the element's affine seed.
        const int nx = cols_ + 1, ny = rows_ + 1;
        root_xi_.resize(static_cast<std::size_t>(nx) * ny);
        root_eta_.resize(root_xi_.size());
        root_ok_.resize(root_xi_.size());
        const Intrinsics& K = samples.K;
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const double qx = (a0_ + i) * kSeedCellPx, qy = (b0_ + j) * kSeedCellPx;
                const double yn = (qy - K.cy) / K.fy, xn = (qx - K.cx - K.skew * yn) / K.fx;
                double sx, sy;
                affineStart<T>(el.seed, qx, qy, sx, sy);
                const InverseMapResult r = solveProjectedResidual<G>(clip, xn, yn, sx, sy, settings);
                const std::size_t k = static_cast<std::size_t>(j) * nx + i;
                root_xi_[k] = r.xi, root_eta_[k] = r.eta, root_ok_[k] = r.converged && !r.escaped;
            }
        // Each cell's affine map: the mean slopes of its four corner roots, through their mean at
        // the cell centre. A cell with a corner that has no root keeps the element's map.
        maps_.resize(static_cast<std::size_t>(cols_) * rows_ * 6);
        for (int b = 0; b < rows_; ++b)
            for (int a = 0; a < cols_; ++a) {
                const std::size_t k00 = static_cast<std::size_t>(b) * nx + a, k10 = k00 + 1, k01 = k00 + nx,
                                  k11 = k01 + 1;
                double* m = &maps_[(static_cast<std::size_t>(b) * cols_ + a) * 6];
                if (!(root_ok_[k00] && root_ok_[k10] && root_ok_[k01] && root_ok_[k11])) {
                    for (int c = 0; c < 6; ++c) m[c] = el.seed[c];
                    continue;
                }
                const double cx = (a0_ + a + 0.5) * kSeedCellPx, cy = (b0_ + b + 0.5) * kSeedCellPx;
                const std::vector<double>* roots[2] = {&root_xi_, &root_eta_};
                for (int c = 0; c < 2; ++c) {
                    const std::vector<double>& r = *roots[c];
                    const double sx = 0.5 * ((r[k10] - r[k00]) + (r[k11] - r[k01])) / kSeedCellPx;
                    const double sy = 0.5 * ((r[k01] - r[k00]) + (r[k11] - r[k10])) / kSeedCellPx;
                    const double mean = 0.25 * ((r[k00] + r[k10]) + (r[k01] + r[k11]));
                    m[3 * c] = sx, m[3 * c + 1] = sy, m[3 * c + 2] = mean - sx * cx - sy * cy;
                }
            }
        // Where each cell's segment of a row begins: the rows of a regular grid share their qx.
        segment_begin_.assign(static_cast<std::size_t>(cols_) + 1, x1);
        for (int i = x1 - 1; i >= x0; --i) segment_begin_[seedCell(samples.qx[at(i, y0)]) - a0_] = i;
        for (int a = cols_ - 1; a >= 0; --a) segment_begin_[a] = std::min(segment_begin_[a], segment_begin_[a + 1]);
        return true;
    }

    // The seed map of the cell holding ideal raster position (qx, qy); one the box reaches.
    const double* map(double qx, double qy) const { return cellMap(seedCell(qx) - a0_, seedCell(qy) - b0_); }
    // The same by cell index relative to the box's first cell (0 <= a < cols, 0 <= b < rows).
    const double* cellMap(int a, int b) const { return &maps_[(static_cast<std::size_t>(b) * cols_ + a) * 6]; }
    int firstRow() const { return b0_; }
    int columns() const { return cols_; }
    // The first sample index x of cell column a's segment of a row (a = columns(): the box's end).
    int segmentBegin(int a) const { return segment_begin_[static_cast<std::size_t>(a)]; }

private:
    int a0_ = 0, b0_ = 0, cols_ = 0, rows_ = 0;
    std::vector<double> root_xi_, root_eta_, maps_;
    std::vector<char> root_ok_;
    std::vector<int> segment_begin_;
};

}  // namespace dicraster::detail
