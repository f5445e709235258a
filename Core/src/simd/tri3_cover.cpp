// SIMD tri3 row coverage (see tri3_cover.hpp), one build per Highway target.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/tri3_cover.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "simd/tri3_cover.hpp"
#include "simd/depth_test-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void CoverTri3Row(const Tri3Row& e, const double* qx_p, const double* qy_p, std::size_t n, std::int32_t k,
                  const double* depth_in, double* depth_out, double* xi_p, double* eta_p, std::int32_t* winner_p) {
    const hn::ScalableTag<double> d;
    using V = hn::Vec<decltype(d)>;
    const std::size_t L = hn::Lanes(d);
    V a[3], b[3], c[3];
    for (int i = 0; i < 3; ++i) a[i] = hn::Set(d, e.a[i]), b[i] = hn::Set(d, e.b[i]), c[i] = hn::Set(d, e.c[i]);
    const V iw0 = hn::Set(d, e.inv_w[0]), iw1 = hn::Set(d, e.inv_w[1]), iw2 = hn::Set(d, e.inv_w[2]);
    const V lo0 = hn::Set(d, e.lower[0]), lo1 = hn::Set(d, e.lower[1]), lo2 = hn::Set(d, e.lower[2]);
    const V one = hn::Set(d, 1.0);
    const V winner = hn::Set(d, static_cast<double>(k));
    for (std::size_t i = 0; i < n; i += L) {
        const auto lanes = hn::FirstN(d, n - i);
        const V qx = hn::LoadU(d, qx_p + i), qy = hn::LoadU(d, qy_p + i);  // padded rows (kLanePad)
        // Plain multiplies and adds (no MulAdd), as the scalar reference computes them.
        const V l0 = a[0] * qx + b[0] * qy + c[0];
        const V l1 = a[1] * qx + b[1] * qy + c[1];
        const V l2 = a[2] * qx + b[2] * qy + c[2];
        auto inside = hn::And(lanes, hn::And(hn::Ge(l0, lo0), hn::And(hn::Ge(l1, lo1), hn::Ge(l2, lo2))));
        if (hn::AllFalse(d, inside)) continue;
        const V p0 = l0 * iw0, p1 = l1 * iw1, p2 = l2 * iw2;
        const V z = one / (p0 + p1 + p2);
        keepNearest(d, inside, z, p1 * z, p2 * z, winner, i, depth_in, depth_out, xi_p, eta_p, winner_p);
    }
}

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dicraster::detail {

HWY_EXPORT(CoverTri3Row);

void coverTri3Row(const Tri3Row& e, const double* qx, const double* qy, std::size_t n, std::int32_t k,
                  const double* depth_in, double* depth_out, double* xi, double* eta, std::int32_t* winner) {
    HWY_DYNAMIC_DISPATCH(CoverTri3Row)(e, qx, qy, n, k, depth_in, depth_out, xi, eta, winner);
}

}  // namespace dicraster::detail
#endif
