#include "geometry.hpp"

#include "element_preparation.hpp"
#include "kernels/parallelogram_homography.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace dicraster::detail {
namespace {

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

// What the stages of prepareMesh's element loop share: the camera as they use it, the options,
// and the mesh record and report they add to. One per mesh.
template <ElementType T>
struct MeshContext {
    const Projector& proj;
    double K2;  // intrinsicNorm: the raster scale of the tolerance pathways' bounds
    const Frustum& frustum;
    const RenderOptions& options;
    RenderReport& report;
    PreparedMesh& out;
    PreparedCells<T>& cells;
    int mesh_index;
    std::int64_t count;  // elements in the mesh

    void inadmissible(std::int64_t e, InadmissibleReason why) {
        ++report.inadmissible;
        report.inadmissible_elements.push_back({mesh_index, e, why});
    }
};

// Node-major stage: deform and transform every node once (camera-space x, y, z per node).
std::vector<double> cameraSpaceNodes(const Mesh& mesh, int frame, const Camera& camera) {
    const Mat3& R = camera.pose().R;
    const Vec3& t = camera.pose().t;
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
    return cam;
}

// The shader as the raster loop sees it (kind, stride, sampler); returns the node-major
// attributes to gather per element, or null when it has none.
const double* shaderAttributes(const Mesh& mesh, PreparedMesh& out) {
    if (const auto* nodal = std::get_if<NodalShader>(&mesh.shader)) {
        out.shader = ShaderKind::Nodal;
        out.stride = nodal->channels;
        return nodal->values.data();
    }
    if (const auto* tex = std::get_if<TextureShader>(&mesh.shader)) {
        out.shader = ShaderKind::Texture;
        out.stride = 2;
        out.sampler.emplace(*tex->texture, tex->kernel, tex->evaluation);
        return tex->uv.data();
    }
    const auto& fn = std::get<AnalyticShader>(mesh.shader);
    out.analytic = &fn;
    if (fn.domain == AnalyticDomain::Texture) {
        out.shader = ShaderKind::AnalyticTexture;
        out.stride = 2;
        return fn.uv.data();
    }
    out.shader = ShaderKind::AnalyticParent;
    out.stride = 0;
    return nullptr;
}

// The element's nodes in camera space; true when every node is in front of the camera.
template <ElementType T>
bool gatherClipNodes(const std::int64_t* conn, const std::vector<double>& cam, PreparedElement<T>& el) {
    bool all_front = true;
    for (int i = 0; i < Traits<T>::kNodes; ++i) {
        const double* c = cam.data() + 3 * conn[i];
        el.clip.X[i] = c[0], el.clip.Y[i] = c[1], el.clip.W[i] = c[2];
        all_front &= c[2] > 0.0;
    }
    return all_front;
}

// The element's geometry as a Bernstein polynomial, for every bound below. An element that is
// exactly its corners' linear one is analysed in that (lower) degree: the same polynomial, far
// cheaper bounds; a flat triangle needs no fold or det J bound.
template <ElementType T>
bern::Poly3 boundedGeometry(const PreparedElement<T>& el, bool linear) {
    if constexpr (Traits<T>::kQuadratic && !Traits<T>::kTriangle) {
        if (linear) return geometryPoly<ElementType::Quad4>(cornerNodes<ElementType::Quad4>(el.clip));
    } else if constexpr (Traits<T>::kTriangle) {
        if (linear) return geometryPoly<ElementType::Tri3>(cornerNodes<ElementType::Tri3>(el.clip));
    }
    return geometryPoly<T>(el.clip);
}

// Stage 2, back faces: the element faces the camera unless the surface normal faces away at
// every node.
template <ElementType T>
bool facesCamera(const PreparedElement<T>& el) {
    constexpr auto parent = nodeParentCoordinates<T>();
    for (int k = 0; k < Traits<T>::kNodes; ++k) {
        Vec3 a, b;
        surfaceTangents(el.clip, parent[k][0], parent[k][1], a, b);
        if (a.cross(b).dot(Vec3(el.clip.X[k], el.clip.Y[k], el.clip.W[k])) < 0.0) return true;
    }
    return false;
}

// Sec. 3.2 stages 1 and 2: true, and counted, when the element is culled. Stage 1: behind the
// camera where the depth's Bernstein bound says so; an element with some of its depth range in
// front is kept and clipped later (clipAtCameraPlane).
template <ElementType T>
bool culled(MeshContext<T>& ctx, const PreparedElement<T>& el, const bern::Poly3& x) {
    if (!(x.w.max() > 0.0)) {
        ++ctx.report.behind_camera;
        return true;
    }
    if (ctx.options.cull_back_faces && !facesCamera(el)) {
        ++ctx.report.back_facing;
        return true;
    }
    return false;
}

// Admissibility: det J = n_c . (x_xi x x_eta) >= 0 over the parent domain. Leaves `normal`
// (x_xi x x_eta as a polynomial) for the fold test; a flat triangle needs neither.
template <ElementType T>
bool admissible(const PreparedElement<T>& el, const bern::Poly3& x, bool linear, bern::Poly3& normal) {
    if (T == ElementType::Tri3 || (linear && Traits<T>::kTriangle)) return true;
    Vec3 a, b;
    surfaceTangents(el.clip, Traits<T>::kCentroid[0], Traits<T>::kCentroid[1], a, b);
    const Vec3 nc = a.cross(b);
    normal = normalPoly(x);
    const double len = nc.norm();
    if (!(len > 0.0 && std::isfinite(len))) return true;
    const Vec3 u = nc / len;
    const bern::Poly D = bern::dot(u.x(), u.y(), u.z(), normal);
    return !(D.min() < 0.0 && jacobianSign<T>(el.clip, CellMap{}, u, 0, 6) < 0);
}

// The one sub-cell builder (Pathway::Cells), for an element that reaches the camera plane or
// whose projection may fold: its cells appended to the mesh's, its box theirs (off the sensor,
// for binning to count, when none is emitted).
template <ElementType T>
CellStats buildSubCells(MeshContext<T>& ctx, PreparedElement<T>& el) {
    el.path = Pathway::Cells;
    // Cells are about a kilobyte each and come one by one: growing the vector from empty copied
    // each twice over, a quarter of a curved sphere's preparation. Room for two cells per
    // remaining element when the first comes (at most 4 MiB; beyond, it grows as usual).
    if (ctx.cells.capacity() == 0)
        ctx.cells.reserve(static_cast<std::size_t>(std::min<std::int64_t>(2 * (ctx.count - el.element), 4096)));
    el.sub_begin = static_cast<std::int64_t>(ctx.cells.size());
    CellStats st;
    Box2 box{kHuge, kHuge, -kHuge, -kHuge};
    buildCells<T>(el, CellMap{}, 0, ctx.proj, ctx.frustum, ctx.options, ctx.cells, box, st);
    el.sub_count = st.emitted;
    el.box = st.emitted ? box : Box2{kHuge, kHuge, kHuge, kHuge};
    return st;
}

// Reaches the camera plane: only the part in front is drawn, a flat triangle by the ray test
// (Pathway::Homogeneous), anything else as its sub-cells in front. False: nothing is drawn.
template <ElementType T>
bool clipAtCameraPlane(MeshContext<T>& ctx, PreparedElement<T>& el, bool linear) {
    if (linear && Traits<T>::kTriangle) {
        if (!homogeneousBox(el, ctx.frustum, ctx.proj, el.box)) {
            el.box = {kHuge, kHuge, kHuge, kHuge};  // off the sensor: binning counts it
        }
        el.path = Pathway::Homogeneous;
    } else {
        const CellStats st = buildSubCells(ctx, el);
        if (st.unresolved) ctx.inadmissible(el.element, InadmissibleReason::CameraPlane);
        if (st.emitted == 0 && st.behind_only) {
            if (!st.unresolved) ++ctx.report.behind_camera;
            return false;
        }
    }
    ++ctx.report.subdivided_elements;
    return true;
}

// Degenerate: the projected Jacobian vanishes at the centroid and every corner.
template <ElementType T>
bool degenerateProjection(const PreparedElement<T>& el, const Projector& proj, const RenderOptions& options) {
    constexpr auto parent = nodeParentCoordinates<T>();
    double det_max = std::fabs(rasterJacobian(el, proj, Traits<T>::kCentroid[0], Traits<T>::kCentroid[1]));
    for (int k = 0; k < Traits<T>::kCorners; ++k)
        det_max = std::max(det_max, std::fabs(rasterJacobian(el, proj, parent[k][0], parent[k][1])));
    return !(det_max > options.det_tolerance);
}

// Whether the projection may fold (self-occlusion), by the fold test at the centroid. A flat
// triangle cannot fold, nor can a parallelogram; a bilinear quad can.
template <ElementType T>
bool mayFold(const PreparedElement<T>& el, const bern::Poly3& x, const bern::Poly3& normal, bool linear,
             bool parallelogram) {
    if constexpr (T != ElementType::Tri3) {
        if (!(linear && Traits<T>::kTriangle) && !parallelogram) {
            constexpr int n = Traits<T>::kNodes;
            double N[n];
            Traits<T>::shape(Traits<T>::kCentroid[0], Traits<T>::kCentroid[1], N);
            Vec3 xc = Vec3::Zero();
            for (int i = 0; i < n; ++i) xc += N[i] * Vec3(el.clip.X[i], el.clip.Y[i], el.clip.W[i]);
            return foldSign(x, normal, xc) == 0;
        }
    }
    return false;
}

// With a tolerance: the cheapest pathway whose proven bound is within it, k-fold linear
// subdivision (one triangle at k = 1) where it costs no more triangles than the element has
// sub-samples, else a quadratic quadrilateral's bilinear quad4; otherwise el stays on Newton.
template <ElementType T>
void chooseWithinTolerance(MeshContext<T>& ctx, PreparedElement<T>& el, const bern::Poly3& x, double wmin) {
    const double tolerance = ctx.options.max_geometric_error_px;
    const double coef = linearErrorCoefficient<T>(x, ctx.K2, maxNormalisedRadius(x), wmin);
    const int k = std::max(1, static_cast<int>(std::ceil(std::sqrt(coef / tolerance))));
    const double samples = (el.box.x1 - el.box.x0) * (el.box.y1 - el.box.y0) * ctx.options.subsampling *
                           ctx.options.subsampling;
    const int triangles = (Traits<T>::kTriangle ? 1 : 2) * k * k;
    if (std::isfinite(coef) && k <= kMaxLinearLevel && (triangles <= 2 || triangles <= samples)) {
        if (Traits<T>::kTriangle && k == 1) {
            el.path = Pathway::Tri3;
        } else {
            el.path = Pathway::Linear;
            el.sub_k = k;
            el.sub_begin = static_cast<std::int64_t>(ctx.out.linear.size());
            buildLinear(el, k, ctx.proj, ctx.out.linear);
        }
        ctx.report.max_error_bound_px = std::max(ctx.report.max_error_bound_px, coef / (k * k));
    } else if constexpr (T == ElementType::Quad8 || T == ElementType::Quad9) {
        const double b = bilinearErrorBound<T>(el.clip, ctx.K2, wmin);
        if (b <= tolerance) {
            el.path = Pathway::Quad4;
            ctx.report.max_error_bound_px = std::max(ctx.report.max_error_bound_px, b);
        }
    }
}

// Wholly in front of the camera: project the nodes, then the pathway, in this order: cells where
// the projection may fold, the closed-form homography of a parallelogram, the linear kernel of an
// element that is exactly linear, a tolerance pathway, else Newton (el's default). False:
// degenerate (or, which cannot happen with W > 0 everywhere, behind the camera).
template <ElementType T>
bool choosePathway(MeshContext<T>& ctx, PreparedElement<T>& el, const bern::Poly3& x, const bern::Poly3& normal,
                   bool linear, double wmin) {
    for (int i = 0; i < Traits<T>::kNodes; ++i)
        ctx.proj(el.clip.X[i], el.clip.Y[i], el.clip.W[i], el.qx[i], el.qy[i]);
    if (degenerateProjection(el, ctx.proj, ctx.options)) {
        ++ctx.report.degenerate;
        return false;
    }
    // A parallelogram is planar and its projection a homography: it cannot fold either.
    const bool parallelogram =
        !Traits<T>::kTriangle && (T == ElementType::Quad4 || linear) && parallelogramCorners(el);
    if (mayFold(el, x, normal, linear, parallelogram)) {
        // The projection may fold (self-occlusion): cells, the nearest sheet wins.
        buildSubCells(ctx, el);
        ++ctx.report.subdivided_elements;
        return true;
    }
    if (!finishElement(el, ctx.proj, ctx.options)) {  // cannot happen with W > 0 everywhere
        ++ctx.report.behind_camera;
        return false;
    }
    if (parallelogram &&
        parallelogramHomography(el.qx, el.qy, el.clip.W, ctx.options.domain_tolerance, el.homography)) {
        el.path = Pathway::Parallelogram;
        ++ctx.report.parallelogram_elements;
    } else if (T != ElementType::Tri3 && linear) {
        el.path = Traits<T>::kTriangle ? Pathway::Tri3 : Pathway::Quad4;
    } else if (T == ElementType::Tri3) {
        el.path = Pathway::Tri3;
    } else if (ctx.options.max_geometric_error_px > 0.0) {
        chooseWithinTolerance(ctx, el, x, wmin);
    }
    return true;
}

// One element through the pipeline: cull -> admissibility -> camera-plane clipping or
// choosePathway. False: not drawn (every such outcome is counted in the report).
template <ElementType T>
bool prepareElement(MeshContext<T>& ctx, PreparedElement<T>& el, bool all_front) {
    const bool linear = T == ElementType::Tri3 || linearGeometry(el);
    const bern::Poly3 x = boundedGeometry(el, linear);
    const double wmin = x.w.min();
    if (culled(ctx, el, x)) return false;
    bern::Poly3 normal;
    if (!admissible(el, x, linear, normal)) {
        ctx.inadmissible(el.element, InadmissibleReason::NonPositiveJacobian);
        return false;
    }
    if (!(wmin > 0.0) || !all_front) return clipAtCameraPlane(ctx, el, linear);
    return choosePathway(ctx, el, x, normal, linear, wmin);
}

template <ElementType T>
void prepareMesh(const Mesh& mesh, int mesh_index, int frame, const Camera& camera, const RenderOptions& options,
                 const Frustum& frustum, RenderReport& report, PreparedMesh& out) {
    constexpr int n = Traits<T>::kNodes;
    const auto& K = camera.intrinsics();
    const Projector proj{K.fx, K.fy, K.cx, K.cy, K.skew};
    const std::vector<double> cam = cameraSpaceNodes(mesh, frame, camera);
    const double* attr_source = shaderAttributes(mesh, out);

    auto& elements = out.elements.template emplace<PreparedElements<T>>();
    auto& cells = out.cells.template emplace<PreparedCells<T>>();
    const std::int64_t count = mesh.elementCount();
    elements.reserve(static_cast<std::size_t>(count));
    out.attributes.reserve(static_cast<std::size_t>(count) * n * out.stride);
    report.elements += count;
    MeshContext<T> ctx{proj, intrinsicNorm(K.fx, K.fy, K.skew), frustum, options, report, out, cells,
                       mesh_index, count};

    for (std::int64_t e = 0; e < count; ++e) {
        const std::int64_t* conn = mesh.connectivity.data() + e * n;
        PreparedElement<T> el;
        el.element = e;
        const bool all_front = gatherClipNodes(conn, cam, el);
        if (!prepareElement(ctx, el, all_front)) continue;
        if (T != ElementType::Tri3 && (el.path == Pathway::Tri3 || el.path == Pathway::Linear)) ++report.linear_elements;
        if (T != ElementType::Quad4 && el.path == Pathway::Quad4) ++report.bilinear_elements;
        elements.push_back(el);
        if (out.stride > 0)
            for (int i = 0; i < n; ++i)
                for (int c = 0; c < out.stride; ++c) out.attributes.push_back(attr_source[conn[i] * out.stride + c]);
    }
}

Frustum sceneFrustum(const Camera& camera, const Box2* ideal_sensor) {
    const auto& K = camera.intrinsics();
    // Sub-samples lie inside the pixel rectangle; a pixel of margin keeps rounding out of it.
    Box2 sensor{-1.5, -1.5, camera.width() + 0.5, camera.height() + 0.5};
    if (ideal_sensor) sensor = {ideal_sensor->x0 - 1.0, ideal_sensor->y0 - 1.0, ideal_sensor->x1 + 1.0, ideal_sensor->y1 + 1.0};
    return !camera.isDistorted() || ideal_sensor
               ? Frustum(K.fx, K.fy, K.cx, K.cy, K.skew, sensor.x0, sensor.y0, sensor.x1, sensor.y1)
               : Frustum();
}

std::shared_ptr<const PreparedMesh> prepareOne(const Mesh& mesh, std::size_t m, int frame, const Camera& camera,
                                               const RenderOptions& options, const Frustum& frustum,
                                               RenderReport& report) {
    auto out = std::make_shared<PreparedMesh>();
    out->mesh = static_cast<int>(m);
    out->type = mesh.type;
    dispatchElement(mesh.type, [&]<ElementType T>() {
        prepareMesh<T>(mesh, static_cast<int>(m), frame, camera, options, frustum, report, *out);
    });
    return out;
}

// The counters prepareMesh adds to. Every mesh, fresh or reused, reaches the report through this
// (prepareScene), so a counter left out here is lost in every render, where its own tests see it,
// rather than only in reused ones.
void addGeometryCounts(RenderReport& into, const RenderReport& part) {
    into.elements += part.elements;
    into.behind_camera += part.behind_camera;
    into.back_facing += part.back_facing;
    into.degenerate += part.degenerate;
    into.inadmissible += part.inadmissible;
    into.inadmissible_elements.insert(into.inadmissible_elements.end(), part.inadmissible_elements.begin(),
                                      part.inadmissible_elements.end());
    into.linear_elements += part.linear_elements;
    into.bilinear_elements += part.bilinear_elements;
    into.subdivided_elements += part.subdivided_elements;
    into.parallelogram_elements += part.parallelogram_elements;
    into.max_error_bound_px = std::max(into.max_error_bound_px, part.max_error_bound_px);
}

}  // namespace

PreparedScene prepareScene(const Scene& scene, int frame, const Camera& camera, const RenderOptions& options,
                           RenderReport& report, const Box2* ideal_sensor, const StaticMeshes* statics) {
    const Frustum frustum = sceneFrustum(camera, ideal_sensor);
    PreparedScene prepared;
    prepared.channels = scene.channels();
    // Mesh by mesh, in scene order, so that inadmissible_elements keeps scene order either way.
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        if (statics && statics->meshes[m]) {
            prepared.meshes.push_back(statics->meshes[m]->prepared);
            addGeometryCounts(report, statics->meshes[m]->report);
        } else {
            RenderReport part;
            prepared.meshes.push_back(prepareOne(scene.meshes[m], m, frame, camera, options, frustum, part));
            addGeometryCounts(report, part);
        }
    }
    return prepared;
}

StaticMesh prepareStaticMesh(const Mesh& mesh, std::size_t index, const Camera& camera, const RenderOptions& options,
                             const Box2* ideal_sensor) {
    StaticMesh s;
    s.prepared = prepareOne(mesh, index, 0, camera, options, sceneFrustum(camera, ideal_sensor), s.report);
    return s;
}

StaticMeshes prepareStaticMeshes(const Scene& scene, const Camera& camera, const RenderOptions& options,
                                 const Box2* ideal_sensor) {
    StaticMeshes statics;
    statics.meshes.resize(scene.meshes.size());
    tbb::parallel_for(std::size_t{0}, scene.meshes.size(), [&](std::size_t m) {
        if (scene.meshes[m].displacements.empty())
            statics.meshes[m] = prepareStaticMesh(scene.meshes[m], m, camera, options, ideal_sensor);
    });
    return statics;
}

}  // namespace dicraster::detail
