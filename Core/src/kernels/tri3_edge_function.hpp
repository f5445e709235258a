// tri3 coverage (Algorithm 2): raster-space edge functions (eq. 22), barycentrics (eq. 23) and
// perspective-correct parent coordinates and depth. Samples on an edge follow the fill rule
// (kernels/fill_rule.hpp).
#pragma once

#include "../geometry.hpp"
#include "tile_scratch.hpp"
#include "half_plane_spans.hpp"
#include "fill_rule.hpp"
#include "../simd/tri3_cover.hpp"

#include <algorithm>
#include <cmath>

namespace dicraster::detail {

// Tolerance (lambda units) of the inside tests the fill rule does not reach: the homogeneous
// pathway's per-sample barycentrics (subdivided_cover.hpp), whose shared edges it keeps watertight
// (the depth test then keeps the first element in scene order).
constexpr double kBarycentricTolerance = 1e-12;

// Eq. 22-23 set up once per triangle: lambda_i(q) = a_i qx + b_i qy + c_i = E_jl(q) / E_jl(q_i),
// (i, j, l) cyclic, from the vertices' raster positions (x_i, y_i). Every coefficient is written;
// false when the projected triangle is degenerate (an E_jl(q_i) zero or not finite), where they
// are not usable.
inline bool barycentricCoefficients(const double x[3], const double y[3], double a[3], double b[3], double c[3]) {
    bool usable = true;
    for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3, l = (i + 2) % 3;
        // E_jl(q) = (qx - xj)(yl - yj) - (qy - yj)(xl - xj)
        const double ea = y[l] - y[j], eb = -(x[l] - x[j]);
        const double ec = -x[j] * ea - y[j] * eb;
        const double at_i = ea * x[i] + eb * y[i] + ec;
        usable = usable && std::fabs(at_i) > 0.0 && std::isfinite(at_i);
        a[i] = ea / at_i, b[i] = eb / at_i, c[i] = ec / at_i;
    }
    return usable;
}

// The fill rule's bounds for the barycentrics of barycentricCoefficients: lambda_i's gradient
// (a_i, b_i) is edge i's inward normal, and lambda_i is already in parent units (the cap).
inline void barycentricBounds(const double a[3], const double b[3], double domain_tolerance, double lower[3]) {
    for (int i = 0; i < 3; ++i) lower[i] = fillBound(a[i], b[i], domain_tolerance);
}

// The sample box an element on the tri3 pathway can write within overlap o on a regular grid:
// o's box narrowed to the union of its rows' spans (empty when the triangle misses the tile's
// samples, as in most tiles of a triangle much larger than a tile).
template <ElementType T>
inline Overlap tri3Reach(const PreparedElement<T>& el, const Overlap& o, double domain_tolerance,
                         const TileSamples& samples) {
    double a[3], b[3], c[3], lower[3];
    barycentricCoefficients(el.qx, el.qy, a, b, c);
    barycentricBounds(a, b, domain_tolerance, lower);
    const HalfPlaneSpans spans(a, b, c, 3, lower, samples, o.y0, o.y1);
    Overlap reach = o;
    reach.x0 = o.x1, reach.x1 = o.x0, reach.y0 = o.y1, reach.y1 = o.y0;
    for (int j = o.y0; j < o.y1; ++j) {
        int i0 = o.x0, i1 = o.x1;
        spans.narrow(j, i0, i1);
        if (i0 >= i1) continue;
        reach.x0 = std::min(reach.x0, i0), reach.x1 = std::max(reach.x1, i1);
        reach.y0 = std::min(reach.y0, j), reach.y1 = j + 1;
    }
    if (reach.x0 >= reach.x1) reach.x0 = reach.x1 = reach.y0 = reach.y1 = 0;
    return reach;
}

// Also used for a tri6 whose midside nodes are its edge midpoints (PreparedElement::reduced): its
// geometry is exactly the tri3 of its corners, whose barycentrics are its parent coordinates.
template <ElementType T>
inline void coverTri3(const PreparedElement<T>& el, const Overlap& o, std::int32_t k, double domain_tolerance,
                      bool simd, TileScratch& s) {
    static_assert(ElementTraits<T>::kTriangle);
    // A degenerate triangle's coefficients are not finite: it covers no sample.
    double a[3], b[3], c[3], lo[3];
    barycentricCoefficients(el.qx, el.qy, a, b, c);
    barycentricBounds(a, b, domain_tolerance, lo);
    const double iw0 = 1.0 / el.clip.W[0], iw1 = 1.0 / el.clip.W[1], iw2 = 1.0 / el.clip.W[2];
    if (simd && s.samples.regular) {  // every sample valid: whole rows go to the SIMD kernel
        const Tri3Row row{{a[0], a[1], a[2]}, {b[0], b[1], b[2]}, {c[0], c[1], c[2]}, {iw0, iw1, iw2},
                          {lo[0], lo[1], lo[2]}};
        const HalfPlaneSpans spans(a, b, c, 3, lo, s.samples, o.y0, o.y1);
        for (int j = o.y0; j < o.y1; ++j) {
            int i0 = o.x0, i1 = o.x1;
            spans.narrow(j, i0, i1);
            if (i0 >= i1) continue;
            s.forEachRow(i0, j, i1, j + 1, [&](const double* qx, const double* qy, std::size_t n, const double* din,
                                               double* dout, double* xi, double* eta, std::int32_t* winner) {
                coverTri3Row(row, qx, qy, n, k, din, dout, xi, eta, winner);
            });
        }
        return;
    }
    s.forEachSample(o.x0, o.y0, o.x1, o.y1, [&](std::size_t t, double qx, double qy) {
        const double l0 = a[0] * qx + b[0] * qy + c[0];
        const double l1 = a[1] * qx + b[1] * qy + c[1];
        const double l2 = a[2] * qx + b[2] * qy + c[2];
        if (!(l0 >= lo[0]) || !(l1 >= lo[1]) || !(l2 >= lo[2])) return;  // as the SIMD row's Ge
        // Hyperbolic interpolation: 1/W is affine in raster space.
        const double p0 = l0 * iw0, p1 = l1 * iw1, p2 = l2 * iw2;
        const double inv = p0 + p1 + p2;
        const double z = 1.0 / inv;
        if (s.nearer(t, z)) s.show(t, z, k, p1 * z, p2 * z);
    });
}

}  // namespace dicraster::detail
