// Coverage of one row of sub-samples by a parallelogram quadrilateral, SIMD across samples.
// coverParallelogram (kernels/parallelogram_homography.hpp) is the scalar reference: the same
// operations in the same order without fused multiply-adds, so both make identical decisions.
#pragma once

#include <cstddef>
#include <cstdint>

namespace dicraster::detail {

// The homography of kernels/parallelogram_homography.hpp as three affine functions of the ideal
// raster position q: h = 1 / W, f = xi / W, g = eta / W (coefficients of qx, qy, 1 each).
struct ParallelogramRow {
    double h[3], f[3], g[3];
    // Inside when h > 0 and each edge's inside function h + f, h - f, h + g, h - g ((1 + xi) / W,
    // (1 - xi) / W, ...: affine in q, zero on the edge) is at least its fill-rule bound
    // (kernels/fill_rule.hpp): no divide for the test.
    double lower[4];
};

// For samples [0, n) of a row: qx, qy their ideal raster positions; depth_in (tested against),
// depth_out (written), xi, eta, winner the tile buffers at the same offsets. A null depth_in
// tests against +inf (TileScratch::depth_test false), a null depth_out stores no depth.
void coverParallelogramRow(const ParallelogramRow& e, const double* qx, const double* qy, std::size_t n,
                           std::int32_t k, const double* depth_in, double* depth_out, double* xi, double* eta,
                           std::int32_t* winner);

}  // namespace dicraster::detail
