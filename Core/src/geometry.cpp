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
    // Cells are about a kilobyte each and come one by one: growing the vector from empty copied
    // each twice over, a quarter of a curved sphere's preparation. Room for two cells per
    // remaining element when the first comes (at most 4 MiB; beyond, it grows as usual).
    auto reserveCells = [&](std::int64_t e) {
        if (cells.capacity() == 0)
            cells.reserve(static_cast<std::size_t>(std::min<std::int64_t>(2 * (count - e), 4096)));
    };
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
                x = geometryPoly<ElementType::Quad4>(cornerNodes<ElementType::Quad4>(el.clip));
            } else {
                x = geometryPoly<T>(el.clip);
            }
        } else if constexpr (Traits<T>::kTriangle) {
            if (linear) {
                x = geometryPoly<ElementType::Tri3>(cornerNodes<ElementType::Tri3>(el.clip));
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
                Vec3 a, b;
                surfaceTangents(el.clip, parent[k][0], parent[k][1], a, b);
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
            Vec3 a, b;
            surfaceTangents(el.clip, Traits<T>::kCentroid[0], Traits<T>::kCentroid[1], a, b);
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
                reserveCells(e);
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
            // A parallelogram is planar and its projection a homography: it cannot fold either.
            const bool parallelogram = !Traits<T>::kTriangle && (T == ElementType::Quad4 || linear) &&
                                       parallelogramCorners(el);
            int fold = 1;
            if constexpr (T != ElementType::Tri3) {
                if (!(linear && Traits<T>::kTriangle) && !parallelogram) {  // a flat triangle cannot fold; a bilinear quad can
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
                reserveCells(e);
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
                if (parallelogram && parallelogramHomography(el.qx, el.qy, el.clip.W, options.domain_tolerance,
                                                             el.homography)) {
                    el.path = Pathway::Parallelogram;
                    ++report.parallelogram_elements;
                } else if (T != ElementType::Tri3 && linear) {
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
