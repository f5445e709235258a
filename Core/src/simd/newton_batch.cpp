// SIMD Newton batch (see newton_batch.hpp). Compiled once per Highway target (AVX2, AVX-512, ...)
// by foreach_target; HWY_DYNAMIC_DISPATCH picks the best one this CPU supports at run time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/newton_batch.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "simd/newton_batch.hpp"

#include <limits>
#include <utility>

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;

// The projected residual r = sum_i N_i(xi, eta) (x_n W_i - X_i) (eq. 26) and W = sum_i N_i W_i are
// polynomials in (xi, eta); expanded once per element into monomials xi^p eta^q, an iteration
// evaluates them and their derivatives from a few powers instead of every shape function and its
// two derivatives (about a third of the arithmetic for quad8). Monomials<T>::kN[i] expands
// ElementTraits<T>::shape's N_i (element.hpp), the scalar reference solveProjectedResidual's map.
template <ElementType T>
struct Monomials;
template <>
struct Monomials<ElementType::Tri6> {
    static constexpr int kCount = 6;
    static constexpr int kP[kCount] = {0, 1, 0, 2, 1, 0}, kQ[kCount] = {0, 0, 1, 0, 1, 2};
    static constexpr double kN[6][kCount] = {{1, -3, -3, 2, 4, 2}, {0, -1, 0, 2, 0, 0}, {0, 0, -1, 0, 0, 2},
                                             {0, 4, 0, -4, -4, 0}, {0, 0, 0, 0, 4, 0},  {0, 0, 4, 0, -4, -4}};
};
template <>
struct Monomials<ElementType::Quad4> {
    static constexpr int kCount = 4;
    static constexpr int kP[kCount] = {0, 1, 0, 1}, kQ[kCount] = {0, 0, 1, 1};
    static constexpr double kN[4][kCount] = {
        {0.25, -0.25, -0.25, 0.25}, {0.25, 0.25, -0.25, -0.25}, {0.25, 0.25, 0.25, 0.25}, {0.25, -0.25, 0.25, -0.25}};
};
template <>
struct Monomials<ElementType::Quad8> {
    static constexpr int kCount = 8;
    static constexpr int kP[kCount] = {0, 1, 0, 2, 1, 0, 2, 1}, kQ[kCount] = {0, 0, 1, 0, 1, 2, 1, 2};
    static constexpr double kN[8][kCount] = {
        {-0.25, 0, 0, 0.25, 0.25, 0.25, -0.25, -0.25}, {-0.25, 0, 0, 0.25, -0.25, 0.25, -0.25, 0.25},
        {-0.25, 0, 0, 0.25, 0.25, 0.25, 0.25, 0.25},   {-0.25, 0, 0, 0.25, -0.25, 0.25, 0.25, -0.25},
        {0.5, 0, -0.5, -0.5, 0, 0, 0.5, 0},            {0.5, 0.5, 0, 0, 0, -0.5, 0, -0.5},
        {0.5, 0, 0.5, -0.5, 0, 0, -0.5, 0},            {0.5, -0.5, 0, 0, 0, -0.5, 0, 0.5}};
};
template <>
struct Monomials<ElementType::Quad9> {
    static constexpr int kCount = 9;
    static constexpr int kP[kCount] = {0, 1, 0, 2, 1, 0, 2, 1, 2}, kQ[kCount] = {0, 0, 1, 0, 1, 2, 1, 2, 2};
    static constexpr double kN[9][kCount] = {
        {0, 0, 0, 0, 0.25, 0, -0.25, -0.25, 0.25},  {0, 0, 0, 0, -0.25, 0, -0.25, 0.25, 0.25},
        {0, 0, 0, 0, 0.25, 0, 0.25, 0.25, 0.25},    {0, 0, 0, 0, -0.25, 0, 0.25, -0.25, 0.25},
        {0, 0, -0.5, 0, 0, 0.5, 0.5, 0, -0.5},      {0, 0.5, 0, 0.5, 0, 0, 0, -0.5, -0.5},
        {0, 0, 0.5, 0, 0, 0.5, -0.5, 0, -0.5},      {0, -0.5, 0, 0.5, 0, 0, 0, 0.5, -0.5},
        {1, 0, 0, -1, 0, -1, 0, 0, 1}};
};

// Monomial coefficients of a nodal field: c_m = sum_i v_i kN[i][m].
template <ElementType T>
void monomialCoefficients(const double* v, double* c) {
    using Mo = Monomials<T>;
    for (int m = 0; m < Mo::kCount; ++m) {
        c[m] = 0.0;
        for (int i = 0; i < ElementTraits<T>::kNodes; ++i) c[m] += Mo::kN[i][m] * v[i];
    }
}

// xi^p eta^q from the powers X[p] = xi^p, Y[q] = eta^q (X[0] = Y[0] = 1 need no multiply).
template <int p, int q>
HWY_INLINE V power(const V* X, const V* Y) {
    if constexpr (p == 0) return Y[q];
    else if constexpr (q == 0) return X[p];
    else return hn::Mul(X[p], Y[q]);
}

// Term m of f = sum_m c_m xi^p eta^q and of its derivatives; d/dxi xi^p eta^q = p xi^(p-1) eta^q
// with DX[p] = p xi^(p-1), likewise for eta.
template <ElementType T, int m>
HWY_INLINE void term(const V* c, const V* X, const V* Y, const V* DX, const V* DY, V& f, V& f_xi, V& f_eta) {
    constexpr int p = Monomials<T>::kP[m], q = Monomials<T>::kQ[m];
    if constexpr (m == 0) {
        f = c[0];
        return;
    } else {
        f = hn::MulAdd(c[m], power<p, q>(X, Y), f);
    }
    if constexpr (p > 0) {
        V t;
        if constexpr (p == 1) t = Y[q];
        else if constexpr (q == 0) t = DX[p];
        else t = hn::Mul(DX[p], Y[q]);
        f_xi = hn::MulAdd(c[m], t, f_xi);
    }
    if constexpr (q > 0) {
        V t;
        if constexpr (q == 1) t = X[p];
        else if constexpr (p == 0) t = DY[q];
        else t = hn::Mul(X[p], DY[q]);
        f_eta = hn::MulAdd(c[m], t, f_eta);
    }
}

template <ElementType T, std::size_t... m>
HWY_INLINE void evaluateTerms(const V* c, const V* X, const V* Y, const V* DX, const V* DY, V& f, V& f_xi, V& f_eta,
                              std::index_sequence<m...>) {
    (term<T, static_cast<int>(m)>(c, X, Y, DX, DY, f, f_xi, f_eta), ...);
}

// f = sum_m c_m xi^p eta^q and its derivatives, with lane-wise coefficients c; f_xi, f_eta must
// come in as zero.
template <ElementType T>
HWY_INLINE void evaluate(const V* c, const V* X, const V* Y, const V* DX, const V* DY, V& f, V& f_xi, V& f_eta) {
    evaluateTerms<T>(c, X, Y, DX, DY, f, f_xi, f_eta, std::make_index_sequence<Monomials<T>::kCount>{});
}

template <ElementType T>
HWY_INLINE M insideDomain(D d, V xi, V eta, double margin) {
    const V lo = hn::Set(d, -margin);
    if constexpr (ElementTraits<T>::kTriangle) {
        return hn::And(hn::And(hn::Ge(xi, lo), hn::Ge(eta, lo)), hn::Le(xi + eta, hn::Set(d, 1.0 + margin)));
    } else {
        const V hi = hn::Set(d, 1.0 + margin), neg = hn::Set(d, -1.0 - margin);
        return hn::And(hn::And(hn::Ge(xi, neg), hn::Le(xi, hi)), hn::And(hn::Ge(eta, neg), hn::Le(eta, hi)));
    }
}

// One vector of sensor points: the same iteration as solveProjectedResidual, lanes retiring as
// they meet its stopping rule; retired lanes keep their values.
template <ElementType T>
HWY_INLINE void solveVector(D d, const ClipNodes<T>& nodes, const NewtonSettings& s, double* HWY_RESTRICT xn_p,
                            double* HWY_RESTRICT yn_p, double* HWY_RESTRICT xi_p, double* HWY_RESTRICT eta_p,
                            double* HWY_RESTRICT depth_p, double* HWY_RESTRICT ok_p) {
    using Mo = Monomials<T>;
    constexpr int nm = Mo::kCount;
    double cx[nm], cy[nm], cw[nm];
    monomialCoefficients<T>(nodes.X, cx);
    monomialCoefficients<T>(nodes.Y, cy);
    monomialCoefficients<T>(nodes.W, cw);
    const V xn = hn::LoadU(d, xn_p), yn = hn::LoadU(d, yn_p);
    // Residual coefficients per lane: x_n W - X and y_n W - Y, expanded.
    V a[nm], b[nm], wc[nm];
    for (int m = 0; m < nm; ++m) {
        wc[m] = hn::Set(d, cw[m]);
        a[m] = hn::MulSub(xn, wc[m], hn::Set(d, cx[m]));
        b[m] = hn::MulSub(yn, wc[m], hn::Set(d, cy[m]));
    }
    V xi = hn::LoadU(d, xi_p), eta = hn::LoadU(d, eta_p);
    V out_xi = xi, out_eta = eta, out_w = hn::Zero(d), out_ok = hn::Zero(d);
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
    const V focal = hn::Set(d, s.focal), focal2 = hn::Set(d, s.focal * s.focal);
    const V target = hn::Set(d, s.target_residual_px), tol = hn::Set(d, s.residual_tolerance_px);
    const V det_tol = hn::Set(d, s.det_tolerance), max_step = hn::Set(d, s.max_step);
    const V step_tol = hn::Set(d, s.step_tolerance);
    M active = hn::FirstN(d, hn::Lanes(d));
    M last = hn::Not(active);
    for (int it = 0;; ++it) {
        const V X[3] = {one, xi, hn::Mul(xi, xi)}, Y[3] = {one, eta, hn::Mul(eta, eta)};
        const V DX[3] = {zero, one, hn::Mul(two, xi)}, DY[3] = {zero, one, hn::Mul(two, eta)};
        V rx = zero, ry = zero, j00 = zero, j01 = zero, j10 = zero, j11 = zero, w = zero, w_xi = zero, w_eta = zero;
        evaluate<T>(a, X, Y, DX, DY, rx, j00, j01);
        evaluate<T>(b, X, Y, DX, DY, ry, j10, j11);
        evaluate<T>(wc, X, Y, DX, DY, w, w_xi, w_eta);  // derivatives unused: the compiler drops them
        const V det = j00 * j11 - j01 * j10;
        const V r2 = rx * rx + ry * ry;
        const V tw = target * w;
        const M behind = hn::Not(hn::Gt(w, zero));
        const M singular = hn::Or(hn::Eq(det, zero), hn::Not(hn::IsFinite(det)));
        const M reached = hn::Le(r2 * focal2, tw * tw);
        const M stop_now = it >= s.max_iterations ? hn::FirstN(d, hn::Lanes(d))
                                                  : hn::Or(hn::Or(last, reached), behind);
        const M finishing = hn::And(active, hn::Or(stop_now, singular));
        if (!hn::AllFalse(d, finishing)) {
            // Acceptance at the returned point, as in the scalar solver.
            const V to_px = focal / w;
            const V res_px = hn::Sqrt(r2) * to_px;
            const V det_px = hn::Abs(det * to_px * to_px);
            M ok = hn::And(hn::Lt(res_px, tol), hn::Gt(det_px, det_tol));
            ok = hn::And(ok, hn::And(hn::IsFinite(xi), hn::IsFinite(eta)));
            ok = hn::AndNot(behind, ok);
            // A singular Jacobian before the stopping rule holds is a failure, as in the scalar code.
            ok = hn::And(ok, stop_now);
            out_xi = hn::IfThenElse(finishing, xi, out_xi);
            out_eta = hn::IfThenElse(finishing, eta, out_eta);
            out_w = hn::IfThenElse(finishing, w, out_w);
            out_ok = hn::IfThenElse(finishing, hn::IfThenElseZero(ok, one), out_ok);
            active = hn::AndNot(finishing, active);
            if (hn::AllFalse(d, active)) break;
        }
        if (it >= s.stall_iterations) {
            const V stall = hn::Set(d, s.stall_residual_px) * w;
            const M stalled = hn::And(active, hn::Gt(r2 * focal2, stall * stall));
            if (!hn::AllFalse(d, stalled)) {
                out_xi = hn::IfThenElse(stalled, xi, out_xi);
                out_eta = hn::IfThenElse(stalled, eta, out_eta);
                out_ok = hn::IfThenElse(stalled, hn::Set(d, -1.0), out_ok);
                active = hn::AndNot(stalled, active);
                if (hn::AllFalse(d, active)) break;
            }
        }
        const V inv_det = one / det;
        V dx = (j11 * rx - j01 * ry) * inv_det;
        V dy = (j00 * ry - j10 * rx) * inv_det;
        const V len = hn::Max(hn::Abs(dx), hn::Abs(dy));
        const M clamp = hn::Gt(len, max_step);
        if (!hn::AllFalse(d, clamp)) {  // rare after the affine seed: skip the divide otherwise
            const V scale = hn::IfThenElse(clamp, max_step / len, one);
            dx = dx * scale;
            dy = dy * scale;
        }
        xi = hn::IfThenElse(active, xi - dx, xi);
        eta = hn::IfThenElse(active, eta - dy, eta);
        if (s.escape_margin > 0.0) {
            const M escaped = hn::AndNot(insideDomain<T>(d, xi, eta, s.escape_margin), active);
            if (!hn::AllFalse(d, escaped)) {
                out_xi = hn::IfThenElse(escaped, xi, out_xi);
                out_eta = hn::IfThenElse(escaped, eta, out_eta);
                out_ok = hn::IfThenElse(escaped, hn::Set(d, -1.0), out_ok);
                active = hn::AndNot(escaped, active);
                if (hn::AllFalse(d, active)) break;
            }
        }
        last = hn::And(active, hn::Lt(len, step_tol));
    }
    hn::StoreU(out_xi, d, xi_p);
    hn::StoreU(out_eta, d, eta_p);
    hn::StoreU(out_w, d, depth_p);
    hn::StoreU(out_ok, d, ok_p);
}

template <ElementType T>
void solveBatch(const ClipNodes<T>& nodes, const NewtonSettings& s, NewtonBatch& batch) {
    const D d;
    const std::size_t L = hn::Lanes(d);
    for (std::size_t k = 0; k < batch.count; k += L)
        solveVector<T>(d, nodes, s, batch.xn.data() + k, batch.yn.data() + k, batch.xi.data() + k,
                       batch.eta.data() + k, batch.depth.data() + k, batch.converged.data() + k);
}

void SolveTri6(const ClipNodes<ElementType::Tri6>& c, const NewtonSettings& s, NewtonBatch& b) { solveBatch(c, s, b); }
void SolveQuad4(const ClipNodes<ElementType::Quad4>& c, const NewtonSettings& s, NewtonBatch& b) { solveBatch(c, s, b); }
void SolveQuad8(const ClipNodes<ElementType::Quad8>& c, const NewtonSettings& s, NewtonBatch& b) { solveBatch(c, s, b); }
void SolveQuad9(const ClipNodes<ElementType::Quad9>& c, const NewtonSettings& s, NewtonBatch& b) { solveBatch(c, s, b); }

}  // namespace dicraster::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dicraster::detail {

HWY_EXPORT(SolveTri6);
HWY_EXPORT(SolveQuad4);
HWY_EXPORT(SolveQuad8);
HWY_EXPORT(SolveQuad9);

template <>
void solveNewtonBatch<ElementType::Tri6>(const ClipNodes<ElementType::Tri6>& c, const NewtonSettings& s, NewtonBatch& b) {
    HWY_DYNAMIC_DISPATCH(SolveTri6)(c, s, b);
}
template <>
void solveNewtonBatch<ElementType::Quad4>(const ClipNodes<ElementType::Quad4>& c, const NewtonSettings& s, NewtonBatch& b) {
    HWY_DYNAMIC_DISPATCH(SolveQuad4)(c, s, b);
}
template <>
void solveNewtonBatch<ElementType::Quad8>(const ClipNodes<ElementType::Quad8>& c, const NewtonSettings& s, NewtonBatch& b) {
    HWY_DYNAMIC_DISPATCH(SolveQuad8)(c, s, b);
}
template <>
void solveNewtonBatch<ElementType::Quad9>(const ClipNodes<ElementType::Quad9>& c, const NewtonSettings& s, NewtonBatch& b) {
    HWY_DYNAMIC_DISPATCH(SolveQuad9)(c, s, b);
}

}  // namespace dicraster::detail
#endif
