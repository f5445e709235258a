// The stores of the SIMD row kernels into the tile buffers and batches, whole vectors only: AVX2's
// masked stores (BlendedStore) cost a dozen cycles or more on AMD cores, and its CompressStore is a
// table look-up and a permute per array. Each takes `all`, whether every lane of the vector is
// taken (the common case inside an element), so that such a vector is stored as it is. Used by
// depth_test-inl.h (keepNearest), nodal_shade.cpp and hull_compact.cpp. Included per Highway
// target (foreach_target), hence the toggle guard.
#if defined(DICRASTER_SIMD_WHOLE_VECTOR_STORES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef DICRASTER_SIMD_WHOLE_VECTOR_STORES_INL_H_
#undef DICRASTER_SIMD_WHOLE_VECTOR_STORES_INL_H_
#else
#define DICRASTER_SIMD_WHOLE_VECTOR_STORES_INL_H_
#endif

#include <hwy/highway.h>

#include "sensor.hpp"  // kLanePad

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

static_assert(HWY_MAX_BYTES / sizeof(double) <= kLanePad, "a whole vector must fit in a tile buffer's padding");

// The lanes `taken` of v into p, the others written back as they were read (p must have a whole
// vector of room: the tile buffers are padded by kLanePad, sensor.hpp).
template <class D, class M, class V = hn::Vec<D>>
HWY_INLINE void storeTaken(D d, M taken, bool all, V v, hn::TFromD<D>* p) {
    hn::StoreU(all ? v : hn::IfThenElse(taken, v, hn::LoadU(d, p)), d, p);
}

// The lanes `taken` of v, in order, at p (a batch's end: whole vectors may be written past what
// they fill, so the batch keeps room for one more vector).
template <class D, class M, class V = hn::Vec<D>>
HWY_INLINE void storeCompacted(D d, M taken, bool all, V v, hn::TFromD<D>* p) {
    if (all)
        hn::StoreU(v, d, p);
    else
        hn::CompressStore(v, taken, d, p);
}

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // toggle guard
