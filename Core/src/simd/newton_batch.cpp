// SIMD Newton batch (see newton_batch.hpp). Compiled once per Highway target (AVX2, AVX-512, ...)
// by foreach_target; HWY_DYNAMIC_DISPATCH picks the best one this CPU supports at run time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/newton_batch.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "simd/newton_batch.hpp"

#include <limits>

HWY_BEFORE_NAMESPACE();
namespace dicraster::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;

// Shape functions and derivatives (element.hpp's ElementTraits, written for vectors).
template <ElementType T>
HWY_INLINE void shapeV(D d, V xi, V eta, V* N, V* dxi, V* deta) {
    const V one = hn::Set(d, 1.0), two = hn::Set(d, 2.0), four = hn::Set(d, 4.0);
    const V half = hn::Set(d, 0.5), quarter = hn::Set(d, 0.25);
    if constexpr (T == ElementType::Tri6) {
        const V l0 = one - xi - eta;
        N[0] = l0 * (two * l0 - one);
        N[1] = xi * (two * xi - one);
        N[2] = eta * (two * eta - one);
        N[3] = four * l0 * xi;
        N[4] = four * xi * eta;
        N[5] = four * eta * l0;
        dxi[0] = one - four * l0;
        dxi[1] = four * xi - one;
        dxi[2] = hn::Zero(d);
        dxi[3] = four * (l0 - xi);
        dxi[4] = four * eta;
        dxi[5] = hn::Neg(four * eta);
        deta[0] = one - four * l0;
        deta[1] = hn::Zero(d);
        deta[2] = four * eta - one;
        deta[3] = hn::Neg(four * xi);
        deta[4] = four * xi;
        deta[5] = four * (l0 - eta);
    } else if constexpr (T == ElementType::Quad4) {
        const V xm = one - xi, xp = one + xi, em = one - eta, ep = one + eta;
        N[0] = quarter * xm * em;
        N[1] = quarter * xp * em;
        N[2] = quarter * xp * ep;
        N[3] = quarter * xm * ep;
        dxi[0] = hn::Neg(quarter * em);
        dxi[1] = quarter * em;
        dxi[2] = quarter * ep;
        dxi[3] = hn::Neg(quarter * ep);
        deta[0] = hn::Neg(quarter * xm);
        deta[1] = hn::Neg(quarter * xp);
        deta[2] = quarter * xp;
        deta[3] = quarter * xm;
    } else if constexpr (T == ElementType::Quad8) {
        const V xm = one - xi, xp = one + xi, em = one - eta, ep = one + eta;
        const V bx = one - xi * xi, by = one - eta * eta;
        N[0] = quarter * xm * em * (hn::Neg(xi) - eta - one);
        N[1] = quarter * xp * em * (xi - eta - one);
        N[2] = quarter * xp * ep * (xi + eta - one);
        N[3] = quarter * xm * ep * (hn::Neg(xi) + eta - one);
        N[4] = half * bx * em;
        N[5] = half * xp * by;
        N[6] = half * bx * ep;
        N[7] = half * xm * by;
        dxi[0] = quarter * em * (two * xi + eta);
        dxi[1] = quarter * em * (two * xi - eta);
        dxi[2] = quarter * ep * (two * xi + eta);
        dxi[3] = quarter * ep * (two * xi - eta);
        dxi[4] = hn::Neg(xi * em);
        dxi[5] = half * by;
        dxi[6] = hn::Neg(xi * ep);
        dxi[7] = hn::Neg(half * by);
        deta[0] = quarter * xm * (xi + two * eta);
        deta[1] = quarter * xp * (hn::Neg(xi) + two * eta);
        deta[2] = quarter * xp * (xi + two * eta);
        deta[3] = quarter * xm * (hn::Neg(xi) + two * eta);
        deta[4] = hn::Neg(half * bx);
        deta[5] = hn::Neg(eta * xp);
        deta[6] = half * bx;
        deta[7] = hn::Neg(eta * xm);
    } else {
        static_assert(T == ElementType::Quad9);
        // Tensor-product Lagrange on nodes (-1, 1, 0) per axis; see ElementTraits<Quad9>.
        V nx[3], dx[3], ny[3], dy[3];
        nx[0] = half * xi * (xi - one), nx[1] = half * xi * (xi + one), nx[2] = one - xi * xi;
        dx[0] = xi - half, dx[1] = xi + half, dx[2] = hn::Neg(two * xi);
        ny[0] = half * eta * (eta - one), ny[1] = half * eta * (eta + one), ny[2] = one - eta * eta;
        dy[0] = eta - half, dy[1] = eta + half, dy[2] = hn::Neg(two * eta);
        constexpr int a[9] = {0, 1, 1, 0, 2, 1, 2, 0, 2};
        constexpr int b[9] = {0, 0, 1, 1, 0, 2, 1, 2, 2};
        for (int i = 0; i < 9; ++i) {
            N[i] = nx[a[i]] * ny[b[i]];
            dxi[i] = dx[a[i]] * ny[b[i]];
            deta[i] = nx[a[i]] * dy[b[i]];
        }
    }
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
    constexpr int n = ElementTraits<T>::kNodes;
    const V xn = hn::LoadU(d, xn_p), yn = hn::LoadU(d, yn_p);
    V a[n], b[n];
    for (int i = 0; i < n; ++i) {
        const V w = hn::Set(d, nodes.W[i]);
        a[i] = hn::MulSub(xn, w, hn::Set(d, nodes.X[i]));
        b[i] = hn::MulSub(yn, w, hn::Set(d, nodes.Y[i]));
    }
    V xi = hn::LoadU(d, xi_p), eta = hn::LoadU(d, eta_p);
    V out_xi = xi, out_eta = eta, out_w = hn::Zero(d), out_ok = hn::Zero(d);
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
    const V focal = hn::Set(d, s.focal), focal2 = hn::Set(d, s.focal * s.focal);
    const V target = hn::Set(d, s.target_residual_px), tol = hn::Set(d, s.residual_tolerance_px);
    const V det_tol = hn::Set(d, s.det_tolerance), max_step = hn::Set(d, s.max_step);
    const V step_tol = hn::Set(d, s.step_tolerance);
    M active = hn::FirstN(d, hn::Lanes(d));
    M last = hn::Not(active);
    V N[n], dxi[n], deta[n];
    for (int it = 0;; ++it) {
        shapeV<T>(d, xi, eta, N, dxi, deta);
        V rx = zero, ry = zero, w = zero, j00 = zero, j01 = zero, j10 = zero, j11 = zero;
        for (int i = 0; i < n; ++i) {
            rx = hn::MulAdd(N[i], a[i], rx);
            ry = hn::MulAdd(N[i], b[i], ry);
            w = hn::MulAdd(N[i], hn::Set(d, nodes.W[i]), w);
            j00 = hn::MulAdd(dxi[i], a[i], j00);
            j01 = hn::MulAdd(deta[i], a[i], j01);
            j10 = hn::MulAdd(dxi[i], b[i], j10);
            j11 = hn::MulAdd(deta[i], b[i], j11);
        }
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
        const V scale = hn::IfThenElse(clamp, max_step / len, one);
        dx = dx * scale;
        dy = dy * scale;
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
