// The renderer: geometry preparation (sec. 3.2), tile binning, the raster loop with a tile-local
// sub-sample depth buffer (sec. 3.3) and the resolve (eq. 4).
#pragma once

#include <dicraster/camera.hpp>
#include <dicraster/mesh.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace dicraster {
namespace detail {
struct StaticMeshes;
}

// Whether the raster loop keeps its sub-sample depth test where it provably decides nothing.
enum class DepthTest : std::uint8_t {
    // Skipped in a tile whose elements cannot write the same sample (raster.cpp): a bin of one
    // element drawn whole (not in sub-triangles or sub-cells), or of a few such elements whose
    // sample boxes are disjoint. The image is bit-identical to Always.
    Automatic,
    Always,  // every tile resets, compares and writes the depth buffer (ablation, tests)
};

struct RenderOptions {
    int subsampling = 1;            // S sub-samples per pixel axis (S^2 per pixel), >= 1
    int tile_size = 0;              // pixels per tile side; 0 = about 64 sub-samples a side
    double background = 0.0;        // value of pixels no element covers
    int threads = 0;                // 0 = all cores; the image is bit-identical for any value
                                    // (and any tile_size)
    bool cull_back_faces = true;    // sec. 3.2; disable for open surfaces seen from behind
    bool adaptive_hull = true;      // false: padded bounding box, no early rejection (ablation)
    bool truth = false;             // fill Image::depth, mesh_id, element_id, parent
    bool simd = true;               // false: the scalar reference kernels (ablation, tests)
    DepthTest depth_test = DepthTest::Automatic;
    // renderFrames refuses (InputError) a sequence whose estimated memory (estimateMemory,
    // streaming) exceeds this many bytes; 0 = no limit.
    std::size_t memory_budget = 0;
    // Newton (eq. 27): iterate until the residual is below 1e-11 px or the step below
    // step_tolerance (parent units), and accept a root when its residual, converted to pixels, is below residual_tolerance_px, |det J| in
    // pixels^2 per parent unit^2 is above det_tolerance, and it lies on the element. A sample on
    // an element's boundary belongs to one side of it only (the top-left fill rule, decided within
    // 1e-10 px of the edge: Core/src/kernels/fill_rule.hpp); domain_tolerance (parent units) caps
    // that band, for every pathway, so that no root or barycentric lies further outside its domain.
    double step_tolerance = 1e-13;
    double residual_tolerance_px = 1e-8;
    double det_tolerance = 1e-12;
    double domain_tolerance = 1e-10;
    int max_newton_iterations = 24;
    // SetMaximumGeometricError: the largest error, in pixels, that the renderer may make in where
    // it shows a material point (geometry, and with it every interpolated attribute and uv: the
    // shading is evaluated at the parent coordinate the approximation shows) in exchange for speed.
    // 0 (the default) = exact: every curved element goes through Newton. With a tolerance, each
    // element takes the cheapest pathway whose proven error bound is below it: k-fold linear
    // subdivision into triangles (the tri3 kernel; k from the bound, up to 8), the bilinear quad4 of
    // a quadratic quadrilateral's corners, else Newton. Bounds: Core/src/pathways.hpp. >= 0, finite.
    double max_geometric_error_px = 0.0;

    bool operator==(const RenderOptions&) const = default;
};

// std::allocator, except that resize() leaves new doubles uninitialised: the raster loop writes
// every pixel of an image, and zeroing 12.8 MB first (a 1600 x 1000 frame) cost a tenth of a
// fast element's render. Cache-line aligned (oneTBB's cache-aligned allocation: plain
// operator new with std::align_val_t maps a fresh, page-faulting block for every frame), so that
// the resolve's streaming stores cover whole rows of an image whose width is a multiple of 8.
void* allocatePixels(std::size_t bytes);
void freePixels(void* p, std::size_t bytes) noexcept;
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
    T* allocate(std::size_t n) {
        if (n > std::allocator_traits<std::allocator<T>>::max_size(*this)) throw std::bad_array_new_length();
        return static_cast<T*>(allocatePixels(n * sizeof(T)));
    }
    void deallocate(T* p, std::size_t n) noexcept { freePixels(p, n * sizeof(T)); }
    template <class U>
    struct rebind {
        using other = UninitialisedAllocator<U>;
    };
    UninitialisedAllocator() = default;
    template <class U>
    UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        std::allocator_traits<std::allocator<T>>::construct(static_cast<std::allocator<T>&>(*this), p,
                                                            std::forward<Args>(args)...);
    }
};

using PixelValues = std::vector<double, UninitialisedAllocator<double>>;

// One rendered camera frame. Row 0 is the top of the sensor (OpenCV's row v = 0).
struct Image {
    int width = 0, height = 0, channels = 1;
    PixelValues values;  // (row * width + column) * channels + c

    // Truth arrays (RenderOptions::truth), per pixel, from the sub-sample nearest the pixel centre
    // (index S/2 on each axis): camera-space depth (+inf = background), mesh and element index (−1
    // = background) and the parent coordinate seen there.
    std::vector<double> depth;
    std::vector<std::int32_t> mesh_id;
    std::vector<std::int64_t> element_id;
    std::vector<double> parent;  // (xi, eta) pairs

    double at(int row, int column, int c = 0) const {
        return values[(static_cast<std::size_t>(row) * width + column) * channels + c];
    }
};

// Why an element is not rendered although it is in front of the camera.
enum class InadmissibleReason : std::uint8_t {
    // det J <= 0 somewhere in the parent domain: the surface folds over or degenerates there.
    // det J is the element's Jacobian projected on its own normal at the parent centroid,
    // (x_xi x x_eta) . n_c; decided by Bernstein bounds (geometry.cpp, pathways.hpp).
    NonPositiveJacobian,
    // The element reaches through the camera plane so close to the optical centre that no finite
    // subdivision separates its visible part from the part behind the camera.
    CameraPlane,
};

struct InadmissibleElement {
    std::int32_t mesh = 0;     // index into Scene::meshes
    std::int64_t element = 0;  // index in that mesh
    InadmissibleReason reason = InadmissibleReason::NonPositiveJacobian;
};

// What the renderer did with the elements: nothing is dropped silently.
struct RenderReport {
    std::int64_t elements = 0;            // elements in the scene
    std::int64_t behind_camera = 0;       // culled: entirely at or behind the camera plane
    std::int64_t back_facing = 0;         // culled by sec. 3.2's back-face test
    std::int64_t off_sensor = 0;          // culled: hull misses every tile
    std::int64_t degenerate = 0;          // skipped: zero projected area / det J <= 0 everywhere
    std::int64_t rasterised = 0;          // elements sent to the raster loop
    std::int64_t tile_overlaps = 0;       // element-tile overlaps after binning
    std::int64_t samples_tested = 0;      // sensor points that reached the exact test
    std::int64_t newton_failures = 0;     // Newton did not converge inside the hull
    std::int64_t invalid_sensor_points = 0;  // distortion inverse failed or folds (camera)
    // Inadmissible elements (not rendered, listed in inadmissible_elements in scene order).
    std::int64_t inadmissible = 0;
    std::vector<InadmissibleElement> inadmissible_elements;
    // Pathways of the rasterised elements (sec. "model only what a scene needs"): drawn as one or
    // more linear triangles (exactly straight, or within max_geometric_error_px), as the bilinear
    // quad4 of their corners (exact or within tolerance), or split into sub-cells each solved by
    // Newton because the element reaches behind the camera plane or its projection folds
    // (self-occlusion: the nearest sheet wins). The rest go through Newton whole.
    std::int64_t linear_elements = 0;
    std::int64_t bilinear_elements = 0;
    std::int64_t subdivided_elements = 0;
    // Quadrilaterals (quad4, or quad8/quad9 that are their corners' quad4) whose corners form a
    // parallelogram in camera space: closed-form homography instead of Newton.
    std::int64_t parallelogram_elements = 0;
    // Tolerance pathways only: the largest proven error bound (px) of the elements that used one.
    double max_error_bound_px = 0.0;
    double geometry_seconds = 0.0;
    double raster_seconds = 0.0;
};

struct RenderResult {
    Image image;
    RenderReport report;
};

// Cancellation and progress: `progress(fraction)` is called only on the thread that called render,
// between tiles; returning false cancels the render (workers stop at their next tile), which then
// throws Cancelled.
using ProgressCallback = std::function<bool(double)>;

using FrameSink = std::function<void(int frame, int camera, RenderResult&& result)>;

class Cancelled : public std::runtime_error {
public:
    Cancelled() : std::runtime_error("render cancelled") {}
};

// Prepared geometry kept between Renderer::render calls, for a caller that renders one frame per
// call and builds its Scene anew each time (the VTK filter: one time step per RequestData). Hold
// one per camera. A mesh is reused from the last render through this cache when the camera and
// options are the same and the mesh at that scene index is exactly the same as it is at the frame
// rendered (type, points, displacement, connectivity, shader with its arrays, texture texels; the
// name aside). A mesh is copied into the cache, with its prepared record (about what
// estimateMemory counts per job for it), once it looks the same two renders in a row (a hash);
// one that changes every render costs the hash and no memory. clear() frees what it holds.
// Concurrent renders through one cache are safe but take turns for the look-up.
class GeometryCache {
public:
    GeometryCache();
    ~GeometryCache();
    GeometryCache(GeometryCache&&) noexcept;
    GeometryCache& operator=(GeometryCache&&) noexcept;

    void clear();
    // Static meshes reused and prepared by renders through this cache so far.
    std::int64_t reused() const;
    std::int64_t prepared() const;
    // Bytes it holds now: each kept mesh's copy, its prepared record and its bins (what a memory
    // estimate of the next render through it must add; estimateMemory knows nothing of caches).
    std::size_t bytes() const;

    struct Impl;

private:
    friend class Renderer;
    std::unique_ptr<Impl> impl_;
};

// A renderer for one camera. It caches what depends only on the camera and options (the inverse
// distortion of every sensor point's tile bounds), so rendering a sequence reuses it.
class Renderer {
public:
    Renderer(Camera camera, RenderOptions options);  // throws InputError for bad options
    ~Renderer();
    Renderer(Renderer&&) noexcept;
    Renderer& operator=(Renderer&&) noexcept;

    // Renders `frame` (0-based; a static mesh ignores it). Throws InputError for a bad scene or
    // frame index, Cancelled if `progress` returns false.
    RenderResult render(const Scene& scene, int frame = 0, const ProgressCallback& progress = {}) const;
    // The same, reusing the static meshes that `cache` holds (GeometryCache); the result is
    // bit-identical to the render without it.
    RenderResult render(const Scene& scene, int frame, const ProgressCallback& progress, GeometryCache& cache) const;

    // Hands back an image the caller no longer needs: a later render of the same size writes into
    // its memory instead of mapping a fresh block and faulting it in page by page (a 1600 x 1000
    // frame is 3125 pages, a tenth of a fast element's render). Keeps at most two; thread-safe.
    void recycle(Image&& image) const;
    // Bytes of the images recycle() keeps: memory its next renders need not get anew (a memory
    // check of the next render counts them as available).
    std::size_t keptBytes() const;

    const Camera& camera() const;
    const RenderOptions& options() const;

    struct Impl;

private:
    friend void renderFrames(const Scene&, const std::vector<Camera>&, const RenderOptions&, const FrameSink&, int);
    friend RenderResult renderValidated(const Impl&, const Scene&, int, const ProgressCallback&,
                                        const detail::StaticMeshes*);
    std::unique_ptr<Impl> impl_;
};

// Every frame of the scene through every camera: the frame-camera job space. Jobs render
// concurrently (each also splitting its tiles over the same options.threads workers) while
// sink(frame, camera, result) receives the images one at a time, frame-major and in order (frame 0
// for every camera, then frame 1, ...), overlapped with the rendering of later jobs — the place to
// save them. At most `jobs_in_flight` images exist at once (0: twice the worker count), so memory
// stays flat however long the sequence. Images are bit-identical to Renderer::render's. Throws
// like Renderer::render; an exception from the sink stops the sequence.
void renderFrames(const Scene& scene, const std::vector<Camera>& cameras, const RenderOptions& options,
                  const FrameSink& sink, int jobs_in_flight = 0);

// Eq. 37: M_total ~ M_geom + M_frames + W M_thread, in bytes, for rendering every frame of
// `scene` through `cameras` with W = options.threads workers (0: this machine's cores).
// M_geom holds the scene's arrays plus, per job in flight, the prepared elements and tile bins;
// M_frames is every image of the sequence when `in_memory`, else the jobs in flight of
// renderFrames (0: its default); M_thread is one worker's tile-local buffers.
struct MemoryEstimate {
    std::size_t geometry = 0, frames = 0, per_thread = 0, threads = 0, total = 0;
};
MemoryEstimate estimateMemory(const Scene& scene, const std::vector<Camera>& cameras, const RenderOptions& options,
                              bool in_memory, int jobs_in_flight = 0);

// The SIMD instruction sets this machine supports, best first, as Highway names them (after
// restrictSimdTarget, those it left).
std::vector<std::string> simdTargets();

// The instruction set the SIMD kernels run on now: the first of simdTargets().
std::string activeSimdTarget();

// Restricts Highway's run-time dispatch to the instruction set `name` ("avx3" for AVX-512, "avx2",
// "sse4", case-insensitive) and the narrower ones, for every later render in this process: an
// AVX-512 machine then measures what an AVX2 one runs. An empty name lifts the restriction.
// Throws InputError naming the target when this machine (or this build) does not have it.
// Not thread-safe against renders in flight: call it before rendering. Without a call, the
// environment variable DICRASTER_SIMD_TARGET (same names) does the same, read once before the
// first render: the way to restrict the VTK filter in ParaView, pvpython or the CLI.
void restrictSimdTarget(const std::string& name);

}  // namespace dicraster
