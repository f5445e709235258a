// tri3 coverage (Algorithm 2): raster-space edge functions (eq. 22), barycentrics (eq. 23) and
// perspective-correct parent coordinates and depth.
#pragma once

#include "../geometry.hpp"
#include "tile_scratch.hpp"
#include "../simd/tri3_cover.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dicraster::detail {

// Barycentric lambda_i = E_jk(q) / E_jk(q_i) is affine in q; tolerance in lambda units keeps
// shared edges watertight (the depth test then keeps the first element in scene order).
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

// Eq. 23's test, lambda_i >= -tolerance (i = 0, 1, 2), solved for the columns of each row of a
// tile's regular sample grid: along a row each lambda_i is affine in qx, so the samples that can
// pass form one interval, and its ends move linearly down the rows. Set up once per triangle and
// tile. The intervals are widened by the test's rounding and by a sample on each side, so that no
// sample the kernel would take is left out (the kernel still tests each one, so the image does
// not change); an edge whose bound is not finite bounds nothing.
class Tri3Spans {
  public:
    // Rows [y0, y1) of `samples`, S sub-samples a pixel: column i of row j sits at
    // (qx[0] + i / S, qy of row 0 + j / S).
    Tri3Spans(const double a[3], const double b[3], const double c[3], const TileSamples& samples, int S, int y0,
              int y1) {
        constexpr double kRounding = 1e-12;  // relative, far above the few ulps eq. 23 is evaluated with
        const double h = 1.0 / S, qx0 = samples.qx[0], qy0 = samples.qy[0];
        const double qx_far = std::fabs(qx0) + h * samples.nx;
        for (int e = 0; e < 3; ++e) {
            side_[e] = 0;
            // lambda_e along row j, at the row's start: r(j) = b_e qy(j) + c_e.
            const double r_top = b[e] * (qy0 + y0 * h) + c[e], r_bottom = b[e] * (qy0 + (y1 - 1) * h) + c[e];
            const double slack =
                kBarycentricTolerance +
                kRounding * (std::fabs(a[e]) * qx_far + std::max(std::fabs(r_top), std::fabs(r_bottom)) + 1.0);
            if (a[e] == 0.0) {  // the edge is a row: it passes or fails the rows whole
                if (std::isfinite(r_top) && std::isfinite(r_bottom) && r_top < -slack && r_bottom < -slack) empty_ = true;
                continue;
            }
            // Column of the bound at row j: ((-slack - c_e - b_e qy(j)) / a_e - qx0) / h.
            first_[e] = ((-slack - c[e] - b[e] * qy0) / a[e] - qx0) / h;
            step_[e] = -b[e] / a[e];
            if (std::isfinite(first_[e]) && std::isfinite(step_[e])) side_[e] = a[e] > 0.0 ? 1 : -1;
        }
    }

    // Narrows [i0, i1) to the columns of row j that can pass (empty: i1 <= i0).
    void narrow(int j, int& i0, int& i1) const {
        if (empty_) {
            i1 = i0;
            return;
        }
        double lo = i0, hi = i1 - 1;
        for (int e = 0; e < 3; ++e) {
            const double at = first_[e] + step_[e] * j;
            if (side_[e] > 0) lo = std::max(lo, std::floor(at) - 1.0);
            if (side_[e] < 0) hi = std::min(hi, std::ceil(at) + 1.0);
        }
        if (lo > hi) {
            i1 = i0;
            return;
        }
        i0 = static_cast<int>(lo), i1 = static_cast<int>(hi) + 1;
    }

  private:
    double first_[3] = {}, step_[3] = {};
    int side_[3] = {};     // +1: edge e bounds the columns below (a_e > 0), -1: above, 0: not at all
    bool empty_ = false;  // an edge along the rows that every row fails
};

// The sample box an element on the tri3 pathway can write within overlap o on a regular grid:
// o's box narrowed to the union of its rows' spans (empty when the triangle misses the tile's
// samples, as in most tiles of a triangle much larger than a tile).
template <ElementType T>
inline Overlap tri3Reach(const PreparedElement<T>& el, const Overlap& o, const TileSamples& samples, int S) {
    double a[3], b[3], c[3];
    barycentricCoefficients(el.qx, el.qy, a, b, c);
    const Tri3Spans spans(a, b, c, samples, S, o.y0, o.y1);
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
inline void coverTri3(const PreparedElement<T>& el, const Overlap& o, std::int32_t k, int S, bool simd,
                      TileScratch& s) {
    static_assert(ElementTraits<T>::kTriangle);
    // A degenerate triangle's coefficients are not finite: it covers no sample.
    double a[3], b[3], c[3];
    barycentricCoefficients(el.qx, el.qy, a, b, c);
    const double iw0 = 1.0 / el.clip.W[0], iw1 = 1.0 / el.clip.W[1], iw2 = 1.0 / el.clip.W[2];
    if (simd && s.samples.regular) {  // every sample valid: whole rows go to the SIMD kernel
        const Tri3Row row{{a[0], a[1], a[2]}, {b[0], b[1], b[2]}, {c[0], c[1], c[2]}, {iw0, iw1, iw2},
                          kBarycentricTolerance};
        const Tri3Spans spans(a, b, c, s.samples, S, o.y0, o.y1);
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
    for (int j = o.y0; j < o.y1; ++j) {
        for (int i = o.x0; i < o.x1; ++i) {
            const std::size_t t = s.index(i, j);
            if (!s.samples.valid[t]) continue;
            const double qx = s.samples.qx[t], qy = s.samples.qy[t];
            const double l0 = a[0] * qx + b[0] * qy + c[0];
            const double l1 = a[1] * qx + b[1] * qy + c[1];
            const double l2 = a[2] * qx + b[2] * qy + c[2];
            if (l0 < -kBarycentricTolerance || l1 < -kBarycentricTolerance || l2 < -kBarycentricTolerance)
                continue;
            // Hyperbolic interpolation: 1/W is affine in raster space.
            const double p0 = l0 * iw0, p1 = l1 * iw1, p2 = l2 * iw2;
            const double inv = p0 + p1 + p2;
            const double z = 1.0 / inv;
            if (!s.nearer(t, z)) continue;
            s.show(t, z, k, p1 * z, p2 * z);
        }
    }
}

}  // namespace dicraster::detail
