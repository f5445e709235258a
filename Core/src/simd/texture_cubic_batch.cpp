// Cubic texture reconstruction with SIMD inside one sample (sec. 3.5's "inner SIMD"): a 4-tap row
// of a grey texture is one 256-bit vector, so a 4 x 4 neighbourhood is four loads and four
// multiply-adds. The tap weights of the BC-cubic family (Catmull-Rom, Mitchell-Netravali, cubic
// B-spline) are a cubic in the fractional position f with one coefficient vector per power,
// evaluated by Horner; the lookup forms gather the four weights from the sampler's table instead.
// The scalar reference is TextureSampler::sample (texture.cpp).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/texture_cubic_batch.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "simd/texture_cubic_batch.hpp"

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D4 = hn::CappedTag<double, 4>;
using V4 = hn::Vec<D4>;

// The four tap weights for fractional position f, lanes = taps -1, 0, 1, 2.
struct HornerWeights {
    V4 c0, c1, c2, c3;
    explicit HornerWeights(const CubicBatchTexture& tex) {
        const D4 d;
        c0 = hn::LoadU(d, tex.coefficients), c1 = hn::LoadU(d, tex.coefficients + 4);
        c2 = hn::LoadU(d, tex.coefficients + 8), c3 = hn::LoadU(d, tex.coefficients + 12);
    }
    V4 operator()(double f) const {
        const V4 fv = hn::Set(D4(), f);
        return hn::MulAdd(hn::MulAdd(hn::MulAdd(c3, fv, c2), fv, c1), fv, c0);
    }
};

// Table weights: one row of the tap table (nearest), or the lerp of two. The scalar TableWeights
// (texture_kernels.hpp) lerps each tap within the per-distance table; with a power-of-two table
// density every tap has the same cell fraction, so the two agree to rounding.
template <bool Lerp>
struct TableWeightsV {
    const double* table;
    double scale;
    explicit TableWeightsV(const CubicBatchTexture& tex) : table(tex.table), scale(tex.table_scale) {}
    V4 operator()(double f) const {
        const D4 d;
        const double pos = f * scale;  // f in [0, 1): row < scale
        if constexpr (Lerp) {
            const int k = static_cast<int>(pos);
            const V4 w0 = hn::LoadU(d, table + 4 * k), w1 = hn::LoadU(d, table + 4 * k + 4);
            return hn::MulAdd(hn::Set(d, pos - k), hn::Sub(w1, w0), w0);
        } else {
            return hn::LoadU(d, table + 4 * static_cast<int>(pos + 0.5));
        }
    }
};

// The 4 x 4 stencil of one interior sample as taps . weights per lane: the caller adds the four
// lanes (a row of the stencil is one vector).
template <class Weights>
HWY_INLINE V4 stencilLanes(const CubicBatchTexture& tex, const Weights& weights, double x, double y) {
    const D4 d;
    HWY_ALIGN double wy[4];
    const int ix = static_cast<int>(x), iy = static_cast<int>(y);  // x, y >= 1: truncation = floor
    const V4 wx = weights(x - ix);
    hn::Store(weights(y - iy), d, wy);
    const double* row = tex.texels + static_cast<std::ptrdiff_t>(iy - 1) * tex.width + (ix - 1);
    V4 acc = hn::Mul(hn::Set(d, wy[0]), hn::LoadU(d, row));
    for (int b = 1; b < 4; ++b) acc = hn::MulAdd(hn::Set(d, wy[b]), hn::LoadU(d, row + b * tex.width), acc);
    return hn::Mul(acc, wx);
}

template <class Weights>
void sampleStencil(const CubicBatchTexture& tex, const Weights& weights, const double* s, const double* t,
                   std::size_t n, double* out, std::uint8_t* handled) {
    const D4 d;
    const double xmax = tex.width - 2.0, ymax = tex.height - 2.0;
    // Interior only: all 16 taps inside, so no clamping or mirroring changes an index.
    auto interior = [&](double x, double y) { return x >= 1.0 && x < xmax && y >= 1.0 && y < ymax; };
    std::size_t k = 0;
#if HWY_TARGET != HWY_SCALAR  // (SampleCubicBatch leaves targets under 4 lanes to the scalar path)
    // Four samples at a time where all four are interior: their four lane sums in one transpose
    // (two interleaves and two block concatenations) instead of four horizontal reductions.
    for (; k + 4 <= n; k += 4) {
        double x[4], y[4];
        bool all = true;
        for (int j = 0; j < 4; ++j) {
            x[j] = s[k + j] * tex.width - 0.5, y[j] = t[k + j] * tex.height - 0.5;
            all = all && interior(x[j], y[j]);
        }
        if (!all) break;
        const V4 p0 = stencilLanes(tex, weights, x[0], y[0]), p1 = stencilLanes(tex, weights, x[1], y[1]);
        const V4 p2 = stencilLanes(tex, weights, x[2], y[2]), p3 = stencilLanes(tex, weights, x[3], y[3]);
        // Within each 128-bit block: [p0_0 + p0_1, p1_0 + p1_1 | p0_2 + p0_3, p1_2 + p1_3].
        const V4 s01 = hn::Add(hn::InterleaveLower(d, p0, p1), hn::InterleaveUpper(d, p0, p1));
        const V4 s23 = hn::Add(hn::InterleaveLower(d, p2, p3), hn::InterleaveUpper(d, p2, p3));
        hn::StoreU(hn::Add(hn::ConcatLowerLower(d, s23, s01), hn::ConcatUpperUpper(d, s23, s01)), d, out + k);
        for (int j = 0; j < 4; ++j) handled[k + j] = 1;
    }
#endif
    for (; k < n; ++k) {
        const double x = s[k] * tex.width - 0.5, y = t[k] * tex.height - 0.5;
        if (!interior(x, y)) {
            handled[k] = 0;
            continue;
        }
        out[k] = hn::GetLane(hn::SumOfLanes(d, stencilLanes(tex, weights, x, y)));
        handled[k] = 1;
    }
}

void SampleCubicBatch(const CubicBatchTexture& tex, const double* s, const double* t, std::size_t n, double* out,
                      std::uint8_t* handled) {
    if (hn::Lanes(D4()) < 4) {  // a target narrower than 256 bits: leave it to the scalar path
        for (std::size_t k = 0; k < n; ++k) handled[k] = 0;
        return;
    }
    switch (tex.weights) {
        case CubicBatchTexture::Weights::Horner:
            return sampleStencil(tex, HornerWeights(tex), s, t, n, out, handled);
        case CubicBatchTexture::Weights::Lookup:
            return sampleStencil(tex, TableWeightsV<false>(tex), s, t, n, out, handled);
        case CubicBatchTexture::Weights::LookupLerp:
            return sampleStencil(tex, TableWeightsV<true>(tex), s, t, n, out, handled);
    }
}

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dicraster::detail {

HWY_EXPORT(SampleCubicBatch);

void sampleCubicBatch(const CubicBatchTexture& tex, const double* s, const double* t, std::size_t n, double* out,
                      std::uint8_t* handled) {
    HWY_DYNAMIC_DISPATCH(SampleCubicBatch)(tex, s, t, n, out, handled);
}

}  // namespace dicraster::detail
#endif
