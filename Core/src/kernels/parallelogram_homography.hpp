// Quadrilaterals whose corners form a parallelogram in camera space: X(xi, eta) = C + xi A + eta B
// (the bilinear map of eq. 19 without its xi eta term) is affine in 3-D, so the parent square maps
// to the sensor by a homography and its inverse is closed-form — no Newton. 1/W, xi/W and eta/W
// are affine in the ideal raster position q: the hyperbolic interpolation of tri3 (eq. 23) over the
// triangle of corners 0, 1, 3, extended to the whole plane of the parallelogram. A plate meshed
// with rectangles, or any quad8/quad9 whose geometry is such a quad4, renders at tri3 cost.
#pragma once

#include "../geometry.hpp"
#include "tile_scratch.hpp"
#include "tri3_edge_function.hpp"
#include "fill_rule.hpp"
#include "../simd/parallelogram_cover.hpp"

#include <algorithm>
#include <cmath>

namespace dicraster::detail {

// The three affine functions from the ideal raster positions (qx, qy) and depths W of corners 0,
// 1 and 3 of the parallelogram. False when their projected triangle is degenerate.
inline bool parallelogramHomography(const double qx[4], const double qy[4], const double W[4], double domain_tolerance,
                                    ParallelogramRow& row) {
    // The triangle of corners 0, 1, 3 and their parent coordinates.
    constexpr int corner[3] = {0, 1, 3};
    constexpr double xi[3] = {-1.0, 1.0, -1.0}, eta[3] = {-1.0, -1.0, 1.0};
    const double x[3] = {qx[0], qx[1], qx[3]}, y[3] = {qy[0], qy[1], qy[3]};
    double a[3], b[3], c[3];
    if (!barycentricCoefficients(x, y, a, b, c)) return false;
    for (int r = 0; r < 3; ++r) row.h[r] = row.f[r] = row.g[r] = 0.0;
    for (int i = 0; i < 3; ++i) {
        const double lam[3] = {a[i], b[i], c[i]};
        for (int r = 0; r < 3; ++r) {
            const double p = lam[r] / W[corner[i]];
            row.h[r] += p, row.f[r] += xi[i] * p, row.g[r] += eta[i] * p;
        }
    }
    for (int r = 0; r < 3; ++r)
        if (!std::isfinite(row.h[r]) || !std::isfinite(row.f[r]) || !std::isfinite(row.g[r])) return false;
    // The edges' inside functions h + f, h - f, h + g, h - g grow by h = 1 / W per parent unit:
    // the band's cap in their units is the domain tolerance times the smallest corner 1 / W.
    const double per_unit = 1.0 / std::max({W[0], W[1], W[2], W[3]});
    const double cap = domain_tolerance * per_unit;
    const double sign[4] = {1.0, -1.0, 1.0, -1.0};
    for (int e = 0; e < 4; ++e) {
        const double* m = e < 2 ? row.f : row.g;
        row.lower[e] = fillBound(row.h[0] + sign[e] * m[0], row.h[1] + sign[e] * m[1], cap);
    }
    return true;
}

template <ElementType T>
inline void coverParallelogram(const PreparedElement<T>& el, const Overlap& o, std::int32_t k, bool simd,
                               TileScratch& s) {
    static_assert(!ElementTraits<T>::kTriangle);
    const ParallelogramRow& e = el.homography;
    if (simd && s.samples.regular) {  // every sample valid: whole rows go to the SIMD kernel
        s.forEachRow(o.x0, o.y0, o.x1, o.y1, [&](const double* qx, const double* qy, std::size_t n, const double* din,
                                                 double* dout, double* xi, double* eta, std::int32_t* winner) {
            coverParallelogramRow(e, qx, qy, n, k, din, dout, xi, eta, winner);
        });
        return;
    }
    s.forEachSample(o.x0, o.y0, o.x1, o.y1, [&](std::size_t t, double qx, double qy) {
        const double h = e.h[0] * qx + e.h[1] * qy + e.h[2];
        const double f = e.f[0] * qx + e.f[1] * qy + e.f[2];
        const double g = e.g[0] * qx + e.g[1] * qy + e.g[2];
        // The SIMD row's tests, in its order.
        if (!(h > 0.0) || !(h + f >= e.lower[0]) || !(h - f >= e.lower[1]) || !(h + g >= e.lower[2]) ||
            !(h - g >= e.lower[3]))
            return;
        const double z = 1.0 / h;
        if (s.nearer(t, z)) s.show(t, z, k, f * z, g * z);
    });
}

}  // namespace dicraster::detail
