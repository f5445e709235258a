// SIMD nodal shading (see nodal_shade.hpp), one build per Highway target.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/nodal_shade.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "simd/nodal_shade.hpp"
#include "simd/whole_vector_stores-inl.h"

#include <algorithm>

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;

// Shape functions of ElementTraits<T>::shape, for a vector of parent coordinates.
template <ElementType T>
HWY_INLINE void shapeV(D d, V xi, V eta, V* N) {
    const V one = hn::Set(d, 1.0);
    if constexpr (T == ElementType::Tri3) {
        N[0] = hn::Sub(hn::Sub(one, xi), eta), N[1] = xi, N[2] = eta;
    } else if constexpr (T == ElementType::Tri6) {
        const V two = hn::Set(d, 2.0), four = hn::Set(d, 4.0);
        const V l0 = hn::Sub(hn::Sub(one, xi), eta);
        N[0] = hn::Mul(l0, hn::Sub(hn::Mul(two, l0), one));
        N[1] = hn::Mul(xi, hn::Sub(hn::Mul(two, xi), one));
        N[2] = hn::Mul(eta, hn::Sub(hn::Mul(two, eta), one));
        N[3] = hn::Mul(hn::Mul(four, l0), xi);
        N[4] = hn::Mul(hn::Mul(four, xi), eta);
        N[5] = hn::Mul(hn::Mul(four, eta), l0);
    } else if constexpr (T == ElementType::Quad4) {
        const V q = hn::Set(d, 0.25);
        const V xm = hn::Sub(one, xi), xp = hn::Add(one, xi), em = hn::Sub(one, eta), ep = hn::Add(one, eta);
        N[0] = hn::Mul(hn::Mul(q, xm), em);
        N[1] = hn::Mul(hn::Mul(q, xp), em);
        N[2] = hn::Mul(hn::Mul(q, xp), ep);
        N[3] = hn::Mul(hn::Mul(q, xm), ep);
    } else if constexpr (T == ElementType::Quad8) {
        const V q = hn::Set(d, 0.25), h = hn::Set(d, 0.5);
        const V xm = hn::Sub(one, xi), xp = hn::Add(one, xi), em = hn::Sub(one, eta), ep = hn::Add(one, eta);
        const V nxi = hn::Neg(xi);
        N[0] = hn::Mul(hn::Mul(hn::Mul(q, xm), em), hn::Sub(hn::Sub(nxi, eta), one));
        N[1] = hn::Mul(hn::Mul(hn::Mul(q, xp), em), hn::Sub(hn::Sub(xi, eta), one));
        N[2] = hn::Mul(hn::Mul(hn::Mul(q, xp), ep), hn::Sub(hn::Add(xi, eta), one));
        N[3] = hn::Mul(hn::Mul(hn::Mul(q, xm), ep), hn::Sub(hn::Add(nxi, eta), one));
        const V bx = hn::Sub(one, hn::Mul(xi, xi)), by = hn::Sub(one, hn::Mul(eta, eta));
        N[4] = hn::Mul(hn::Mul(h, bx), em);
        N[5] = hn::Mul(hn::Mul(h, xp), by);
        N[6] = hn::Mul(hn::Mul(h, bx), ep);
        N[7] = hn::Mul(hn::Mul(h, xm), by);
    } else {  // Quad9: tensor-product Lagrange, detail::lagrange2 per axis
        static_assert(T == ElementType::Quad9);
        const V h = hn::Set(d, 0.5);
        const V nx[3] = {hn::Mul(hn::Mul(h, xi), hn::Sub(xi, one)), hn::Mul(hn::Mul(h, xi), hn::Add(xi, one)),
                         hn::Sub(one, hn::Mul(xi, xi))};
        const V ny[3] = {hn::Mul(hn::Mul(h, eta), hn::Sub(eta, one)), hn::Mul(hn::Mul(h, eta), hn::Add(eta, one)),
                         hn::Sub(one, hn::Mul(eta, eta))};
        using Traits = ElementTraits<ElementType::Quad9>;
        for (int i = 0; i < 9; ++i) N[i] = hn::Mul(nx[Traits::kA[i]], ny[Traits::kB[i]]);
    }
}

template <ElementType T>
HWY_INLINE void shadeRow(const double* attr, const double* xi_p, const double* eta_p, const std::int32_t* winner_p,
                         std::size_t n, std::int32_t k, double* value_p) {
    constexpr int nodes = ElementTraits<T>::kNodes;
    const D d;
    const hn::Rebind<std::int32_t, D> di;
    const std::size_t L = hn::Lanes(d);
    const V kv = hn::Set(d, static_cast<double>(k));  // winners compared as doubles: exact for int32
    for (std::size_t i = 0; i < n; i += L) {
        // Whole vectors of the padded tile buffers (kLanePad, sensor.hpp).
        const auto m = hn::And(hn::FirstN(d, n - i), hn::Eq(hn::PromoteTo(d, hn::LoadU(di, winner_p + i)), kv));
        if (hn::AllFalse(d, m)) continue;
        V N[nodes];
        shapeV<T>(d, hn::LoadU(d, xi_p + i), hn::LoadU(d, eta_p + i), N);
        // Accumulated from zero in node order, as the scalar reference sums.
        V v = hn::Zero(d);
        for (int q = 0; q < nodes; ++q) v = hn::Add(v, hn::Mul(N[q], hn::Set(d, attr[q])));
        storeTaken(d, m, hn::AllTrue(d, m), v, value_p + i);
    }
}

// Texture coordinates (u, v) = sum_i N_i (u_i, v_i) of the samples k won, compacted: the batch
// the texture sampler then takes (kernels/shade.hpp, shadeTexture).
template <ElementType T>
HWY_INLINE std::size_t uvRow(const double* attr, const double* xi_p, const double* eta_p,
                             const std::int32_t* winner_p, std::size_t n, std::int32_t k, std::size_t first,
                             double* u_p, double* v_p, std::size_t* sample_p) {
    constexpr int nodes = ElementTraits<T>::kNodes;
    const D d;
    const hn::Rebind<std::int32_t, D> di;
    const hn::RebindToUnsigned<D> du;
    const std::size_t L = hn::Lanes(d);
    const V kv = hn::Set(d, static_cast<double>(k));
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; i += L) {
        const auto m = hn::And(hn::FirstN(d, n - i), hn::Eq(hn::PromoteTo(d, hn::LoadU(di, winner_p + i)), kv));
        if (hn::AllFalse(d, m)) continue;
        V N[nodes];
        shapeV<T>(d, hn::LoadU(d, xi_p + i), hn::LoadU(d, eta_p + i), N);
        V u = hn::Zero(d), v = hn::Zero(d);
        for (int q = 0; q < nodes; ++q) {
            u = hn::Add(u, hn::Mul(N[q], hn::Set(d, attr[2 * q])));
            v = hn::Add(v, hn::Mul(N[q], hn::Set(d, attr[2 * q + 1])));
        }
        // Whole vectors may be written past `count`: the caller pads the outputs by Lanes.
        const auto index = hn::Iota(du, static_cast<std::uint64_t>(first + i));
        auto* sample = reinterpret_cast<std::uint64_t*>(sample_p) + count;
        const std::size_t won = hn::CountTrue(d, m);
        const bool all = won == std::min(L, n - i);  // every lane of the row k's: already in order
        storeCompacted(d, m, all, u, u_p + count);
        storeCompacted(d, m, all, v, v_p + count);
        storeCompacted(du, hn::RebindMask(du, m), all, index, sample);
        count += won;
    }
    return count;
}

// HWY_EXPORT needs one named, non-template function per kernel: one pair per element type.
#define DICRASTER_NODAL_ROW_KERNELS(T)                                                                        \
    void ShadeNodalRow##T(const double* a, const double* x, const double* e, const std::int32_t* w,          \
                          std::size_t n, std::int32_t k, double* v) {                                      \
        shadeRow<ElementType::T>(a, x, e, w, n, k, v);                                                      \
    }                                                                                                       \
    std::size_t UvRow##T(const double* a, const double* x, const double* e, const std::int32_t* w,           \
                         std::size_t n, std::int32_t k, std::size_t first, double* u, double* v,           \
                         std::size_t* t) {                                                                  \
        return uvRow<ElementType::T>(a, x, e, w, n, k, first, u, v, t);                                    \
    }
DICRASTER_NODAL_ROW_KERNELS(Tri3)
DICRASTER_NODAL_ROW_KERNELS(Tri6)
DICRASTER_NODAL_ROW_KERNELS(Quad4)
DICRASTER_NODAL_ROW_KERNELS(Quad8)
DICRASTER_NODAL_ROW_KERNELS(Quad9)
#undef DICRASTER_NODAL_ROW_KERNELS

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dicraster::detail {

static_assert(HWY_MAX_BYTES / sizeof(double) <= kUvRowPadding);

// Each element type's two kernels, exported, dispatched and instantiated.
#define DICRASTER_NODAL_ROW_DISPATCH(T)                                                                       \
    HWY_EXPORT(ShadeNodalRow##T);                                                                           \
    HWY_EXPORT(UvRow##T);                                                                                   \
    template <>                                                                                             \
    void shadeNodalRow<ElementType::T>(const double* attr, const double* xi, const double* eta,             \
                                       const std::int32_t* winner, std::size_t n, std::int32_t k,          \
                                       double* value) {                                                     \
        HWY_DYNAMIC_DISPATCH(ShadeNodalRow##T)(attr, xi, eta, winner, n, k, value);                         \
    }                                                                                                       \
    template <>                                                                                             \
    std::size_t uvRow<ElementType::T>(const double* attr, const double* xi, const double* eta,              \
                                      const std::int32_t* winner, std::size_t n, std::int32_t k,           \
                                      std::size_t first, double* u, double* v, std::size_t* sample) {      \
        return HWY_DYNAMIC_DISPATCH(UvRow##T)(attr, xi, eta, winner, n, k, first, u, v, sample);            \
    }
DICRASTER_NODAL_ROW_DISPATCH(Tri3)
DICRASTER_NODAL_ROW_DISPATCH(Tri6)
DICRASTER_NODAL_ROW_DISPATCH(Quad4)
DICRASTER_NODAL_ROW_DISPATCH(Quad8)
DICRASTER_NODAL_ROW_DISPATCH(Quad9)
#undef DICRASTER_NODAL_ROW_DISPATCH

}  // namespace dicraster::detail
#endif
