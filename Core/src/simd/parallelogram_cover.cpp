// SIMD parallelogram row coverage (see parallelogram_cover.hpp), one build per Highway target.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/parallelogram_cover.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "simd/parallelogram_cover.hpp"
#include "simd/depth_test-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void CoverParallelogramRow(const ParallelogramRow& e, const double* qx_p, const double* qy_p, std::size_t n,
                           std::int32_t k, const double* depth_in, double* depth_out, double* xi_p, double* eta_p, std::int32_t* winner_p) {
    const hn::ScalableTag<double> d;
    using V = hn::Vec<decltype(d)>;
    const std::size_t L = hn::Lanes(d);
    const V ha = hn::Set(d, e.h[0]), hb = hn::Set(d, e.h[1]), hc = hn::Set(d, e.h[2]);
    const V fa = hn::Set(d, e.f[0]), fb = hn::Set(d, e.f[1]), fc = hn::Set(d, e.f[2]);
    const V ga = hn::Set(d, e.g[0]), gb = hn::Set(d, e.g[1]), gc = hn::Set(d, e.g[2]);
    const V lo0 = hn::Set(d, e.lower[0]), lo1 = hn::Set(d, e.lower[1]), lo2 = hn::Set(d, e.lower[2]),
            lo3 = hn::Set(d, e.lower[3]);
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
    const V winner = hn::Set(d, static_cast<double>(k));
    for (std::size_t i = 0; i < n; i += L) {
        const auto lanes = hn::FirstN(d, n - i);
        const V qx = hn::LoadU(d, qx_p + i), qy = hn::LoadU(d, qy_p + i);  // padded rows (kLanePad)
        // Plain multiplies and adds (no MulAdd), as the scalar reference computes them.
        const V h = ha * qx + hb * qy + hc;
        const V f = fa * qx + fb * qy + fc;
        const V g = ga * qx + gb * qy + gc;
        const auto in_xi = hn::And(hn::Ge(h + f, lo0), hn::Ge(h - f, lo1));
        const auto in_eta = hn::And(hn::Ge(h + g, lo2), hn::Ge(h - g, lo3));
        auto inside = hn::And(lanes, hn::And(hn::Gt(h, zero), hn::And(in_xi, in_eta)));
        if (hn::AllFalse(d, inside)) continue;
        const V z = one / h;
        keepNearest(d, inside, z, f * z, g * z, winner, i, depth_in, depth_out, xi_p, eta_p, winner_p);
    }
}

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dicraster::detail {

HWY_EXPORT(CoverParallelogramRow);

void coverParallelogramRow(const ParallelogramRow& e, const double* qx, const double* qy, std::size_t n,
                           std::int32_t k, const double* depth_in, double* depth_out, double* xi, double* eta,
                           std::int32_t* winner) {
    HWY_DYNAMIC_DISPATCH(CoverParallelogramRow)(e, qx, qy, n, k, depth_in, depth_out, xi, eta, winner);
}

}  // namespace dicraster::detail
#endif
