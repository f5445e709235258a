// SIMD hull pass and compaction (see hull_compact.hpp), one build per Highway target.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/hull_compact.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "simd/hull_compact.hpp"
#include "simd/whole_vector_stores-inl.h"

#include <algorithm>

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void CompactHullRow(const HullRow& h, const double* qx_p, const double* qy_p, const double* xn_p, const double* yn_p,
                    std::size_t n, std::size_t first, NewtonBatch& batch) {
    const hn::ScalableTag<double> d;
    const hn::RebindToUnsigned<decltype(d)> du;
    using V = hn::Vec<decltype(d)>;
    const std::size_t L = hn::Lanes(d);
    const V lo = hn::Set(d, -h.tolerance), hi = hn::Set(d, h.tolerance);
    const V s0 = hn::Set(d, h.seed[0]), s1 = hn::Set(d, h.seed[1]), s2 = hn::Set(d, h.seed[2]);
    const V s3 = hn::Set(d, h.seed[3]), s4 = hn::Set(d, h.seed[4]), s5 = hn::Set(d, h.seed[5]);
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0), minus_one = hn::Set(d, -1.0);
    std::size_t count = batch.count;
    for (std::size_t i = 0; i < n; i += L) {
        const auto lanes = hn::FirstN(d, n - i);
        const V qx = hn::LoadU(d, qx_p + i), qy = hn::LoadU(d, qy_p + i);  // padded rows (kLanePad)
        auto pass = lanes;
        if (h.fans > 0 && h.convex) {  // half the lines of the fan test (insideFan)
            for (int j = 0; j < h.fans; ++j) {
                const V outer = hn::Add(hn::Add(hn::Mul(hn::Set(d, h.outer_a[j]), qx), hn::Mul(hn::Set(d, h.outer_b[j]), qy)),
                                        hn::Set(d, h.outer_c[j]));
                pass = hn::And(pass, hn::Ge(outer, lo));
            }
            if (hn::AllFalse(d, pass)) continue;
        } else if (h.fans > 0) {
            auto inside = hn::FirstN(d, 0);
            V r0 = hn::Add(hn::Add(hn::Mul(hn::Set(d, h.radial_a[0]), qx), hn::Mul(hn::Set(d, h.radial_b[0]), qy)),
                           hn::Set(d, h.radial_c[0]));
            for (int j = 0; j < h.fans; ++j) {
                const V r1 = hn::Add(hn::Add(hn::Mul(hn::Set(d, h.radial_a[j + 1]), qx),
                                             hn::Mul(hn::Set(d, h.radial_b[j + 1]), qy)),
                                     hn::Set(d, h.radial_c[j + 1]));
                const V outer = hn::Add(hn::Add(hn::Mul(hn::Set(d, h.outer_a[j]), qx), hn::Mul(hn::Set(d, h.outer_b[j]), qy)),
                                        hn::Set(d, h.outer_c[j]));
                inside = hn::Or(inside, hn::And(hn::Ge(r0, lo), hn::And(hn::Le(r1, hi), hn::Ge(outer, lo))));
                r0 = r1;
            }
            pass = hn::And(pass, inside);
            if (hn::AllFalse(d, pass)) continue;
        }
        V xi = hn::Add(hn::Add(hn::Mul(s0, qx), hn::Mul(s1, qy)), s2);
        V eta = hn::Add(hn::Add(hn::Mul(s3, qx), hn::Mul(s4, qy)), s5);
        if (h.triangle) {
            xi = hn::Max(xi, zero), eta = hn::Max(eta, zero);
            const V sum = hn::Add(xi, eta);
            const auto over = hn::And(pass, hn::Gt(sum, one));
            if (!hn::AllFalse(d, over)) {  // the divides only where a seed needs them
                xi = hn::IfThenElse(over, hn::Div(xi, sum), xi);
                eta = hn::IfThenElse(over, hn::Div(eta, sum), eta);
            }
        } else {
            xi = hn::Min(hn::Max(xi, minus_one), one);
            eta = hn::Min(hn::Max(eta, minus_one), one);
        }
        const auto index = hn::Iota(du, static_cast<std::uint64_t>(first + i));
        auto* sample = reinterpret_cast<std::uint64_t*>(batch.sample.data()) + count;
        // Whole vectors may be written past `count`: NewtonBatch keeps kPad entries of room.
        // Every sample of the vector passes (the common case inside an element, and every vector
        // when the box lies inside the hull): stored as it is, not through five compressions, which
        // cost AVX2 about as much as the Newton solve of a full-sensor element.
        const std::size_t passed = hn::CountTrue(d, pass);
        const bool all = passed == std::min(L, n - i);
        storeCompacted(d, pass, all, xi, batch.xi.data() + count);
        storeCompacted(d, pass, all, eta, batch.eta.data() + count);
        storeCompacted(d, pass, all, hn::LoadU(d, xn_p + i), batch.xn.data() + count);
        storeCompacted(d, pass, all, hn::LoadU(d, yn_p + i), batch.yn.data() + count);
        storeCompacted(du, hn::RebindMask(du, pass), all, index, sample);
        count += passed;
    }
    batch.count = count;
}

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dicraster::detail {

static_assert(HWY_MAX_BYTES / sizeof(double) <= NewtonBatch::kPad);
static_assert(sizeof(std::size_t) == sizeof(std::uint64_t));

HWY_EXPORT(CompactHullRow);

void compactHullRow(const HullRow& hull, const double* qx, const double* qy, const double* xn, const double* yn,
                    std::size_t n, std::size_t first, NewtonBatch& batch) {
    HWY_DYNAMIC_DISPATCH(CompactHullRow)(hull, qx, qy, xn, yn, n, first, batch);
}

}  // namespace dicraster::detail
#endif
