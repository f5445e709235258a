// The depth test and the winner's stores of the closed-form cover kernels (tri3_cover.cpp,
// parallelogram_cover.cpp), one lane per sub-sample: what TileScratch::nearer and show do in the
// scalar references. Included per Highway target (foreach_target), hence the toggle guard.
#if defined(DICRASTER_SIMD_DEPTH_TEST_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef DICRASTER_SIMD_DEPTH_TEST_INL_H_
#undef DICRASTER_SIMD_DEPTH_TEST_INL_H_
#else
#define DICRASTER_SIMD_DEPTH_TEST_INL_H_
#endif

#include <hwy/highway.h>

#include "simd/whole_vector_stores-inl.h"

#include <cstddef>
#include <cstdint>

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The lanes of `inside` (a subset of the row's first lanes) nearer than depth_in (+inf where null:
// no depth test in this tile) take depth z (stored where depth_out is not null), parent coordinate
// (xi, eta) and overlap `winner`, at offset i of the row. False when no lane wins. Whole vectors
// are stored (whole_vector_stores-inl.h), the lanes not won as they were.
template <class D, class M, class V = hn::Vec<D>>
HWY_INLINE bool keepNearest(D d, M inside, V z, V xi, V eta, V winner, std::size_t i, const double* depth_in,
                            double* depth_out, double* xi_p, double* eta_p, std::int32_t* winner_p) {
    const V bound = depth_in ? hn::LoadU(d, depth_in + i) : hn::Inf(d);
    const auto win = hn::And(inside, hn::Lt(z, bound));
    if (hn::AllFalse(d, win)) return false;
    const bool all = hn::AllTrue(d, win);  // inside an element: nothing to keep, nothing to read
    if (depth_out) storeTaken(d, win, all, z, depth_out + i);
    storeTaken(d, win, all, xi, xi_p + i);
    storeTaken(d, win, all, eta, eta_p + i);
    // Winner indices are int32 beside double lanes: merge as doubles (exact for any int32), narrow.
    const hn::Rebind<std::int32_t, D> di;
    const V merged = all ? winner : hn::IfThenElse(win, winner, hn::PromoteTo(d, hn::LoadU(di, winner_p + i)));
    hn::StoreU(hn::DemoteTo(di, merged), di, winner_p + i);
    return true;
}

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // toggle guard
