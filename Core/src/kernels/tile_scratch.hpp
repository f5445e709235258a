// Tile-local buffers of the raster loop (sec. 3.3): one entry per sub-sample of the tile.
#pragma once

#include "../binning.hpp"
#include "../sensor.hpp"
#include "../simd/newton_batch.hpp"
#include "seed_lattice.hpp"

#include <cstdint>
#include <limits>
#include <vector>

namespace dicraster::detail {

struct TileCounters {
    std::int64_t samples_tested = 0;
    std::int64_t newton_failures = 0;
};

struct TileScratch {
    TileSamples samples;
    std::vector<Overlap> reach;         // the tile's overlaps, boxes narrowed to what each can write
    std::vector<double> depth;          // camera-space z of the nearest surface so far
    std::vector<std::int32_t> winner;   // index of the winning overlap in the tile, -1 = none
    std::vector<double> xi, eta;        // its parent coordinate (tri3: perspective-correct)
    std::vector<double> value;          // shaded sub-samples, `channels` per sample
    NewtonBatch batch;                  // the Newton path's compacted candidates
    NewtonBatch fold_batch;             // a folded cell's unsettled candidates x its fold seeds
    SeedLattice lattice;                // Newton's seeds of the overlap in hand (seed_lattice.hpp)
    // The texture shader's batch: texture coordinates of one element's winning sub-samples.
    std::vector<double> shade_u, shade_v;
    std::vector<std::size_t> shade_sample;
    TileCounters counters;
    // False where no two writes of the tile's elements can reach the same sample (rasterTile
    // decides): the kernels then compare against the bound of a freshly reset buffer (+inf, which
    // rejects the same NaN and infinite depths) instead of the buffer, which is neither reset nor
    // read, and store depth only when `keep_depth` (the truth arrays read it).
    bool depth_test = true;
    bool keep_depth = true;

    std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * samples.nx + i; }
    bool nearer(std::size_t t, double z) const {
        return depth_test ? z < depth[t] : z < std::numeric_limits<double>::infinity();
    }
    // The scalar kernels' loop over the valid samples of the half-open box [x0, x1) x [y0, y1):
    // sample(t, qx, qy) with each one's tile index and ideal raster position.
    template <class Sample>
    void forEachSample(int x0, int y0, int x1, int y1, Sample&& sample) const {
        for (int j = y0; j < y1; ++j)
            for (int i = x0; i < x1; ++i) {
                const std::size_t t = index(i, j);
                if (samples.valid[t]) sample(t, samples.qx[t], samples.qy[t]);
            }
    }
    // The SIMD cover kernels' row loop over the half-open sample box [x0, x1) x [y0, y1):
    // row(qx, qy, n, depth_in, depth_out, xi, eta, winner) with the row's buffers, the depth ones
    // as nearer() and show() use them (depth_in null: no depth test; depth_out null: not kept).
    template <class Row>
    void forEachRow(int x0, int y0, int x1, int y1, Row&& row) {
        for (int j = y0; j < y1; ++j) {
            const std::size_t t = index(x0, j);
            row(samples.qx.data() + t, samples.qy.data() + t, static_cast<std::size_t>(x1 - x0),
                depth_test ? depth.data() + t : nullptr, keep_depth ? depth.data() + t : nullptr, xi.data() + t,
                eta.data() + t, winner.data() + t);
        }
    }
    // Sample t now shows overlap k at depth z and parent coordinate (x, e).
    void show(std::size_t t, double z, std::int32_t k, double x, double e) {
        if (keep_depth) depth[t] = z;
        winner[t] = k;
        xi[t] = x;
        eta[t] = e;
    }
    // show() where `take`, as selects rather than a branch.
    void showIf(bool take, std::size_t t, double z, std::int32_t k, double x, double e) {
        if (keep_depth) depth[t] = take ? z : depth[t];
        winner[t] = take ? k : winner[t];
        xi[t] = take ? x : xi[t];
        eta[t] = take ? e : eta[t];
    }
};

}  // namespace dicraster::detail
