// SIMD nodal shading (see nodal_shade.hpp), one build per Highway target.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/nodal_shade.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "simd/nodal_shade.hpp"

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
        const auto lanes = hn::FirstN(di, n - i);
        const auto m = hn::And(hn::FirstN(d, n - i), hn::Eq(hn::PromoteTo(d, hn::MaskedLoad(lanes, di, winner_p + i)), kv));
        if (hn::AllFalse(d, m)) continue;
        V N[nodes];
        shapeV<T>(d, hn::MaskedLoad(m, d, xi_p + i), hn::MaskedLoad(m, d, eta_p + i), N);
        // Accumulated from zero in node order, as the scalar reference sums.
        V v = hn::Zero(d);
        for (int q = 0; q < nodes; ++q) v = hn::Add(v, hn::Mul(N[q], hn::Set(d, attr[q])));
        hn::BlendedStore(v, m, d, value_p + i);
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
        const auto lanes = hn::FirstN(di, n - i);
        const auto m = hn::And(hn::FirstN(d, n - i), hn::Eq(hn::PromoteTo(d, hn::MaskedLoad(lanes, di, winner_p + i)), kv));
        if (hn::AllFalse(d, m)) continue;
        V N[nodes];
        shapeV<T>(d, hn::MaskedLoad(m, d, xi_p + i), hn::MaskedLoad(m, d, eta_p + i), N);
        V u = hn::Zero(d), v = hn::Zero(d);
        for (int q = 0; q < nodes; ++q) {
            u = hn::Add(u, hn::Mul(N[q], hn::Set(d, attr[2 * q])));
            v = hn::Add(v, hn::Mul(N[q], hn::Set(d, attr[2 * q + 1])));
        }
        // CompressStore may write a whole vector: the caller pads the outputs by Lanes.
        hn::CompressStore(u, m, d, u_p + count);
        hn::CompressStore(v, m, d, v_p + count);
        const auto index = hn::Iota(du, static_cast<std::uint64_t>(first + i));
        count += hn::CompressStore(index, hn::RebindMask(du, m), du, reinterpret_cast<std::uint64_t*>(sample_p) + count);
    }
    return count;
}

void ShadeNodalRowTri3(const double* a, const double* x, const double* e, const std::int32_t* w, std::size_t n,
                       std::int32_t k, double* v) {
    shadeRow<ElementType::Tri3>(a, x, e, w, n, k, v);
}
void ShadeNodalRowTri6(const double* a, const double* x, const double* e, const std::int32_t* w, std::size_t n,
                       std::int32_t k, double* v) {
    shadeRow<ElementType::Tri6>(a, x, e, w, n, k, v);
}
void ShadeNodalRowQuad4(const double* a, const double* x, const double* e, const std::int32_t* w, std::size_t n,
                        std::int32_t k, double* v) {
    shadeRow<ElementType::Quad4>(a, x, e, w, n, k, v);
}
void ShadeNodalRowQuad8(const double* a, const double* x, const double* e, const std::int32_t* w, std::size_t n,
                        std::int32_t k, double* v) {
    shadeRow<ElementType::Quad8>(a, x, e, w, n, k, v);
}
void ShadeNodalRowQuad9(const double* a, const double* x, const double* e, const std::int32_t* w, std::size_t n,
                        std::int32_t k, double* v) {
    shadeRow<ElementType::Quad9>(a, x, e, w, n, k, v);
}

std::size_t UvRowTri3(const double* a, const double* x, const double* e, const std::int32_t* w, std::size_t n,
                     std::int32_t k, std::size_t first, double* u, double* v, std::size_t* t) {
    return uvRow<ElementType::Tri3>(a, x, e, w, n, k, first, u, v, t);
}
std::size_t UvRowTri6(const double* a, const double* x, const double* e, const std::int32_t* w, std::size_t n,
                     std::int32_t k, std::size_t first, double* u, double* v, std::size_t* t) {
    return uvRow<ElementType::Tri6>(a, x, e, w, n, k, first, u, v, t);
}
std::size_t UvRowQuad4(const double* a, const double* x, const double* e, const std::int32_t* w, std::size_t n,
                     std::int32_t k, std::size_t first, double* u, double* v, std::size_t* t) {
    return uvRow<ElementType::Quad4>(a, x, e, w, n, k, first, u, v, t);
}
std::size_t UvRowQuad8(const double* a, const double* x, const double* e, const std::int32_t* w, std::size_t n,
                     std::int32_t k, std::size_t first, double* u, double* v, std::size_t* t) {
    return uvRow<ElementType::Quad8>(a, x, e, w, n, k, first, u, v, t);
}
std::size_t UvRowQuad9(const double* a, const double* x, const double* e, const std::int32_t* w, std::size_t n,
                     std::int32_t k, std::size_t first, double* u, double* v, std::size_t* t) {
    return uvRow<ElementType::Quad9>(a, x, e, w, n, k, first, u, v, t);
}

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dicraster::detail {

static_assert(HWY_MAX_BYTES / sizeof(double) <= kUvRowPadding);

HWY_EXPORT(ShadeNodalRowTri3);
HWY_EXPORT(ShadeNodalRowTri6);
HWY_EXPORT(ShadeNodalRowQuad4);
HWY_EXPORT(ShadeNodalRowQuad8);
HWY_EXPORT(ShadeNodalRowQuad9);
HWY_EXPORT(UvRowTri3);
HWY_EXPORT(UvRowTri6);
HWY_EXPORT(UvRowQuad4);
HWY_EXPORT(UvRowQuad8);
HWY_EXPORT(UvRowQuad9);

template <ElementType T>
void shadeNodalRow(const double* attr, const double* xi, const double* eta, const std::int32_t* winner, std::size_t n,
                   std::int32_t k, double* value) {
    if constexpr (T == ElementType::Tri3) HWY_DYNAMIC_DISPATCH(ShadeNodalRowTri3)(attr, xi, eta, winner, n, k, value);
    if constexpr (T == ElementType::Tri6) HWY_DYNAMIC_DISPATCH(ShadeNodalRowTri6)(attr, xi, eta, winner, n, k, value);
    if constexpr (T == ElementType::Quad4) HWY_DYNAMIC_DISPATCH(ShadeNodalRowQuad4)(attr, xi, eta, winner, n, k, value);
    if constexpr (T == ElementType::Quad8) HWY_DYNAMIC_DISPATCH(ShadeNodalRowQuad8)(attr, xi, eta, winner, n, k, value);
    if constexpr (T == ElementType::Quad9) HWY_DYNAMIC_DISPATCH(ShadeNodalRowQuad9)(attr, xi, eta, winner, n, k, value);
}

template void shadeNodalRow<ElementType::Tri3>(const double*, const double*, const double*, const std::int32_t*,
                                               std::size_t, std::int32_t, double*);
template void shadeNodalRow<ElementType::Tri6>(const double*, const double*, const double*, const std::int32_t*,
                                               std::size_t, std::int32_t, double*);
template void shadeNodalRow<ElementType::Quad4>(const double*, const double*, const double*, const std::int32_t*,
                                                std::size_t, std::int32_t, double*);
template void shadeNodalRow<ElementType::Quad8>(const double*, const double*, const double*, const std::int32_t*,
                                                std::size_t, std::int32_t, double*);
template void shadeNodalRow<ElementType::Quad9>(const double*, const double*, const double*, const std::int32_t*,
                                                std::size_t, std::int32_t, double*);

template <ElementType T>
std::size_t uvRow(const double* attr, const double* xi, const double* eta, const std::int32_t* winner, std::size_t n,
                  std::int32_t k, std::size_t first, double* u, double* v, std::size_t* sample) {
    if constexpr (T == ElementType::Tri3) return HWY_DYNAMIC_DISPATCH(UvRowTri3)(attr, xi, eta, winner, n, k, first, u, v, sample);
    if constexpr (T == ElementType::Tri6) return HWY_DYNAMIC_DISPATCH(UvRowTri6)(attr, xi, eta, winner, n, k, first, u, v, sample);
    if constexpr (T == ElementType::Quad4) return HWY_DYNAMIC_DISPATCH(UvRowQuad4)(attr, xi, eta, winner, n, k, first, u, v, sample);
    if constexpr (T == ElementType::Quad8) return HWY_DYNAMIC_DISPATCH(UvRowQuad8)(attr, xi, eta, winner, n, k, first, u, v, sample);
    if constexpr (T == ElementType::Quad9) return HWY_DYNAMIC_DISPATCH(UvRowQuad9)(attr, xi, eta, winner, n, k, first, u, v, sample);
}
template std::size_t uvRow<ElementType::Tri3>(const double*, const double*, const double*, const std::int32_t*, std::size_t,
                                               std::int32_t, std::size_t, double*, double*, std::size_t*);
template std::size_t uvRow<ElementType::Tri6>(const double*, const double*, const double*, const std::int32_t*, std::size_t,
                                               std::int32_t, std::size_t, double*, double*, std::size_t*);
template std::size_t uvRow<ElementType::Quad4>(const double*, const double*, const double*, const std::int32_t*, std::size_t,
                                               std::int32_t, std::size_t, double*, double*, std::size_t*);
template std::size_t uvRow<ElementType::Quad8>(const double*, const double*, const double*, const std::int32_t*, std::size_t,
                                               std::int32_t, std::size_t, double*, double*, std::size_t*);
template std::size_t uvRow<ElementType::Quad9>(const double*, const double*, const double*, const std::int32_t*, std::size_t,
                                               std::int32_t, std::size_t, double*, double*, std::size_t*);

}  // namespace dicraster::detail
#endif
