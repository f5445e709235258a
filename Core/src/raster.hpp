// The raster loop over one tile (sec. 3.3-3.4): map the tile's sensor points, test every overlapping
// element against the tile-local depth buffer, shade the winners, resolve (eq. 4) into the image.
#pragma once

#include "binning.hpp"
#include "kernels/fill_rule.hpp"
#include "kernels/tile_scratch.hpp"

#include <dicraster/render.hpp>

namespace dicraster::detail {

struct RasterContext {
    const Camera& camera;
    const TileGrid& grid;
    const PreparedScene& scene;
    const TileBins& bins;
    NewtonSettings newton;
    FillRule fill;  // the camera's pixel axes and the domain tolerance (kernels/fill_rule.hpp)
    double background;
    bool truth;
    bool simd;
    DepthTest depth_test = DepthTest::Automatic;
};

void rasterTile(const RasterContext& ctx, int tile, TileScratch& scratch, Image& image);

// Fills a tile that no element reaches with the background (and background truth).
void fillBackground(const RasterContext& ctx, int tile, Image& image);

}  // namespace dicraster::detail
