// Coverage of the pathways that draw an element in pieces (geometry.hpp's Pathway): the k-fold
// linear subdivision (tolerance), the sub-cells of an element that reaches the camera plane or
// whose projection folds, and the flat triangle that reaches behind the camera. Every piece
// writes the element's own overlap index and parent coordinate, so shading and truth see the
// element, and the depth buffer picks the nearest piece.
#pragma once

#include "newton_projected_residual.hpp"
#include "tri3_edge_function.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace dicraster::detail {

// The sub-sample index box of an overlap that can hold points of an ideal-raster box: from the
// grid's formula when the samples are the regular grid, else from the rows' and columns' extents.
class SampleRanges {
public:
    SampleRanges(const SampleBox& o, int S, const TileSamples& samples, const TileScratch& s) : o_(o), S_(S), gx0_(samples.gx0), gy0_(samples.gy0), regular_(samples.regular) {
        if (regular_ || o.empty()) return;
        const double inf = std::numeric_limits<double>::infinity();
        col_lo_.assign(o.x1 - o.x0, inf), col_hi_.assign(o.x1 - o.x0, -inf);
        row_lo_.assign(o.y1 - o.y0, inf), row_hi_.assign(o.y1 - o.y0, -inf);
        for (int j = o.y0; j < o.y1; ++j)
            for (int i = o.x0; i < o.x1; ++i) {
                const std::size_t t = s.index(i, j);
                if (!samples.valid[t]) continue;
                const double x = samples.qx[t], y = samples.qy[t];
                col_lo_[i - o.x0] = std::min(col_lo_[i - o.x0], x), col_hi_[i - o.x0] = std::max(col_hi_[i - o.x0], x);
                row_lo_[j - o.y0] = std::min(row_lo_[j - o.y0], y), row_hi_[j - o.y0] = std::max(row_hi_[j - o.y0], y);
            }
    }
    SampleBox of(double x0, double y0, double x1, double y1) const {
        constexpr double m = 1e-8;  // binning's margin
        if (regular_) {
            // Sub-sample g sits at (g + 1/2) / S - 1/2.
            auto lo = [&](double v, int g0, int b0) {
                const double g = std::ceil((v - m + 0.5) * S_ - 0.5) - g0;
                return static_cast<int>(std::clamp(g, static_cast<double>(b0), 1e9));
            };
            auto hi = [&](double v, int g0, int b1) {
                const double g = std::floor((v + m + 0.5) * S_ - 0.5) - g0 + 1;
                return static_cast<int>(std::clamp(g, -1e9, static_cast<double>(b1)));
            };
            return {lo(x0, gx0_, o_.x0), lo(y0, gy0_, o_.y0), hi(x1, gx0_, o_.x1), hi(y1, gy0_, o_.y1)};
        }
        SampleBox r{o_.x1, o_.y1, o_.x0, o_.y0};
        for (int i = o_.x0; i < o_.x1; ++i)
            if (col_hi_[i - o_.x0] >= x0 - m && col_lo_[i - o_.x0] <= x1 + m) r.x0 = std::min(r.x0, i), r.x1 = std::max(r.x1, i + 1);
        for (int j = o_.y0; j < o_.y1; ++j)
            if (row_hi_[j - o_.y0] >= y0 - m && row_lo_[j - o_.y0] <= y1 + m) r.y0 = std::min(r.y0, j), r.y1 = std::max(r.y1, j + 1);
        return r;
    }

private:
    SampleBox o_;
    int S_, gx0_, gy0_;
    bool regular_;
    std::vector<double> col_lo_, col_hi_, row_lo_, row_hi_;
};

// One triangle of a linear subdivision: edge functions (eq. 22), perspective-correct
// barycentrics (eq. 23), and the parent coordinate interpolated with them.
// (xa, ya), ... are the vertices' parent coordinates.
inline void coverLinearTriangle(const LinearVertex& A, const LinearVertex& B, const LinearVertex& C, double xa,
                                double ya, double xb, double yb, double xc, double yc, const SampleRanges& ranges,
                                std::int32_t k, double domain_tolerance, TileScratch& s) {
    const SampleBox r = ranges.of(std::min({A.qx, B.qx, C.qx}), std::min({A.qy, B.qy, C.qy}),
                                  std::max({A.qx, B.qx, C.qx}), std::max({A.qy, B.qy, C.qy}));
    if (r.empty()) return;
    const double x[3] = {A.qx, B.qx, C.qx}, y[3] = {A.qy, B.qy, C.qy};
    double a[3], b[3], c[3], lo[3];
    if (!barycentricCoefficients(x, y, a, b, c)) return;  // zero projected area
    barycentricBounds(a, b, domain_tolerance, lo);  // the fill rule, shared edges inside the element too
    s.forEachSample(r.x0, r.y0, r.x1, r.y1, [&](std::size_t t, double qx, double qy) {
        const double l0 = a[0] * qx + b[0] * qy + c[0];
        const double l1 = a[1] * qx + b[1] * qy + c[1];
        const double l2 = a[2] * qx + b[2] * qy + c[2];
        if (!(l0 >= lo[0]) || !(l1 >= lo[1]) || !(l2 >= lo[2])) return;
        const double p0 = l0 * A.inv_w, p1 = l1 * B.inv_w, p2 = l2 * C.inv_w;
        const double z = 1.0 / (p0 + p1 + p2);
        if (s.nearer(t, z)) s.show(t, z, k, (p0 * xa + p1 * xb + p2 * xc) * z, (p0 * ya + p1 * yb + p2 * yc) * z);
    });
}

template <ElementType T>
void coverLinear(const PreparedElement<T>& el, const std::vector<LinearVertex>& vertices, const Overlap& ov,
                 std::int32_t k, int S, double domain_tolerance, TileScratch& s) {
    const SampleRanges ranges(SampleBox{ov.x0, ov.y0, ov.x1, ov.y1}, S, s.samples, s);
    const LinearVertex* v = vertices.data() + el.sub_begin;
    const int n = el.sub_k;
    const double h = 1.0 / n;
    if constexpr (ElementTraits<T>::kTriangle) {
        auto id = [n](int i, int j) { return j * (n + 1) - j * (j - 1) / 2 + i; };
        for (int j = 0; j < n; ++j)
            for (int i = 0; i + j < n; ++i) {
                const double x0 = i * h, x1 = (i + 1) * h, y0 = j * h, y1 = (j + 1) * h;
                coverLinearTriangle(v[id(i, j)], v[id(i + 1, j)], v[id(i, j + 1)], x0, y0, x1, y0, x0, y1, ranges, k, domain_tolerance, s);
                if (i + j + 1 < n)
                    coverLinearTriangle(v[id(i + 1, j)], v[id(i + 1, j + 1)], v[id(i, j + 1)], x1, y0, x1, y1, x0, y1,
                                        ranges, k, domain_tolerance, s);
            }
    } else {
        auto id = [n](int i, int j) { return j * (n + 1) + i; };
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double x0 = -1.0 + 2.0 * i * h, x1 = -1.0 + 2.0 * (i + 1) * h;
                const double y0 = -1.0 + 2.0 * j * h, y1 = -1.0 + 2.0 * (j + 1) * h;
                coverLinearTriangle(v[id(i, j)], v[id(i + 1, j)], v[id(i + 1, j + 1)], x0, y0, x1, y0, x1, y1, ranges, k, domain_tolerance, s);
                coverLinearTriangle(v[id(i, j)], v[id(i + 1, j + 1)], v[id(i, j + 1)], x0, y0, x1, y1, x0, y1, ranges, k, domain_tolerance, s);
            }
    }
}

// Pathway::Cells: each sub-cell over the part of the overlap its box reaches.
template <ElementType T>
void coverCells(const PreparedElement<T>& el, const PreparedCells<T>& cells, const Overlap& ov, std::int32_t k,
                int S, const NewtonSettings& settings, const FillRule& rule, bool simd, TileScratch& s) {
    const SampleRanges ranges(SampleBox{ov.x0, ov.y0, ov.x1, ov.y1}, S, s.samples, s);
    for (std::int32_t c = 0; c < el.sub_count; ++c) {
        const PreparedCell<T>& cell = cells[static_cast<std::size_t>(el.sub_begin + c)];
        const Box2& b = cell.el.box;
        const SampleBox r = ranges.of(b.x0, b.y0, b.x1, b.y1);
        if (r.empty()) continue;
        coverNewtonWith<T, T>(cell.el, cell.el.clip, r, k, settings, rule, simd, s, &cell.map, cell.folded,
                              cell.cull);
    }
}

// Pathway::Homogeneous: a flat triangle reaching behind the camera, tested per sample by the
// ray x_n = (x_n, y_n, 1) t against the triangle in camera space (no projected vertices): the
// barycentrics are e_i / sum e with e_i = d . (v_j x v_k), the hit at t = v_0 . (v_1 x v_2) / sum e,
// and only hits with t > 0 (in front of the camera) count.
template <ElementType T>
void coverHomogeneous(const PreparedElement<T>& el, const Overlap& o, std::int32_t k, TileScratch& s) {
    static_assert(ElementTraits<T>::kTriangle);
    const Vec3 v0(el.clip.X[0], el.clip.Y[0], el.clip.W[0]), v1(el.clip.X[1], el.clip.Y[1], el.clip.W[1]),
        v2(el.clip.X[2], el.clip.Y[2], el.clip.W[2]);
    const Vec3 c0 = v1.cross(v2), c1 = v2.cross(v0), c2 = v0.cross(v1);
    const double volume = v0.dot(c0);
    if (!(std::fabs(volume) > 0.0)) return;  // the plane holds the optical centre: edge-on
    s.samples.ensureNormalised();
    s.forEachSample(o.x0, o.y0, o.x1, o.y1, [&](std::size_t t, double, double) {
        const Vec3 d(s.samples.xn[t], s.samples.yn[t], 1.0);  // the ray, not the raster position
        const double e0 = d.dot(c0), e1 = d.dot(c1), e2 = d.dot(c2);
        const double sum = e0 + e1 + e2;
        if (!(std::fabs(sum) > 0.0)) return;
        const double inv = 1.0 / sum;
        const double l0 = e0 * inv, l1 = e1 * inv, l2 = e2 * inv;
        if (l0 < -kBarycentricTolerance || l1 < -kBarycentricTolerance || l2 < -kBarycentricTolerance) return;
        const double z = volume * inv;
        if (z > 0.0 && s.nearer(t, z)) s.show(t, z, k, l1, l2);
    });
}

}  // namespace dicraster::detail
