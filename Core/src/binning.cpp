#include "binning.hpp"

#include <algorithm>
#include <cmath>

namespace dicraster::detail {
namespace {

// Margin (pixels) by which boxes are grown so that a sensor point on a box edge is never lost to
// rounding; larger than the raster loop's edge tolerance.
constexpr double kBoxMarginPx = 1e-8;

bool intersects(const Box2& a, const Box2& b) {
    return a.x0 <= b.x1 && b.x0 <= a.x1 && a.y0 <= b.y1 && b.y0 <= a.y1;
}

// Global sub-sample range [g0, g1] (inclusive) whose positions fall in [lo, hi], clamped to [0, n).
void sampleRange(double lo, double hi, int S, std::int64_t n, std::int64_t& g0, std::int64_t& g1) {
    const double a = std::ceil((lo - kBoxMarginPx + 0.5) * S - 0.5);
    const double b = std::floor((hi + kBoxMarginPx + 0.5) * S - 0.5);
    g0 = static_cast<std::int64_t>(std::clamp(a, 0.0, static_cast<double>(n)));
    g1 = static_cast<std::int64_t>(std::clamp(b, -1.0, static_cast<double>(n - 1)));
}

// Calls visit(tile, overlap-without-ids) for every tile the element's box reaches.
template <class Visit>
void forEachTile(const Box2& box, const TileGrid& grid, const DistortedTileBounds* distorted,
                 Visit&& visit) {
    const int S = grid.S;
    const int span = grid.tile * S;
    if (!distorted) {
        std::int64_t gx0, gx1, gy0, gy1;
        sampleRange(box.x0, box.x1, S, std::int64_t(grid.width) * S, gx0, gx1);
        sampleRange(box.y0, box.y1, S, std::int64_t(grid.height) * S, gy0, gy1);
        if (gx0 > gx1 || gy0 > gy1) return;
        for (std::int64_t ty = gy0 / span; ty <= gy1 / span; ++ty)
            for (std::int64_t tx = gx0 / span; tx <= gx1 / span; ++tx) {
                const std::int64_t bx = tx * span, by = ty * span;
                Overlap o{};
                o.x0 = static_cast<std::int32_t>(std::max(gx0, bx) - bx);
                o.y0 = static_cast<std::int32_t>(std::max(gy0, by) - by);
                o.x1 = static_cast<std::int32_t>(std::min(gx1 + 1, bx + span) - bx);
                o.y1 = static_cast<std::int32_t>(std::min(gy1 + 1, by + span) - by);
                visit(static_cast<int>(ty * grid.tiles_x + tx), o);
            }
        return;
    }
    const Box2 grown{box.x0 - kBoxMarginPx, box.y0 - kBoxMarginPx, box.x1 + kBoxMarginPx,
                     box.y1 + kBoxMarginPx};
    for (int ty = 0; ty < grid.tiles_y; ++ty) {
        if (!intersects(grown, distorted->rows[ty])) continue;
        for (int tx = 0; tx < grid.tiles_x; ++tx) {
            if (!intersects(grown, distorted->columns[tx])) continue;
            const int t = ty * grid.tiles_x + tx;
            if (!intersects(grown, distorted->tiles[t])) continue;
            int x0, y0, x1, y1;
            grid.pixels(t, x0, y0, x1, y1);
            visit(t, Overlap{0, 0, 0, 0, (x1 - x0) * S, (y1 - y0) * S});
        }
    }
}

template <class F>
void forEachElementBox(const PreparedMesh& mesh, F&& f) {
    std::visit(
        [&](const auto& elements) {
            for (std::size_t e = 0; e < elements.size(); ++e) f(static_cast<std::int32_t>(e), elements[e].box);
        },
        mesh.elements);
}

}  // namespace

TileBins binElements(const PreparedScene& scene, const TileGrid& grid, const DistortedTileBounds* distorted,
                     RenderReport& report, const std::vector<const TileBins*>& reuse) {
    TileBins bins;
    const int tiles = grid.tileCount();
    const auto meshes = static_cast<std::int32_t>(scene.meshes.size());
    auto reused = [&](std::int32_t m) -> const TileBins* {
        return static_cast<std::size_t>(m) < reuse.size() ? reuse[m] : nullptr;
    };
    std::vector<std::int64_t> counts(tiles, 0);
    // Pass 1: overlaps per tile.
    for (std::int32_t m = 0; m < meshes; ++m) {
        if (const TileBins* r = reused(m)) {
            for (int t : r->active) counts[t] += r->offsets[t + 1] - r->offsets[t];
            bins.off_sensor += r->off_sensor;
            continue;
        }
        forEachElementBox(scene.meshes[m], [&](std::int32_t, const Box2& box) {
            bool any = false;
            forEachTile(box, grid, distorted, [&](int t, const Overlap&) {
                ++counts[t];
                any = true;
            });
            bins.off_sensor += any ? 0 : 1;
        });
    }
    // Pass 2: offsets and the active tiles, one allocation each.
    bins.offsets.assign(tiles + 1, 0);
    for (int t = 0; t < tiles; ++t) {
        bins.offsets[t + 1] = bins.offsets[t] + counts[t];
        if (counts[t] > 0) bins.active.push_back(t);
    }
    bins.overlaps.resize(static_cast<std::size_t>(bins.offsets[tiles]));
    // Pass 3: fill, in scene order, so every tile sees its elements in the same order always (a
    // reused mesh's own bins are in that order too).
    std::vector<std::int64_t> cursor(bins.offsets.begin(), bins.offsets.end() - 1);
    for (std::int32_t m = 0; m < meshes; ++m) {
        if (const TileBins* r = reused(m)) {
            for (int t : r->active) {
                const auto first = r->overlaps.begin() + r->offsets[t], last = r->overlaps.begin() + r->offsets[t + 1];
                std::copy(first, last, bins.overlaps.begin() + cursor[t]);
                cursor[t] += last - first;
            }
            continue;
        }
        forEachElementBox(scene.meshes[m], [&](std::int32_t e, const Box2& box) {
            forEachTile(box, grid, distorted, [&](int t, Overlap o) {
                o.mesh = m;
                o.element = e;
                bins.overlaps[cursor[t]++] = o;
            });
        });
    }
    report.off_sensor += bins.off_sensor;
    report.tile_overlaps = static_cast<std::int64_t>(bins.overlaps.size());
    return bins;
}

TileBins binMesh(const PreparedMesh& mesh, std::int32_t m, const TileGrid& grid, const DistortedTileBounds* distorted) {
    // The scene's binning restricted to one mesh: a scene whose meshes before m are empty.
    PreparedScene alone;
    for (std::int32_t i = 0; i < m; ++i) alone.meshes.push_back(std::make_shared<PreparedMesh>());
    alone.meshes.push_back(std::shared_ptr<const PreparedMesh>(std::shared_ptr<const PreparedMesh>{}, &mesh));
    RenderReport unused;
    return binElements(alone, grid, distorted, unused);
}

}  // namespace dicraster::detail
