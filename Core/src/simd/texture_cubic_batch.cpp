// Cubic texture reconstruction with SIMD inside one sample (sec. 3.5's "inner SIMD"): a 4-tap row
// of a grey texture is one 256-bit vector, so a 4 x 4 neighbourhood is four loads and four
// multiply-adds. The tap weights of the BC-cubic family (Catmull-Rom, Mitchell-Netravali, cubic
// B-spline) are a cubic in the fractional position f with one coefficient vector per power,
// evaluated by Horner. The scalar reference is TextureSampler::sample (texture.cpp).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/texture_cubic_batch.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "simd/texture_cubic_batch.hpp"

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void SampleCubicBatch(const CubicBatchTexture& tex, const double* s, const double* t, std::size_t n, double* out,
                      std::uint8_t* handled) {
    const hn::CappedTag<double, 4> d;
    if (hn::Lanes(d) < 4) {  // a target narrower than 256 bits: leave it to the scalar path
        for (std::size_t k = 0; k < n; ++k) handled[k] = 0;
        return;
    }
    using V = hn::Vec<decltype(d)>;
    const V c0 = hn::LoadU(d, tex.coefficients), c1 = hn::LoadU(d, tex.coefficients + 4);
    const V c2 = hn::LoadU(d, tex.coefficients + 8), c3 = hn::LoadU(d, tex.coefficients + 12);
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
        const V fx = hn::Set(d, x - ix), fy = hn::Set(d, y - iy);
        const V wx = hn::MulAdd(hn::MulAdd(hn::MulAdd(c3, fx, c2), fx, c1), fx, c0);
        hn::Store(hn::MulAdd(hn::MulAdd(hn::MulAdd(c3, fy, c2), fy, c1), fy, c0), d, wy);
        const double* row = tex.texels + static_cast<std::ptrdiff_t>(iy - 1) * tex.width + (ix - 1);
        V acc = hn::Mul(hn::Set(d, wy[0]), hn::LoadU(d, row));
        for (int b = 1; b < 4; ++b) acc = hn::MulAdd(hn::Set(d, wy[b]), hn::LoadU(d, row + b * tex.width), acc);
        out[k] = hn::GetLane(hn::SumOfLanes(d, hn::Mul(acc, wx)));
        handled[k] = 1;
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
