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

#include <cstddef>
#include <cstdint>

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The lanes of `inside` nearer than depth_in (+inf where null: no depth test in this tile) take
// depth z (stored where depth_out is not null), parent coordinate (xi, eta) and overlap `winner`,
// at offset i of a row of n samples. False when no lane wins.
template <class D, class M, class V = hn::Vec<D>>
HWY_INLINE bool keepNearest(D d, M inside, V z, V xi, V eta, V winner, std::size_t i, std::size_t n,
                            const double* depth_in, double* depth_out, double* xi_p, double* eta_p,
                            std::int32_t* winner_p) {
    const V bound = depth_in ? hn::MaskedLoad(inside, d, depth_in + i) : hn::Inf(d);
    const auto win = hn::And(inside, hn::Lt(z, bound));
    if (hn::AllFalse(d, win)) return false;
    if (depth_out) hn::BlendedStore(z, win, d, depth_out + i);
    hn::BlendedStore(xi, win, d, xi_p + i);
    hn::BlendedStore(eta, win, d, eta_p + i);
    // Winner indices are int32 beside double lanes: merge as doubles (exact for any int32), narrow.
    const hn::Rebind<std::int32_t, D> di;
    const auto ilanes = hn::FirstN(di, n - i);
    const V old = hn::PromoteTo(d, hn::MaskedLoad(ilanes, di, winner_p + i));
    hn::BlendedStore(hn::DemoteTo(di, hn::IfThenElse(win, winner, old)), ilanes, di, winner_p + i);
    return true;
}

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // toggle guard
