// tri3 coverage of one row of sub-samples, SIMD across samples (Algorithm 2, eq. 22-23).
// coverTri3 (kernels/tri3_edge_function.hpp) is the scalar reference: the same operations in the
// same order without fused multiply-adds, so both make identical inside/outside decisions.
#pragma once

#include <cstddef>
#include <cstdint>

namespace dicraster::detail {

struct Tri3Row {
    double a[3], b[3], c[3];  // barycentric lambda_i = a_i qx + b_i qy + c_i
    double inv_w[3];          // 1 / W_i for the hyperbolic interpolation
    double lower[3];          // inside when lambda_i >= lower_i (fillBound, kernels/fill_rule.hpp)
};

// For samples [0, n) of a row: qx, qy their ideal raster positions; depth_in (tested against),
// depth_out (written), xi, eta, winner the tile buffers at the same offsets. A null depth_in
// tests against +inf (TileScratch::depth_test false), a null depth_out stores no depth.
void coverTri3Row(const Tri3Row& e, const double* qx, const double* qy, std::size_t n, std::int32_t k,
                  const double* depth_in, double* depth_out, double* xi, double* eta, std::int32_t* winner);

}  // namespace dicraster::detail
