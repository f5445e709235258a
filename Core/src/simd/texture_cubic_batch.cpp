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

template <class Weights>
void sampleStencil(const CubicBatchTexture& tex, const Weights& weights, const double* s, const double* t,
                   std::size_t n, double* out, std::uint8_t* handled) {
    const D4 d;
    const double xmax = tex.width - 2.0, ymax = tex.height - 2.0;
    HWY_ALIGN double wy[4];
    for (std::size_t k = 0; k < n; ++k) {
        const double x = s[k] * tex.width - 0.5, y = t[k] * tex.height - 0.5;
        // Interior only: all 16 taps inside, so no clamping or mirroring changes an index.
        if (!(x >= 1.0 && x < xmax && y >= 1.0 && y < ymax)) {
            handled[k] = 0;
            continue;
        }
        const int ix = static_cast<int>(x), iy = static_cast<int>(y);  // x, y >= 1: truncation = floor
        const V4 wx = weights(x - ix);
        hn::Store(weights(y - iy), d, wy);
        const double* row = tex.texels + static_cast<std::ptrdiff_t>(iy - 1) * tex.width + (ix - 1);
        V4 acc = hn::Mul(hn::Set(d, wy[0]), hn::LoadU(d, row));
        for (int b = 1; b < 4; ++b) acc = hn::MulAdd(hn::Set(d, wy[b]), hn::LoadU(d, row + b * tex.width), acc);
        out[k] = hn::GetLane(hn::SumOfLanes(d, hn::Mul(acc, wx)));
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
