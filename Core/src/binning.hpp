// Element-tile binning (sec. 3.2) in three passes with exact allocation: count overlaps per tile,
// prefix-sum them into offsets, fill. Each overlap carries the tile-clipped sub-sample box that the
// raster loop scans, so no sensor point outside an element's bounding box is ever visited.
#pragma once

#include "geometry.hpp"
#include "sensor.hpp"

#include <cstdint>
#include <vector>

namespace dicraster::detail {

struct Overlap {
    std::int32_t mesh;     // index into PreparedScene::meshes
    std::int32_t element;  // index into that mesh's prepared elements
    std::int32_t x0, y0, x1, y1;  // tile-local sub-sample box, half-open
};

struct TileBins {
    std::vector<std::int64_t> offsets;  // tileCount + 1; overlaps of tile t: [offsets[t], offsets[t+1])
    std::vector<Overlap> overlaps;
    std::vector<int> active;            // tiles with at least one overlap, ascending
    std::int64_t off_sensor = 0;        // elements that overlap no tile
};

// `distorted` is null for an undistorted camera, where sample boxes follow from the ideal raster
// boxes directly. Elements that overlap no tile are counted in report.off_sensor. `reuse[m]`,
// where present and not null: mesh m's own bins (binMesh, same grid and camera), taken as they are.
TileBins binElements(const PreparedScene& scene, const TileGrid& grid, const DistortedTileBounds* distorted,
                     RenderReport& report, const std::vector<const TileBins*>& reuse = {});

// The bins of mesh m alone (a static mesh binned once per camera, for binElements' `reuse`).
TileBins binMesh(const PreparedMesh& mesh, std::int32_t m, const TileGrid& grid, const DistortedTileBounds* distorted);

}  // namespace dicraster::detail
