// What the geometry stage proves about an element before choosing how to draw it:
// admissibility (det J > 0 over the parent domain), whether it reaches the camera plane, whether
// its projection folds (self-occlusion), and the error of drawing it as linear triangles or as
// its corners' bilinear quad4. All bounds are Bernstein bounds (bernstein.hpp) of exact
// polynomials built from the nodes, so they hold for the whole parent domain, not for samples.
//
// Error bound of the tolerance pathways (RenderOptions::max_geometric_error_px). A pathway that
// replaces the element's map x(xi) by an approximation x~(xi) with the same parent coordinates
// shows, at the sensor point p = pi(x~(xi)), the material point xi, whose true image is
// pi(x(xi)). The shading is evaluated at xi with the element's own shape functions, so the whole
// error — silhouette, texture position, every interpolated attribute — is the image-plane
// distance |pi(x(xi)) - pi(x~(xi))|, in pixels. With e = x - x~ = (e_X, e_Y, e_W) and x_n~ the
// normalised image of x~(xi):
//     pi(x) - pi(x~) = K2 (e_XY - x_n~ e_W) / W(xi),
// so |pi(x) - pi(x~)| <= |K2| (|e_XY| + |x_n~| |e_W|) / W_min, where K2 is the 2 x 2 intrinsic
// matrix [fx skew; 0 fy] (|K2| its spectral norm), W_min > 0 the smallest Bernstein coefficient
// of W (a lower bound of the depth), and |x_n~| is bounded by the largest |x_n| of the projected
// Bernstein control points (x~ lies in their convex hull, and so does its projection).
//  * k-fold linear subdivision (triangles whose vertices are surface points; tri3 kernel): linear
//    interpolation on a triangle with smallest enclosing radius R errs by at most R^2 / 2 times
//    max |D^2 x(u, u)| over unit directions u (Waldron 1998; for a segment of length h this is
//    the familiar h^2 / 8 |x''|). D^2 x(u, u) = u1^2 x_xixi + 2 u1 u2 x_xieta + u2^2 x_etaeta, so
//    with A, B, C the largest norms of the Bernstein coefficients of x_xixi, x_xieta, x_etaeta
//    (separately for the XY and the W components), max |D^2 x(u, u)| <= M = (A + C) / 2 +
//    sqrt(((A - C) / 2)^2 + B^2), the largest eigenvalue of [A B; B C]. Quadrilaterals are cut
//    into k x k squares of side 2 / k, each into two right triangles: R^2 = 2 / k^2. Triangles into
//    k^2 triangles with legs 1 / k: R^2 = 1 / (2 k^2). Hence
//        bound(k) = |K2| R^2(k) / 2 (M_XY + |x_n|max M_W) / W_min,
//    and k is the smallest integer with bound(k) <= tolerance.
//  * Bilinear quad4 of a quad8/quad9's corners: both bases reproduce bilinear functions, so
//    x - x~ = sum_m N_m(xi) delta_m over the midside (and centre) nodes, delta_m the node's offset
//    from the bilinear interpolant of the corners there; |N_m| <= 1 on the domain, so
//    |e| <= sum_m |delta_m|, and x~ lies in the convex hull of the corners.
#pragma once

#include "bernstein.hpp"

#include <dicraster/inverse_map.hpp>
#include <dicraster/math.hpp>

#include <array>
#include <cmath>

namespace dicraster::detail {

// Parent coordinates of each node, in VTK order (element.hpp).
template <ElementType T>
constexpr auto nodeParentCoordinates() {
    if constexpr (T == ElementType::Tri3) {
        return std::array<std::array<double, 2>, 3>{{{0, 0}, {1, 0}, {0, 1}}};
    } else if constexpr (T == ElementType::Tri6) {
        return std::array<std::array<double, 2>, 6>{{{0, 0}, {1, 0}, {0, 1}, {0.5, 0}, {0.5, 0.5}, {0, 0.5}}};
    } else if constexpr (T == ElementType::Quad4) {
        return std::array<std::array<double, 2>, 4>{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
    } else if constexpr (T == ElementType::Quad8) {
        return std::array<std::array<double, 2>, 8>{
            {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {0, -1}, {1, 0}, {0, 1}, {-1, 0}}};
    } else {
        return std::array<std::array<double, 2>, 9>{
            {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {0, -1}, {1, 0}, {0, 1}, {-1, 0}, {0, 0}}};
    }
}

// Affine map from a sub-cell's own parent coordinates (s, t) to the element's:
// xi = m[0] + m[1] s + m[2] t, eta = m[3] + m[4] s + m[5] t. Quadrilateral cells are axis-aligned
// rectangles (the restriction of a quad4/8/9 map to one is again such a map); triangle cells are
// positively oriented sub-triangles.
struct CellMap {
    double m[6] = {0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
    void apply(double s, double t, double& xi, double& eta) const {
        xi = m[0] + m[1] * s + m[2] * t;
        eta = m[3] + m[4] * s + m[5] * t;
    }
};

// The sub-cell's nodes: the element's map evaluated at the cell's node positions.
template <ElementType T>
ClipNodes<T> restrictNodes(const ClipNodes<T>& el, const CellMap& map) {
    constexpr int n = ElementTraits<T>::kNodes;
    constexpr auto parent = nodeParentCoordinates<T>();
    ClipNodes<T> sub;
    for (int k = 0; k < n; ++k) {
        double xi, eta, N[n];
        map.apply(parent[k][0], parent[k][1], xi, eta);
        ElementTraits<T>::shape(xi, eta, N);
        double X = 0, Y = 0, W = 0;
        for (int i = 0; i < n; ++i) X += N[i] * el.X[i], Y += N[i] * el.Y[i], W += N[i] * el.W[i];
        sub.X[k] = X, sub.Y[k] = Y, sub.W[k] = W;
    }
    return sub;
}

// The four children of a cell (quadrants; for triangles the corner triangles and the middle one,
// all positively oriented).
template <ElementType T>
std::array<CellMap, 4> splitCell(const CellMap& c) {
    std::array<CellMap, 4> out;
    if constexpr (ElementTraits<T>::kTriangle) {
        // Child vertices in the cell's own coordinates (s, t): origin, s-edge vector, t-edge vector.
        const double v[4][6] = {{0, 0, 0.5, 0, 0, 0.5},
                                {0.5, 0, 0.5, 0, 0, 0.5},
                                {0, 0.5, 0.5, 0, 0, 0.5},
                                {0.5, 0.5, -0.5, 0, 0, -0.5}};
        for (int k = 0; k < 4; ++k) {
            const double s0 = v[k][0], t0 = v[k][1];
            const double as = v[k][2], at = v[k][3], bs = v[k][4], bt = v[k][5];
            double x0, y0;
            c.apply(s0, t0, x0, y0);
            CellMap& m = out[k];
            m.m[0] = x0, m.m[3] = y0;
            m.m[1] = c.m[1] * as + c.m[2] * at, m.m[4] = c.m[4] * as + c.m[5] * at;
            m.m[2] = c.m[1] * bs + c.m[2] * bt, m.m[5] = c.m[4] * bs + c.m[5] * bt;
        }
    } else {
        for (int k = 0; k < 4; ++k) {
            const double ds = (k & 1) ? 0.5 : -0.5, dt = (k & 2) ? 0.5 : -0.5;
            CellMap& m = out[k];
            m.m[0] = c.m[0] + c.m[1] * ds, m.m[1] = 0.5 * c.m[1], m.m[2] = 0.0;
            m.m[3] = c.m[3] + c.m[5] * dt, m.m[4] = 0.0, m.m[5] = 0.5 * c.m[5];
        }
    }
    return out;
}

template <ElementType T>
bern::Poly3 geometryPoly(const ClipNodes<T>& c) {
    return {bern::fromNodes<T>(c.X), bern::fromNodes<T>(c.Y), bern::fromNodes<T>(c.W)};
}
inline bern::Poly3 normalPoly(const bern::Poly3& x) { return bern::cross(bern::derivXi(x), bern::derivEta(x)); }

// Admissibility: D = n_c . (x_xi x x_eta). Returns +1 when D >= 0 everywhere (a bound), -1 when
// D < 0 at a corner or the centre of some cell (a value), 0 when max_depth halvings leave it
// undecided (the element is then at its limit to rounding, and is treated as admissible).
template <ElementType T>
int jacobianSign(const ClipNodes<T>& el, const CellMap& cell, const Vec3& nc, int depth, int max_depth) {
    const bern::Poly3 x = geometryPoly<T>(restrictNodes<T>(el, cell));
    const bern::Poly D = bern::dot(nc.x(), nc.y(), nc.z(), normalPoly(x));
    if (D.min() >= 0.0) return 1;
    constexpr double ct = ElementTraits<T>::kCentroid[0], ce = ElementTraits<T>::kCentroid[1];
    if (D.cornerMin() < 0.0 || bern::evaluate(D, ct, ce) < 0.0) return -1;
    if (depth >= max_depth) return 0;
    int result = 1;
    for (const CellMap& child : splitCell<T>(cell)) {
        const int s = jacobianSign<T>(el, child, nc, depth + 1, max_depth);
        if (s < 0) return -1;
        result = std::min(result, s);
    }
    return result;
}

// Sign of x . (x_xi x x_eta), the projected Jacobian's sign (det d(x_n)/d(xi) = x . N / W^3):
// +1 or -1 when it has one sign over the cell (the projection is locally one-to-one and the
// image is bounded by the image of the boundary), 0 when it may change sign (a fold: the view
// ray is tangent to the surface somewhere; several sheets can cover one sensor point). A cheap
// bound first: x . N = x_c . N + (x - x_c) . N with |x - x_c| <= rho and |N| <= max |N_j|.
inline int foldSign(const bern::Poly3& x, const bern::Poly3& N, const Vec3& xc) {
    const bern::Poly Dc = bern::dot(xc.x(), xc.y(), xc.z(), N);
    double rho = 0.0;
    x.x.forEach([&](int i, int j, double v) {
        rho = std::max(rho, (Vec3(v, x.y.c[i][j], x.w.c[i][j]) - xc).norm());
    });
    const double slack = rho * bern::maxNorm(N);
    if (Dc.min() - slack > 0.0) return 1;
    if (Dc.max() + slack < 0.0) return -1;
    const bern::Poly P = bern::dot(x, N);
    if (P.min() > 0.0) return 1;
    if (P.max() < 0.0) return -1;
    return 0;
}

// The view frustum in camera space: q = K x_n inside [x0, x1] x [y0, y1] (ideal raster) is four
// linear inequalities L(X, Y, W) >= 0, and a cell whose Bernstein coefficients of one L are all
// negative has no point in it (with W > 0 or not).
struct Frustum {
    bool valid = false;
    double L[4][3] = {};  // coefficients of X, Y, W
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    Frustum() = default;
    Frustum(double fx, double fy, double cx, double cy, double skew, double bx0, double by0, double bx1, double by1)
        : valid(true), x0(bx0), y0(by0), x1(bx1), y1(by1) {
        const double l[4][3] = {{fx, skew, cx - x0}, {-fx, -skew, x1 - cx}, {0.0, fy, cy - y0}, {0.0, -fy, y1 - cy}};
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 3; ++j) L[i][j] = l[i][j];
    }
    bool outside(const bern::Poly3& x) const {
        if (!valid) return false;
        for (const auto& l : L)
            if (bern::dot(l[0], l[1], l[2], x).max() < 0.0) return true;
        return false;
    }
};

// Largest |x_n| over the projected Bernstein control points (all W > 0).
inline double maxNormalisedRadius(const bern::Poly3& x) {
    double r = 0.0;
    x.x.forEach([&](int i, int j, double X) {
        const double W = x.w.c[i][j];
        r = std::max(r, std::hypot(X / W, x.y.c[i][j] / W));
    });
    return r;
}

// Spectral norm of [fx skew; 0 fy].
inline double intrinsicNorm(double fx, double fy, double skew) {
    const double a = fx * fx + skew * skew + fy * fy, d = std::fabs(fx * fy);
    return std::sqrt(0.5 * (a + std::sqrt(std::max(0.0, a * a - 4.0 * d * d))));
}

// bound(k) = coefficient / k^2 for the k-fold linear subdivision (see the top of this file).
template <ElementType T>
double linearErrorCoefficient(const bern::Poly3& x, double K2, double rn, double wmin) {
    const bern::Poly3 xi = bern::derivXi(x);
    const bern::Poly3 d2[3] = {bern::derivXi(xi), bern::derivEta(xi), bern::derivEta(bern::derivEta(x))};
    double xy[3] = {0, 0, 0}, w[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
        d2[k].x.forEach([&](int i, int j, double X) {
            xy[k] = std::max(xy[k], std::hypot(X, d2[k].y.c[i][j]));
            w[k] = std::max(w[k], std::fabs(d2[k].w.c[i][j]));
        });
    auto eig = [](double A, double B, double C) { return 0.5 * (A + C) + std::hypot(0.5 * (A - C), B); };
    const double M = eig(xy[0], xy[1], xy[2]) + rn * eig(w[0], w[1], w[2]);
    const double R2k2 = ElementTraits<T>::kTriangle ? 0.5 : 2.0;  // R^2 k^2
    return K2 * 0.5 * R2k2 * M / wmin;
}

// Bound of the bilinear quad4 of a quad8/quad9's corners.
template <ElementType T>
double bilinearErrorBound(const ClipNodes<T>& c, double K2, double wmin) {
    static_assert(T == ElementType::Quad8 || T == ElementType::Quad9);
    double exy = 0.0, ew = 0.0, rc = 0.0;
    auto offset = [&](int m, double X, double Y, double W) {
        exy += std::hypot(c.X[m] - X, c.Y[m] - Y);
        ew += std::fabs(c.W[m] - W);
    };
    for (int e = 0; e < 4; ++e) {
        const int a = e, b = (e + 1) % 4;
        offset(4 + e, 0.5 * (c.X[a] + c.X[b]), 0.5 * (c.Y[a] + c.Y[b]), 0.5 * (c.W[a] + c.W[b]));
        rc = std::max(rc, std::hypot(c.X[e] / c.W[e], c.Y[e] / c.W[e]));
    }
    if constexpr (T == ElementType::Quad9)
        offset(8, 0.25 * (c.X[0] + c.X[1] + c.X[2] + c.X[3]), 0.25 * (c.Y[0] + c.Y[1] + c.Y[2] + c.Y[3]),
               0.25 * (c.W[0] + c.W[1] + c.W[2] + c.W[3]));
    return K2 * (exy + rc * ew) / wmin;
}

}  // namespace dicraster::detail
