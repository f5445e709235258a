// SIMD Newton batch (see newton_batch.hpp). Compiled once per Highway target (AVX2, AVX-512, ...)
// by foreach_target; HWY_DYNAMIC_DISPATCH picks the best one this CPU supports at run time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/newton_batch.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "simd/newton_batch.hpp"

#include <algorithm>
#include <limits>
#include <utility>

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;

// The projected residual r = sum_i N_i(xi, eta) (x_n W_i - X_i) (eq. 26) and W = sum_i N_i W_i are
// polynomials in (xi, eta); expanded once per element into monomials xi^p eta^q (Monomials<T>,
// element.hpp), an iteration evaluates them and their derivatives from a few powers instead of
// every shape function and its two derivatives (about a third of the arithmetic for quad8).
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

// The element's X, Y and W as monomial coefficients (monomialCoefficients), once per batch.
template <ElementType T>
struct ExpandedNodes {
    double cx[Monomials<T>::kCount], cy[Monomials<T>::kCount], cw[Monomials<T>::kCount];
    explicit ExpandedNodes(const ClipNodes<T>& nodes) {
        monomialCoefficients<T>(nodes.X, cx);
        monomialCoefficients<T>(nodes.Y, cy);
        monomialCoefficients<T>(nodes.W, cw);
    }
};

// The batch-wide constants of the iteration, as vectors.
struct IterationConstants {
    V zero, one, two, focal, focal2, target, tol, det_tol, max_step, step_tol, stall;
    bool predict;
    explicit IterationConstants(D d, const NewtonSettings& s)
        : zero(hn::Zero(d)), one(hn::Set(d, 1.0)), two(hn::Set(d, 2.0)), focal(hn::Set(d, s.focal)),
          focal2(hn::Set(d, s.focal * s.focal)), target(hn::Set(d, s.target_residual_px)),
          tol(hn::Set(d, s.residual_tolerance_px)), det_tol(hn::Set(d, s.det_tolerance)),
          max_step(hn::Set(d, s.max_step)), step_tol(hn::Set(d, s.step_tolerance)),
          stall(hn::Set(d, s.stall_residual_px)),
          // Every iterate stays within the escape margin of the domain, where the remainder bound holds.
          predict(s.escape_margin > 0.0 && s.escape_margin <= 1.0) {}
};

// One vector of sensor points in flight: the same iteration as solveProjectedResidual, lanes
// retiring as they meet its stopping rule; retired lanes keep their values.
template <ElementType T>
struct VectorSolve {
    static constexpr int nm = Monomials<T>::kCount;
    V a[nm], b[nm];    // residual coefficients per lane: x_n W - X and y_n W - Y, expanded
    V remainder;       // 1/2 max|d2 R| per unit step, for the predicted stop
    V xi, eta, out_xi, out_eta, out_w, out_ok;
    M active, last;

    // Lanes [0, n) of xn/yn/xi/eta (n <= Lanes; the rest take no part).
    VectorSolve(D d, const ExpandedNodes<T>& e, const V* wc, const NewtonRemainderWeights<T>& weights,
                const double* xn_p, const double* yn_p, const double* xi_p, const double* eta_p, std::size_t n) {
        const V xn = hn::LoadU(d, xn_p), yn = hn::LoadU(d, yn_p);
        for (int m = 0; m < nm; ++m) {
            a[m] = hn::MulSub(xn, wc[m], hn::Set(d, e.cx[m]));
            b[m] = hn::MulSub(yn, wc[m], hn::Set(d, e.cy[m]));
        }
        // The predicted stop's bound from the lane's own monomial coefficients, as
        // NewtonRemainderWeights::remainder computes it in the scalar solver.
        // Only the monomials of degree two and more have second derivatives: the zero weights'
        // terms (kP, kQ are constants of the unrolled loop) are left out, as adding zero changes
        // no sum.
        auto largest = [&](const V* c) {
            V hxx = hn::Zero(d), hxy = hn::Zero(d), hyy = hn::Zero(d);
            for (int m = 0; m < nm; ++m) {
                const int p = Monomials<T>::kP[m], q = Monomials<T>::kQ[m];
                if (p + q < 2) continue;
                const V abs_c = hn::Abs(c[m]);
                if (p >= 2) hxx = hn::Add(hxx, hn::Mul(hn::Set(d, weights.xx[m]), abs_c));
                if (p >= 1 && q >= 1) hxy = hn::Add(hxy, hn::Mul(hn::Set(d, weights.xy[m]), abs_c));
                if (q >= 2) hyy = hn::Add(hyy, hn::Mul(hn::Set(d, weights.yy[m]), abs_c));
            }
            return hn::Max(hxx, hn::Max(hxy, hyy));
        };
        remainder = hn::Mul(hn::Set(d, 0.5), hn::Add(largest(a), largest(b)));
        xi = hn::LoadU(d, xi_p), eta = hn::LoadU(d, eta_p);
        out_xi = xi, out_eta = eta, out_w = hn::Zero(d), out_ok = hn::Zero(d);
        active = hn::FirstN(d, n);
        last = hn::Not(hn::FirstN(d, hn::Lanes(d)));
    }

    // Retires the lanes in `m` with the given results; false once no lane is left.
    HWY_INLINE bool retire(D d, M m, V x, V e, V w, V ok) {
        out_xi = hn::IfThenElse(m, x, out_xi);
        out_eta = hn::IfThenElse(m, e, out_eta);
        out_w = hn::IfThenElse(m, w, out_w);
        out_ok = hn::IfThenElse(m, ok, out_ok);
        active = hn::AndNot(m, active);
        return !hn::AllFalse(d, active);
    }

    // Iteration `it`; false once every lane has retired.
    HWY_INLINE bool iterate(D d, int it, const V* wc, const IterationConstants& c, const NewtonSettings& s) {
        const V X[3] = {c.one, xi, hn::Mul(xi, xi)}, Y[3] = {c.one, eta, hn::Mul(eta, eta)};
        const V DX[3] = {c.zero, c.one, hn::Mul(c.two, xi)}, DY[3] = {c.zero, c.one, hn::Mul(c.two, eta)};
        V rx = c.zero, ry = c.zero, j00 = c.zero, j01 = c.zero, j10 = c.zero, j11 = c.zero, w = c.zero,
          w_xi = c.zero, w_eta = c.zero;
        evaluate<T>(a, X, Y, DX, DY, rx, j00, j01);
        evaluate<T>(b, X, Y, DX, DY, ry, j10, j11);
        evaluate<T>(wc, X, Y, DX, DY, w, w_xi, w_eta);  // derivatives unused: the compiler drops them
        const V det = j00 * j11 - j01 * j10;
        const V r2 = rx * rx + ry * ry;
        const V tw = c.target * w;
        const M behind = hn::Not(hn::Gt(w, c.zero));
        const M singular = hn::Or(hn::Eq(det, c.zero), hn::Not(hn::IsFinite(det)));
        const M reached = hn::Le(r2 * c.focal2, tw * tw);
        const M stop_now = it >= s.max_iterations ? hn::FirstN(d, hn::Lanes(d)) : hn::Or(hn::Or(last, reached), behind);
        const M finishing = hn::And(active, hn::Or(stop_now, singular));
        if (!hn::AllFalse(d, finishing)) {
            // Acceptance at the returned point, as in the scalar solver.
            const V to_px = c.focal / w;
            const V res_px = hn::Sqrt(r2) * to_px;
            const V det_px = hn::Abs(det * to_px * to_px);
            M ok = hn::And(hn::Lt(res_px, c.tol), hn::Gt(det_px, c.det_tol));
            ok = hn::And(ok, hn::And(hn::IsFinite(xi), hn::IsFinite(eta)));
            ok = hn::AndNot(behind, ok);
            // A singular Jacobian before the stopping rule holds is a failure, as in the scalar code.
            ok = hn::And(ok, stop_now);
            if (!retire(d, finishing, xi, eta, w, hn::IfThenElseZero(ok, c.one))) return false;
        }
        const V escaped_flag = hn::Set(d, -1.0);
        if (it >= s.stall_iterations) {
            const V stall = c.stall * w;
            const M stalled = hn::And(active, hn::Gt(r2 * c.focal2, stall * stall));
            if (!hn::AllFalse(d, stalled) && !retire(d, stalled, xi, eta, out_w, escaped_flag)) return false;
        }
        const V inv_det = c.one / det;
        V dx = (j11 * rx - j01 * ry) * inv_det;
        V dy = (j00 * ry - j10 * rx) * inv_det;
        const V len = hn::Max(hn::Abs(dx), hn::Abs(dy));
        const M clamp = hn::Gt(len, c.max_step);
        if (!hn::AllFalse(d, clamp)) {  // rare after the affine seed: skip the divide otherwise
            const V scale = hn::IfThenElse(clamp, c.max_step / len, c.one);
            dx = dx * scale;
            dy = dy * scale;
        }
        xi = hn::IfThenElse(active, xi - dx, xi);
        eta = hn::IfThenElse(active, eta - dy, eta);
        if (s.escape_margin > 0.0) {
            const M escaped = hn::AndNot(insideDomain<T>(d, xi, eta, s.escape_margin), active);
            if (!hn::AllFalse(d, escaped) && !retire(d, escaped, xi, eta, out_w, escaped_flag)) return false;
        }
        if (c.predict) {  // the step's remainder already below the target: no evaluation to confirm it
            const V step1 = hn::Add(hn::Abs(dx), hn::Abs(dy));
            const M done = hn::AndNot(clamp, hn::And(active, hn::Le(remainder * step1 * step1 * c.focal, c.target * w)));
            if (!hn::AllFalse(d, done)) {
                const V to_px = c.focal / w;
                M ok = hn::Gt(hn::Abs(det * to_px * to_px), c.det_tol);
                ok = hn::And(ok, hn::And(hn::IsFinite(xi), hn::IsFinite(eta)));
                // W at the new point, as the scalar code has it.
                V w_new = c.zero, w_new_xi = c.zero, w_new_eta = c.zero;
                const V X1[3] = {c.one, xi, hn::Mul(xi, xi)}, Y1[3] = {c.one, eta, hn::Mul(eta, eta)};
                const V DX1[3] = {c.zero, c.one, hn::Mul(c.two, xi)}, DY1[3] = {c.zero, c.one, hn::Mul(c.two, eta)};
                evaluate<T>(wc, X1, Y1, DX1, DY1, w_new, w_new_xi, w_new_eta);
                if (!retire(d, done, xi, eta, w_new, hn::IfThenElseZero(ok, c.one))) return false;
            }
        }
        last = hn::And(active, hn::Lt(len, c.step_tol));
        return true;
    }
};

// Two vectors in flight at once: an iteration is one long dependent chain (powers, sums, the
// divide), so a second, independent chain fills the pipeline the first leaves idle.
template <ElementType T>
void solveBatch(const ClipNodes<T>& nodes, const NewtonSettings& s, NewtonBatch& batch) {
    constexpr int kInFlight = 2;
    static_assert(kInFlight * 8 <= NewtonBatch::kPad);
    const D d;
    const std::size_t L = hn::Lanes(d);
    const ExpandedNodes<T> expanded(nodes);
    V wc[Monomials<T>::kCount];
    for (int m = 0; m < Monomials<T>::kCount; ++m) wc[m] = hn::Set(d, expanded.cw[m]);
    const IterationConstants c(d, s);
    const NewtonRemainderWeights<T> weights(s.escape_margin);
    for (std::size_t k = 0; k < batch.count; k += kInFlight * L) {
        auto solve = [&](std::size_t at) {
            return VectorSolve<T>(d, expanded, wc, weights, batch.xn.data() + at, batch.yn.data() + at,
                                  batch.xi.data() + at, batch.eta.data() + at,
                                  at < batch.count ? std::min(L, batch.count - at) : 0);
        };
        VectorSolve<T> v[kInFlight] = {solve(k), solve(k + L)};
        bool running[kInFlight];
        bool any = false;
        for (int u = 0; u < kInFlight; ++u) any = (running[u] = !hn::AllFalse(d, v[u].active)) || any;
        for (int it = 0; any; ++it) {
            any = false;
            for (int u = 0; u < kInFlight; ++u)
                if (running[u]) any = (running[u] = v[u].iterate(d, it, wc, c, s)) || any;
        }
        for (int u = 0; u < kInFlight; ++u) {
            const std::size_t at = k + u * L;
            hn::StoreU(v[u].out_xi, d, batch.xi.data() + at);
            hn::StoreU(v[u].out_eta, d, batch.eta.data() + at);
            hn::StoreU(v[u].out_w, d, batch.depth.data() + at);
            hn::StoreU(v[u].out_ok, d, batch.converged.data() + at);
        }
    }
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
