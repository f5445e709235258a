#include "sensor.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <limits>

namespace dicraster::detail {

TileGrid::TileGrid(int w, int h, int subsampling, int tile_pixels)
    : width(w), height(h), S(subsampling), tile(tile_pixels) {
    tiles_x = (width + tile - 1) / tile;
    tiles_y = (height + tile - 1) / tile;
}

void TileGrid::pixels(int t, int& x0, int& y0, int& x1, int& y1) const {
    const int tx = t % tiles_x, ty = t / tiles_x;
    x0 = tx * tile;
    y0 = ty * tile;
    x1 = std::min(width, x0 + tile);
    y1 = std::min(height, y0 + tile);
}

namespace {

// No distortion: the sensor points are already in ideal raster space (no solve), a regular grid
// whose rows repeat the first row's x; rows are copies, which this runs for every tile of every
// frame. The values are those of the per-sample formulas below (eq. 15).
void mapRegularTileSamples(int S, TileSamples& out) {
    const auto nx = static_cast<std::size_t>(out.nx);
    double* qx0 = out.qx.data();
    for (std::size_t i = 0; i < nx; ++i) qx0[i] = samplePosition(out.gx0 + static_cast<int>(i), S);
    for (int j = 0; j < out.ny; ++j) {
        const std::size_t row = static_cast<std::size_t>(j) * nx;
        std::fill_n(out.qy.data() + row, nx, samplePosition(out.gy0 + j, S));
        if (j > 0) std::copy_n(qx0, nx, out.qx.data() + row);
    }
    std::fill(out.valid.begin(), out.valid.end(), std::uint8_t{1});
    out.normalised = false;
}

}  // namespace

void TileSamples::ensureNormalised() {
    if (normalised) return;
    normalised = true;
    const auto n = static_cast<std::size_t>(nx);
    const double yn_first = (qy[0] - K.cy) / K.fy;
    for (std::size_t i = 0; i < n; ++i) xn[i] = (qx[i] - K.cx - K.skew * yn_first) / K.fx;
    for (int j = 0; j < ny; ++j) {
        const std::size_t row = static_cast<std::size_t>(j) * n;
        const double yn_row = (qy[row] - K.cy) / K.fy;
        std::fill_n(yn.data() + row, n, yn_row);
        if (j == 0) continue;
        if (K.skew == 0.0) {
            std::copy_n(xn.data(), n, xn.data() + row);
        } else {
            for (std::size_t i = 0; i < n; ++i) xn[row + i] = (qx[i] - K.cx - K.skew * yn_row) / K.fx;
        }
    }
}

void mapTileSamples(const Camera& camera, const TileGrid& grid, int tile, TileSamples& out) {
    int x0, y0, x1, y1;
    grid.pixels(tile, x0, y0, x1, y1);
    const int S = grid.S;
    out.gx0 = x0 * S;
    out.gy0 = y0 * S;
    out.S = S;
    out.nx = (x1 - x0) * S;
    out.ny = (y1 - y0) * S;
    const std::size_t count = static_cast<std::size_t>(out.nx) * out.ny;
    const std::size_t padded = count + kLanePad;
    out.qx.resize(padded), out.qy.resize(padded), out.xn.resize(padded), out.yn.resize(padded);
    out.valid.resize(count);
    out.invalid = 0;
    const auto& K = camera.intrinsics();
    const bool distorted = camera.isDistorted();
    out.regular = !distorted;
    out.K = K;
    if (!distorted) {
        mapRegularTileSamples(S, out);
        return;
    }
    out.normalised = true;
    for (int j = 0; j < out.ny; ++j) {
        const double y = samplePosition(out.gy0 + j, S);
        for (int i = 0; i < out.nx; ++i) {
            const std::size_t s = static_cast<std::size_t>(j) * out.nx + i;
            const double x = samplePosition(out.gx0 + i, S);
            const InverseResult inv = camera.normalisedFromPixel(Vec2(x, y));
            out.valid[s] = inv.valid ? 1 : 0;
            out.invalid += inv.valid ? 0 : 1;
            out.xn[s] = inv.normalised.x(), out.yn[s] = inv.normalised.y();
            out.qx[s] = K.fx * inv.normalised.x() + K.skew * inv.normalised.y() + K.cx;
            out.qy[s] = K.fy * inv.normalised.y() + K.cy;
        }
    }
}

DistortedTileBounds computeDistortedTileBounds(const Camera& camera, const TileGrid& grid, int threads) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const Box2 empty{inf, inf, -inf, -inf};
    DistortedTileBounds bounds;
    bounds.tiles.assign(grid.tileCount(), empty);
    std::vector<std::int64_t> invalid(grid.tileCount(), 0);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(0, grid.tileCount(), [&](int t) {
            TileSamples samples;
            mapTileSamples(camera, grid, t, samples);
            Box2 b = empty;
            for (std::size_t s = 0; s < samples.valid.size(); ++s) {
                if (!samples.valid[s]) continue;
                b.x0 = std::min(b.x0, samples.qx[s]), b.x1 = std::max(b.x1, samples.qx[s]);
                b.y0 = std::min(b.y0, samples.qy[s]), b.y1 = std::max(b.y1, samples.qy[s]);
            }
            bounds.tiles[t] = b;
            invalid[t] = samples.invalid;
        });
    });
    bounds.columns.assign(grid.tiles_x, empty);
    bounds.rows.assign(grid.tiles_y, empty);
    for (int t = 0; t < grid.tileCount(); ++t) {
        const Box2& b = bounds.tiles[t];
        for (Box2* u : {&bounds.columns[t % grid.tiles_x], &bounds.rows[t / grid.tiles_x]}) {
            u->x0 = std::min(u->x0, b.x0), u->x1 = std::max(u->x1, b.x1);
            u->y0 = std::min(u->y0, b.y0), u->y1 = std::max(u->y1, b.y1);
        }
        bounds.invalid_samples += invalid[t];
    }
    return bounds;
}

}  // namespace dicraster::detail
