// Batched BC-cubic sampling of a grey texture, SIMD within each sample (texture_cubic_batch.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace dicraster::detail {

struct CubicBatchTexture {
    const double* texels;  // row-major, one channel
    int width, height;
    // Tap weights for taps at offsets -1, 0, 1, 2 from floor(x): w = c0 + f c1 + f^2 c2 + f^3 c3,
    // coefficients[4 * power + tap].
    double coefficients[16];
    // The lookup forms instead read a tap table: row k holds the four tap weights for a sample at
    // fraction f = k / table_scale; the nearest row, or the lerp between the rows around f.
    enum class Weights { Horner, Lookup, LookupLerp } weights = Weights::Horner;
    const double* table = nullptr;
    double table_scale = 0.0;
};

// Mitchell-Netravali's BC family: (B, C) = (0, 1/2) Catmull-Rom, (1/3, 1/3) Mitchell, (1, 0) B-spline.
inline CubicBatchTexture cubicBatchTexture(const double* texels, int width, int height, double B, double C) {
    CubicBatchTexture t{texels, width, height, {}, CubicBatchTexture::Weights::Horner, nullptr, 0.0};
    const double w[4][4] = {
        {B / 6.0, -B / 2.0 - C, B / 2.0 + 2.0 * C, -B / 6.0 - C},             // tap -1: 1, f, f^2, f^3
        {1.0 - B / 3.0, 0.0, -3.0 + 2.0 * B + C, 2.0 - 1.5 * B - C},          // tap 0
        {B / 6.0, B / 2.0 + C, 3.0 - 2.5 * B - 2.0 * C, -2.0 + 1.5 * B + C},  // tap 1
        {0.0, 0.0, -C, B / 6.0 + C},                                          // tap 2
    };
    for (int tap = 0; tap < 4; ++tap)
        for (int power = 0; power < 4; ++power) t.coefficients[4 * power + tap] = w[tap][power];
    return t;
}

// The same stencil with table weights (KernelEvaluation::Lookup / LookupLerp of a radius-2 kernel).
inline CubicBatchTexture cubicBatchTableTexture(const double* texels, int width, int height, bool lerp,
                                                const double* table, double table_scale) {
    return {texels, width, height, {}, lerp ? CubicBatchTexture::Weights::LookupLerp : CubicBatchTexture::Weights::Lookup,
            table, table_scale};
}

// Samples (s[k], t[k]) for k < n into out[k] where all 16 taps lie inside the texture
// (handled[k] = 1); the rest (borders, or a machine without 256-bit vectors) are left to the
// caller (handled[k] = 0).
void sampleCubicBatch(const CubicBatchTexture& tex, const double* s, const double* t, std::size_t n, double* out,
                      std::uint8_t* handled);

}  // namespace dicraster::detail
