#include <dicraster/render.hpp>
#include <dicraster/memory.hpp>

#include "binning.hpp"
#include "geometry.hpp"
#include "raster.hpp"
#include "sensor.hpp"

#include <hwy/targets.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/cache_aligned_allocator.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iterator>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>

namespace dicraster {

void* allocatePixels(std::size_t bytes) { return tbb::cache_aligned_allocator<char>().allocate(bytes); }
void freePixels(void* p, std::size_t bytes) noexcept {
    tbb::cache_aligned_allocator<char>().deallocate(static_cast<char*>(p), bytes);
}
namespace {

void validateOptions(const RenderOptions& o) {
    auto fail = [](const std::string& what) { throw InputError("render options: " + what); };
    if (o.subsampling < 1 || o.subsampling > 64)
        fail("subsampling must be between 1 and 64 (got " + std::to_string(o.subsampling) + ")");
    if (o.tile_size < 0) fail("tile_size must be >= 0 (got " + std::to_string(o.tile_size) + ")");
    if (o.threads < 0) fail("threads must be >= 0 (got " + std::to_string(o.threads) + ")");
    if (!std::isfinite(o.background)) fail("background is not finite");
    // The resolve sums up to 64^2 sub-samples: a background near DBL_MAX would overflow to inf.
    if (std::fabs(o.background) > 1e300) fail("background is too large (|value| > 1e300)");
    for (auto [name, v] : {std::pair{"step_tolerance", o.step_tolerance},
                           std::pair{"residual_tolerance_px", o.residual_tolerance_px},
                           std::pair{"det_tolerance", o.det_tolerance},
                           std::pair{"domain_tolerance", o.domain_tolerance}})
        if (!(v >= 0.0) || !std::isfinite(v)) fail(std::string(name) + " must be finite and >= 0");
    if (o.max_newton_iterations < 1) fail("max_newton_iterations must be >= 1");
    if (!(o.max_geometric_error_px >= 0.0) || !std::isfinite(o.max_geometric_error_px))
        fail("max_geometric_error_px must be finite and >= 0 (0 = exact)");
}

int automaticTileSize(int S) { return std::max(4, 64 / S); }

// A static mesh (no displacements) is the same in every frame: renderFrames prepares it once per
// camera and every frame's render shares that record, when there is more than one frame to share it.
// Pathway::Linear vertices an element may store (0 without a geometric tolerance).
std::size_t linearVertexBound(ElementType type, const RenderOptions& options) {
    if (!(options.max_geometric_error_px > 0.0) || type == ElementType::Tri3) return 0;
    constexpr std::size_t k = detail::kMaxLinearLevel;
    const bool triangle = type == ElementType::Tri6;
    return triangle ? (k + 1) * (k + 2) / 2 : (k + 1) * (k + 1);
}

bool reusesStaticGeometry(const Scene& scene) {
    return scene.frameCount() > 1 &&
           std::any_of(scene.meshes.begin(), scene.meshes.end(), [](const Mesh& m) { return m.displacements.empty(); });
}

}  // namespace

struct Renderer::Impl {
    Camera camera;
    RenderOptions options;
    detail::TileGrid grid;
    std::optional<detail::DistortedTileBounds> distorted;
    // Where a distorted camera's valid sensor points lie in ideal raster space: elements that reach
    // the camera plane are clipped to it.
    std::optional<detail::Box2> ideal_sensor;
    // The raster loop's tile buffers, one set per worker thread, kept from render to render so that
    // a frame does not allocate and fault them in again. Concurrent renders through this renderer
    // (renderFrames) share them safely: a worker uses its set for one whole tile, and rasterTile
    // never waits on other tasks, so no other tile runs on that thread in between.
    mutable tbb::enumerable_thread_specific<detail::TileScratch> scratch;
    // Images handed back by recycle(), reused by the next renders of their size.
    mutable std::mutex spare_mutex;
    mutable std::vector<Image> spare;

    // An image of this camera's size for `channels` and `truth`: a recycled one when it fits.
    Image takeImage(int channels, bool truth) const {
        Image image;
        {
            const std::lock_guard lock(spare_mutex);
            const auto fits = std::find_if(spare.begin(), spare.end(), [&](const Image& s) {
                return s.channels == channels && s.depth.empty() == !truth;
            });
            if (fits != spare.end()) {
                image = std::move(*fits);
                spare.erase(fits);
            }
        }
        image.width = camera.width();
        image.height = camera.height();
        image.channels = channels;
        const std::size_t pixels = static_cast<std::size_t>(image.width) * image.height;
        image.values.resize(pixels * channels);
        if (truth) {
            image.depth.resize(pixels);
            image.mesh_id.resize(pixels);
            image.element_id.resize(pixels);
            image.parent.resize(2 * pixels);
        }
        return image;
    }

    Impl(Camera c, RenderOptions o)
        : camera(std::move(c)),
          options(o),
          grid(camera.width(), camera.height(), o.subsampling,
               o.tile_size > 0 ? o.tile_size : automaticTileSize(o.subsampling)) {
        if (!camera.isDistorted()) return;
        distorted = detail::computeDistortedTileBounds(camera, grid, options.threads);
        for (const detail::Box2& b : distorted->rows)
            if (b.x0 <= b.x1 && b.y0 <= b.y1)
                ideal_sensor = ideal_sensor ? detail::Box2{std::min(ideal_sensor->x0, b.x0), std::min(ideal_sensor->y0, b.y0),
                                                           std::max(ideal_sensor->x1, b.x1), std::max(ideal_sensor->y1, b.y1)}
                                            : b;
    }
    const detail::Box2* idealSensor() const { return ideal_sensor ? &*ideal_sensor : nullptr; }

    // Bytes of the recycled images kept for the next renders (they need no new memory).
    std::size_t spareBytes() const {
        const std::lock_guard lock(spare_mutex);
        std::size_t bytes = 0;
        for (const Image& s : spare)
            bytes += s.values.capacity() * sizeof(double) + s.depth.capacity() * sizeof(double) +
                     s.mesh_id.capacity() * sizeof(std::int32_t) + s.element_id.capacity() * sizeof(std::int64_t) +
                     s.parent.capacity() * sizeof(double);
        return bytes;
    }

    // Refuses (InsufficientMemory, before anything is allocated) a render of `scene` that would not
    // fit in the memory this machine has, counting the kept images as available; and reports a
    // std::bad_alloc that still happens with the numbers instead of its one word.
    template <class Render>
    RenderResult guarded(const Scene& scene, Render&& render) const {
        const MemoryEstimate needed = estimateMemory(scene, {camera}, options, false, 1);
        AvailableMemory available = availableMemoryFor(needed.total);
        available.bytes += spareBytes();
        const std::string what = "the render of a " + std::to_string(camera.width()) + " x " +
                                 std::to_string(camera.height()) + " px camera";
        requireMemory(needed, what, options, available);
        try {
            return render();
        } catch (const std::bad_alloc&) {
            throw InsufficientMemory(what + " ran out of memory (std::bad_alloc) although it was estimated at about " +
                                         formatBytes(needed.total) + " (" + std::to_string(needed.total) +
                                         " bytes) with " + formatBytes(available.bytes) + " available (" +
                                         available.source + "); lower the image size, sub-sampling or threads",
                                     needed.total, available.bytes);
        }
    }
};

namespace {
void applySimdTargetFromEnvironment();  // DICRASTER_SIMD_TARGET: with restrictSimdTarget, below
}

Renderer::Renderer(Camera camera, RenderOptions options) {
    validateOptions(options);
    applySimdTargetFromEnvironment();
    impl_ = std::make_unique<Impl>(std::move(camera), options);
}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const Camera& Renderer::camera() const { return impl_->camera; }

void Renderer::recycle(Image&& image) const {
    constexpr std::size_t kKept = 2;
    const std::size_t pixels = static_cast<std::size_t>(impl_->camera.width()) * impl_->camera.height();
    if (image.values.size() != pixels * static_cast<std::size_t>(image.channels)) return;  // not this camera's
    const std::lock_guard lock(impl_->spare_mutex);
    if (impl_->spare.size() < kKept) impl_->spare.push_back(std::move(image));
}
const RenderOptions& Renderer::options() const { return impl_->options; }
std::size_t Renderer::keptBytes() const { return impl_->spareBytes(); }

RenderResult Renderer::render(const Scene& scene, int frame, const ProgressCallback& progress) const {
    validate(scene);
    return impl_->guarded(scene, [&] {
        RenderResult result;
        tbb::task_arena arena(impl_->options.threads > 0 ? impl_->options.threads : tbb::task_arena::automatic);
        arena.execute([&] { result = renderValidated(*impl_, scene, frame, progress, nullptr); });
        return result;
    });
}

RenderResult Renderer::render(const Scene& scene, int frame, const ProgressCallback& progress,
                              GeometryCache& cache) const {
    validate(scene);
    return impl_->guarded(scene, [&] {
        RenderResult result;
        tbb::task_arena arena(impl_->options.threads > 0 ? impl_->options.threads : tbb::task_arena::automatic);
        arena.execute([&] {
            // The look-up (exact comparison, and preparation where the cache takes a mesh in) is geometry time.
            const auto t0 = std::chrono::steady_clock::now();
            const detail::StaticMeshes statics = detail::cachedStaticMeshes(
                *cache.impl_, scene, frame, impl_->camera, impl_->options, impl_->idealSensor(), impl_->grid,
                impl_->distorted ? &*impl_->distorted : nullptr);
            const double lookup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            result = renderValidated(*impl_, scene, frame, progress, &statics);
            result.report.geometry_seconds += lookup;
        });
        return result;
    });
}

// The render of one frame for a validated scene, inside the caller's task arena: Renderer::render
// gives it one of its own, renderFrames runs many of these concurrently in one, reusing `statics`
// (the static meshes prepared once for this renderer).
RenderResult renderValidated(const Renderer::Impl& im, const Scene& scene, int frame, const ProgressCallback& progress,
                             const detail::StaticMeshes* statics) {
    using clock = std::chrono::steady_clock;
    if (frame < 0 || frame >= scene.frameCount())
        throw InputError("frame " + std::to_string(frame) + " is out of range (the scene has " +
                         std::to_string(scene.frameCount()) + " frames)");
    const RenderOptions& opt = im.options;
    RenderResult result;
    RenderReport& report = result.report;
    result.image = im.takeImage(scene.channels(), opt.truth);
    Image& image = result.image;

    const auto t0 = clock::now();
    const detail::PreparedScene prepared =
        detail::prepareScene(scene, frame, im.camera, opt, report, im.idealSensor(), statics);
    std::vector<const detail::TileBins*> reuse_bins(statics ? statics->meshes.size() : 0, nullptr);
    for (std::size_t m = 0; m < reuse_bins.size(); ++m)
        if (statics->meshes[m]) reuse_bins[m] = statics->meshes[m]->bins.get();
    const detail::TileBins bins =
        detail::binElements(prepared, im.grid, im.distorted ? &*im.distorted : nullptr, report, reuse_bins);
    std::int64_t prepared_count = 0;
    for (std::size_t m = 0; m < prepared.meshes.size(); ++m)
        prepared_count += std::visit([](const auto& e) { return static_cast<std::int64_t>(e.size()); },
                                     prepared.meshes[m].elements);
    report.rasterised = prepared_count - report.off_sensor;
    report.invalid_sensor_points = im.distorted ? im.distorted->invalid_samples : 0;
    const auto t1 = clock::now();

    const auto& K = im.camera.intrinsics();
    const detail::RasterContext ctx{
        im.camera, im.grid, prepared, bins,
        NewtonSettings{.step_tolerance = opt.step_tolerance,
                       .residual_tolerance_px = opt.residual_tolerance_px,
                       .det_tolerance = opt.det_tolerance,
                       .max_iterations = opt.max_newton_iterations,
                       .focal = std::max(K.fx, K.fy)},
        detail::FillRule{.fx = K.fx, .fy = K.fy, .skew = K.skew, .domain_tolerance = opt.domain_tolerance},
        opt.background, opt.truth, opt.simd, opt.depth_test};

    const int tiles = im.grid.tileCount();
    std::vector<std::uint8_t> is_active(tiles, 0);
    for (int t : bins.active) is_active[t] = 1;
    tbb::enumerable_thread_specific<detail::TileCounters> counters;
    std::atomic<bool> cancelled{false};
    std::atomic<int> done{0};
    const auto caller = std::this_thread::get_id();

    // Tiles in dynamic grains of one: tile costs vary by orders of magnitude across an image.
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int>& range) {
        for (int t = range.begin(); t != range.end(); ++t) {
            if (cancelled.load(std::memory_order_relaxed)) return;
            if (is_active[t]) {
                detail::TileScratch& s = im.scratch.local();
                s.counters = {};
                detail::rasterTile(ctx, t, s, image);
                detail::TileCounters& c = counters.local();
                c.samples_tested += s.counters.samples_tested;
                c.newton_failures += s.counters.newton_failures;
            } else
                detail::fillBackground(ctx, t, image);
            const int finished = done.fetch_add(1, std::memory_order_relaxed) + 1;
            if (progress && std::this_thread::get_id() == caller &&
                !progress(static_cast<double>(finished) / tiles))
                cancelled.store(true);
        }
    });
    if (cancelled.load()) throw Cancelled();
    for (const auto& c : counters) {
        report.samples_tested += c.samples_tested;
        report.newton_failures += c.newton_failures;
    }
    const auto t2 = clock::now();
    report.geometry_seconds = std::chrono::duration<double>(t1 - t0).count();
    report.raster_seconds = std::chrono::duration<double>(t2 - t1).count();
    return result;
}

void renderFrames(const Scene& scene, const std::vector<Camera>& cameras, const RenderOptions& options,
                  const FrameSink& sink, int jobs_in_flight) {
    validate(scene);
    if (options.memory_budget > 0) {
        const MemoryEstimate m = estimateMemory(scene, cameras, options, false, jobs_in_flight);
        if (m.total > options.memory_budget)
            throw InputError("the sequence needs about " + std::to_string(m.total >> 20) +
                             " MiB even when streamed (geometry " + std::to_string(m.geometry >> 20) +
                             " MiB, images in flight " + std::to_string(m.frames >> 20) + " MiB, " +
                             std::to_string(m.threads) + " workers x " + std::to_string(m.per_thread >> 20) +
                             " MiB), over the memory budget of " + std::to_string(options.memory_budget >> 20) +
                             " MiB; fewer jobs in flight, fewer threads or smaller tiles reduce it");
    }
    if (!cameras.empty()) {
        const auto largest = std::max_element(cameras.begin(), cameras.end(), [](const Camera& a, const Camera& b) {
            return static_cast<double>(a.width()) * a.height() < static_cast<double>(b.width()) * b.height();
        });
        requireMemory(estimateMemory(scene, cameras, options, false, jobs_in_flight),
                      "the sequence of " + std::to_string(scene.frameCount()) + " frames through " +
                          std::to_string(cameras.size()) + " camera(s) (camera " +
                          std::to_string(largest - cameras.begin()) + " the largest, " +
                          std::to_string(largest->width()) + " x " + std::to_string(largest->height()) + " px)",
                      options);
    }
    std::vector<Renderer> renderers;
    renderers.reserve(cameras.size());
    for (const Camera& c : cameras) renderers.emplace_back(c, options);
    const int count = scene.frameCount() * static_cast<int>(renderers.size());
    if (count == 0) return;
    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
    const int live = jobs_in_flight > 0 ? jobs_in_flight : 2 * arena.max_concurrency();
    // The first exception of a render or of the sink. A filter that throws cancels the
    // pipeline, which then leaks the images in flight between stages (LeakSanitizer on
    // JobSpaceMatchesSingleRenders); instead, no new job is issued, the ones in flight drain
    // past the sink, and the exception is rethrown once the pipeline is done.
    std::exception_ptr failure;
    std::mutex failure_mutex;
    std::atomic<bool> failed{false};
    auto fail = [&] {
        const std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        failed.store(true);
    };
    // Read-only once built, so the concurrent jobs share them without locks.
    std::vector<detail::StaticMeshes> statics(reusesStaticGeometry(scene) ? renderers.size() : 0);
    arena.execute([&] {
        tbb::parallel_for(std::size_t{0}, statics.size(), [&](std::size_t c) {
            const Renderer::Impl& im = *renderers[c].impl_;
            statics[c] = detail::prepareStaticMeshes(scene, im.camera, im.options, im.idealSensor());
            for (std::size_t m = 0; m < statics[c].meshes.size(); ++m)
                if (auto& s = statics[c].meshes[m])
                    s->bins = std::make_shared<const detail::TileBins>(detail::binMesh(
                        *s->prepared, static_cast<std::int32_t>(m), im.grid, im.distorted ? &*im.distorted : nullptr));
        });
        int next = 0;
        // Three stages: issue frame-camera jobs in order; render them concurrently (each render's
        // tiles share the same workers); hand them to the sink serially and in order. The token
        // limit bounds how many images exist at once, so memory stays flat over any sequence.
        tbb::parallel_pipeline(
            static_cast<std::size_t>(live),
            tbb::make_filter<void, int>(tbb::filter_mode::serial_in_order,
                                        [&](tbb::flow_control& fc) {
                                            if (next == count || failed.load()) {
                                                fc.stop();
                                                return 0;
                                            }
                                            return next++;
                                        }) &
                tbb::make_filter<int, std::pair<int, RenderResult>>(
                    tbb::filter_mode::parallel,
                    [&](int job) {
                        const int cams = static_cast<int>(renderers.size());
                        const int c = job % cams;
                        std::pair<int, RenderResult> out{job, {}};
                        if (failed.load()) return out;
                        try {
                            out.second = renderValidated(*renderers[c].impl_, scene, job / cams, {},
                                                         statics.empty() ? nullptr : &statics[c]);
                        } catch (...) {
                            fail();
                        }
                        return out;
                    }) &
                tbb::make_filter<std::pair<int, RenderResult>, void>(
                    tbb::filter_mode::serial_in_order, [&](std::pair<int, RenderResult> done) {
                        if (failed.load()) return;
                        const int cams = static_cast<int>(renderers.size());
                        try {
                            sink(done.first / cams, done.first % cams, std::move(done.second));
                            // A sink that saved the image and left it here: its memory serves a later job.
                            renderers[static_cast<std::size_t>(done.first % cams)].recycle(std::move(done.second.image));
                        } catch (...) {
                            fail();
                        }
                    }));
    });
    if (failure) std::rethrow_exception(failure);
}

MemoryEstimate estimateMemory(const Scene& scene, const std::vector<Camera>& cameras, const RenderOptions& options,
                              bool in_memory, int jobs_in_flight) {
    MemoryEstimate m;
    m.threads = options.threads > 0 ? static_cast<std::size_t>(options.threads)
                                    : static_cast<std::size_t>(tbb::this_task_arena::max_concurrency());
    const std::size_t live = jobs_in_flight > 0 ? static_cast<std::size_t>(jobs_in_flight) : 2 * m.threads;
    const std::size_t channels = static_cast<std::size_t>(scene.channels());
    // M_geom: the caller's arrays, then per live job the camera-space nodes, prepared elements
    // (the largest record, quad9's, bounds them all) with gathered attributes and, with a
    // geometric tolerance, their Pathway::Linear vertices (at the finest subdivision), and the
    // bins (about four tile overlaps per element). Not counted: Pathway::Cells sub-cells (one
    // prepared record, ~1 KB, each), which only elements reaching the camera plane or whose
    // projection folds get. Their worst case, 4^kFoldDepth = 64 cells for a fold and
    // 4^kPlaneDepth = 16384 at the camera plane, would swamp the estimate for what real scenes
    // emit: the halving stops at cells off the frustum, so at the camera plane only cells near
    // the optical centre are split, and test_render's CrossingTheCameraPlane scenes emit 1-4
    // cells per subdivided element (tri6, quad4/8/9, 1x1 to 8x8 elements, 1600 x 1000 sensor).
    // A static mesh that renderFrames prepares and bins once per camera (reusesStaticGeometry)
    // counts its prepared elements and its own bins once per camera instead of per job; its
    // camera-space nodes (freed after preparation) and its share of every job's bins stay per job.
    const bool reuse = reusesStaticGeometry(scene);
    std::size_t arrays = 0, per_job = 0, per_camera = 0;
    for (const Mesh& mesh : scene.meshes) {
        arrays += mesh.points.size() * sizeof(double) + mesh.connectivity.size() * sizeof(std::int64_t);
        for (const auto& d : mesh.displacements) arrays += d.size() * sizeof(double);
        const std::size_t stride = std::visit(
            [](const auto& sh) -> std::size_t {
                using S = std::decay_t<decltype(sh)>;
                if constexpr (std::is_same_v<S, NodalShader>) return sh.channels;
                else if constexpr (std::is_same_v<S, TextureShader>) return 2;
                else return sh.domain == AnalyticDomain::Texture ? 2 : 0;
            },
            mesh.shader);
        arrays += static_cast<std::size_t>(mesh.nodeCount()) * stride * sizeof(double);
        if (const auto* tex = std::get_if<TextureShader>(&mesh.shader); tex && tex->texture)
            arrays += tex->texture->texels().size() * sizeof(double);
        const auto elements = static_cast<std::size_t>(mesh.elementCount());
        const std::size_t prepared = elements * (sizeof(detail::PreparedElement<ElementType::Quad9>) +
                                                 static_cast<std::size_t>(nodeCount(mesh.type)) * stride * sizeof(double) +
                                                 linearVertexBound(mesh.type, options) * sizeof(detail::LinearVertex));
        // A shared static mesh also keeps its own bins per camera (and every job's bins hold a copy).
        per_job += static_cast<std::size_t>(mesh.nodeCount()) * 3 * sizeof(double) + elements * 4 * sizeof(detail::Overlap);
        (reuse && mesh.displacements.empty() ? per_camera : per_job) +=
            prepared + (reuse && mesh.displacements.empty() ? elements * 4 * sizeof(detail::Overlap) : 0);
    }
    m.geometry = arrays + live * per_job + cameras.size() * per_camera;
    // M_frames: one image is its values plus, with truth arrays, depth, ids and parent coordinates.
    std::size_t image_bytes = 0;
    int tile_pixels = options.tile_size > 0 ? options.tile_size : automaticTileSize(std::max(1, options.subsampling));
    for (const Camera& c : cameras) {
        const std::size_t pixels = static_cast<std::size_t>(c.width()) * c.height();
        image_bytes = std::max(image_bytes, pixels * (channels * sizeof(double) +
                                                      (options.truth ? 2 * sizeof(double) + sizeof(double) +
                                                                           sizeof(std::int64_t) + sizeof(std::int32_t)
                                                                     : 0)));
    }
    const std::size_t jobs = static_cast<std::size_t>(scene.frameCount()) * cameras.size();
    m.frames = image_bytes * (in_memory ? jobs : std::min(jobs, live));
    // M_thread: the tile-local buffers of sensor.hpp / kernels/tile_scratch.hpp per sub-sample.
    const std::size_t samples = static_cast<std::size_t>(tile_pixels) * tile_pixels *
                                static_cast<std::size_t>(options.subsampling) * options.subsampling;
    const std::size_t per_sample = 4 * sizeof(double) + 1                 // q, x_n, valid
                                   + 3 * sizeof(double) + sizeof(std::int32_t)  // depth, xi, eta, winner
                                   + channels * sizeof(double)                  // shaded values
                                   + 6 * sizeof(double) + sizeof(std::size_t)   // Newton batch
                                   + 2 * sizeof(double) + sizeof(std::size_t);  // texture batch
    m.per_thread = samples * per_sample;
    m.total = m.geometry + m.frames + m.threads * m.per_thread;
    return m;
}

namespace {
std::once_flag simd_target_from_environment;

// Highway's names of the targets it dispatches to now, best first.
std::vector<std::string> dispatchedTargetNames() {
    std::vector<std::string> names;
    for (std::int64_t t : hwy::SupportedAndGeneratedTargets()) names.emplace_back(hwy::TargetName(t));
    return names;
}
std::atomic<bool> simd_target_chosen{false};  // restrictSimdTarget was called: it wins over the environment

// DICRASTER_SIMD_TARGET (avx3, avx2 or sse4) restricts the dispatch as restrictSimdTarget does, for
// the programs that cannot call it: the VTK filter in ParaView, pvpython and pvbatch scripts, the
// CLI. Read once, before the first render or target query. An unknown or unavailable target
// throws InputError from there (a Renderer's constructor: the filter reports it), every time.
void applySimdTargetFromEnvironment() {
    if (simd_target_chosen.load()) return;
    std::call_once(simd_target_from_environment, [] {
        const char* name = std::getenv("DICRASTER_SIMD_TARGET");
        if (name && *name) restrictSimdTarget(name);
        simd_target_chosen.store(false);  // the environment's choice, not an explicit one
    });
}
}  // namespace

std::vector<std::string> simdTargets() {
    applySimdTargetFromEnvironment();
    return dispatchedTargetNames();
}

std::string activeSimdTarget() {
    const std::vector<std::string> names = simdTargets();
    return names.empty() ? std::string("none") : names.front();
}

void restrictSimdTarget(const std::string& name) {
    hwy::SetSupportedTargetsForTest(0);  // the machine's own set, against which `name` is checked
    if (name.empty()) {
        simd_target_chosen.store(true);
        return;
    }
    std::string key;
    for (char c : name) key += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    // Highway's bits: a smaller bit is a wider (better) target; the restriction keeps `name` and
    // every target above its bit (the narrower ones, which dispatch falls back to).
    const std::pair<const char*, std::int64_t> known[] = {{"avx3", HWY_AVX3}, {"avx512", HWY_AVX3},
                                                          {"avx2", HWY_AVX2}, {"sse4", HWY_SSE4}};
    const auto it = std::find_if(std::begin(known), std::end(known), [&](const auto& k) { return key == k.first; });
    if (it == std::end(known))
        throw InputError("unknown SIMD target '" + name + "' (known: avx3, avx2, sse4)");
    const std::int64_t bit = it->second;
    const std::int64_t available = hwy::SupportedTargets() & HWY_TARGETS;
    if (!(available & bit)) {
        std::string have;
        for (const std::string& t : dispatchedTargetNames())  // not simdTargets(): it may be calling us
            have += (have.empty() ? "" : ", ") + t;
        throw InputError("SIMD target '" + name + "' is not available on this machine or in this build (it has: " +
                         have + ")");
    }
    // Keep `bit` and every narrower target (larger bits); drop the wider ones (smaller bits).
    hwy::SetSupportedTargetsForTest(available & ~(bit - 1));
    simd_target_chosen.store(true);
}

}  // namespace dicraster
