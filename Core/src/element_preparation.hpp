// Preparation of one element or sub-cell for the raster loop (sec. 2.4, 3.2): projection, adaptive
// hull, affine Newton seed, and the recursive sub-cells of elements that reach the camera plane or
// whose projection folds. Shared by prepareScene (geometry.cpp) and ElementInverse
// (element_inverse.cpp).
#pragma once

#include "geometry.hpp"

#include "binning.hpp"
#include "kernels/newton_projected_residual.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace dicraster::detail {


struct Projector {
    double fx, fy, cx, cy, skew;
    void operator()(double X, double Y, double W, double& qx, double& qy) const {
        const double xn = X / W, yn = Y / W;
        qx = fx * xn + skew * yn + cx;
        qy = fy * yn + cy;
    }
};

inline double cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

constexpr double kHuge = 1e300;

// Line through (x0, y0) -> (x1, y1), positive on the side where orientation * cross > 0, scaled to
// signed distance. Returns false for a zero-length segment.
inline bool makeLine(double x0, double y0, double x1, double y1, double orientation, Line2& line) {
    const double dx = x1 - x0, dy = y1 - y0;
    const double len = std::hypot(dx, dy);
    if (!(len > 0.0)) return false;
    // cross(d, p - p0) = dx (py - y0) - dy (px - x0)
    const double s = orientation / len;
    line.a = -dy * s;
    line.b = dx * s;
    line.c = (dy * x0 - dx * y0) * s;
    return true;
}

template <ElementType T>
using Traits = ElementTraits<T>;

// Ideal-raster Jacobian determinant d(q)/d(xi) at a parent point (pixels^2 per parent unit^2).
template <ElementType T>
double rasterJacobian(const PreparedElement<T>& el, const Projector& proj, double xi, double eta) {
    double J[2][2];
    if (!projectedJacobian(el.clip, xi, eta, J)) return 0.0;
    return proj.fx * proj.fy * (J[0][0] * J[1][1] - J[0][1] * J[1][0]);
}

// Sec. 2.4: walk the boundary inserting each corner and its edge's support point — the projected
// midside node for an inward bulge, the projected Bezier control point for an outward one. The
// projection of a quadratic edge is a rational quadratic Bezier curve whose control points are
// the projections of the 3D control points with weights W; with all weights positive it lies in
// their convex hull, which is why the 3D control point (not the 2D one) is projected.
template <ElementType T>
bool buildHull(PreparedElement<T>& el, const Projector& proj, double centre_x, double centre_y,
               double orientation) {
    constexpr int corners = Traits<T>::kCorners;
    Hull& h = el.hull;
    h.count = 0;
    for (int e = 0; e < corners; ++e) {
        const int a = e, b = (e + 1) % corners;
        h.x[h.count] = el.qx[a];
        h.y[h.count] = el.qy[a];
        ++h.count;
        if constexpr (Traits<T>::kQuadratic) {
            const int m = corners + e;
            const double side = orientation * cross(el.qx[b] - el.qx[a], el.qy[b] - el.qy[a],
                                                    el.qx[m] - el.qx[a], el.qy[m] - el.qy[a]);
            if (side > 0.0) {  // inward bulge: the midside node bounds the curve
                h.x[h.count] = el.qx[m];
                h.y[h.count] = el.qy[m];
            } else {
                const double X = 2.0 * el.clip.X[m] - 0.5 * (el.clip.X[a] + el.clip.X[b]);
                const double Y = 2.0 * el.clip.Y[m] - 0.5 * (el.clip.Y[a] + el.clip.Y[b]);
                const double W = 2.0 * el.clip.W[m] - 0.5 * (el.clip.W[a] + el.clip.W[b]);
                if (!(W > 0.0)) return false;  // the curved edge reaches the camera plane
                proj(X, Y, W, h.x[h.count], h.y[h.count]);
            }
            ++h.count;
        }
    }
    el.box = {h.x[0], h.y[0], h.x[0], h.y[0]};
    for (int j = 1; j < h.count; ++j) {
        el.box.x0 = std::min(el.box.x0, h.x[j]);
        el.box.x1 = std::max(el.box.x1, h.x[j]);
        el.box.y0 = std::min(el.box.y0, h.y[j]);
        el.box.y1 = std::max(el.box.y1, h.y[j]);
    }
    // The fan covers the hull only if the hull is star-shaped about the centre: every fan
    // triangle must have the element's orientation. Otherwise fall back to the box alone.
    h.use_fan = true;
    for (int j = 0; j < h.count && h.use_fan; ++j) {
        const int k = (j + 1) % h.count;
        const double area = orientation * cross(h.x[j] - centre_x, h.y[j] - centre_y,
                                                h.x[k] - centre_x, h.y[k] - centre_y);
        h.use_fan = area > 0.0 && makeLine(centre_x, centre_y, h.x[j], h.y[j], orientation, h.radial[j]) &&
                    makeLine(h.x[j], h.y[j], h.x[k], h.y[k], orientation, h.outer[j]);
    }
    h.convex = h.use_fan;
    for (int j = 0; j < h.count && h.convex; ++j) {
        const int k = (j + 1) % h.count, l = (j + 2) % h.count;
        h.convex = orientation * cross(h.x[k] - h.x[j], h.y[k] - h.y[j], h.x[l] - h.x[k], h.y[l] - h.y[k]) >= 0.0;
    }
    return true;
}

// The affine map through the projected corners (triangles) or the bilinear map's linearisation
// at the centre (quadrilaterals), inverted. Returns false when it is singular.
template <ElementType T>
bool affineSeed(PreparedElement<T>& el, double centre_x, double centre_y) {
    double ax, ay, bx, by, ox, oy, o_xi, o_eta;
    if constexpr (Traits<T>::kTriangle) {
        ax = el.qx[1] - el.qx[0], ay = el.qy[1] - el.qy[0];  // d q / d xi
        bx = el.qx[2] - el.qx[0], by = el.qy[2] - el.qy[0];  // d q / d eta
        ox = el.qx[0], oy = el.qy[0], o_xi = 0.0, o_eta = 0.0;
    } else {
        ax = 0.25 * (el.qx[1] + el.qx[2] - el.qx[0] - el.qx[3]);
        ay = 0.25 * (el.qy[1] + el.qy[2] - el.qy[0] - el.qy[3]);
        bx = 0.25 * (el.qx[2] + el.qx[3] - el.qx[0] - el.qx[1]);
        by = 0.25 * (el.qy[2] + el.qy[3] - el.qy[0] - el.qy[1]);
        ox = centre_x, oy = centre_y, o_xi = 0.0, o_eta = 0.0;
    }
    const double det = ax * by - bx * ay;
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det)) return false;
    const double i00 = by / det, i01 = -bx / det, i10 = -ay / det, i11 = ax / det;
    el.seed[0] = i00, el.seed[1] = i01, el.seed[2] = o_xi - i00 * ox - i01 * oy;
    el.seed[3] = i10, el.seed[4] = i11, el.seed[5] = o_eta - i10 * ox - i11 * oy;
    return true;
}

// Sec. "model only what a scene needs": is the quadratic element its corners' linear element?
template <ElementType T>
bool linearGeometry(const PreparedElement<T>& el) {
    if constexpr (!Traits<T>::kQuadratic) {
        return false;
    } else {
        constexpr int corners = Traits<T>::kCorners;
        auto node = [&](int i) { return Vec3(el.clip.X[i], el.clip.Y[i], el.clip.W[i]); };
        double size = 0.0;
        for (int i = 0; i < corners; ++i) size = std::max(size, (node(i) - node((i + 1) % corners)).norm());
        const double tol = 1e-12 * std::max(size, node(0).norm());
        for (int e = 0; e < corners; ++e)
            if ((node(corners + e) - 0.5 * (node(e) + node((e + 1) % corners))).norm() > tol) return false;
        if constexpr (T == ElementType::Quad9)
            if ((node(8) - 0.25 * (node(0) + node(1) + node(2) + node(3))).norm() > tol) return false;
        return true;
    }
}

// Pathway::Parallelogram: do a quadrilateral's corners form a parallelogram in camera space, i.e.
// is the xi eta coefficient of its bilinear map, (X0 - X1 + X2 - X3) / 4, zero to 1e-12 of its
// size? Then X(xi, eta) is affine (kernels/parallelogram_homography.hpp).
template <ElementType T>
bool parallelogramCorners(const PreparedElement<T>& el) {
    if constexpr (Traits<T>::kTriangle) {
        return false;
    } else {
        auto node = [&](int i) { return Vec3(el.clip.X[i], el.clip.Y[i], el.clip.W[i]); };
        double size = 0.0;
        for (int i = 0; i < 4; ++i) size = std::max(size, (node(i) - node((i + 1) % 4)).norm());
        const double twist = (node(0) - node(1) + node(2) - node(3)).norm();
        return twist <= 4e-12 * std::max(size, node(0).norm());
    }
}

// Orientation, adaptive hull, affine seed (or the padded box of the ablation) of an element or a
// sub-cell whose depth is positive everywhere. False when the hull cannot be built.
template <ElementType T>
bool finishElement(PreparedElement<T>& el, const Projector& proj, const RenderOptions& options) {
    constexpr int n = Traits<T>::kNodes;
    for (int i = 0; i < n; ++i) proj(el.clip.X[i], el.clip.Y[i], el.clip.W[i], el.qx[i], el.qy[i]);
    if constexpr (T == ElementType::Tri3) {
        el.box = {std::min({el.qx[0], el.qx[1], el.qx[2]}), std::min({el.qy[0], el.qy[1], el.qy[2]}),
                  std::max({el.qx[0], el.qx[1], el.qx[2]}), std::max({el.qy[0], el.qy[1], el.qy[2]})};
        return true;
    } else {
        // Orientation of the projected boundary (corners and midside nodes in order).
        constexpr int corners = Traits<T>::kCorners;
        double area = 0.0;
        for (int e2 = 0; e2 < corners; ++e2) {
            const int a = e2, b = (e2 + 1) % corners;
            if constexpr (Traits<T>::kQuadratic) {
                const int m = corners + e2;
                area += cross(el.qx[a], el.qy[a], el.qx[m], el.qy[m]) + cross(el.qx[m], el.qy[m], el.qx[b], el.qy[b]);
            } else {
                area += cross(el.qx[a], el.qy[a], el.qx[b], el.qy[b]);
            }
        }
        const double orientation = area >= 0.0 ? 1.0 : -1.0;
        double N[n];
        Traits<T>::shape(Traits<T>::kCentroid[0], Traits<T>::kCentroid[1], N);
        double X = 0, Y = 0, W = 0;
        for (int i = 0; i < n; ++i) X += N[i] * el.clip.X[i], Y += N[i] * el.clip.Y[i], W += N[i] * el.clip.W[i];
        if (!(W > 0.0)) return false;
        double centre_x = 0, centre_y = 0;
        proj(X, Y, W, centre_x, centre_y);
        if (!buildHull(el, proj, centre_x, centre_y, orientation)) return false;
        if (!affineSeed(el, centre_x, centre_y)) {  // centroid seed: xi = const
            for (double& c : el.seed) c = 0.0;
            el.seed[2] = Traits<T>::kCentroid[0];
            el.seed[5] = Traits<T>::kCentroid[1];
        }
        if (!options.adaptive_hull) {
            // The paper's padded-BB baseline (sec. 5.4): nodal box grown by 15 % of its span.
            Box2 b{el.qx[0], el.qy[0], el.qx[0], el.qy[0]};
            for (int i = 1; i < n; ++i) {
                b.x0 = std::min(b.x0, el.qx[i]), b.x1 = std::max(b.x1, el.qx[i]);
                b.y0 = std::min(b.y0, el.qy[i]), b.y1 = std::max(b.y1, el.qy[i]);
            }
            const double px = 0.15 * (b.x1 - b.x0), py = 0.15 * (b.y1 - b.y0);
            el.box = {b.x0 - px, b.y0 - py, b.x1 + px, b.y1 + py};
            el.hull.use_fan = false;
        }
        return true;
    }
}

// Bounding box of the projected Bernstein control points (all W > 0): with positive weights the
// projected patch is a rational Bezier patch inside their convex hull, folds and all.
inline Box2 controlBox(const bern::Poly3& x, const Projector& proj) {
    Box2 b{kHuge, kHuge, -kHuge, -kHuge};
    x.x.forEach([&](int i, int j, double X) {
        double qx, qy;
        proj(X, x.y.c[i][j], x.w.c[i][j], qx, qy);
        b.x0 = std::min(b.x0, qx), b.x1 = std::max(b.x1, qx), b.y0 = std::min(b.y0, qy), b.y1 = std::max(b.y1, qy);
    });
    return b;
}

inline Box2 unite(const Box2& a, const Box2& b) {
    return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}
inline Box2 intersect(const Box2& a, const Box2& b) {
    return {std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
}

// Halvings: of cells that reach the camera plane, and of cells whose projection may fold.
constexpr int kPlaneDepth = 7;
constexpr int kFoldDepth = 3;

struct CellStats {
    int emitted = 0;
    bool unresolved = false;   // a cell at the camera plane could not be separated from it
    bool behind_only = true;   // every dropped cell was behind the camera (not merely off-sensor)
};

// Pathway::Cells: recursive halving of the parent domain until every cell is either invisible
// (behind the camera plane or outside the frustum: dropped), or in front with one projected
// orientation (its own hull and seed), or folded at kFoldDepth (control box, several seeds).
template <ElementType T>
void buildCells(const PreparedElement<T>& el, const CellMap& map, int depth, const Projector& proj,
                const Frustum& frustum, const RenderOptions& options, PreparedCells<T>& cells, Box2& box,
                CellStats& st) {
    const ClipNodes<T> sub = restrictNodes<T>(el.clip, map);
    const bern::Poly3 x = geometryPoly<T>(sub);
    if (!(x.w.max() > 0.0)) return;
    if (frustum.outside(x)) {
        st.behind_only = false;
        return;
    }
    const bool descend = depth < (x.w.min() > 0.0 ? kFoldDepth : kPlaneDepth);
    int fold = 0;
    if (x.w.min() > 0.0) {
        constexpr int n = Traits<T>::kNodes;
        double N[n];
        Traits<T>::shape(Traits<T>::kCentroid[0], Traits<T>::kCentroid[1], N);
        Vec3 xc = Vec3::Zero();
        for (int i = 0; i < n; ++i) xc += N[i] * Vec3(sub.X[i], sub.Y[i], sub.W[i]);
        fold = T == ElementType::Tri3 ? 1 : foldSign(x, normalPoly(x), xc);
    } else if (!descend) {
        st.unresolved = true;
        return;
    }
    if (fold == 0 && descend) {
        for (const CellMap& child : splitCell<T>(map))
            buildCells<T>(el, child, depth + 1, proj, frustum, options, cells, box, st);
        return;
    }
    // Back-face culling, cell by cell: x . N > 0 everywhere faces away from the camera (the
    // element test of sec. 3.2 culls only elements that face away at every node).
    if (fold > 0 && options.cull_back_faces) return;
    PreparedCell<T> cell;
    cell.el.clip = sub;
    cell.el.element = el.element;
    cell.map = map;
    if (!finishElement(cell.el, proj, options)) {
        st.unresolved = true;
        return;
    }
    const Box2 cb = controlBox(x, proj);
    cell.cull = options.cull_back_faces;
    if (fold == 0) {
        cell.folded = true;
        cell.el.hull.use_fan = false;
        cell.el.box = cb;
    } else {
        cell.el.box = intersect(cell.el.box, cb);
    }
    box = unite(box, cell.el.box);
    cells.push_back(cell);
    ++st.emitted;
}

}  // namespace dicraster::detail
