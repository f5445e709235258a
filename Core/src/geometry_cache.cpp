// GeometryCache (render.hpp): static meshes prepared once and reused across Renderer::render calls
// whose Scene is rebuilt every call, recognised by content rather than by address.
#include "binning.hpp"
#include "geometry.hpp"

#include <algorithm>
#include <functional>
#include <mutex>
#include <string_view>
#include <type_traits>

namespace dicraster {
namespace {

bool sameCamera(const Camera& a, const Camera& b) {
    const Intrinsics &p = a.intrinsics(), &q = b.intrinsics();
    return a.width() == b.width() && a.height() == b.height() && p.fx == q.fx && p.fy == q.fy && p.cx == q.cx &&
           p.cy == q.cy && p.skew == q.skew && a.pose().R == b.pose().R && a.pose().t == b.pose().t &&
           a.distortion().model() == b.distortion().model() &&
           a.distortion().coefficients() == b.distortion().coefficients();
}

bool sameTexture(const std::shared_ptr<const Texture>& a, const std::shared_ptr<const Texture>& b) {
    if (a == b) return true;
    return a && b && a->width() == b->width() && a->height() == b->height() && a->channels() == b->channels() &&
           a->texels() == b->texels();
}

bool sameShader(const Shader& a, const Shader& b) {
    if (a.index() != b.index()) return false;
    if (const auto* n = std::get_if<NodalShader>(&a)) {
        const auto& m = std::get<NodalShader>(b);
        return n->channels == m.channels && n->values == m.values;
    }
    if (const auto* t = std::get_if<TextureShader>(&a)) {
        const auto& u = std::get<TextureShader>(b);
        return t->kernel == u.kernel && t->evaluation == u.evaluation && t->uv == u.uv && sameTexture(t->texture, u.texture);
    }
    const auto& f = std::get<AnalyticShader>(a);
    const auto& g = std::get<AnalyticShader>(b);
    return f.function == g.function && f.domain == g.domain && f.parameters == g.parameters && f.uv == g.uv;
}

// The displacement prepareMesh applies to `mesh` at `frame` (a mesh holds its last frame), or null.
const std::vector<double>* displacementAt(const Mesh& mesh, int frame) {
    if (mesh.displacements.empty()) return nullptr;
    return &mesh.displacements[std::min<std::size_t>(static_cast<std::size_t>(frame), mesh.displacements.size() - 1)];
}

// `copy` (a cache entry: at most one displacement frame) is `mesh` as it is at `frame`. Exact, so
// that no collision can show a stale image; linear in the mesh, far below preparing it.
bool sameAtFrame(const Mesh& copy, const Mesh& mesh, int frame) {
    const std::vector<double>* d = displacementAt(mesh, frame);
    const bool same_displacement = d ? copy.displacements.size() == 1 && copy.displacements[0] == *d
                                     : copy.displacements.empty();
    return copy.type == mesh.type && same_displacement && copy.points == mesh.points &&
           copy.connectivity == mesh.connectivity && sameShader(copy.shader, mesh.shader);
}

template <class T>
std::size_t hashOf(const std::vector<T>& v) {
    return std::hash<std::string_view>{}(
        std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)));
}

// A fingerprint of the geometry at `frame` (points, displacement, connectivity): only a hint of
// whether a mesh is the same as last time, to decide whether keeping a copy is worth it.
std::size_t fingerprint(const Mesh& mesh, int frame) {
    std::size_t h = hashOf(mesh.points) ^ (hashOf(mesh.connectivity) * 0x9e3779b97f4a7c15ull);
    if (const std::vector<double>* d = displacementAt(mesh, frame)) h ^= hashOf(*d) * 0xc2b2ae3d27d4eb4full;
    return h;
}

template <class V>
std::size_t heldBytes(const V& v) {
    return v.capacity() * sizeof(typename V::value_type);
}

std::size_t meshBytes(const Mesh& m) {
    std::size_t b = heldBytes(m.points) + heldBytes(m.connectivity) + heldBytes(m.displacements) + m.name.capacity();
    for (const auto& d : m.displacements) b += heldBytes(d);
    std::visit(
        [&](const auto& sh) {
            using S = std::decay_t<decltype(sh)>;
            if constexpr (std::is_same_v<S, NodalShader>) b += heldBytes(sh.values);
            else b += heldBytes(sh.uv);  // a texture is shared with the scene, not copied
        },
        m.shader);
    return b;
}

// The prepared record's arrays (the texture sampler's small tables aside).
std::size_t preparedBytes(const detail::StaticMesh& s) {
    std::size_t b = sizeof(detail::PreparedMesh) + heldBytes(s.report.inadmissible_elements);
    if (const detail::PreparedMesh* p = s.prepared.get()) {
        b += heldBytes(p->attributes) + heldBytes(p->linear);
        std::visit([&](const auto& e) { b += heldBytes(e); }, p->elements);
        std::visit([&](const auto& c) { b += heldBytes(c); }, p->cells);
    }
    if (const detail::TileBins* t = s.bins.get())
        b += sizeof(detail::TileBins) + heldBytes(t->offsets) + heldBytes(t->overlaps) + heldBytes(t->active);
    return b;
}

}  // namespace

// One static mesh's copy and its prepared record, which points into the copy (analytic shader,
// texture): renders hold the entry through the record's aliasing pointer, so replacing it in the
// cache never frees what a render in flight still reads.
struct CacheEntry {
    Mesh mesh;
    detail::StaticMesh prepared;
};

// Per scene index: the entry held, or only the fingerprint of what was there last time. A mesh
// is copied into the cache the second time in a row it looks the same, so a mesh that changes
// every call (the usual deforming specimen) costs a hash and no memory.
struct CacheSlot {
    std::shared_ptr<CacheEntry> entry;
    std::optional<std::size_t> last_fingerprint;
};

struct GeometryCache::Impl {
    std::mutex mutex;
    std::optional<Camera> camera;
    RenderOptions options;
    std::vector<CacheSlot> slots;
    std::int64_t reused = 0, prepared = 0;
};

GeometryCache::GeometryCache() : impl_(std::make_unique<Impl>()) {}
GeometryCache::~GeometryCache() = default;
GeometryCache::GeometryCache(GeometryCache&&) noexcept = default;
GeometryCache& GeometryCache::operator=(GeometryCache&&) noexcept = default;

void GeometryCache::clear() {
    const std::lock_guard lock(impl_->mutex);
    impl_->slots.clear();
    impl_->camera.reset();
}

std::int64_t GeometryCache::reused() const {
    const std::lock_guard lock(impl_->mutex);
    return impl_->reused;
}

std::int64_t GeometryCache::prepared() const {
    const std::lock_guard lock(impl_->mutex);
    return impl_->prepared;
}

std::size_t GeometryCache::bytes() const {
    const std::lock_guard lock(impl_->mutex);
    std::size_t b = heldBytes(impl_->slots);
    for (const CacheSlot& slot : impl_->slots)
        if (slot.entry) b += sizeof(CacheEntry) + meshBytes(slot.entry->mesh) + preparedBytes(slot.entry->prepared);
    return b;
}

namespace detail {

StaticMeshes cachedStaticMeshes(GeometryCache::Impl& cache, const Scene& scene, int frame, const Camera& camera,
                                const RenderOptions& options, const Box2* ideal_sensor, const TileGrid& grid,
                                const DistortedTileBounds* distorted) {
    const std::lock_guard lock(cache.mutex);
    if (!cache.camera || !sameCamera(*cache.camera, camera) || !(cache.options == options)) {
        cache.slots.clear();
        cache.camera = camera;
        cache.options = options;
    }
    cache.slots.resize(scene.meshes.size());
    StaticMeshes statics;
    statics.meshes.resize(scene.meshes.size());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        CacheSlot& slot = cache.slots[m];
        if (slot.entry && sameAtFrame(slot.entry->mesh, mesh, frame)) {
            ++cache.reused;
        } else {
            const std::size_t h = fingerprint(mesh, frame);
            const bool keep = slot.last_fingerprint == h;
            slot.last_fingerprint = h;
            slot.entry.reset();
            if (!keep) continue;  // prepared with the frame, as without a cache
            auto entry = std::make_shared<CacheEntry>();
            entry->mesh.type = mesh.type;
            entry->mesh.points = mesh.points;
            entry->mesh.connectivity = mesh.connectivity;
            if (const std::vector<double>* d = displacementAt(mesh, frame)) entry->mesh.displacements = {*d};
            entry->mesh.shader = mesh.shader;
            entry->prepared = prepareStaticMesh(entry->mesh, m, camera, options, ideal_sensor);
            // The grid and distortion bounds follow from the camera and options, like the record.
            entry->prepared.bins = std::make_shared<const TileBins>(
                binMesh(*entry->prepared.prepared, static_cast<std::int32_t>(m), grid, distorted));
            slot.entry = std::move(entry);
            ++cache.prepared;
        }
        statics.meshes[m] = StaticMesh{std::shared_ptr<const PreparedMesh>(slot.entry, slot.entry->prepared.prepared.get()),
                                       slot.entry->prepared.report,
                                       std::shared_ptr<const TileBins>(slot.entry, slot.entry->prepared.bins.get())};
    }
    return statics;
}

}  // namespace detail
}  // namespace dicraster
