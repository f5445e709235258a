#include "geometry.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace dicraster::detail {
namespace {

// Parent coordinates of each node, in VTK order (element.hpp).
template <ElementType T>
constexpr auto nodeParentCoordinates() {
    if constexpr (T == ElementType::Tri3) {
        return std::array<std::array<double, 2>, 3>{{{0, 0}, {1, 0}, {0, 1}}};
    } else if constexpr (T == ElementType::Tri6) {
        return std::array<std::array<double, 2>, 6>{
            {{0, 0}, {1, 0}, {0, 1}, {0.5, 0}, {0.5, 0.5}, {0, 0.5}}};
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

struct Projector {
    double fx, fy, cx, cy, skew;
    void operator()(double X, double Y, double W, double& qx, double& qy) const {
        const double xn = X / W, yn = Y / W;
        qx = fx * xn + skew * yn + cx;
        qy = fy * yn + cy;
    }
};

double cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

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

template <ElementType T>
void prepareMesh(const Mesh& mesh, int frame, const Camera& camera,
                 const RenderOptions& options, RenderReport& report, PreparedMesh& out) {
    constexpr int n = Traits<T>::kNodes;
    const auto& K = camera.intrinsics();
    const Projector proj{K.fx, K.fy, K.cx, K.cy, K.skew};
    const Mat3& R = camera.pose().R;
    const Vec3& t = camera.pose().t;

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
    const std::int64_t count = mesh.elementCount();
    elements.reserve(static_cast<std::size_t>(count));
    out.attributes.reserve(static_cast<std::size_t>(count) * n * out.stride);
    report.elements += count;

    for (std::int64_t e = 0; e < count; ++e) {
        const std::int64_t* conn = mesh.connectivity.data() + e * n;
        PreparedElement<T> el;
        el.element = e;
        bool behind = false;
        for (int i = 0; i < n; ++i) {
            const double* c = cam.data() + 3 * conn[i];
            el.clip.X[i] = c[0], el.clip.Y[i] = c[1], el.clip.W[i] = c[2];
            behind |= !(c[2] > 0.0);
        }
        if (behind) {  // sec. 3.2 stage 1: a node at or behind the camera plane
            ++report.behind_camera;
            continue;
        }
        for (int i = 0; i < n; ++i) proj(el.clip.X[i], el.clip.Y[i], el.clip.W[i], el.qx[i], el.qy[i]);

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

        // Degenerate: the projected Jacobian vanishes at the centroid and every corner.
        double det_max = std::fabs(rasterJacobian(el, proj, Traits<T>::kCentroid[0], Traits<T>::kCentroid[1]));
        for (int k = 0; k < Traits<T>::kCorners; ++k)
            det_max = std::max(det_max, std::fabs(rasterJacobian(el, proj, parent[k][0], parent[k][1])));
        if (!(det_max > options.det_tolerance)) {
            ++report.degenerate;
            continue;
        }

        if constexpr (T == ElementType::Tri3) {
            el.box = {std::min({el.qx[0], el.qx[1], el.qx[2]}), std::min({el.qy[0], el.qy[1], el.qy[2]}),
                      std::max({el.qx[0], el.qx[1], el.qx[2]}), std::max({el.qy[0], el.qy[1], el.qy[2]})};
        } else {
            // Orientation of the projected boundary (corners and midside nodes in order).
            constexpr int corners = Traits<T>::kCorners;
            double area = 0.0;
            for (int e2 = 0; e2 < corners; ++e2) {
                const int a = e2, b = (e2 + 1) % corners;
                if constexpr (Traits<T>::kQuadratic) {
                    const int m = corners + e2;
                    area += cross(el.qx[a], el.qy[a], el.qx[m], el.qy[m]) +
                            cross(el.qx[m], el.qy[m], el.qx[b], el.qy[b]);
                } else {
                    area += cross(el.qx[a], el.qy[a], el.qx[b], el.qy[b]);
                }
            }
            const double orientation = area >= 0.0 ? 1.0 : -1.0;
            double N[n];
            Traits<T>::shape(Traits<T>::kCentroid[0], Traits<T>::kCentroid[1], N);
            double X = 0, Y = 0, W = 0;
            for (int i = 0; i < n; ++i) X += N[i] * el.clip.X[i], Y += N[i] * el.clip.Y[i], W += N[i] * el.clip.W[i];
            double centre_x = 0, centre_y = 0;
            if (W > 0.0) proj(X, Y, W, centre_x, centre_y);
            if (!buildHull(el, proj, centre_x, centre_y, orientation) || !(W > 0.0)) {
                ++report.behind_camera;
                continue;
            }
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
        }
        el.reduced = linearGeometry(el);
        elements.push_back(el);
        if (out.stride > 0)
            for (int i = 0; i < n; ++i)
                for (int c = 0; c < out.stride; ++c)
                    out.attributes.push_back(attr_source[conn[i] * out.stride + c]);
    }
}

}  // namespace

PreparedScene prepareScene(const Scene& scene, int frame, const Camera& camera,
                           const RenderOptions& options, RenderReport& report) {
    PreparedScene prepared;
    prepared.channels = scene.channels();
    prepared.meshes.resize(scene.meshes.size());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        PreparedMesh& out = prepared.meshes[m];
        out.mesh = static_cast<int>(m);
        out.type = mesh.type;
        dispatchElement(mesh.type, [&]<ElementType T>() {
            prepareMesh<T>(mesh, frame, camera, options, report, out);
        });
    }
    return prepared;
}

}  // namespace dicraster::detail
