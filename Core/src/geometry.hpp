// Geometry preparation for one frame and camera (sec. 3.2): deform, transform to clip space, cull,
// build adaptive hulls (sec. 2.4) and gather node-major input into element-major records.
//
// Everything 2D here lives in *ideal raster space*: q = K x_n (eq. 7 applied to the undistorted
// normalised coordinate). For an undistorted camera it is the sensor's raster space itself; for a
// distorted one, sensor points are mapped into it once per tile (sensor.hpp), so edge functions,
// hulls and Newton all work on the exact pinhole geometry.
#pragma once

#include "pathways.hpp"
#include "simd/parallelogram_cover.hpp"

#include <dicraster/camera.hpp>
#include <dicraster/inverse_map.hpp>
#include <dicraster/mesh.hpp>
#include <dicraster/render.hpp>
#include <dicraster/texture.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <variant>
#include <vector>

namespace dicraster::detail {

struct Box2 {
    double x0, y0, x1, y1;
};

// A line a x + b y + c scaled so that its value is the signed distance in pixels, positive inside.
struct Line2 {
    double a = 0, b = 0, c = 0;
    double operator()(double x, double y) const { return a * x + b * y + c; }
};

// The adaptive hull (eq. 29) as the triangle fan of eq. 30 around the projected centroid: fan
// triangle j is bounded by radial[j], radial[j + 1] (reversed) and outer[j]. `use_fan` is false
// when the hull is not star-shaped about the centroid; then only the bounding box rejects.
struct Hull {
    static constexpr int kMax = 8;
    int count = 0;
    double x[kMax], y[kMax];
    Line2 radial[kMax], outer[kMax];
    bool use_fan = false;
    bool convex = false;  // then a box whose corners are inside is inside
};

// How the raster loop draws an element (RenderReport's pathway counters).
enum class Pathway : std::uint8_t {
    Newton,       // the element's own map, Newton from the affine seed (quad4, tri6, quad8, quad9)
    Tri3,         // the triangle of its corners: tri3 itself, a tri6 that is exactly (or within
                  // the tolerance) its corners' tri3
    Quad4,        // the bilinear quad4 of its corners, exactly or within the tolerance
    Linear,       // k-fold linear subdivision into triangles, within the tolerance
    Cells,        // split into sub-cells, each its own hull and Newton seed: the element reaches
                  // the camera plane or its projection folds (the nearest sheet wins)
    Homogeneous,  // a flat triangle reaching behind the camera: ray-triangle test per sample
    Parallelogram,  // a quadrilateral whose corners form a parallelogram in camera space, exactly
                    // or within the tolerance: closed-form homography (kernels/parallelogram_homography.hpp)
};

template <ElementType T>
struct PreparedElement {
    static constexpr int kNodes = ElementTraits<T>::kNodes;
    ClipNodes<T> clip;            // camera-space X, Y, W (= Z) of the nodes
    double qx[kNodes], qy[kNodes];  // ideal raster positions of the nodes
    Hull hull;
    Box2 box;                     // ideal raster bounding box (hull, or padded nodes)
    // Affine approximation of the inverse map, xi ~ seed[0] qx + seed[1] qy + seed[2] and
    // eta ~ seed[3] qx + seed[4] qy + seed[5]: the Newton start point (exact for an affine image).
    double seed[6] = {0, 0, 0, 0, 0, 0};
    std::int64_t element = 0;     // index in the input mesh
    // Tri3 / Quad4 also for a quadratic element whose midside (and centre) nodes sit where the
    // linear element of its corners puts them, to 1e-12 of its size: its geometry is exactly that
    // linear element's, so the cheaper kernel covers it exactly.
    Pathway path = Pathway::Newton;
    std::int32_t sub_k = 0;      // Linear: subdivision level
    std::int32_t sub_count = 0;  // Cells: number of cells
    std::int64_t sub_begin = 0;  // Linear: first vertex in PreparedMesh::linear; Cells: first cell
    ParallelogramRow homography{};  // Parallelogram: 1/W, xi/W, eta/W as affine functions of q
};

// One sub-cell of a Pathway::Cells element: the element restricted to a part of its parent
// domain, itself prepared like an element (nodes, hull, seed), and the map back.
template <ElementType T>
struct PreparedCell {
    PreparedElement<T> el;
    CellMap map;
    bool folded = false;  // its projection may still fold: box of the control points, no fan,
                          // several seeds, the nearest root
    bool cull = false;    // back faces culled: a folded cell shows its front-facing root
};

// The corners of a quadratic element as the linear element they span (quad8/quad9 -> quad4,
// tri6 -> tri3): corner nodes come first in VTK order.
template <ElementType L, ElementType T>
ClipNodes<L> cornerNodes(const ClipNodes<T>& c) {
    static_assert(ElementTraits<L>::kNodes <= ElementTraits<T>::kNodes);
    ClipNodes<L> out;
    for (int i = 0; i < ElementTraits<L>::kNodes; ++i) out.X[i] = c.X[i], out.Y[i] = c.Y[i], out.W[i] = c.W[i];
    return out;
}

// Tangents x_xi and x_eta of the camera-space surface (eq. 19 differentiated) at a parent point.
template <ElementType T>
void surfaceTangents(const ClipNodes<T>& c, double xi, double eta, Vec3& a, Vec3& b) {
    constexpr int n = ElementTraits<T>::kNodes;
    double dxi[n], deta[n];
    ElementTraits<T>::shapeDerivatives(xi, eta, dxi, deta);
    a = Vec3::Zero(), b = Vec3::Zero();
    for (int i = 0; i < n; ++i) {
        const Vec3 v(c.X[i], c.Y[i], c.W[i]);
        a += dxi[i] * v, b += deta[i] * v;
    }
}

// The surface point x (eq. 19) as well as its tangents.
template <ElementType T>
Vec3 surfacePointAndTangents(const ClipNodes<T>& c, double xi, double eta, Vec3& a, Vec3& b) {
    constexpr int n = ElementTraits<T>::kNodes;
    double N[n];
    ElementTraits<T>::shape(xi, eta, N);
    surfaceTangents(c, xi, eta, a, b);
    Vec3 p = Vec3::Zero();
    for (int i = 0; i < n; ++i) p += N[i] * Vec3(c.X[i], c.Y[i], c.W[i]);
    return p;
}

// Vertex of a Pathway::Linear subdivision: a surface point's ideal raster position and 1 / W
// (its parent coordinate follows from its place in the k-fold grid).
struct LinearVertex {
    double qx, qy, inv_w;
};

// The finest Pathway::Linear subdivision: k-fold, k <= 8, so at most (k + 1)^2 vertices for a
// quadrilateral, (k + 1)(k + 2) / 2 for a triangle (estimateMemory's bound).
constexpr int kMaxLinearLevel = 8;

template <ElementType T>
using PreparedElements = std::vector<PreparedElement<T>>;

using AnyPreparedElements =
    std::variant<PreparedElements<ElementType::Tri3>, PreparedElements<ElementType::Tri6>,
                 PreparedElements<ElementType::Quad4>, PreparedElements<ElementType::Quad8>,
                 PreparedElements<ElementType::Quad9>>;

enum class ShaderKind { Nodal, Texture, AnalyticParent, AnalyticTexture };

// One mesh ready for the raster loop. Attributes are gathered element-major:
// attributes[(i * nodes + node) * stride + c] for prepared element i.
template <ElementType T>
using PreparedCells = std::vector<PreparedCell<T>>;

using AnyPreparedCells = std::variant<PreparedCells<ElementType::Tri3>, PreparedCells<ElementType::Tri6>,
                                      PreparedCells<ElementType::Quad4>, PreparedCells<ElementType::Quad8>,
                                      PreparedCells<ElementType::Quad9>>;

struct PreparedMesh {
    int mesh = 0;  // index into Scene::meshes
    ElementType type = ElementType::Tri3;
    AnyPreparedElements elements;
    ShaderKind shader = ShaderKind::AnalyticParent;
    int stride = 0;
    std::vector<double> attributes;
    const AnalyticShader* analytic = nullptr;
    std::optional<TextureSampler> sampler;
    AnyPreparedCells cells;             // Pathway::Cells elements' sub-cells
    std::vector<LinearVertex> linear;   // Pathway::Linear elements' vertices
};

// The scene's meshes by index. A static mesh's record may be shared, read-only, with every other
// frame rendered through the same camera (StaticMeshes).
class PreparedMeshes {
public:
    const PreparedMesh& operator[](std::size_t m) const { return *meshes_[m]; }
    std::size_t size() const { return meshes_.size(); }
    void push_back(std::shared_ptr<const PreparedMesh> mesh) { meshes_.push_back(std::move(mesh)); }

private:
    std::vector<std::shared_ptr<const PreparedMesh>> meshes_;
};

struct PreparedScene {
    PreparedMeshes meshes;
    int channels = 1;
};

// A static mesh (no displacements) prepared once for one camera, and what preparing it added to
// the report: a frame that reuses it adds the same counts, so its report equals a fresh one's.
struct TileBins;  // binning.hpp

struct StaticMesh {
    std::shared_ptr<const PreparedMesh> prepared;
    RenderReport report;
    std::shared_ptr<const TileBins> bins;  // its own bins for the camera's tile grid (binMesh), or null
};
struct StaticMeshes {
    std::vector<std::optional<StaticMesh>> meshes;  // per scene mesh; empty: animated
};

// `ideal_sensor`: the box in ideal raster space that holds every valid sensor point (for a
// distorted camera the union of DistortedTileBounds; null: computed for an undistorted camera,
// unbounded for a distorted one). Elements reaching the camera plane are clipped to it.
// `statics`: the static meshes already prepared for this camera, options and ideal_sensor
// (prepareStaticMeshes); the others are prepared for `frame`.
PreparedScene prepareScene(const Scene& scene, int frame, const Camera& camera,
                           const RenderOptions& options, RenderReport& report,
                           const Box2* ideal_sensor = nullptr, const StaticMeshes* statics = nullptr);

// A static mesh, scene index `index`, prepared for the camera (independently of the frame). The
// record points into `mesh` (its analytic shader, its texture), which must outlive it.
StaticMesh prepareStaticMesh(const Mesh& mesh, std::size_t index, const Camera& camera, const RenderOptions& options,
                             const Box2* ideal_sensor = nullptr);

// The meshes of `scene` at `frame` that `cache` (GeometryCache) holds prepared (and binned on
// `grid`) for this camera and options, or prepares into it once a mesh looks the same two calls in
// a row; the others (empty) are for prepareScene to prepare.
struct TileGrid;
struct DistortedTileBounds;  // sensor.hpp
StaticMeshes cachedStaticMeshes(GeometryCache::Impl& cache, const Scene& scene, int frame, const Camera& camera,
                                const RenderOptions& options, const Box2* ideal_sensor, const TileGrid& grid,
                                const DistortedTileBounds* distorted);

// Every static mesh of the scene prepared for the camera (independently of the frame), in
// parallel over the meshes.
StaticMeshes prepareStaticMeshes(const Scene& scene, const Camera& camera, const RenderOptions& options,
                                 const Box2* ideal_sensor = nullptr);

}  // namespace dicraster::detail
