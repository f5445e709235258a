#include "geometry.hpp"

#include "binning.hpp"
#include "kernels/newton_projected_residual.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace dicraster::detail {
namespace {

struct Projector {
    double fx, fy, cx, cy, skew;
    void operator()(double X, double Y, double W, double& qx, double& qy) const {
        const double xn = X / W, yn = Y / W;
        qx = fx * xn + skew * yn + cx;
        qy = fy * yn + cy;
    }
};

double cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

constexpr double kHuge = 1e300;

// Line through (x0, y0) -> (x1, y1), positive on the side where orientation * cross > 0, scaled to
// signed distance. Returns false for a zero-length segment.
bool makeLine(double x0, double y0, double x1, double y1, double orientation, Line2& line) {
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
    constexpr int n = Traits<T>::kNodes;
    double N[n], dxi[n], deta[n];
    Traits<T>::shape(xi, eta, N);
    Traits<T>::shapeDerivatives(xi, eta, dxi, deta);
    double X = 0, Y = 0, W = 0, Xa = 0, Ya = 0, Wa = 0, Xb = 0, Yb = 0, Wb = 0;
    for (int i = 0; i < n; ++i) {
        X += N[i] * el.clip.X[i], Y += N[i] * el.clip.Y[i], W += N[i] * el.clip.W[i];
        Xa += dxi[i] * el.clip.X[i], Ya += dxi[i] * el.clip.Y[i], Wa += dxi[i] * el.clip.W[i];
        Xb += deta[i] * el.clip.X[i], Yb += deta[i] * el.clip.Y[i], Wb += deta[i] * el.clip.W[i];
    }
    if (!(W > 0.0)) return 0.0;
    // d(X/W) = (dX W - X dW) / W^2
    const double xa = (Xa * W - X * Wa) / (W * W), ya = (Ya * W - Y * Wa) / (W * W);
    const double xb = (Xb * W - X * Wb) / (W * W), yb = (Yb * W - Y * Wb) / (W * W);
    return proj.fx * proj.fy * (xa * yb - xb * ya);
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
Box2 controlBox(const bern::Poly3& x, const Projector& proj) {
    Box2 b{kHuge, kHuge, -kHuge, -kHuge};
    x.x.forEach([&](int i, int j, double X) {
        double qx, qy;
        proj(X, x.y.c[i][j], x.w.c[i][j], qx, qy);
        b.x0 = std::min(b.x0, qx), b.x1 = std::max(b.x1, qx), b.y0 = std::min(b.y0, qy), b.y1 = std::max(b.y1, qy);
    });
    return b;
}

Box2 unite(const Box2& a, const Box2& b) {
    return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}
Box2 intersect(const Box2& a, const Box2& b) {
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

// Pathway::Homogeneous: a flat triangle that reaches behind the camera. Its visible part is the
// triangle clipped by the four side planes of the frustum (Sutherland-Hodgman in camera space;
// the side planes together imply W >= 0), whose projected box bounds what it can cover.
template <ElementType T>
bool homogeneousBox(const PreparedElement<T>& el, const Frustum& frustum, const Projector& proj, Box2& box) {
    if (!frustum.valid) {
        box = {-kHuge, -kHuge, kHuge, kHuge};
        return true;
    }
    std::vector<Vec3> poly{Vec3(el.clip.X[0], el.clip.Y[0], el.clip.W[0]), Vec3(el.clip.X[1], el.clip.Y[1], el.clip.W[1]),
                           Vec3(el.clip.X[2], el.clip.Y[2], el.clip.W[2])};
    for (const auto& l : frustum.L) {
        std::vector<Vec3> next;
        for (std::size_t i = 0; i < poly.size(); ++i) {
            const Vec3& a = poly[i];
            const Vec3& b = poly[(i + 1) % poly.size()];
            const double la = l[0] * a.x() + l[1] * a.y() + l[2] * a.z();
            const double lb = l[0] * b.x() + l[1] * b.y() + l[2] * b.z();
            if (la >= 0.0) next.push_back(a);
            if ((la >= 0.0) != (lb >= 0.0)) next.push_back(a + (b - a) * (la / (la - lb)));
        }
        poly.swap(next);
        if (poly.empty()) return false;
    }
    box = {kHuge, kHuge, -kHuge, -kHuge};
    for (const Vec3& p : poly) {
        if (!(p.z() > 0.0)) continue;  // the apex: contributes the frustum's own edges only
        double qx, qy;
        proj(p.x(), p.y(), p.z(), qx, qy);
        box = unite(box, Box2{qx, qy, qx, qy});
    }
    // Clipped to the frustum: at most the sensor box (rounding at the planes aside).
    box = intersect(box, Box2{frustum.x0 - 1.0, frustum.y0 - 1.0, frustum.x1 + 1.0, frustum.y1 + 1.0});
    return box.x0 <= box.x1 && box.y0 <= box.y1;
}

// Pathway::Linear: the vertices of the k-fold subdivision (surface points).
template <ElementType T>
void buildLinear(const PreparedElement<T>& el, int k, const Projector& proj, std::vector<LinearVertex>& out) {
    constexpr int n = Traits<T>::kNodes;
    for (int j = 0; j <= k; ++j)
        for (int i = 0; i <= (Traits<T>::kTriangle ? k - j : k); ++i) {
            const double xi = Traits<T>::kTriangle ? static_cast<double>(i) / k : -1.0 + 2.0 * i / k;
            const double eta = Traits<T>::kTriangle ? static_cast<double>(j) / k : -1.0 + 2.0 * j / k;
            double N[n];
            Traits<T>::shape(xi, eta, N);
            double X = 0, Y = 0, W = 0;
            for (int q = 0; q < n; ++q) X += N[q] * el.clip.X[q], Y += N[q] * el.clip.Y[q], W += N[q] * el.clip.W[q];
            LinearVertex v{0, 0, 1.0 / W};
            proj(X, Y, W, v.qx, v.qy);
            out.push_back(v);
        }
}

constexpr int kMaxLinearLevel = 8;

template <ElementType T>
void prepareMesh(const Mesh& mesh, int mesh_index, int frame, const Camera& camera, const RenderOptions& options,
                 const Frustum& frustum, RenderReport& report, PreparedMesh& out) {
    constexpr int n = Traits<T>::kNodes;
    const auto& K = camera.intrinsics();
    const Projector proj{K.fx, K.fy, K.cx, K.cy, K.skew};
    const Mat3& R = camera.pose().R;
    const Vec3& t = camera.pose().t;
    const double K2 = intrinsicNorm(K.fx, K.fy, K.skew);
    const double tolerance = options.max_geometric_error_px;

    // Node-major stage: deform and transform every node once.
    const std::int64_t nodes = mesh.nodeCount();
    std::vector<double> cam(static_cast<std::size_t>(nodes) * 3);
    const double* disp = mesh.displacements.empty()
                             ? nullptr
                             : mesh.displacements[std::min<std::size_t>(frame, mesh.displacements.size() - 1)].data();
    for (std::int64_t i = 0; i < nodes; ++i) {
        Vec3 p(mesh.points[3 * i], mesh.points[3 * i + 1], mesh.points[3 * i + 2]);
        if (disp) p += Vec3(disp[3 * i], disp[3 * i + 1], disp[3 * i + 2]);
        const Vec3 c = R * p + t;
        cam[3 * i] = c.x(), cam[3 * i + 1] = c.y(), cam[3 * i + 2] = c.z();
    }

    // Shader attributes to gather.
    const double* attr_source = nullptr;
    if (const auto* nodal = std::get_if<NodalShader>(&mesh.shader)) {
        out.shader = ShaderKind::Nodal;
        out.stride = nodal->channels;
        attr_source = nodal->values.data();
    } else if (const auto* tex = std::get_if<TextureShader>(&mesh.shader)) {
        out.shader = ShaderKind::Texture;
        out.stride = 2;
        attr_source = tex->uv.data();
        out.sampler.emplace(*tex->texture, tex->kernel, tex->evaluation);
    } else {
        const auto& fn = std::get<AnalyticShader>(mesh.shader);
        out.analytic = &fn;
        if (fn.domain == AnalyticDomain::Texture) {
            out.shader = ShaderKind::AnalyticTexture;
            out.stride = 2;
            attr_source = fn.uv.data();
        } else {
            out.shader = ShaderKind::AnalyticParent;
            out.stride = 0;
        }
    }

    constexpr auto parent = nodeParentCoordinates<T>();
    auto& elements = out.elements.template emplace<PreparedElements<T>>();
    auto& cells = out.cells.template emplace<PreparedCells<T>>();
    const std::int64_t count = mesh.elementCount();
    elements.reserve(static_cast<std::size_t>(count));
    out.attributes.reserve(static_cast<std::size_t>(count) * n * out.stride);
    report.elements += count;
    auto inadmissible = [&](std::int64_t e, InadmissibleReason why) {
        ++report.inadmissible;
        report.inadmissible_elements.push_back({mesh_index, e, why});
    };

    for (std::int64_t e = 0; e < count; ++e) {
        const std::int64_t* conn = mesh.connectivity.data() + e * n;
        PreparedElement<T> el;
        el.element = e;
        bool all_front = true;
        for (int i = 0; i < n; ++i) {
            const double* c = cam.data() + 3 * conn[i];
            el.clip.X[i] = c[0], el.clip.Y[i] = c[1], el.clip.W[i] = c[2];
            all_front &= c[2] > 0.0;
        }
        // Sec. 3.2 stage 1: behind the camera where the depth's Bernstein bound says so. An
        // element with some of its depth range in front is kept and clipped below.
        // An element that is exactly its corners' linear one is analysed in that (lower) degree:
        // the same polynomial, far cheaper bounds; a flat triangle needs no fold or det J bound.
        const bool linear = T == ElementType::Tri3 || linearGeometry(el);
        bern::Poly3 x;
        if constexpr (Traits<T>::kQuadratic && !Traits<T>::kTriangle) {
            if (linear) {
                ClipNodes<ElementType::Quad4> corners;
                for (int i = 0; i < 4; ++i)
                    corners.X[i] = el.clip.X[i], corners.Y[i] = el.clip.Y[i], corners.W[i] = el.clip.W[i];
                x = geometryPoly<ElementType::Quad4>(corners);
            } else {
                x = geometryPoly<T>(el.clip);
            }
        } else if constexpr (Traits<T>::kTriangle) {
            if (linear) {
                ClipNodes<ElementType::Tri3> corners;
                for (int i = 0; i < 3; ++i)
                    corners.X[i] = el.clip.X[i], corners.Y[i] = el.clip.Y[i], corners.W[i] = el.clip.W[i];
                x = geometryPoly<ElementType::Tri3>(corners);
            } else {
                x = geometryPoly<T>(el.clip);
            }
        } else {
            x = geometryPoly<T>(el.clip);
        }
        const double wmin = x.w.min();
        if (!(x.w.max() > 0.0)) {
            ++report.behind_camera;
            continue;
        }

        // Stage 2, back faces: cull only if the surface normal faces away at every node.
        if (options.cull_back_faces) {
            bool any_front = false;
            for (int k = 0; k < n && !any_front; ++k) {
                double dxi[n], deta[n];
                Traits<T>::shapeDerivatives(parent[k][0], parent[k][1], dxi, deta);
                Vec3 a = Vec3::Zero(), b = Vec3::Zero();
                for (int i = 0; i < n; ++i) {
                    const Vec3 c(el.clip.X[i], el.clip.Y[i], el.clip.W[i]);
                    a += dxi[i] * c;
                    b += deta[i] * c;
                }
                any_front = a.cross(b).dot(Vec3(el.clip.X[k], el.clip.Y[k], el.clip.W[k])) < 0.0;
            }
            if (!any_front) {
                ++report.back_facing;
                continue;
            }
        }

        // Admissibility: det J = n_c . (x_xi x x_eta) >= 0 over the parent domain.
        bern::Poly3 normal;
        if (T != ElementType::Tri3 && !(linear && Traits<T>::kTriangle)) {
            double dxi[n], deta[n];
            Traits<T>::shapeDerivatives(Traits<T>::kCentroid[0], Traits<T>::kCentroid[1], dxi, deta);
            Vec3 a = Vec3::Zero(), b = Vec3::Zero();
            for (int i = 0; i < n; ++i) {
                const Vec3 c(el.clip.X[i], el.clip.Y[i], el.clip.W[i]);
                a += dxi[i] * c, b += deta[i] * c;
            }
            const Vec3 nc = a.cross(b);
            normal = normalPoly(x);
            const double len = nc.norm();
            if (len > 0.0 && std::isfinite(len)) {
                const Vec3 u = nc / len;
                const bern::Poly D = bern::dot(u.x(), u.y(), u.z(), normal);
                if (D.min() < 0.0 && jacobianSign<T>(el.clip, CellMap{}, u, 0, 6) < 0) {
                    inadmissible(e, InadmissibleReason::NonPositiveJacobian);
                    continue;
                }
            }
        }

        if (!(wmin > 0.0) || !all_front) {
            // Reaches the camera plane: only the part in front is drawn.
            if (linear && Traits<T>::kTriangle) {
                if (!homogeneousBox(el, frustum, proj, el.box)) {
                    el.box = {kHuge, kHuge, kHuge, kHuge};  // off the sensor: binning counts it
                }
                el.path = Pathway::Homogeneous;
            } else {
                el.path = Pathway::Cells;
                el.sub_begin = static_cast<std::int64_t>(cells.size());
                CellStats st;
                Box2 box{kHuge, kHuge, -kHuge, -kHuge};
                buildCells<T>(el, CellMap{}, 0, proj, frustum, options, cells, box, st);
                el.sub_count = st.emitted;
                if (st.unresolved) inadmissible(e, InadmissibleReason::CameraPlane);
                if (st.emitted == 0 && st.behind_only) {
                    if (!st.unresolved) ++report.behind_camera;
                    continue;
                }
                el.box = st.emitted ? box : Box2{kHuge, kHuge, kHuge, kHuge};
            }
            ++report.subdivided_elements;
        } else {
            for (int i = 0; i < n; ++i) proj(el.clip.X[i], el.clip.Y[i], el.clip.W[i], el.qx[i], el.qy[i]);
            // Degenerate: the projected Jacobian vanishes at the centroid and every corner.
            double det_max = std::fabs(rasterJacobian(el, proj, Traits<T>::kCentroid[0], Traits<T>::kCentroid[1]));
            for (int k = 0; k < Traits<T>::kCorners; ++k)
                det_max = std::max(det_max, std::fabs(rasterJacobian(el, proj, parent[k][0], parent[k][1])));
            if (!(det_max > options.det_tolerance)) {
                ++report.degenerate;
                continue;
            }
            int fold = 1;
            if constexpr (T != ElementType::Tri3) {
                if (!(linear && Traits<T>::kTriangle)) {  // a flat triangle cannot fold; a bilinear quad can
                    double N[n];
                    Traits<T>::shape(Traits<T>::kCentroid[0], Traits<T>::kCentroid[1], N);
                    Vec3 xc = Vec3::Zero();
                    for (int i = 0; i < n; ++i) xc += N[i] * Vec3(el.clip.X[i], el.clip.Y[i], el.clip.W[i]);
                    fold = foldSign(x, normal, xc);
                }
            }
            if (fold == 0) {
                // The projection may fold (self-occlusion): cells, the nearest sheet wins.
                el.path = Pathway::Cells;
                el.sub_begin = static_cast<std::int64_t>(cells.size());
                CellStats st;
                Box2 box{kHuge, kHuge, -kHuge, -kHuge};
                buildCells<T>(el, CellMap{}, 0, proj, frustum, options, cells, box, st);
                el.sub_count = st.emitted;
                el.box = st.emitted ? box : Box2{kHuge, kHuge, kHuge, kHuge};
                ++report.subdivided_elements;
            } else {
                if (!finishElement(el, proj, options)) {  // cannot happen with W > 0 everywhere
                    ++report.behind_camera;
                    continue;
                }
                if (T != ElementType::Tri3 && linear) {
                    el.path = Traits<T>::kTriangle ? Pathway::Tri3 : Pathway::Quad4;
                } else if (T == ElementType::Tri3) {
                    el.path = Pathway::Tri3;
                } else if (tolerance > 0.0) {
                    // The cheapest pathway whose proven bound is within the tolerance.
                    const double coef = linearErrorCoefficient<T>(x, K2, maxNormalisedRadius(x), wmin);
                    const int k = std::max(1, static_cast<int>(std::ceil(std::sqrt(coef / tolerance))));
                    const double samples = (el.box.x1 - el.box.x0) * (el.box.y1 - el.box.y0) *
                                           options.subsampling * options.subsampling;
                    const int triangles = (Traits<T>::kTriangle ? 1 : 2) * k * k;
                    if (std::isfinite(coef) && k <= kMaxLinearLevel && (triangles <= 2 || triangles <= samples)) {
                        if (Traits<T>::kTriangle && k == 1) {
                            el.path = Pathway::Tri3;
                        } else {
                            el.path = Pathway::Linear;
                            el.sub_k = k;
                            el.sub_begin = static_cast<std::int64_t>(out.linear.size());
                            buildLinear(el, k, proj, out.linear);
                        }
                        report.max_error_bound_px = std::max(report.max_error_bound_px, coef / (k * k));
                    } else if constexpr (T == ElementType::Quad8 || T == ElementType::Quad9) {
                        const double b = bilinearErrorBound<T>(el.clip, K2, wmin);
                        if (b <= tolerance) {
                            el.path = Pathway::Quad4;
                            report.max_error_bound_px = std::max(report.max_error_bound_px, b);
                        }
                    }
                }
            }
        }
        if (T != ElementType::Tri3 && (el.path == Pathway::Tri3 || el.path == Pathway::Linear)) ++report.linear_elements;
        if (T != ElementType::Quad4 && el.path == Pathway::Quad4) ++report.bilinear_elements;
        elements.push_back(el);
        if (out.stride > 0)
            for (int i = 0; i < n; ++i)
                for (int c = 0; c < out.stride; ++c) out.attributes.push_back(attr_source[conn[i] * out.stride + c]);
    }
}

}  // namespace

PreparedScene prepareScene(const Scene& scene, int frame, const Camera& camera,
                           const RenderOptions& options, RenderReport& report, const Box2* ideal_sensor) {
    const auto& K = camera.intrinsics();
    // Sub-samples lie inside the pixel rectangle; a pixel of margin keeps rounding out of it.
    Box2 sensor{-1.5, -1.5, camera.width() + 0.5, camera.height() + 0.5};
    if (ideal_sensor) sensor = {ideal_sensor->x0 - 1.0, ideal_sensor->y0 - 1.0, ideal_sensor->x1 + 1.0, ideal_sensor->y1 + 1.0};
    const Frustum frustum = !camera.isDistorted() || ideal_sensor
                                ? Frustum(K.fx, K.fy, K.cx, K.cy, K.skew, sensor.x0, sensor.y0, sensor.x1, sensor.y1)
                                : Frustum();
    PreparedScene prepared;
    prepared.channels = scene.channels();
    prepared.meshes.resize(scene.meshes.size());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        PreparedMesh& out = prepared.meshes[m];
        out.mesh = static_cast<int>(m);
        out.type = mesh.type;
        dispatchElement(mesh.type, [&]<ElementType T>() {
            prepareMesh<T>(mesh, static_cast<int>(m), frame, camera, options, frustum, report, out);
        });
    }
    return prepared;
}

}  // namespace dicraster::detail

namespace dicraster {

template <ElementType T>
ElementInverse<T>::ElementInverse(const ClipNodes<T>& nodes, const NewtonSettings& settings, double domain_tolerance)
    : nodes_(nodes), settings_(settings), domain_tolerance_(domain_tolerance) {
    using namespace detail;
    // A unit camera: the seeds are affine maps of x_n, and the pathway decision does not depend on
    // the intrinsics (nothing is clipped to a sensor here).
    const Projector unit{1.0, 1.0, 0.0, 0.0, 0.0};
    RenderOptions options;
    options.cull_back_faces = false;  // every sheet: the nearest root is wanted, whichever way it faces
    PreparedElement<T> el;
    el.clip = nodes;
    const bern::Poly3 x = geometryPoly<T>(nodes);
    bool cells = !(x.w.min() > 0.0);
    if (!cells && !(ElementTraits<T>::kTriangle && linearGeometry(el))) {
        constexpr int n = ElementTraits<T>::kNodes;
        double N[n];
        ElementTraits<T>::shape(ElementTraits<T>::kCentroid[0], ElementTraits<T>::kCentroid[1], N);
        Vec3 xc = Vec3::Zero();
        for (int i = 0; i < n; ++i) xc += N[i] * Vec3(nodes.X[i], nodes.Y[i], nodes.W[i]);
        cells = foldSign(x, normalPoly(x), xc) == 0;
    }
    for (double& c : seed_) c = 0.0;
    seed_[2] = ElementTraits<T>::kCentroid[0], seed_[5] = ElementTraits<T>::kCentroid[1];
    if (!cells) {
        if (finishElement(el, unit, options)) std::copy(el.seed, el.seed + 6, seed_);
        return;
    }
    PreparedCells<T> built;
    Box2 box{kHuge, kHuge, -kHuge, -kHuge};
    CellStats st;
    buildCells<T>(el, CellMap{}, 0, unit, Frustum(), options, built, box, st);
    for (const auto& c : built) {
        Cell cell;
        cell.clip = c.el.clip;
        std::copy(c.el.seed, c.el.seed + 6, cell.seed);
        std::copy(c.map.m, c.map.m + 6, cell.map);
        cell.folded = c.folded;
        cells_.push_back(cell);
    }
}

template <ElementType T>
InverseMapResult ElementInverse<T>::solve(double xn, double yn) const {
    using namespace detail;
    auto start = [&](const double* sd, double& xi, double& eta) {
        PreparedElement<T> tmp;
        std::copy(sd, sd + 6, tmp.seed);
        affineStart<T>(tmp, xn, yn, xi, eta);
    };
    auto full = [&](const ClipNodes<T>& clip, const double* sd, bool folded) {
        double sx, sy;
        start(sd, sx, sy);
        InverseMapResult r = solveProjectedResidual<T>(clip, xn, yn, sx, sy, settings_);
        if (!r.converged && !r.escaped) {
            r = solveProjectedResidual<T>(clip, xn, yn, ElementTraits<T>::kCentroid[0], ElementTraits<T>::kCentroid[1], settings_);
            for (const auto& f : fallbackSeeds<T>()) {
                if (r.converged) break;
                r = solveProjectedResidual<T>(clip, xn, yn, f[0], f[1], settings_);
            }
        }
        if (folded)
            for (const auto& f : foldSeeds<T>()) {
                const InverseMapResult q = solveProjectedResidual<T>(clip, xn, yn, f[0], f[1], settings_);
                if (q.converged && (!r.converged || q.depth < r.depth)) r = q;
            }
        return r;
    };
    if (cells_.empty()) {
        InverseMapResult r = full(nodes_, seed_, false);
        r.converged = r.converged && insideParentDomain<T>(r.xi, r.eta, domain_tolerance_);
        return r;
    }
    InverseMapResult best;
    for (const Cell& c : cells_) {
        InverseMapResult r = full(c.clip, c.seed, c.folded);
        if (!r.converged) {
            best.escaped = best.escaped || r.escaped;
            continue;
        }
        CellMap m;
        std::copy(c.map, c.map + 6, m.m);
        m.apply(r.xi, r.eta, r.xi, r.eta);
        if (!insideParentDomain<T>(r.xi, r.eta, domain_tolerance_)) continue;
        if (!best.converged || r.depth < best.depth) best = r;
    }
    return best;
}

template class ElementInverse<ElementType::Tri6>;
template class ElementInverse<ElementType::Quad4>;
template class ElementInverse<ElementType::Quad8>;
template class ElementInverse<ElementType::Quad9>;

}  // namespace dicraster
