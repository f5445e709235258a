// The hull-pass stage of the Newton path (sec. 3.5, Algorithm 3), SIMD across the samples of a
// row: the adaptive-hull fan test (eq. 30), the affine seed, and compaction of the samples that
// pass into the Newton batch, so that its lanes stay full. The scalar reference is the loop in
// coverNewtonWith (kernels/newton_projected_residual.hpp) with insideFan and affineStart: the same
// line and seed formulas, so both pass the same samples (up to FMA rounding at the 1e-9 px
// tolerance) with seeds equal to rounding.
#pragma once

#include "simd/newton_batch.hpp"

#include <cstddef>

namespace dicraster::detail {

struct HullRow {
    static constexpr int kMax = 8;
    int fans = 0;  // fan triangles; 0: no fan test, every sample passes (box already inside)
    // Fan triangle j holds (x, y) when radial[j] >= -tol, radial[j + 1] <= tol, outer[j] >= -tol,
    // each line l(x, y) = a x + b y + c.
    double radial_a[kMax + 1], radial_b[kMax + 1], radial_c[kMax + 1];
    double outer_a[kMax], outer_b[kMax], outer_c[kMax];
    bool convex = false;  // the fan's union is convex: the outer lines alone decide
    double tolerance = 0.0;
    double seed[6] = {};    // xi ~ seed[0] qx + seed[1] qy + seed[2], eta ~ seed[3] qx + ...
    bool triangle = false;  // clamp the seed into the triangle (else into [-1, 1]^2)
};

// Appends to `batch` each sample i < n of a row that passes: sample index first + i, target
// (xn[i], yn[i]), the clamped affine seed at (qx[i], qy[i]). The batch must have room for n more
// entries plus NewtonBatch::kPad.
void compactHullRow(const HullRow& hull, const double* qx, const double* qy, const double* xn, const double* yn,
                    std::size_t n, std::size_t first, NewtonBatch& batch);

}  // namespace dicraster::detail
