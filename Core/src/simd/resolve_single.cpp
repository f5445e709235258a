// SIMD resolve at S = 1 (see resolve_single.hpp), one build per Highway target.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/resolve_single.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/cache_control.h>
#include <hwy/highway.h>

#include "simd/resolve_single.hpp"

#include <cstdint>

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void ResolveSingle(const double* value, const std::int32_t* winner, std::size_t stride, std::size_t rows,
                   std::size_t n, double background, double* out, std::size_t out_stride) {
    const hn::ScalableTag<double> d;
    const hn::Rebind<std::int32_t, decltype(d)> di;
    const std::size_t L = hn::Lanes(d);
    const auto bg = hn::Set(d, background);
    const auto none = hn::Zero(d);
    for (std::size_t j = 0; j < rows; ++j) {
        const double* v = value + j * stride;
        const std::int32_t* w = winner + j * stride;
        double* o = out + j * out_stride;
        // Stream needs aligned stores: the row's unaligned head and short tail go one by one.
        std::size_t i = 0;
        for (; i < n && reinterpret_cast<std::uintptr_t>(o + i) % (L * sizeof(double)) != 0; ++i)
            o[i] = w[i] >= 0 ? v[i] : background;
        for (; i + L <= n; i += L) {
            const auto won = hn::Ge(hn::PromoteTo(d, hn::LoadU(di, w + i)), none);
            hn::Stream(hn::IfThenElse(won, hn::LoadU(d, v + i), bg), d, o + i);
        }
        for (; i < n; ++i) o[i] = w[i] >= 0 ? v[i] : background;
    }
    hwy::FlushStream();
}

void FillBackgroundRows(std::size_t rows, std::size_t n, double background, double* out, std::size_t out_stride) {
    const hn::ScalableTag<double> d;
    const std::size_t L = hn::Lanes(d);
    const auto bg = hn::Set(d, background);
    for (std::size_t j = 0; j < rows; ++j) {
        double* o = out + j * out_stride;
        std::size_t i = 0;
        for (; i < n && reinterpret_cast<std::uintptr_t>(o + i) % (L * sizeof(double)) != 0; ++i) o[i] = background;
        for (; i + L <= n; i += L) hn::Stream(bg, d, o + i);
        for (; i < n; ++i) o[i] = background;
    }
    hwy::FlushStream();
}

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dicraster::detail {

HWY_EXPORT(ResolveSingle);
HWY_EXPORT(FillBackgroundRows);

void resolveSingle(const double* value, const std::int32_t* winner, std::size_t stride, std::size_t rows,
                   std::size_t n, double background, double* out, std::size_t out_stride) {
    HWY_DYNAMIC_DISPATCH(ResolveSingle)(value, winner, stride, rows, n, background, out, out_stride);
}

void fillBackgroundRows(std::size_t rows, std::size_t n, double background, double* out, std::size_t out_stride) {
    HWY_DYNAMIC_DISPATCH(FillBackgroundRows)(rows, n, background, out, out_stride);
}

}  // namespace dicraster::detail
#endif
