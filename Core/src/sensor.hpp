// The sensor's sub-sample grid, its tiles, and the inverse camera chain (eq. 18) per tile.
//
// Sub-sample k of S in pixel u sits at u - 1/2 + (2k + 1) / (2S) = (g + 1/2) / S - 1/2 for the
// global sub-sample index g = u S + k (eq. 14 shifted by half a pixel: OpenCV's pixel centres).
#pragma once

#include "geometry.hpp"

#include <dicraster/camera.hpp>

#include <cstdint>
#include <vector>

namespace dicraster::detail {

inline double samplePosition(std::int64_t g, int S) { return (static_cast<double>(g) + 0.5) / S - 0.5; }

struct TileGrid {
    int width = 0, height = 0;  // pixels
    int S = 1;                  // sub-samples per pixel axis
    int tile = 32;              // pixels per tile side
    int tiles_x = 0, tiles_y = 0;

    TileGrid(int w, int h, int subsampling, int tile_pixels);
    int tileCount() const { return tiles_x * tiles_y; }
    // Pixel range [x0, x1) x [y0, y1) of tile t.
    void pixels(int t, int& x0, int& y0, int& x1, int& y1) const;
};

// Entries past the end of every per-sample tile buffer (TileSamples' positions, TileScratch's
// depth, winner, parent coordinates and values). The SIMD row kernels load and store whole vectors
// (at most 8 doubles, AVX-512) instead of masked ones, whose stores AVX2 cores, AMD's above all,
// run far slower: a row's last vector reads the next row's entries, or this padding, and writes
// back what it read where no lane is taken.
inline constexpr std::size_t kLanePad = 8;

// Ideal raster (q) and normalised (x_n) coordinates of every sub-sample of one tile, and whether
// the inverse camera chain succeeded there. Row-major over the tile's sub-samples.
struct TileSamples {
    int gx0 = 0, gy0 = 0;  // global index of the first sub-sample
    int nx = 0, ny = 0;    // sub-samples per row / column
    int S = 1;             // sub-samples per pixel axis
    std::vector<double> qx, qy, xn, yn;  // xn, yn: read only after ensureNormalised()
    std::vector<std::uint8_t> valid;
    std::int64_t invalid = 0;
    bool regular = true;  // q is the regular sub-sample grid itself (undistorted camera)

    // A regular grid's normalised coordinates are made on first use: the tri3 and parallelogram
    // kernels never read them, and writing them was a sixth of a tri3 tile's time.
    void ensureNormalised();
    bool normalised = true;
    Intrinsics K{};
};

void mapTileSamples(const Camera& camera, const TileGrid& grid, int tile, TileSamples& out);

// For a distorted camera, where each tile's sub-samples land in ideal raster space: the bounding
// box of the valid ones (empty tiles get an inverted box). Computed once per camera, it makes
// binning exact: an element whose hull box misses a tile's box covers none of its samples.
struct DistortedTileBounds {
    std::vector<Box2> tiles;
    std::vector<Box2> columns, rows;  // unions over each tile column / row, to find candidates
    std::int64_t invalid_samples = 0;
};

DistortedTileBounds computeDistortedTileBounds(const Camera& camera, const TileGrid& grid, int threads);

}  // namespace dicraster::detail
